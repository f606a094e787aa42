// The installed name of hofa/law/sampled_loop.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/sampled_loop.h"
