// The installed name of hofa/numerics/normal_sequence.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/numerics/normal_sequence.h"
