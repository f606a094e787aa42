// `hofa sim` end to end: the law compiled by the system compiler and loaded at run time,
// the output contracts (docs/design.md §4), the cache, and the guard under a reference that
// demands negative thrust.
#include <gtest/gtest.h>

#include <hofa/error.h>
#include <hofa/law.h>
#include <hofa/report.h>
#include <hofa/simulation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "cli_runner.h"
#include "test_util.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::number_after;
using hofa_test::run_hofa;
using hofa_test::slurp;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

class Sim : public ::testing::Test {
 protected:
  void SetUp() override { dir = fresh_directory("sim"); }
  void TearDown() override { fs::remove_all(dir); }
  hofa_test::Run sim(const std::string& arguments) {
    return run_hofa("sim " + arguments, dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  }
  fs::path seed() const { return kSource / "models/planar_quadrotor.yaml"; }
  fs::path dir;
};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

fs::path only_shared_object(const fs::path& cache) {
  fs::path found;
  for (const auto& entry : fs::recursive_directory_iterator(cache))
    if (entry.path().extension() == ".so") found = entry.path();
  return found;
}

// A report of the seed's shape, filled by hand: coordinates x, z, theta, outputs x and z, inputs
// u1 (limited to [1, 20]) and u2, one run of three samples.
hofa::RunReport seed_like_report() {
  hofa::RunReport report;
  report.model = "seed_like";
  report.duration = 0.002;
  report.mode = "sampled at 1000 Hz";
  report.output_names = {"x", "z"};
  report.units = {"m", "m"};
  report.input_names = {"u1", "u2"};
  report.limited = true;
  report.input_lower = {1, -std::numeric_limits<double>::infinity()};
  report.input_upper = {20, std::numeric_limits<double>::infinity()};
  report.coordinate_names = {"x", "z", "theta"};
  report.coordinate_units = {"m", "m", "rad"};
  report.input_units = {"m/s^2", ""};
  report.state_names = {"x", "z", "theta", "x'", "z'", "theta'"};
  hofa::Run run;
  run.controller = "hofa";
  hofa::Trajectory& tr = run.trajectory;
  tr.time = {0, 0.001, 0.002};
  tr.state = Eigen::MatrixXd::Zero(3, 6);
  tr.state(1, 2) = 0.25;  // theta
  tr.input = Eigen::MatrixXd::Constant(3, 2, 9.8);
  tr.input(2, 1) = -3;
  tr.output = Eigen::MatrixXd::Zero(3, 2);
  tr.output(1, 0) = 0.12345678901234567;
  tr.reference = Eigen::MatrixXd::Zero(3, 2);
  tr.linear_output = Eigen::MatrixXd::Zero(3, 2);
  report.runs.push_back(run);
  return report;
}

}  // namespace

// The plot's data carry every digit of a double: at the 6 of an ostream's default, an error of
// 1e-5 was drawn as a staircase.
TEST(Plot, DataCarrySeventeenSignificantDigits) {
  const std::string script = hofa::plot_script(seed_like_report());
  EXPECT_NE(script.find("$run0 << EOD\n0 0 0 0 0 9.8000000000000007 9.8000000000000007"), std::string::npos) << script;
  EXPECT_NE(script.find("\n0.001 0.12345678901234566 0 0 0 "), std::string::npos) << script;
  EXPECT_EQ(std::strtod("0.12345678901234566", nullptr), 0.12345678901234567);
}

