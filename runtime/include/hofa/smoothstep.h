// The installed name of hofa/numerics/smoothstep.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/smoothstep.h"
