// Missions from the command line (docs/spec.md "mission", docs/usage.md "hofa plan"): the
// waypoints' path flown, hofa plan's peaks against a flown run's, an infeasible mission refused
// before anything is compiled, and each refusal of a mission's spec at its place.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::number_after;
using hofa_test::run_hofa;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

std::string bicopter_with(const std::string& from, const std::string& to) {
  std::string spec = slurp(kSource / "models/bicopter_mission.yaml");
  const std::size_t at = spec.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? spec : spec.replace(at, from.size(), to);
}

// Per CSV column, the largest |value| and where (its signed value, its time).
std::map<std::string, std::pair<double, double>> csv_peaks(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::pair<double, double>> peaks;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> values;
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
    for (std::size_t i = 1; i < values.size() && i < names.size(); ++i) {
      auto& peak = peaks[names[i]];
      if (std::abs(values[i]) > std::abs(peak.first)) peak = {values[i], values[0]};
    }
  }
  return peaks;
}

}  // namespace

// The waypoints are reached: the flown x and z pass each within the sampled loop's deviation.
TEST(Mission, TheBicopterFliesThroughItsWaypoints) {
  const fs::path dir = fresh_directory("mission_fly");
  const hofa_test::Run run =
      run_hofa("sim '" + (kSource / "models/bicopter_mission.yaml").string() + "' --csv flight.csv --json flight.json", dir,
               "HOFA_CACHE_DIR=" + (dir / "cache").string());
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string csv = slurp(dir / "flight.csv");
  const std::map<double, std::pair<double, double>> waypoints = {{0, {0, 1}}, {4, {2, 1.5}}, {8, {4, 1}}, {12, {0, 1}}};
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.substr(0, 14), "t,x,z,theta,x'");
  int found = 0;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    for (const auto& [t, point] : waypoints) {
      if (std::abs(v[0] - t) > 1e-9) continue;
      ++found;
      EXPECT_NEAR(v[1], point.first, 1e-4) << "x at t = " << t;
      EXPECT_NEAR(v[2], point.second, 1e-4) << "z at t = " << t;
    }
  }
  EXPECT_EQ(found, 4);
  // The sampled loop stays within its zero-order hold's deviation of the assigned linear loop.
  EXPECT_LT(number_after(slurp(dir / "flight.json"), "\"max_deviation_from_linear\": "), 1e-4);
}

