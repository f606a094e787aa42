// The installed name of hofa/law/loop_effects.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/law/loop_effects.h"