// Columns of $run0: t, x, x_ref, z, z_ref, u1, u2, then the state x, z, theta, x', z', theta'.
// Every coordinate no output shows has its panel from the state (the seed's pitch angle), with
// its unit; the outputs' coordinates have none besides their tracking.
TEST(Plot, EveryCoordinateThatIsNoOutputHasItsPanel) {
  const std::string script = hofa::plot_script(seed_like_report());
  EXPECT_NE(script.find("\n0.001 0.12345678901234566 0 0 0 9.8000000000000007 9.8000000000000007 0 0 0.25 0 0 0\n"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("set title 'coordinate theta' noenhanced\nset xlabel 'time t [s]'\nset ylabel 'theta [rad]' "
                        "noenhanced\nplot $run0 using 1:10 with lines lw 2 lc rgb '#1f77b4' title 'hofa' noenhanced\n"),
            std::string::npos)
      << script;
  EXPECT_EQ(script.find("'coordinate x'"), std::string::npos) << script;
  EXPECT_EQ(script.find("'coordinate z'"), std::string::npos) << script;
  EXPECT_NE(script.find("set title 'tracking of x' noenhanced\nset xlabel 'time t [s]'\nset ylabel 'x [m]' noenhanced\n"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("set ylabel 'x - x_ref [m]' noenhanced\n"), std::string::npos) << script;
}

// Every input has its panel, limited or not, labelled with its unit where it has one; the
// limits are dotted inside a y-range that holds them and the data with room to spare, so that
// no limit line is drawn on the frame.
TEST(Plot, EveryInputHasItsPanelWithItsLimitsInsideTheRange) {
  const std::string script = hofa::plot_script(seed_like_report());
  const std::size_t u1 = script.find("set title 'u1 as applied at the plant' noenhanced\nset xlabel 'time t [s]'\n"
                                     "set ylabel 'u1 [m/s^2]' noenhanced\nset yrange [");
  ASSERT_NE(u1, std::string::npos) << script;
  const std::size_t range = script.find("set yrange [", u1) + 12;
  const double lo = std::strtod(script.c_str() + range, nullptr);
  const double hi = std::strtod(script.c_str() + script.find(':', range) + 1, nullptr);
  EXPECT_LT(lo, 1);  // the lower limit, strictly inside
  EXPECT_GT(hi, 20);  // the upper limit
  EXPECT_NEAR(lo, 1 - 0.08 * 19, 1e-12);
  EXPECT_NEAR(hi, 20 + 0.08 * 19, 1e-12);
  EXPECT_NE(script.find("plot $run0 using 1:6 with lines lw 2 lc rgb '#1f77b4' title 'hofa' noenhanced, 1 with lines lw "
                        "1.5 dt 3 lc rgb 'black' title 'limits', 20 with lines lw 1.5 dt 3 lc rgb 'black' notitle\n"
                        "set autoscale y\n",
                        u1),
            std::string::npos)
      << script;
  // u2 has no limits and no unit: its panel all the same, its range the data's (-3 to 9.8) padded.
  const std::size_t u2 = script.find("set title 'u2 as applied at the plant' noenhanced\nset xlabel 'time t [s]'\n"
                                     "set ylabel 'u2' noenhanced\nset yrange [");
  ASSERT_NE(u2, std::string::npos) << script;
  EXPECT_NE(script.find("plot $run0 using 1:7 with lines lw 2 lc rgb '#1f77b4' title 'hofa' noenhanced\nset autoscale y\n",
                        u2),
            std::string::npos)
      << script;
  // Without limits at all, every input still has its panel.
  hofa::RunReport unlimited = seed_like_report();
  unlimited.limited = false;
  const std::string free = hofa::plot_script(unlimited);
  EXPECT_NE(free.find("set title 'u1 as applied at the plant'"), std::string::npos) << free;
  EXPECT_NE(free.find("set title 'u2 as applied at the plant'"), std::string::npos) << free;
  EXPECT_EQ(free.find("'limits'"), std::string::npos) << free;
}

// A planar model's path, z against x, at equal scale across the canvas below the panels: the
// run's from the state, the reference path dashed from the outputs' references.
TEST(Plot, APlanarModelHasItsPathAtEqualScale) {
  const std::string script = hofa::plot_script(seed_like_report());
  const std::size_t path = script.find("set origin 0,0\nset size ratio -1 1,");
  ASSERT_NE(path, std::string::npos) << script;
  EXPECT_NE(script.find("set title 'path (z against x)' noenhanced\nset xlabel 'x [m]' noenhanced\nset ylabel 'z [m]' "
                        "noenhanced\nplot $run0 using 3:5 with lines lw 2 dt 2 lc rgb 'black' title 'reference path', "
                        "$run0 using 8:9 with lines lw 2 lc rgb '#1f77b4' title 'hofa' noenhanced\n",
                        path),
            std::string::npos)
      << script;
  EXPECT_EQ(script.find("size ratio"), path + 19);
  EXPECT_EQ(script.rfind("size ratio"), path + 19) << "one path panel";
}

// A model with x, y and z has its path seen from above (its altitude is z's own panel); one with
// neither has no path panel.
TEST(Plot, ASixDofModelHasItsTopViewAndAnArmNone) {
  hofa::RunReport report = seed_like_report();
  report.coordinate_names = {"x", "y", "z"};
  report.coordinate_units = {"m", "m", "m"};
  report.state_names = {"x", "y", "z", "x'", "y'", "z'"};
  std::string script = hofa::plot_script(report);
  EXPECT_NE(script.find("set title 'path seen from above (y against x)' noenhanced\nset xlabel 'x [m]' noenhanced\n"
                        "set ylabel 'y [m]' noenhanced\nplot $run0 using 8:9 with lines"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("set title 'coordinate y'"), std::string::npos) << script;
  EXPECT_NE(script.find("set size ratio -1 1,"), std::string::npos) << script;
  report.coordinate_names = {"q1", "q2", "q3"};
  report.state_names = {"q1", "q2", "q3", "q1'", "q2'", "q3'"};
  script = hofa::plot_script(report);
  EXPECT_EQ(script.find("path"), std::string::npos) << script;
  EXPECT_EQ(script.find("size ratio"), std::string::npos) << script;
}

// Waypoints are marked on each of their outputs' tracking, at (t, value), and on the path, at
// (x, z), from a data block of their own at full precision; without them, no marker.
TEST(Plot, WaypointsAreMarkedOnTheTrackingAndThePath) {
  hofa::RunReport report = seed_like_report();
  EXPECT_EQ(hofa::plot_script(report).find("waypoints"), std::string::npos);
  report.waypoint_outputs = {"x", "z"};
  report.waypoints = {{0.001, 0.12345678901234567, 0.5}, {0.002, 1, -0.25}};
  const std::string script = hofa::plot_script(report);
  EXPECT_NE(script.find("$waypoints << EOD\n0.001 0.12345678901234566 0.5\n0.002 1 -0.25\nEOD\n"), std::string::npos)
      << script;
  const std::string marker = " with points pt 7 ps 1.5 lc rgb 'black' title 'waypoints'";
  const std::size_t x = script.find("set title 'tracking of x'"), z = script.find("set title 'tracking of z'"),
                    path = script.find("set title 'path (z against x)'");
  ASSERT_NE(path, std::string::npos) << script;
  ASSERT_NE(x, std::string::npos) << script;
  ASSERT_NE(z, std::string::npos) << script;
  EXPECT_NE(script.find("title 'x (hofa)' noenhanced, $waypoints using 1:2" + marker + "\n", x), std::string::npos)
      << script;
  EXPECT_NE(script.find("title 'z (hofa)' noenhanced, $waypoints using 1:3" + marker + "\n", z), std::string::npos)
      << script;
  EXPECT_NE(script.find("title 'hofa' noenhanced, $waypoints using 2:3" + marker + "\n", path), std::string::npos)
      << script;
  // Only the outputs it names: a waypoint of z alone marks z's tracking, not x's, nor the path.
  report.waypoint_outputs = {"z"};
  report.waypoints = {{0.001, 0.5}};
  const std::string z_only = hofa::plot_script(report);
  EXPECT_NE(z_only.find("title 'z (hofa)' noenhanced, $waypoints using 1:2" + marker), std::string::npos) << z_only;
  EXPECT_EQ(z_only.find("title 'x (hofa)' noenhanced, $waypoints"), std::string::npos) << z_only;
  EXPECT_EQ(z_only.find("title 'hofa' noenhanced, $waypoints"), std::string::npos) << z_only;
}

TEST_F(Sim, PrintsTheMetricsTableAndWritesCsvAndJsonByContract) {
  const auto run = sim("'" + seed().string() + "' --baseline pid --csv out.csv --json out.json --duration 2");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto table = lines(run.out);
  ASSERT_EQ(table.size(), 6u) << run.out;
  EXPECT_EQ(table[0], "planar_quadrotor: 2 s, sampled at 1000 Hz (zero-order hold, plant by RK4 to 1e-11)");
  EXPECT_EQ(table[2].rfind("x        hofa", 0), 0u) << table[2];
  EXPECT_EQ(table[3].rfind("x        pid", 0), 0u) << table[3];

  const auto csv = lines(slurp(dir / "out.csv"));
  ASSERT_EQ(csv.size(), 2002u);  // header and 2001 samples
  EXPECT_EQ(csv[0], "t,x,z,theta,x',z',theta',u1,u2,x_ref,z_ref,x_linear,z_linear");
  EXPECT_EQ(csv[1].rfind("0,0,0,0,0,0,0,", 0), 0u) << csv[1];
  EXPECT_EQ(csv.back().rfind("2,", 0), 0u) << csv.back();

  const std::string json = slurp(dir / "out.json");
  for (const char* key : {"\"model\": \"planar_quadrotor\"", "\"duration\": 2", "\"wall_seconds\": ",
                          "\"guard_activations\": 0", "\"outputs\": {", "\"x\": {\"rms_error\": ",
                          "\"steady_rms_error\": ", "\"max_error\": ", "\"max_deviation_from_linear\": ",
                          "\"baseline\": {", "\"controller\": \"pid\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in\n" << json;
  }
  EXPECT_EQ(json.find("null"), std::string::npos);
}

// The bicopter on 0..7 N rotors along tanh steps (docs/figures/bicopter_tight.yaml): where the
// climbs saturate a rotor, the allocated law keeps the attitude command and gives up thrust, the
// x loop closed with the thrust applied. Its x error stays within the 0.062 m (0.026 m steady) of
// an attitude-first mixer written by hand; the saturated law clipped behind it (--limits
// saturate) leaves 0.247 m (0.081 m steady), 7.5% and 8.3% of the samples at a limit. The run
// says which loops lost authority: the allocated law's x loop only (u_z1 held or moved), where
// clipped behind the law every loop, at the same samples.
TEST_F(Sim, TheTightBicopterKeepsItsAttitudeOnItsRotorsLimits) {
  const std::string spec = "'" + (kSource / "docs/figures/bicopter_tight.yaml").string() + "'";
  struct Flown {
    double max, steady, f1, f2, z1, z2, clipped;
    std::string table;
  };
  const auto fly = [&](const std::string& limits) {
    const auto run = sim(spec + limits + " --json out.json");
    EXPECT_EQ(run.status, 0) << run.err;
    const std::string json = slurp(dir / "out.json");
    const std::string x = json.substr(json.find("\"x\": {")), lost = json.substr(json.find("\"authority_lost\": "));
    return Flown{number_after(x, "\"max_error\": "), number_after(x, "\"steady_rms_error\": "),
                 number_after(json, "\"f1\": "), number_after(json, "\"f2\": "),
                 number_after(lost, "\"z1\": {\"loops\": [\"x\"], \"fraction\": "),
                 number_after(lost, "\"z2\": {\"loops\": [\"z\", \"theta\"], \"fraction\": "),
                 number_after(lost, "\"clipped\": {\"fraction\": "), run.out};
  };
  const Flown allocated = fly(""), clipped = fly(" --limits saturate");
  EXPECT_LT(allocated.max, 0.062);
  EXPECT_LT(allocated.steady, 0.026);
  EXPECT_GT(allocated.f1 + allocated.f2, 0.02);  // the limits act
  EXPECT_NEAR_FIGURE(clipped.max, 0.247, 0.01);
  EXPECT_NEAR_FIGURE(clipped.steady, 0.081, 0.01);
  EXPECT_NEAR_FIGURE(clipped.f1, 0.075, 0.01);
  EXPECT_NEAR_FIGURE(clipped.f2, 0.083, 0.01);
  EXPECT_GT(allocated.z1, 0.05);  // the thrust held or moved where a rotor would leave its range
  EXPECT_EQ(allocated.z2, 0.0);   // the attitude kept throughout
  EXPECT_EQ(allocated.clipped, 0.0);
  EXPECT_GT(clipped.clipped, clipped.f1);  // behind the law: every loop, wherever a rotor is cut
  EXPECT_EQ(clipped.z2, clipped.clipped);
  EXPECT_NE(allocated.table.find("hofa: the z1 loop (x) lost authority to the limits at "), std::string::npos)
      << allocated.table;
  EXPECT_EQ(allocated.table.find("the z2 loops"), std::string::npos) << allocated.table;
  EXPECT_NE(clipped.table.find("hofa: every loop (the input clipped) lost authority to the limits at "),
            std::string::npos)
      << clipped.table;
  std::printf("allocated: x max %.4g, steady %.4g; f1 %.3g, f2 %.3g at a limit; x lost authority at %.3g\n"
              "clipped: x max %.4g, steady %.4g; f1 %.3g, f2 %.3g; every loop lost authority at %.3g\n",
              allocated.max, allocated.steady, allocated.f1, allocated.f2, allocated.z1, clipped.max, clipped.steady,
              clipped.f1, clipped.f2, clipped.clipped);
}

TEST_F(Sim, LimitsTakesTheThreeWaysOnly) {
  const auto run = sim("'" + seed().string() + "' --limits mixer");
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.err.find("--limits: mixer not in {allocate,saturate,clip}"), std::string::npos) << run.err;
}

// A delay is a whole number of samples, rounded (0.29 s at 100 Hz is 28.999999999999996
// periods in double, 29 samples): the input of t_0 is applied at t_0 .. t_29, and the law's
// second input first at t_30.
TEST_F(Sim, ADelayIsRoundedToWholeSamples) {
  const auto run = sim("'" + seed().string() + "' --rate 100 --delay 0.29 --duration 0.5 --csv out.csv");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto csv = lines(slurp(dir / "out.csv"));
  ASSERT_EQ(csv.size(), 52u);
  const auto inputs = [&](std::size_t row) {  // the u1 and u2 columns, as written
    std::istringstream fields(csv[row]);
    std::string field, u;
    for (int column = 0; std::getline(fields, field, ','); ++column) {
      if (column == 7 || column == 8) u += field + ",";
    }
    return u;
  };
  std::size_t held = 1;
  while (held + 1 < csv.size() && inputs(held + 1) == inputs(1)) ++held;
  EXPECT_EQ(held, 30u) << "rows 1.." << held << " hold the first input " << inputs(1);
}

// --noise NAME=SIGMA reaches that entry alone: with the same seed, noise on theta is a run of its
// own, neither the noiseless one nor the one with the same sigma on every entry.
TEST_F(Sim, NoiseByNameReachesThatEntryAlone) {
  int runs = 0;
  const auto csv_of = [&](const std::string& noise) {
    const std::string name = "run" + std::to_string(++runs) + ".csv";
    const auto run = sim("'" + seed().string() + "' --duration 0.5 --seed 7 --csv " + name + noise);
    EXPECT_EQ(run.status, 0) << run.err;
    return slurp(dir / name);
  };
  const std::string theta = csv_of(" --noise theta=1e-3"), every = csv_of(" --noise 1e-3"), none = csv_of("");
  EXPECT_NE(theta, every);
  EXPECT_NE(theta, none);
  EXPECT_NE(every, none);
  EXPECT_EQ(csv_of(" --noise theta=1e-3"), theta);  // the same seed, the same run
}

TEST_F(Sim, SecondRunUsesTheCachedLawWithoutRecompiling) {
  const auto first = sim("'" + seed().string() + "' --duration 0.1");
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_EQ(first.err.rfind("hofa: compiled law ", 0), 0u) << first.err;
  const fs::path so = only_shared_object(dir / "cache");
  ASSERT_FALSE(so.empty());
  const auto written = fs::last_write_time(so);
  const auto second = sim("'" + seed().string() + "' --duration 0.1");
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(second.err.rfind("hofa: law from cache ", 0), 0u) << second.err;
  EXPECT_EQ(fs::last_write_time(so), written);
  EXPECT_EQ(first.out, second.out);
}

// The law cache is keyed by the code alone: each spec key edited in turn reuses the seed's
// compiled law exactly when the edit leaves the code as it was (values hofa sim passes at run
// time: gains of the same degrees, parameter values, the start, the duration, the limits; units,
// comments, a partition the search finds anyway, the file's name) and compiles otherwise: the references' unit
// alone for a reference; the code for the dynamics, a numerator's degree, the observer, the
// inputs, the coordinates, the name. (The order cannot change alone: the dynamics are of order
// 2.) A reused law gives what a fresh build of the edited spec gives.
TEST_F(Sim, AnEditCompilesExactlyWhenItChangesTheCode) {
  const std::string seed_text = slurp(seed());
  fs::create_directories(dir / "edited");
  hofa_test::write_file(dir / "edited/planar_quadrotor.yaml", seed_text);
  const auto seed_run = sim("edited/planar_quadrotor.yaml --duration 0.05");
  ASSERT_EQ(seed_run.status, 0) << seed_run.err;
  const fs::path seed_law = only_shared_object(dir / "cache");
  // A copy under another name, in another directory, is the same law: no file name is compiled.
  hofa_test::write_file(dir / "copy of the seed.yaml", seed_text);
  const auto copy_run = sim("'copy of the seed.yaml' --duration 0.05");
  ASSERT_EQ(copy_run.status, 0) << copy_run.err;
  EXPECT_EQ(copy_run.err, "hofa: law from cache " + fs::canonical(seed_law).string() + "\n");
  EXPECT_EQ(copy_run.out, seed_run.out);
  struct Edit {
    const char* key;
    std::string from, to;
    bool compiles;
    bool against_a_fresh_build = false;  // the values that reach the law at run time
  };
  const std::vector<Edit> edits = {
      {"control: characteristic and transfer values", "characteristic: (s+6)^4, transfer: 36/(s+6)^2",
       "characteristic: (s+5)^4, transfer: 25/(s+5)^2", false, true},
      {"control: the issue's z edit", "characteristic: s^2+16*s+64, transfer: 8/(s+8)",
       "characteristic: s^2+18*s+81, transfer: 9/(s+9)", false},
      {"parameters", "parameters: {g: 9.8}", "parameters: {g: 9.81}", false, true},
      {"simulation: initial", "initial: {x: 0, \"x'\": 0}", "initial: {x: 0.1, \"x'\": 0.2}", false, true},
      {"simulation: duration", "duration: 10", "duration: 3", false},
      {"limits", "units:", "limits: {u1: [0, 30]}\nunits:", false},
      {"envelope", "units:", "envelope: {theta: [-1.4, 1.4]}\nunits:", false},
      {"units", "units: {x: m,", "units: {x: ft,", false},
      {"a comment", "name: planar_quadrotor", "# tuned\nname: planar_quadrotor", false},
      {"hofa (left to the partition search, which finds the same)", "hofa:\n  z1: [x]\n  z2: [z, theta]\n  uz1: [u1]\n  uz2: [u2]\n",
       "", false},
      {"control: reference", "reference: sin(t)", "reference: sin(2*t)", true},
      {"control: the numerator's degree", "transfer: 36/(s+6)^2", "transfer: (s+36)/(s+6)^2", true},
      {"dynamics", "theta: u2", "theta: 2*u2", true},
      {"observer", "observer: {bandwidth: 30", "observer: {bandwidth: 40", true},
      {"inputs", "u2", "tau", true},
      {"coordinates", "theta", "phi", true},
      {"name", "name: planar_quadrotor", "name: planar_quadrotor_b", true},
  };
  for (const Edit& edit : edits) {
    std::string text = seed_text;
    ASSERT_NE(text.find(edit.from), std::string::npos) << edit.key;
    for (std::size_t at = text.find(edit.from); at != std::string::npos; at = text.find(edit.from, at + edit.to.size())) {
      text.replace(at, edit.from.size(), edit.to);
    }
    hofa_test::write_file(dir / "edited/planar_quadrotor.yaml", text);
    const auto run = sim("edited/planar_quadrotor.yaml --duration 0.05 --json edited.json");
    ASSERT_EQ(run.status, 0) << edit.key << ": " << run.err;
    if (edit.compiles) {
      EXPECT_EQ(run.err.rfind("hofa: compiled law ", 0), 0u) << edit.key << ": " << run.err;
      // A reference edit compiles the references' unit alone; the rest compiles the code.
      const bool references_only = std::string(edit.key) == "control: reference";
      EXPECT_EQ(run.err.find(" (the references; the code from cache)\n") != std::string::npos, references_only)
          << edit.key << ": " << run.err;
      continue;
    }
    EXPECT_EQ(run.err, "hofa: law from cache " + fs::canonical(seed_law).string() + "\n") << edit.key;
    if (!edit.against_a_fresh_build) continue;
    // What the edited spec gives from a fresh build, but for the wall time.
    const auto fresh = run_hofa("sim edited/planar_quadrotor.yaml --duration 0.05 --json fresh.json", dir,
                                "HOFA_CACHE_DIR='" + (dir / "fresh_cache").string() + "'");
    ASSERT_EQ(fresh.status, 0) << fresh.err;
    EXPECT_EQ(fresh.err.rfind("hofa: compiled law ", 0), 0u) << fresh.err;
    EXPECT_EQ(run.out, fresh.out) << edit.key;
    const auto without_wall_time = [](std::string json) {
      const std::size_t at = json.find("\"wall_seconds\": ");
      return at == std::string::npos ? json : json.erase(at, json.find('\n', at) - at);
    };
    EXPECT_EQ(without_wall_time(slurp(dir / "edited.json")), without_wall_time(slurp(dir / "fresh.json"))) << edit.key;
    fs::remove_all(dir / "fresh_cache");
  }
}

// The spec's envelope ends a run that leaves it as a failure: the seed's pitch passes 0.2 rad at
// t = 0.225 s (its peak is 0.2185 rad at t = 0.296 s), so an envelope of +-0.2 rad ends the run
// there, with exit status 2, the table's line and the JSON's record (no divisor: nothing
// diverged); one of +-1.4 rad is never met, and the run is the run without it, to the bit.
TEST_F(Sim, AnEnvelopeEndsTheRunThatLeavesIt) {
  const auto enveloped = [&](const std::string& name, const std::string& envelope) {
    std::string text = slurp(seed());
    text.replace(text.find("units:"), 6, envelope + "\nunits:");
    hofa_test::write_file(dir / name, text);
  };
  enveloped("narrow.yaml", "envelope: {theta: [-0.2, 0.2]}");
  const auto narrow = sim("narrow.yaml --json narrow.json");
  EXPECT_EQ(narrow.status, 2) << narrow.err;
  EXPECT_NE(narrow.out.find("\nhofa: left the envelope at t = 0.225: theta = 0.200422 (envelope [-0.2, 0.2])\n"),
            std::string::npos)
      << narrow.out;
  const std::string json = slurp(dir / "narrow.json");
  EXPECT_NE(json.find("  \"diverged_at\": 0.22500000000000001,\n"
                      "  \"left_envelope\": {\"t\": 0.22500000000000001, \"name\": \"theta\", \"value\": 0.2004220251"),
            std::string::npos)
      << json;
  EXPECT_EQ(json.find("smallest_divisor"), std::string::npos) << json;
  // The continuous loop leaves it within the sample before.
  const auto continuous = sim("narrow.yaml --continuous --json continuous.json");
  EXPECT_EQ(continuous.status, 2) << continuous.err;
  const double left = number_after(slurp(dir / "continuous.json"), "\"left_envelope\": {\"t\": ");
  EXPECT_GT(left, 0.224);
  EXPECT_LE(left, 0.225);
  enveloped("wide.yaml", "envelope: {theta: [-1.4, 1.4], z: [-20, 20]}");
  const auto wide = sim("wide.yaml --json wide.json");
  ASSERT_EQ(wide.status, 0) << wide.err;
  const auto plain = sim("'" + seed().string() + "' --json plain.json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(wide.out, plain.out);
  const auto without_wall_time = [](std::string json) {
    for (std::size_t at; (at = json.find("\"wall_seconds\": ")) != std::string::npos;) json.erase(at, json.find('\n', at) - at);
    return json;
  };
  EXPECT_EQ(without_wall_time(slurp(dir / "wide.json")), without_wall_time(slurp(dir / "plain.json")));
}

TEST_F(Sim, TheLoaderRefusesALawBuiltFromAnotherSpecOrVersion) {
  ASSERT_EQ(sim("'" + seed().string() + "' --duration 0.01").status, 0);
  const fs::path so = only_shared_object(dir / "cache");
  // hofa sim's law (the C target's, beside the object) carries no spec digest and no default
  // values: they come at run time, and the cache is keyed by the code alone.
  fs::path code;  // the code's unit, cached under objects/
  for (const auto& entry : fs::directory_iterator(dir / "cache/objects"))
    if (entry.path().filename().string().rfind("planar_quadrotor-code-", 0) == 0) code = entry.path();
  const std::string source = slurp(code / "planar_quadrotor.c");
  EXPECT_NE(source.find(".spec_digest = \"\","), std::string::npos);
  EXPECT_EQ(slurp(code / "planar_quadrotor.h").find("default_gains"), std::string::npos);
  const hofa::Law law = hofa::Law::load(so.string(), "", HOFA_VERSION);
  EXPECT_THROW((void)law.default_gains(), hofa::Error);  // the caller has the spec's
  EXPECT_EQ(law.model(), "planar_quadrotor");
  try {
    (void)hofa::Law::load(so.string(), "0000000000000000", HOFA_VERSION);
    FAIL() << "loaded a law for another spec";
  } catch (const hofa::Error& e) {
    EXPECT_NE(std::string(e.what()).find("the law was built from another spec (digest "), std::string::npos) << e.what();
  }
  try {
    (void)hofa::Law::load(so.string(), law.c().spec_digest, "9.9.9");
    FAIL() << "loaded a law of another tool version";
  } catch (const hofa::Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::string("the law was built by hofa ") + HOFA_VERSION + ", expected 9.9.9"), std::string::npos)
        << e.what();
  }
}

// z_ref = -6 t^2 asks for z'' = -12 < -g: the thrust must cross zero, where det Gamma = u1/cos(theta)
// vanishes. The run finishes, every number finite, and the guard says it acted.
TEST_F(Sim, NegativeThrustReferenceFinishesFiniteWithGuardActivations) {
  std::string spec = slurp(seed());
  spec.replace(spec.find("reference: 0.5*sin(2*t)"), 23, "reference: -6*t^2");
  hofa_test::write_file(dir / "negative.yaml", spec);
  const auto run = sim("negative.yaml --json - --csv out.csv");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::size_t at = run.out.find("\"guard_activations\": ");
  ASSERT_NE(at, std::string::npos) << run.out;
  EXPECT_GT(std::stoi(run.out.substr(at + 21)), 0) << run.out;
  EXPECT_EQ(run.out.find("null"), std::string::npos) << run.out;
  const std::string csv = slurp(dir / "out.csv");
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
}

// The linear baseline runs beside the exact law on models the PID cannot fly (the two-link arm,
// fully actuated), shown like the PID in the table and under "baseline" in the JSON.
TEST_F(Sim, RunsTheLinearBaselineOnAnyModel) {
  for (const char* model : {"planar_quadrotor", "two_link_arm"}) {
    const auto run = sim("'" + (kSource / "models" / (std::string(model) + ".yaml")).string() +
                         "' --baseline linear --duration 1 --json out.json");
    ASSERT_EQ(run.status, 0) << run.err;
    const auto table = lines(run.out);
    ASSERT_EQ(table.size(), 6u) << run.out;
    EXPECT_NE(table[3].find(" linear "), std::string::npos) << table[3];
    const std::string json = slurp(dir / "out.json");
    EXPECT_NE(json.find("\"baseline\": {\n    \"controller\": \"linear\""), std::string::npos) << json;
    EXPECT_EQ(json.find("null"), std::string::npos) << json;
  }
}

// Thrust limited to [0.1 g, 3 g] under a reference whose thrust would cross zero
// (docs/figures/zero_crossing.yaml): without the limits the run diverges, a result naming
// det_Gamma; with them it finishes finite, reports the saturation (0.9% of the samples) and 80
// guard activations, and x, thrown off its assigned loop as the thrust leaves its bound (by
// 4.8e-2 at t = 2.47), is back on it (1.1e-4, below its departure before the first stretch,
// 2.6e-4) before the next saturated stretch at t = 5.06: docs/usage.md's figures.
TEST_F(Sim, ThrustLimitsCarryAZeroCrossingReferenceAndTheLoopRecovers) {
  const std::string limited = slurp(kSource / "docs/figures/zero_crossing.yaml");
  hofa_test::write_file(dir / "limited.yaml", limited);
  std::string free = limited;
  free.erase(free.find("limits:"));
  hofa_test::write_file(dir / "free.yaml", free);
  const auto diverged = sim("free.yaml --json free.json --csv free.csv");
  EXPECT_EQ(diverged.status, 2) << diverged.err;
  const std::string free_json = slurp(dir / "free.json");
  EXPECT_NE(free_json.find("\"diverged_at\": 1.97"), std::string::npos) << free_json;
  EXPECT_NE(free_json.find("\"smallest_divisor\": {\"det_Gamma\": "), std::string::npos) << free_json;
  EXPECT_LT(lines(slurp(dir / "free.csv")).size(), 1981u);  // up to the failure

  const auto run = sim("limited.yaml --json out.json --csv out.csv");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string json = slurp(dir / "out.json");
  EXPECT_EQ(json.find("null"), std::string::npos);
  EXPECT_EQ(json.find("diverged_at"), std::string::npos);
  EXPECT_NEAR_FIGURE(number_after(json, "\"saturated_fraction\": {\"u1\": "), 0.009, 0.1);
  EXPECT_EQ(number_after(json, "\"guard_activations\": "), 80);
  // x - x_linear from the CSV (columns t, x, ..., u1, u2, x_ref, z_ref, x_linear, z_linear).
  const auto rows = lines(slurp(dir / "out.csv"));
  ASSERT_EQ(rows.size(), 10002u);
  const auto departure = [&](std::size_t k) {
    std::vector<double> v;
    std::stringstream row(rows[k + 1]);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    return std::abs(v[1] - v[11]);
  };
  double before = 0, after = 0, recovered = 0;  // over 0-1.9 s, 2-3 s, 5-5.06 s
  for (std::size_t k = 0; k < 1900; ++k) before = hofa_test::larger(before, departure(k));
  for (std::size_t k = 2000; k < 3000; ++k) after = hofa_test::larger(after, departure(k));
  for (std::size_t k = 5000; k < 5060; ++k) recovered = hofa_test::larger(recovered, departure(k));
  std::printf("x off its assigned loop: %.3g before the first stretch, %.3g after it, %.3g before the next\n", before,
              after, recovered);
  EXPECT_NEAR_FIGURE(before, 2.6e-4, 0.1);
  EXPECT_NEAR_FIGURE(after, 4.8e-2, 0.1);      // thrown off as the thrust leaves its bound
  EXPECT_NEAR_FIGURE(recovered, 1.1e-4, 0.1);  // and back, closer than before the first stretch
}

TEST_F(Sim, WritesAPlot) {
  const auto run = sim("'" + seed().string() + "' --duration 1 --baseline pid --plot out.png");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string png = slurp(dir / "out.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST_F(Sim, RefusesABaselineTheModelCannotHave) {
  std::string spec = slurp(seed());
  hofa_test::write_file(dir / "bad.yaml", spec);
  const auto run = sim("bad.yaml --baseline lqr");
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.err.find("--baseline: lqr not in {pid,linear}"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "cache"));
}

// A law built for an older layout of law_abi.h (ABI 1: before sampled_run) is refused with a
// message that says what to do; hofa sim's cache, keyed by law_abi.h, never offers one.
TEST_F(Sim, TheLoaderRefusesALawOfAnotherAbiVersion) {
  std::string header = slurp(kSource / "generated/planar_quadrotor/planar_quadrotor.h");
  const std::string assertion = "static_assert(HOFA_LAW_ABI_VERSION == 12";
  ASSERT_NE(header.find(assertion), std::string::npos);
  header.erase(header.find(assertion), header.find('\n', header.find(assertion)) - header.find(assertion));
  const std::string version = "c.abi_version = HOFA_LAW_ABI_VERSION;";
  ASSERT_NE(header.find(version), std::string::npos);
  header.replace(header.find(version), version.size(), "c.abi_version = 1;");
  // Another namespace: GCC makes the static of an inline law_v1() a process-wide unique symbol,
  // so a second object defining planar_quadrotor::law_v1() would resolve to the first one loaded.
  for (std::size_t at; (at = header.find("planar_quadrotor")) != std::string::npos;) header.replace(at, 16, "old_quadrotor");
  hofa_test::write_file(dir / "old.h", header);
  hofa_test::write_file(dir / "old.cc", "#include <hofa/law_abi.h>\n#define HOFA_DEFINE_C_ENTRY\n#include \"old.h\"\n");
  const std::string compile = "cd '" + dir.string() + "' && c++ -std=c++17 -shared -fPIC -isystem " HOFA_EIGEN_INCLUDE
                              " -I '" + (kSource / "runtime/include").string() + "' old.cc -o old.so";
  ASSERT_EQ(std::system(compile.c_str()), 0) << compile;
  try {
    (void)hofa::Law::load((dir / "old.so").string(), "", HOFA_VERSION);
    FAIL() << "loaded a law of ABI version 1";
  } catch (const hofa::Error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "old.so").string() +
                                         ": error: the law was built for law ABI version 1; this hofa reads version 12 "
                                         "(derive and build it again; hofa sim rebuilds its cache by itself)");
  }
}

