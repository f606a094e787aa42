// The installed name of hofa/control/controllers.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/control/controllers.h"
