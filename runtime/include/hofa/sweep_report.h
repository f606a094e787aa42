// The installed name of hofa/sweeps/sweep_report.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/sweeps/sweep_report.h"
