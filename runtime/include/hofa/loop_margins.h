// The installed name of hofa/numerics/loop_margins.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/loop_margins.h"
