// The installed name of hofa/plants/mujoco_plant.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/plants/mujoco_plant.h"
