// Missions from the command line (docs/spec.md "mission", docs/usage.md "hofa plan"): the
// waypoints' path flown, hofa plan's peaks against a flown run's, an infeasible mission refused
// before anything is compiled, and each refusal of a mission's spec at its place.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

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
  EXPECT_NE(plan.out.find("not feasible: the mission asks f2 = 6.021 N at t = 2.435 s, above its upper limit 6 N "
                          "(first beyond it at t = 1.863 s)\n"),
            std::string::npos)
      << plan.out;
  const std::string cache = "HOFA_CACHE_DIR=" + (dir / "cache").string();
  const hofa_test::Run sim = run_hofa("sim tight.yaml --json run.json", dir, cache);
  EXPECT_EQ(sim.status, 1);
  EXPECT_EQ(sim.err, "tight.yaml:23:3: error: the mission asks f2 = 6.021 N at t = 2.435 s, above its upper limit 6 N "
                     "(first beyond it at t = 1.863 s); hofa plan shows the mission's peaks, --fly-infeasible flies it anyway\n");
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
      {{"  waypoints:", "  minimize: snap\n  waypoints:"},
       "bad.yaml:23:13: error: the law reads r up to its derivative 4, which minimum snap leaves discontinuous at a "
       "waypoint at rest: minimize crackle or a higher derivative"},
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

// A reference from a CSV file's samples: sin t sampled at 100 Hz flies as the closed form does.
TEST(CsvReference, SamplesOfTheSeedsSineFlyAsTheClosedForm) {
  const fs::path dir = fresh_directory("csv_sine");
  std::ostringstream csv;
  csv.precision(17);
  csv << "t, x_ref, count\n";
  for (int i = 0; i <= 1100; ++i) csv << i * 0.01 << ", " << std::sin(i * 0.01) << ", " << i << "\n";
  write_file(dir / "ref.csv", csv.str());
  write_file(dir / "seed.yaml", hofa_test::seed_with("reference: sin(t)}", "reference: {csv: ref.csv, column: x_ref}}"));
  const std::string cache = "HOFA_CACHE_DIR=" + (dir / "cache").string();
  const hofa_test::Run data = run_hofa("sim seed.yaml --json data.json", dir, cache);
  ASSERT_EQ(data.status, 0) << data.err;
  const hofa_test::Run closed = run_hofa("sim '" + (kSource / "models/planar_quadrotor.yaml").string() + "' --json closed.json", dir, cache);
  ASSERT_EQ(closed.status, 0) << closed.err;
  const std::string a = slurp(dir / "data.json"), b = slurp(dir / "closed.json");
  for (const char* key : {"\"rms_error\": ", "\"max_error\": ", "\"max_deviation_from_linear\": "}) {
    EXPECT_NEAR(number_after(a, key), number_after(b, key), 1e-9) << key;
  }
  // An edit of the data compiles nothing.
  write_file(dir / "ref.csv", csv.str() + "11.01, 0.99999, 1101\n");
  const hofa_test::Run edited = run_hofa("sim seed.yaml", dir, cache);
  ASSERT_EQ(edited.status, 0) << edited.err;
  EXPECT_NE(edited.err.find("hofa: law from cache "), std::string::npos) << edited.err;
}

