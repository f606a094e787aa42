// The installed name of hofa/numerics/lanes.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/lanes.h"
