// The MJCF model's load in a child process within MjcfLimits (mujoco_plant.h, SECURITY.md):
// MuJoCo parses and compiles it there and sends the compiled model back. Internal to the runtime.
#pragma once

#include <mujoco/mujoco.h>

#include <string>

#include "hofa/plants/mujoco_plant.h"

namespace hofa {

// The compiled model (the caller frees it with mj_deleteModel), MuJoCo's warnings in
// `warnings`; throws hofa::Error saying how the load ended where it did not load.
[[nodiscard]] mjModel* load_isolated(const std::string& path, const MjcfLimits& limits, std::string& warnings);

}  // namespace hofa
