// The installed name of hofa/law/law.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/law.h"