// Measuring positions only, with noise 1e-3 on them (the aggressive scenario at 1 kHz): backward
// differences of the measured q feed the law the noise divided by h and the run diverges (exit
// status 2, a JSON that says when); the spec's observer keeps the steady RMS of x at 2.9e-4
// against the full noisy state's 6.7e-5 (docs/observer.md's table). The JSON gives the
// observer's bandwidths and how far its estimate went from the state.
TEST_F(Sim, TheObserverTracksWherePositionsAloneAreMeasured) {
  const std::string noisy = "'" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                            "' --noise 1e-3 --seed 1 --json out.json ";
  // The steady RMS of x of a run that finishes (a missing key fails and reads as NaN).
  const auto steady_x = [&](const std::string& options, std::string* json = nullptr) {
    const auto run = sim(noisy + options);
    EXPECT_EQ(run.status, 0) << options << ": " << run.err;
    const std::string text = slurp(dir / "out.json");
    if (json != nullptr) *json = text;
    return number_after(text, "\"steady_rms_error\": ");
  };
  std::string json;
  const double full = steady_x(""), observed = steady_x("--observer", &json);
  std::printf("steady RMS of x: %.3g reading the state, %.3g through the observer\n", full, observed);
  EXPECT_NEAR_FIGURE(full, 6.7e-5, 0.1);
  EXPECT_NEAR_FIGURE(observed, 2.9e-4, 0.1);
  EXPECT_NE(json.find("\"observer\": {\"bandwidth\": {\"x\": 30, \"z\": 30, \"theta\": 60}, \"max_estimation_error\": {\"x\": "),
            std::string::npos)
      << json;
  EXPECT_EQ(json.find("null"), std::string::npos);
  const auto differences = sim(noisy + "--measure coordinates");
  EXPECT_EQ(differences.status, 2) << differences.err;
  EXPECT_NE(slurp(dir / "out.json").find("\"diverged_at\": "), std::string::npos);
}

