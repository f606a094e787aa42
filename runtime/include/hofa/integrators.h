// The installed name of hofa/numerics/integrators.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/integrators.h"
