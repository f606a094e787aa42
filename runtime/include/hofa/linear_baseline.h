// The installed name of hofa/control/linear_baseline.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/control/linear_baseline.h"
