// The spec's `mission:` (docs/spec.md "mission", docs/design.md §2 "Missions"): per output on
// it, the minimum-derivative path through its waypoints (numerics/path_design.h), at the
// spec's parameter values. The path is data the compiled law reads at run time, never code.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <hofa/path_design.h>

#include "model/model.h"
#include "model/reference_paths.h"
#include "spec/spec.h"

namespace hofa {

// How a mission's paths are formed for a law that reads `jets` reference jets r, r', ...: the
// squared integral of the `minimized` derivative least; at a waypoint at rest, every derivative
// 1..rest zero; derivatives 0..continuity continuous at the others; pieces of `degree`.
struct MissionShape {
  int minimized = 4;
  int rest = 3;        // max(minimized - 1, jets - 1)
  int continuity = 6;  // max(2 minimized - 2, jets - 1)
  int degree = 7;      // max(2 minimized - 1, 2 rest + 1)
};
[[nodiscard]] MissionShape mission_shape(int minimized, int jets);

struct Mission {
  MissionShape shape;
  std::vector<double> times;                               // of the waypoints
  ReferencePaths paths;  // per output (nullopt: off the mission)
  // The waypoints for plots: per output on the mission (names), its value at each waypoint
  // (NaN where the waypoint leaves it free).
  std::vector<std::string> outputs;
  std::vector<std::vector<double>> values;  // waypoint x outputs
};

// The spec's mission for the law's `outputs` (in their order) reading `jets` jets; nullopt
// without one. Throws hofa::Error at the entry to blame: an unknown output, an output that also
// has a reference, times that do not increase, a first or last waypoint without every output on
// the mission, waypoints at one place with `speed`, a path the conditions do not determine.
[[nodiscard]] std::optional<Mission> read_mission(const Spec& spec, const Model& model,
                                                  const std::vector<std::string>& outputs, int jets);

}  // namespace hofa
