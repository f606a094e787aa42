// The installed name of hofa/numerics/pole_placement.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/pole_placement.h"