// A CSV file is untrusted input: each fault at its row and column, nothing written.
TEST(CsvReference, EachFaultOfTheFileIsPlacedAndWritesNothing) {
  const fs::path dir = fresh_directory("csv_faults");
  write_file(dir / "seed.yaml", hofa_test::seed_with("reference: sin(t)}", "reference: {csv: ref.csv, column: x_ref}}"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"t,x_ref\n0,0\n0.1,0.1\n0.2,abc\n0.3,0.3\n", "ref.csv:4:5: error: 'abc' is not a finite number"},
      {"t,x_ref\n0,0\n0.1,0.1\n0.2,nan\n0.3,0.3\n", "ref.csv:4:5: error: 'nan' is not a finite number"},
      {"t,x_ref\n0,0\n0.2,0.1\n0.1,0.2\n0.3,0.3\n", "ref.csv:4:1: error: t = 0.10000000000000001 does not follow t = 0.20000000000000001: the times must increase"},
      {"t,x_ref\n0,0\n0.1,0.1,7\n", "ref.csv:3:1: error: a row of 3 cells where the header names 2"},
      {"time,x_ref\n0,0\n", "ref.csv:1:1: error: the CSV's header has no column t (it names time, x_ref)"},
      {"t,x_ref\n0,0\n0.1,0.1\n0.2,0.2\n", "ref.csv: error: a CSV reference needs 4 rows or more (it has 3)"},
      {"t,y\n0,0\n", "seed.yaml:18:88: error: the CSV file 'ref.csv' has no column 'x_ref' (it names t, y)"},
  };
  for (const auto& [content, message] : cases) {
    write_file(dir / "ref.csv", content);
    const hofa_test::Run run = run_hofa("sim seed.yaml --json run.json", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
    EXPECT_EQ(run.status, 1) << content;
    EXPECT_EQ(run.err, message + "\n") << content;
    EXPECT_FALSE(fs::exists(dir / "run.json"));
    EXPECT_FALSE(fs::exists(dir / "cache"));
  }
  // A link to a file, a FIFO, a path out of the spec's directory: refused unread.
  fs::remove(dir / "ref.csv");
  write_file(dir / "real.csv", "t,x_ref\n0,0\n1,1\n2,2\n3,3\n");
  fs::create_symlink(dir / "real.csv", dir / "ref.csv");
  hofa_test::Run run = run_hofa("sim seed.yaml", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  EXPECT_EQ(run.err, "seed.yaml:18:71: error: the CSV file 'ref.csv' is a symbolic link, which hofa does not follow\n");
  fs::remove(dir / "ref.csv");
  ASSERT_EQ(::mkfifo((dir / "ref.csv").c_str(), 0600), 0);
  run = run_hofa("sim seed.yaml", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  EXPECT_EQ(run.err, "seed.yaml:18:71: error: the CSV file 'ref.csv' is not a regular file\n");
  write_file(dir / "up.yaml", hofa_test::seed_with("reference: sin(t)}", "reference: {csv: ../ref.csv, column: x_ref}}"));
  run = run_hofa("sim up.yaml", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
  EXPECT_EQ(run.err, "up.yaml:18:71: error: a CSV reference is a file in the spec's directory or below it, a relative path without '..'\n");
  EXPECT_FALSE(fs::exists(dir / "cache"));
}

// docs/missions.md's tables: each shipped mission flown at 1 kHz and planned, at the printed digits.
TEST(Mission, TheDocumentedTablesAreWhatHofaGivesNow) {
  const fs::path dir = fresh_directory("mission_docs");
  const std::string doc = slurp(kSource / "docs/missions.md");
  std::map<std::string, std::pair<std::string, std::string>> runs;  // mission -> (sim JSON, plan JSON)
  for (const std::string mission : {"bicopter_mission", "quadrotor_6dof_mission"}) {
    const std::string spec = "'" + (kSource / "models" / (mission + ".yaml")).string() + "'";
    const hofa_test::Run sim = run_hofa("sim " + spec + " --json sim.json", dir, "HOFA_CACHE_DIR=" + (dir / "cache").string());
    ASSERT_EQ(sim.status, 0) << sim.err;
    const hofa_test::Run plan = run_hofa("plan " + spec + " --json plan.json", dir);
    ASSERT_EQ(plan.status, 0) << plan.err;
    runs[mission] = {slurp(dir / "sim.json"), slurp(dir / "plan.json")};
  }
  const std::regex flown(R"(\| (\w+_mission) \| (\w+) \| ([0-9.e+-]+) \| ([0-9.e+-]+) \|)");
  int rows = 0;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), flown); it != std::sregex_iterator(); ++it, ++rows) {
    const std::string& json = runs.at((*it)[1]).first;
    const std::string output = json.substr(json.find("\"" + (*it)[2].str() + "\": {\"rms_error\""));
    EXPECT_EQ(hofa_test::printed_like(number_after(output, "\"max_error\": "), (*it)[3]), (*it)[3]) << it->str();
    EXPECT_EQ(hofa_test::printed_like(number_after(output, "\"max_deviation_from_linear\": "), (*it)[4]), (*it)[4]) << it->str();
  }
  EXPECT_EQ(rows, 6);
  const std::regex planned(R"(\| (\w+_mission) \| (\w+) \| (-?[0-9.]+) \w+ \| ([0-9.]+) \|)");
  rows = 0;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), planned); it != std::sregex_iterator(); ++it, ++rows) {
    const std::string& json = runs.at((*it)[1]).second;
    const std::string key = "\"" + (*it)[2].str() + "\": {\"value\": ";
    EXPECT_EQ(hofa_test::printed_like(number_after(json, key), (*it)[3]), (*it)[3]) << it->str();
    EXPECT_EQ(hofa_test::printed_like(number_after(json.substr(json.find(key)), "\"t\": "), (*it)[4]), (*it)[4]) << it->str();
  }
  EXPECT_EQ(rows, 6);
}

