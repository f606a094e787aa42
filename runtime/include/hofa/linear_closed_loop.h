// The installed name of hofa/law/linear_closed_loop.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/linear_closed_loop.h"
