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

// How a mission's paths are formed: the squared integral of the k-th derivative least (k =
// `minimized`); at a waypoint at rest every derivative 1..k-1 zero; derivatives 0..2k-2
// continuous at the others (one of them free where a derivative is given); pieces of degree
// 2k - 1. For a law that reads r, r', ..., r^(jets-1), k >= jets keeps every jet it reads
// continuous at a stop too, and an end at rest holds.
struct MissionShape {
  int minimized = 4;
  int rest = 3;        // k - 1
  int continuity = 6;  // 2k - 2
  int degree = 7;      // 2k - 1
};
[[nodiscard]] MissionShape mission_shape(int minimized);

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