// A divergence names the divisor nearest zero for its scale, not by absolute value: det_L at
// 0.997 of its start (1) against det_Gamma fallen from 95.6 to 3.2 is det_Gamma's doing; a
// divisor that starts below the guard margin is measured against the margin.
TEST(Divergence, TheDivisorNearestZeroIsJudgedForItsScale) {
  EXPECT_EQ(hofa::nearest_zero_for_scale(Eigen::Vector2d(1.0, 95.6), Eigen::Vector2d(0.997, 3.2), 0.01), 1);
  EXPECT_EQ(hofa::nearest_zero_for_scale(Eigen::Vector2d(1.0, 95.6), Eigen::Vector2d(0.02, 3.2), 0.01), 0);
  EXPECT_EQ(hofa::nearest_zero_for_scale(Eigen::Vector2d(-1.0, -95.6), Eigen::Vector2d(-0.997, 3.2), 0.01), 1);
  EXPECT_EQ(hofa::nearest_zero_for_scale(Eigen::Vector2d(0.0, 95.6), Eigen::Vector2d(0.005, 3.2), 0.01), 1);
  EXPECT_EQ(hofa::nearest_zero_for_scale(Eigen::Vector2d(0.0, 95.6), Eigen::Vector2d(1e-4, 3.2), 0.01), 0);
}

