// The installed name of hofa/simulation/simulation.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/simulation/simulation.h"
