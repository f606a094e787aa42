// The installed name of hofa/numerics/path_design.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/path_design.h"
