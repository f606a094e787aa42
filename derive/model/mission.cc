#include "model/mission.h"

#include <hofa/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "model/observer.h"
#include "spec/expression_parser.h"
#include "spec/names.h"

namespace hofa {
namespace {

const std::vector<std::string> kDerivativeWords = {"velocity", "acceleration", "jerk", "snap", "crackle", "pop"};
const std::string kContext = "in a mission (its values may use the parameters)";

std::string listed(const std::vector<std::string>& names) {
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

// x'' -> ("x", 2).
std::pair<std::string, int> split_primes(const std::string& name) {
  std::size_t end = name.size();
  while (end > 0 && name[end - 1] == '\'') --end;
  return {name.substr(0, end), static_cast<int>(name.size() - end)};
}

}  // namespace

MissionShape mission_shape(int minimized) {
  return {minimized, minimized - 1, 2 * minimized - 2, 2 * minimized - 1};
}

std::optional<Mission> read_mission(const Spec& spec, const Model& model, const std::vector<std::string>& outputs,
                                    int jets) {
  if (!spec.mission) return std::nullopt;
  const Spec::Mission& m = *spec.mission;
  int minimized = std::max(4, jets);  // snap, or the first derivative the law does not read
  if (m.minimize) {
    const auto word = std::find(kDerivativeWords.begin(), kDerivativeWords.end(), m.minimize->text);
    if (word == kDerivativeWords.end()) throw Error(m.minimize->where, "minimize must be " + listed(kDerivativeWords));
    minimized = static_cast<int>(word - kDerivativeWords.begin()) + 1;
    if (minimized < jets) {
      throw Error(m.minimize->where, "the law reads r up to its derivative " + std::to_string(jets - 1) + ", which minimum " +
                                         m.minimize->text + " leaves discontinuous at a waypoint at rest: minimize " +
                                         kDerivativeWords[static_cast<std::size_t>(jets - 1)] + " or a higher derivative");
    }
  }
  Mission mission;
  mission.shape = mission_shape(minimized);
  const MissionShape& shape = mission.shape;
  const std::size_t points = m.waypoints.size();

  // The outputs on the mission, in the law's order, and each waypoint's entries by output and derivative.
  std::vector<std::map<std::pair<int, int>, const Spec::Mission::Waypoint::Value*>> entries(points);
  std::vector<bool> on(outputs.size(), false);
  for (std::size_t i = 0; i < points; ++i) {
    for (const auto& v : m.waypoints[i].values) {
      const auto [base, primes] = split_primes(v.name.text);
      const auto o = std::find(outputs.begin(), outputs.end(), base);
      if (o == outputs.end()) {
        const std::string closest = closest_name(base, outputs);
        throw Error(v.name.where, "'" + base + "' is not a controlled output (control: has " + listed(outputs) + ")" +
                                      (closest.empty() ? "" : "; did you mean '" + closest + "'?"));
      }
      if (primes > shape.rest) {
        throw Error(v.name.where, "a waypoint gives derivatives below the minimized one, up to " +
                                      std::to_string(shape.rest) + " primes");
      }
      const int index = static_cast<int>(o - outputs.begin());
      on[static_cast<std::size_t>(index)] = true;
      entries[i][{index, primes}] = &v;
    }
  }
  for (const Spec::Control& c : spec.control) {
    const auto o = std::find(outputs.begin(), outputs.end(), c.output.text);
    if (o != outputs.end() && on[static_cast<std::size_t>(o - outputs.begin())] && (c.reference || c.csv)) {
      throw Error(c.reference ? c.reference->where : c.csv->where, "'" + c.output.text + "' follows the mission: give it no reference");
    }
  }
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    if (!on[o]) continue;
    mission.outputs.push_back(outputs[o]);
    for (const std::size_t end : {std::size_t{0}, points - 1}) {
      if (entries[end].count({static_cast<int>(o), 0}) == 0) {
        throw Error(m.waypoints[end].where, std::string("the ") + (end == 0 ? "first" : "last") +
                                                " waypoint must place every output of the mission: '" + outputs[o] +
                                                "' is missing");
      }
    }
  }
  const auto value_of = [&](const Spec::Mission::Waypoint::Value& v) {
    return constant_at_spec_values(model, v.value, "a waypoint's value", kContext);
  };

