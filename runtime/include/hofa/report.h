// The installed name of hofa/reports/report.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/reports/report.h"
