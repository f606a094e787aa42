// The installed name of hofa/sweeps/tune_report.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/sweeps/tune_report.h"
