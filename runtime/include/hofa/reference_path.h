// The installed name of hofa/law/reference_path.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/reference_path.h"
