// The installed name of hofa/law/law_abi.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/law_abi.h"
