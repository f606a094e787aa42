// The installed name of hofa/numerics/sine.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/sine.h"
