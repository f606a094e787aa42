// The installed name of hofa/numerics/backward_differences.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/backward_differences.h"