// The seed with a hundredfold pitch input (det_Gamma starts at 980) told to fall at 0.98 g: the
// thrust fades, det_Gamma with it, and the divergence names it with its start.
TEST_F(Sim, ADivergenceNamesTheDivisorThatFell) {
  std::string spec = hofa_test::seed_with("reference: 0.5*sin(2*t)", "reference: -4.9*t^2");
  spec.replace(spec.find("theta: u2"), 9, "theta: 100*u2");
  hofa_test::write_file(dir / "fall.yaml", spec);
  const auto run = sim("fall.yaml --duration 3 --json fall.json");
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_NE(run.out.find("(the guarded divisor nearest zero for its scale: det_Gamma = 5.934e-01, from 9.800e+02 at the start)\n"),
            std::string::npos)
      << run.out;
  EXPECT_NE(slurp(dir / "fall.json").find("\"smallest_divisor\": {\"det_Gamma\": 0.5933"), std::string::npos);
}

// The PID baseline reads its gains at hover at the first reference, not at q = 0: a thrust in
// ground effect, u1 (1 + c/z^2), undefined at z = 0, hovering at z = 0.35: it
// tracks z within 10% of the exact law's steady error (7.4%).
TEST_F(Sim, ThePidBaselineHoversAtTheFirstReference) {
  std::string spec = hofa_test::seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, c: 0.01}");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"x: u1*sin(theta)", "x: u1*(1 + c/z^2)*sin(theta)"},
           {"z: u1*cos(theta) - g", "z: u1*(1 + c/z^2)*cos(theta) - g"},
           {"reference: 0.5*sin(2*t)", "reference: 0.35 + 0.05*sin(2*t)"},
           {"initial: {x: 0, \"x'\": 0}", "initial: {x: 0, \"x'\": 0, z: 0.35}"}}) {
    ASSERT_NE(spec.find(from), std::string::npos) << from;
    spec.replace(spec.find(from), from.size(), to);
  }
  hofa_test::write_file(dir / "ground.yaml", spec);
  const auto run = sim("ground.yaml --baseline pid --json ground.json");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string json = slurp(dir / "ground.json");
  const auto steady_z = [&](std::size_t from) {
    const std::size_t at = json.find("\"z\": {\"rms_error\": ", from);
    return std::stod(json.substr(json.find("\"steady_rms_error\": ", at) + 20));
  };
  const double hofa_z = steady_z(0), pid_z = steady_z(json.find("\"baseline\""));
  EXPECT_GT(hofa_z, 1e-3);
  EXPECT_LT(std::abs(pid_z - hofa_z), 0.1 * hofa_z) << pid_z << " vs " << hofa_z;
}