// A spec without limits and without a mission: hofa plan gives its peaks and says there is nothing
// to check; the seed's start asks u1 = g + 8 z_ref'(0) = 17.8 (its first sample).
TEST(Mission, APlanWithoutLimitsHasNothingToCheck) {
  const fs::path dir = fresh_directory("plan_seed");
  const hofa_test::Run plan = run_hofa("plan '" + (kSource / "models/planar_quadrotor.yaml").string() + "' --json -", dir);
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_NE(plan.err.find("feasible: the spec gives no limits to check\n"), std::string::npos) << plan.err;
  EXPECT_NE(plan.out.find("\"feasible\": true"), std::string::npos);
  EXPECT_NEAR(number_after(plan.out, "\"u1\": {\"value\": "), 17.8, 1e-9);
}

// A hand-written piecewise mission: x steps from 1 to 3 over [1, 4] by smoothstep; the reference
// and its jets are exact (the continuous loop is the linear one to round-off), and smoothstep
// elsewhere than in a reference is refused at its place.
TEST(Smoothstep, AStepInAReferenceIsFollowedExactly) {
  const fs::path dir = fresh_directory("smoothstep");
  write_file(dir / "step.yaml", hofa_test::seed_with("reference: sin(t)}", "reference: 1 + 2*smoothstep((t - 1)/3)}"));
  const hofa_test::Run run = run_hofa("sim step.yaml --continuous --csv step.csv --json step.json", dir,
                                      "HOFA_CACHE_DIR=" + (dir / "cache").string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_LT(number_after(slurp(dir / "step.json"), "\"max_deviation_from_linear\": "), 1e-13);
  std::istringstream rows(slurp(dir / "step.csv"));
  std::string row, header;
  std::getline(rows, header);
  const std::size_t x_ref = static_cast<std::size_t>(std::count(header.begin(), header.begin() + static_cast<std::ptrdiff_t>(header.find(",x_ref")), ',')) + 1;
  std::map<double, double> expected{{0.5, 1}, {2.5, 2}, {4.5, 3}};
  int seen = 0;
  while (std::getline(rows, row)) {
    std::vector<double> v;
    std::stringstream cells(row);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    for (const auto& [t, x] : expected) {
      if (std::abs(v[0] - t) > 1e-9) continue;
      EXPECT_NEAR(v[x_ref], x, 1e-14) << t;
      ++seen;
    }
  }
  EXPECT_EQ(seen, 3);
  write_file(dir / "bad.yaml", hofa_test::seed_with("x: u1*sin(theta)", "x: u1*sin(theta)*smoothstep(x)"));
  const hofa_test::Run bad = run_hofa("check bad.yaml", dir);
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err, "bad.yaml:9:20: error: smoothstep is a step for references; it is not available in the dynamics\n");
}
