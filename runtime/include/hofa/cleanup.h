// The installed name of hofa/base/cleanup.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/base/cleanup.h"
