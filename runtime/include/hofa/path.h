// The installed name of hofa/law/path.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/path.h"
