// The files of an MJCF model, read by hofa before MuJoCo reads them (SECURITY.md, "An MJCF
// model"): the model, the files its <include>s name (MuJoCo 2.2.2 resolves each against the
// model's directory, and splices the included file's top elements in the include's place), and
// the asset files its <mesh>, <hfield>, <texture> and <skin> elements name (against the
// <compiler>'s meshdir or texturedir unless absolute). Each must be a regular file (never a
// device or a FIFO, opened without blocking) of bounded size; the includes bounded in number and
// depth, the elements' nesting bounded across them; the height fields' and textures' sizes
// bounded; every face of an OBJ mesh naming vertices, normals and texture coordinates that it
// has (MuJoCo's OBJ loader reads past them otherwise).
#pragma once

#include <string>
#include <vector>

#include "hofa/plants/mujoco_plant.h"

namespace hofa {

// The files read (the model first, then its includes and assets, as named for opening). Throws
// hofa::Error({path, 0, 0}, ...) naming the file at fault and the bound it passes.
std::vector<std::string> check_mjcf_bundle(const std::string& path, const MjcfLimits& limits);

}  // namespace hofa