  // The times: each waypoint's t, or from the distances at `speed`.
  if (m.speed) {
    const double speed = constant_at_spec_values(model, *m.speed, "the speed", kContext);
    if (!(speed > 0) || !std::isfinite(speed)) throw Error(m.speed->where, "the speed must be positive");
    std::map<std::string, std::string> units(spec.units.begin(), spec.units.end());
    mission.times.push_back(0);
    for (std::size_t i = 0; i + 1 < points; ++i) {
      double squares = 0;
      for (std::size_t o = 0; o < outputs.size(); ++o) {
        const std::string unit = units.count(outputs[o]) ? units[outputs[o]] : "";
        if (!on[o] || unit == "rad" || unit == "deg") continue;  // angles take no part in the distance
        const auto a = entries[i].find({static_cast<int>(o), 0}), b = entries[i + 1].find({static_cast<int>(o), 0});
        if (a == entries[i].end() || b == entries[i + 1].end()) {
          const auto& w = a == entries[i].end() ? m.waypoints[i] : m.waypoints[i + 1];
          throw Error(w.where, "with speed, every waypoint places every output of the mission: '" + outputs[o] + "' is missing");
        }
        squares += std::pow(value_of(*b->second) - value_of(*a->second), 2);
      }
      if (!(squares > 0)) {
        throw Error(m.waypoints[i + 1].where, "this waypoint is where the one before is: give the waypoints t, not the mission a speed");
      }
      mission.times.push_back(mission.times.back() + std::sqrt(squares) / speed);
    }
    for (const auto& w : m.waypoints) {
      if (w.t) throw Error(w.t->where, "give the mission a speed or its waypoints t, not both");
    }
  } else {
    for (const auto& w : m.waypoints) {
      if (!w.t) throw Error(w.where, "a waypoint needs its time t (or the mission a speed)");
      const double t = constant_at_spec_values(model, *w.t, "a waypoint's time", kContext);
      if (!mission.times.empty() && !(t > mission.times.back())) {
        std::ostringstream text;
        text.precision(17);
        text << "the waypoints' times must increase: t = " << t << " follows t = " << mission.times.back();
        throw Error(w.t->where, text.str());
      }
      mission.times.push_back(t);
    }
  }

  // Per output on the mission, its conditions and its path.
  mission.paths.resize(outputs.size());
  mission.values.assign(points, std::vector<double>(mission.outputs.size(), std::nan("")));
  int column = 0;
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    if (!on[o]) continue;
    PathProblem problem;
    problem.knots = mission.times;
    problem.minimized = shape.minimized;
    problem.continuity = shape.continuity;
    problem.degree = shape.degree;
    for (std::size_t i = 0; i < points; ++i) {
      const auto& w = m.waypoints[i];
      const bool end = i == 0 || i + 1 == points;
      const bool explicit_rest = w.derivatives && w.derivatives->text == "rest";
      const bool rest = w.derivatives ? explicit_rest : end;
      for (int k = 0; k <= shape.rest; ++k) {
        const auto entry = entries[i].find({static_cast<int>(o), k});
        if (entry != entries[i].end()) {
          if (explicit_rest && k > 0) {
            throw Error(entry->second->name.where, "a waypoint at rest takes no derivative; say derivatives: free, or leave it out");
          }
          const double value = value_of(*entry->second);
          problem.conditions.push_back({static_cast<int>(i), k, value});
          if (k == 0) mission.values[i][static_cast<std::size_t>(column)] = value;
        } else if (rest && k >= 1 && k <= shape.rest) {
          problem.conditions.push_back({static_cast<int>(i), k, 0});
        }
      }
    }
    try {
      mission.paths[o] = minimum_derivative_path(problem);
    } catch (const Error& e) {
      throw Error(m.where, "the path of '" + outputs[o] + "': " + e.message());
    }
    ++column;
  }
  return mission;
}

}  // namespace hofa
