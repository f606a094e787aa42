// The installed name of hofa/numerics/uz1_range.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/uz1_range.h"
