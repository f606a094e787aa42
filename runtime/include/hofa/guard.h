// The installed name of hofa/numerics/guard.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/guard.h"
