// The installed name of hofa/base/process.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/base/process.h"