// hofa plan, which simulates no plant, against the peaks of the flown run: within 1%.
TEST(Mission, PlanPeaksAreTheFlownRunsWithinOnePercent) {
  const fs::path dir = fresh_directory("mission_plan");
  const std::string spec = "'" + (kSource / "models/bicopter_mission.yaml").string() + "'";
  const hofa_test::Run plan = run_hofa("plan " + spec + " --json plan.json", dir);
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_NE(plan.out.find("feasible: every input stays within its limits\n"), std::string::npos) << plan.out;
  EXPECT_FALSE(fs::exists(dir / "cache"));  // nothing compiled
  const hofa_test::Run sim = run_hofa("sim " + spec + " --csv flight.csv", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  ASSERT_EQ(sim.status, 0) << sim.err;
  const auto flown = csv_peaks(slurp(dir / "flight.csv"));
  const std::string json = slurp(dir / "plan.json");
  EXPECT_NE(json.find("\"feasible\": true"), std::string::npos);
  int compared = 0;
  for (const std::string name : {"x", "z", "theta", "x'", "z'", "theta'", "f1", "f2"}) {
    const double planned = number_after(json, "\"" + name + "\": {\"value\": ");
    const double when = number_after(json.substr(json.find("\"" + name + "\": {\"value\": ")), "\"t\": ");
    ASSERT_EQ(flown.count(name), 1u) << name;
    EXPECT_NEAR(planned, flown.at(name).first, 0.01 * std::abs(flown.at(name).first)) << name;
    EXPECT_NEAR(when, flown.at(name).second, 0.01 * 14) << name;
    ++compared;
  }
  EXPECT_EQ(compared, 8);
}

// Rotors of 6 N where the mission asks 6.01: hofa plan says when and which, exits 2; hofa sim
// refuses before it compiles (no cache is made), and --fly-infeasible flies it saturated.
TEST(Mission, AnInfeasibleMissionIsRefusedBeforeAnyCompile) {
  const fs::path dir = fresh_directory("mission_infeasible");
  write_file(dir / "tight.yaml", bicopter_with("fmax: 7}", "fmax: 6}"));
  const hofa_test::Run plan = run_hofa("plan tight.yaml", dir);
  EXPECT_EQ(plan.status, 2);
  EXPECT_NE(plan.out.find("not feasible: the mission asks f2 = 6.013 N at t = 2.095 s, above its upper limit 6 N "
                          "(first beyond it at t = 1.686 s)\n"),
            std::string::npos)
      << plan.out;
  const std::string cache = "HOFA_CACHE_DIR=" + (dir / "cache").string();
  const hofa_test::Run sim = run_hofa("sim tight.yaml --json run.json", dir, cache);
  EXPECT_EQ(sim.status, 1);
  EXPECT_EQ(sim.err, "tight.yaml:23:3: error: the mission asks f2 = 6.013 N at t = 2.095 s, above its upper limit 6 N "
                     "(first beyond it at t = 1.686 s); hofa plan shows the mission's peaks, --fly-infeasible flies it anyway\n");
  EXPECT_FALSE(fs::exists(dir / "cache"));
  EXPECT_FALSE(fs::exists(dir / "run.json"));
  const hofa_test::Run flown = run_hofa("sim tight.yaml --fly-infeasible", dir, cache);
  EXPECT_EQ(flown.status, 0) << flown.err;
  EXPECT_NE(flown.out.find("saturated"), std::string::npos) << flown.out;
}

// Each mistake in a mission at its place, with nothing written.
TEST(Mission, EachMistakeIsRefusedAtItsPlace) {
  const fs::path dir = fresh_directory("mission_refusals");
  const std::vector<std::pair<std::pair<std::string, std::string>, std::string>> cases = {
      {{"- {t: 4, x: 2, z: 1.5}", "- {t: 4, y: 2, z: 1.5}"},
       "bad.yaml:25:14: error: 'y' is not a controlled output (control: has x, z)"},
      {{"- {t: 8, x: 4, z: 1}", "- {t: 3, x: 4, z: 1}"},
       "bad.yaml:26:11: error: the waypoints' times must increase: t = 3 follows t = 4"},
      {{"- {t: 12, x: 0, z: 1}", "- {t: 12, x: 0}"},
       "bad.yaml:27:7: error: the last waypoint must place every output of the mission: 'z' is missing"},
      {{"x: {characteristic: (s+3)^4}", "x: {characteristic: (s+3)^4, reference: sin(t)}"},
       "bad.yaml:20:43: error: 'x' follows the mission: give it no reference"},
      {{"  waypoints:", "  speed: 1\n  waypoints:"},
       "bad.yaml:25:11: error: give the mission a speed or its waypoints t, not both"},
      {{"  waypoints:", "  minimize: jolt\n  waypoints:"},
       "bad.yaml:23:13: error: minimize must be velocity, acceleration, jerk, snap, crackle, pop"},
      {{"- {t: 4, x: 2, z: 1.5}", "- {t: 4, x: 2, z: 1.5, derivatives: still}"},
       "bad.yaml:25:41: error: a waypoint's derivatives must be rest or free"},
      {{"- {t: 4, x: 2, z: 1.5}", "- {t: 4, x: 2, z: 1.5, derivatives: rest, \"x'\": 1}"},
       "bad.yaml:25:48: error: a waypoint at rest takes no derivative; say derivatives: free, or leave it out"},
      {{"- {t: 4, x: 2, z: 1.5}", "- {x: 2, z: 1.5}"}, "bad.yaml:25:7: error: a waypoint needs its time t (or the mission a speed)"},
  };
  for (const auto& [edit, message] : cases) {
    write_file(dir / "bad.yaml", bicopter_with(edit.first, edit.second));
    const hofa_test::Run run = run_hofa("plan bad.yaml --json plan.json", dir);
    EXPECT_EQ(run.status, 1) << edit.second;
    EXPECT_EQ(run.err, message + "\n") << edit.second;
    EXPECT_FALSE(fs::exists(dir / "plan.json"));
  }
}

// A velocity at a waypoint and times from a speed: the path honours both.
TEST(Mission, AVelocityAtAWaypointAndTimesFromASpeed) {
  const fs::path dir = fresh_directory("mission_speed");
  std::string spec = bicopter_with("- {t: 4, x: 2, z: 1.5}", "- {t: 4, x: 2, z: 1.5, \"x'\": 0.75}");
  write_file(dir / "velocity.yaml", spec);
  const hofa_test::Run run = run_hofa("sim velocity.yaml --csv flight.csv", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string csv = slurp(dir / "flight.csv");
  const std::size_t row = csv.find("\n4,");
  ASSERT_NE(row, std::string::npos);
  std::stringstream line(csv.substr(row + 1, csv.find('\n', row + 1) - row - 1));
  std::vector<double> v;
  for (std::string cell; std::getline(line, cell, ',');) v.push_back(std::stod(cell));
  EXPECT_NEAR(v[1], 2, 1e-4);     // x
  EXPECT_NEAR(v[4], 0.75, 1e-3);  // x'
  // With speed 1 m/s, the times are the distances: sqrt(2^2 + 0.5^2), then 2.06, then 4.
  std::string timed = slurp(kSource / "models/bicopter_mission.yaml");
  for (const char* t : {"t: 0, ", "t: 4, ", "t: 8, ", "t: 12, "}) timed.erase(timed.find(t), std::string(t).size());
  timed.replace(timed.find("  waypoints:"), 12, "  speed: 1\n  waypoints:");
  write_file(dir / "speed.yaml", timed);
  const hofa_test::Run flight = run_hofa("sim speed.yaml --duration 10 --csv speed.csv", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  ASSERT_EQ(flight.status, 0) << flight.err;
  // The far waypoint, x = 4, at 2 sqrt(2^2 + 0.5^2) = 4.1231 s; the end, x = 0, at 8.1231 s.
  std::istringstream rows(slurp(dir / "speed.csv"));
  std::string sample;
  std::getline(rows, sample);
  std::map<double, double> x_at{{4.123, 4}, {8.123, 0}, {10, 0}};
  int seen = 0;
  while (std::getline(rows, sample)) {
    const double t = std::stod(sample), x = std::stod(sample.substr(sample.find(',') + 1));
    for (const auto& [when, expected] : x_at) {
      if (std::abs(t - when) > 1e-6) continue;
      EXPECT_NEAR(x, expected, 2e-3) << "x at t = " << when;
      ++seen;
    }
  }
  EXPECT_EQ(seen, 3);
}
