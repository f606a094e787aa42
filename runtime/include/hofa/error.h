// The installed name of hofa/base/error.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/base/error.h"
