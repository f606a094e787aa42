// The spec's `mission:` (docs/spec.md "mission"): its shape, each entry at its place.
#include "spec/reader.h"

namespace hofa {

Spec::Mission SpecReader::read_mission(const YAML::Node& mission) const {
  if (!mission.IsMap()) fail(mission, "mission must be a map with waypoints (and minimize, speed)");
  only_keys(mission, {"waypoints", "minimize", "speed"}, "in mission");
  Spec::Mission result;
  result.where = at(mission);
  if (mission["minimize"]) result.minimize = scalar(mission["minimize"], "minimize");
  if (mission["speed"]) result.speed = scalar(mission["speed"], "speed");
  const YAML::Node& waypoints = required(mission, "waypoints", mission);
  if (!waypoints.IsSequence() || waypoints.size() < 2) fail(waypoints, "waypoints must be a list of two or more");
  if (waypoints.size() > 10000) fail(waypoints, "a mission holds at most 10000 waypoints");
  for (const YAML::Node& point : waypoints) {
    if (!point.IsMap()) fail(point, "a waypoint must be a map of t and output: value");
    Spec::Mission::Waypoint w;
    w.where = at(point);
    for (const auto& entry : point) {
      const Text key = scalar(entry.first, "a waypoint's key");
      if (key.text == "t") {
        w.t = scalar(entry.second, "a waypoint's time");
      } else if (key.text == "derivatives") {
        w.derivatives = scalar(entry.second, "derivatives");
        if (w.derivatives->text != "rest" && w.derivatives->text != "free") {
          throw Error(w.derivatives->where, "a waypoint's derivatives must be rest or free");
        }
      } else {
        w.values.push_back({key, scalar(entry.second, "a waypoint's value")});
      }
    }
    result.waypoints.push_back(std::move(w));
  }
  return result;
}

}  // namespace hofa