// The continuous loop with limits is the limit of the sampled one: the zero-crossing run at
// 10 kHz and continuous agree on z's figures to 1e-3, and both fall. With the thrust held at
// its floor the law keeps x on its loop by tilting: theta passes -pi/2 at t = 1.944 and the
// thrust, now pointing down, stays at its bound (z off by 22 m after 4 s). The 1 kHz run
// recovers (ThrustLimitsCarryAZeroCrossingReferenceAndTheLoopRecovers) by its hold's doing.
TEST_F(Sim, ContinuousWithLimitsIsTheLimitOfFastSampling) {
  const std::string spec = "'" + (kSource / "docs/figures/zero_crossing.yaml").string() + "' --duration 4";
  ASSERT_EQ(sim(spec + " --rate 10000 --json fast.json").status, 0);
  const auto run = sim(spec + " --continuous --json continuous.json --csv continuous.csv");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto z_figure = [&](const std::string& file, const std::string& key) {
    const std::string json = slurp(dir / file);
    const std::size_t z = json.find("\"z\": {\"rms_error\": ");
    return std::stod(json.substr(json.find("\"" + key + "\": ", z) + key.size() + 4));
  };
  for (const char* key : {"rms_error", "max_error", "max_deviation_from_linear"}) {
    const double fast = z_figure("fast.json", key), continuous = z_figure("continuous.json", key);
    EXPECT_NEAR(fast, continuous, 1e-3 * continuous) << key;
  }
  EXPECT_NEAR(z_figure("continuous.json", "max_error"), 22.05, 0.01);
  const auto rows = lines(slurp(dir / "continuous.csv"));
  double flipped_at = -1;
  for (std::size_t k = 1; k < rows.size() && flipped_at < 0; ++k) {
    double t = 0, x = 0, z = 0, theta = 0;
    if (std::sscanf(rows[k].c_str(), "%lf,%lf,%lf,%lf", &t, &x, &z, &theta) == 4 && theta < -M_PI / 2) flipped_at = t;
  }
  EXPECT_NEAR(flipped_at, 1.944, 1e-9);
}
