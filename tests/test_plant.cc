// The spec's plant: section (docs/spec.md "The flown plant"): the world a law meets, flown in place of the
// model it was derived on, by hofa sim, hofa sweep and Python (tests/python/test_plant.py).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cli_runner.h"
#include "test_util.h"

namespace fs = std::filesystem;
using hofa_test::number_after;
using hofa_test::run_hofa;
using hofa_test::slurp;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

class FlownPlant : public hofa_test::CliSuite<FlownPlant> {
 protected:
  // The bicopter mission (rotor forces f1, f2, within [0, 7] N) with `plant` after it, as a spec.
  std::string bicopter(const std::string& plant, const std::string& name = "bicopter.yaml") {
    hofa_test::write_file(dir / name, slurp(kSource / "models/bicopter_mission.yaml") + plant);
    return name;
  }
};

// The rows of a CSV of numbers (its head dropped).
std::vector<std::vector<double>> csv_rows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// The bicopter's six state entries of two runs' CSVs (flown against expected), sample by sample,
// within `bound`.
void expect_same_states(const std::string& flown, const std::string& expected, double bound, const std::string& name) {
  const auto a = csv_rows(expected), b = csv_rows(flown);
  ASSERT_EQ(a.size(), b.size()) << name;
  hofa_test::Comparison compare;
  for (std::size_t k = 0; k < a.size(); ++k) {
    for (std::size_t i = 1; i <= 6; ++i) compare.absolute(b[k][i], a[k][i], static_cast<long>(k));
  }
  compare.expect_at_most(bound, name);
}

// A plant: section that changes nothing (lags of 0) flies the model's own loop: the run is the
// model's to the bit, and says nothing of a plant.
TEST_F(FlownPlant, ThatChangesNothingFliesTheModelToTheBit) {
  const auto model = hofa("sim " + bicopter("") + " --duration 4 --csv model.csv --json model.json");
  const auto zero = hofa("sim " + bicopter("plant: {parameters: {tau: 0}, lag: {f1: tau, f2: 0}}\n", "zero.yaml") +
                         " --duration 4 --csv zero.csv --json zero.json");
  ASSERT_EQ(model.status, 0) << model.err;
  ASSERT_EQ(zero.status, 0) << zero.err;
  EXPECT_EQ(slurp(dir / "zero.csv"), slurp(dir / "model.csv"));
  EXPECT_EQ(slurp(dir / "zero.json").find("\"plant\""), std::string::npos);
  EXPECT_EQ(slurp(dir / "zero.json").find("max_deviation_from_design"), std::string::npos);
}

// Dynamics that repeat the model's, flown by the plant's own integrator (Dormand-Prince to 1e-12
// a hold), are the model's run to 1e-12, and the report says so beside the linear loop's.
TEST_F(FlownPlant, WhoseDynamicsAreTheModelsFliesTheModelsRun) {
  const std::string same = bicopter(
      "plant:\n  dynamics:\n    x: (f1 + f2)*sin(theta)/m - cx*x'/m\n    z: (f1 + f2)*cos(theta)/m - g - cz*z'/m\n"
      "    theta: L*(f2 - f1)/J\n");
  const auto model = hofa("sim " + bicopter("", "model.yaml") + " --duration 6 --csv model.csv");
  const auto flown = hofa("sim " + same + " --duration 6 --csv flown.csv --json flown.json");
  ASSERT_EQ(model.status, 0) << model.err;
  ASSERT_EQ(flown.status, 0) << flown.err;
  EXPECT_NE(flown.out.find("(zero-order hold, the spec's plant: section by Dormand-Prince 5(4) to 1e-12 a hold)"),
            std::string::npos)
      << flown.out;
  EXPECT_NE(flown.out.find("max_dev_design"), std::string::npos) << flown.out;
  const std::string json = slurp(dir / "flown.json");
  EXPECT_NE(json.find("\"plant\": \"spec\""), std::string::npos) << json;
  for (const char* output : {"\"x\": {", "\"z\": {"}) {
    const std::string row = json.substr(json.find(output));
    EXPECT_LE(number_after(row, "\"max_deviation_from_design\": "), 1e-12) << row;
  }
  expect_same_states(slurp(dir / "flown.csv"), slurp(dir / "model.csv"), 1e-12, "flown_model_vs_model");
}

// The flown plant is its equations integrated: rotor lags of 40 ms, a quadratic drag on x (a
// disturbance of the state, with abs) and a gust on z in t, against an independent integration
// (RK4, 50 steps a hold) from each sample's state of the CSV under the inputs it applied, the
// lags carried from the first command on.
TEST_F(FlownPlant, IsItsEquationsIntegrated) {
  const std::string spec = bicopter("plant: {parameters: {tau: 0.04}, lag: {f1: tau, f2: tau}}\n");
  const auto run = hofa("sim " + spec + " --duration 3 --disturbance \"x=-0.3*x'*abs(x')\" --disturbance \"z=0.1*sin(2*t)\""
                        " --csv run.csv");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("the spec's plant: section"), std::string::npos) << run.out;
  const auto rows = csv_rows(slurp(dir / "run.csv"));  // t, x, z, theta, x', z', theta', f1, f2, ...
  ASSERT_EQ(rows.size(), 3001u);
  const double m = 1.2, L = 0.2, J = 0.015, cx = 0.3, cz = 0.4, g = 9.81, tau = 0.04, h = 1e-3;
  using State = std::array<double, 8>;  // x, z, theta, x', z', theta', the lags' f1, f2
  const auto derivative = [&](double t, const State& s, double u1, double u2) {
    const double thrust = s[6] + s[7];
    return State{s[3], s[4], s[5],
                 thrust * std::sin(s[2]) / m - cx * s[3] / m - 0.3 * s[3] * std::abs(s[3]),
                 thrust * std::cos(s[2]) / m - g - cz * s[4] / m + 0.1 * std::sin(2 * t),
                 L * (s[7] - s[6]) / J, (u1 - s[6]) / tau, (u2 - s[7]) / tau};
  };
  double lag1 = rows[0][7], lag2 = rows[0][8];  // at rest at the first command
  hofa_test::Comparison compare;
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    State s{rows[k][1], rows[k][2], rows[k][3], rows[k][4], rows[k][5], rows[k][6], lag1, lag2};
    const double u1 = rows[k][7], u2 = rows[k][8];
    for (int step = 0; step < 50; ++step) {
      const double dt = h / 50, t = static_cast<double>(k) * h + step * dt;
      const auto at = [&](const State& base, const State& slope, double by) {
        State out;
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = base[i] + by * slope[i];
        return out;
      };
      const State k1 = derivative(t, s, u1, u2), k2 = derivative(t + dt / 2, at(s, k1, dt / 2), u1, u2);
      const State k3 = derivative(t + dt / 2, at(s, k2, dt / 2), u1, u2), k4 = derivative(t + dt, at(s, k3, dt), u1, u2);
      for (std::size_t i = 0; i < s.size(); ++i) s[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    for (std::size_t i = 0; i < 6; ++i) compare.absolute(rows[k + 1][i + 1], s[i], static_cast<long>(k));
    lag1 = s[6], lag2 = s[7];
  }
  compare.expect_at_most(1e-12, "flown_plant_vs_its_equations");
  // The lags cost the mission accuracy: the run is not the model's.
  const std::string json_run = "sim " + spec + " --duration 3 --json -";
  const auto lagged = hofa(json_run);
  ASSERT_EQ(lagged.status, 0) << lagged.err;
  EXPECT_GT(number_after(lagged.out.substr(lagged.out.find("\"x\": {")), "\"max_deviation_from_design\": "), 1e-5);
}

// A section of lags alone is the model with its inputs lagged, which the loop flies itself (RK4,
// the lags in closed form over each hold, a gust in t through the loop): the same run as the
// plant's own integrator gives where a dynamics entry that repeats the model's sends it there,
// to 1e-12 over 3 s.
TEST_F(FlownPlant, OfLagsAloneIsTheModelWithItsLagsFlownByTheLoop) {
  const std::string lags = "plant:\n  parameters: {tau: 0.04}\n  lag: {f1: tau, f2: tau}\n";
  const std::string gust = " --duration 3 --disturbance \"z=0.1*sin(2*t)\"";
  const auto alone = hofa("sim " + bicopter(lags) + gust + " --csv alone.csv");
  const auto integrated =
      hofa("sim " + bicopter(lags + "  dynamics: {theta: L*(f2 - f1)/J}\n", "integrated.yaml") + gust + " --csv integrated.csv");
  ASSERT_EQ(alone.status, 0) << alone.err;
  ASSERT_EQ(integrated.status, 0) << integrated.err;
  EXPECT_NE(alone.out.find("(zero-order hold, the spec's plant: section by the model's RK4 to 1e-11 a step, its inputs' "
                           "lags exact over each hold)"),
            std::string::npos)
      << alone.out;
  EXPECT_NE(integrated.out.find("by Dormand-Prince 5(4) to 1e-12 a hold"), std::string::npos) << integrated.out;
  expect_same_states(slurp(dir / "alone.csv"), slurp(dir / "integrated.csv"), 1e-12, "lags_alone_vs_integrated");
}

// Every number after `key` in `text`, in order.
std::vector<double> numbers_after(const std::string& text, const std::string& key) {
  std::vector<double> found;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    found.push_back(number_after(text.substr(at), key));
  }
  return found;
}

// The section's constants are of the run's parameters: a parameter k = m g and a state T that
// starts at m g and stays there, entering as T - k, leave the plant the model's under --plant
// m=1.3 (baked at the spec's m = 1.2 they would push by 0.98 N).
TEST_F(FlownPlant, ItsConstantsAreOfTheRunsParameters) {
  const std::string shifted = bicopter(
      "plant:\n  parameters: {k: m*g}\n  states: {T: 0}\n  initial: {T: m*g}\n  dynamics:\n"
      "    z: (f1 + f2 + T - k)*cos(theta)/m - g - cz*z'/m\n");
  const auto model = hofa("sim " + bicopter("", "model.yaml") + " --duration 3 --plant m=1.3 --csv model.csv");
  const auto flown = hofa("sim " + shifted + " --duration 3 --plant m=1.3 --csv flown.csv");
  ASSERT_EQ(model.status, 0) << model.err;
  ASSERT_EQ(flown.status, 0) << flown.err;
  expect_same_states(slurp(dir / "flown.csv"), slurp(dir / "model.csv"), 1e-12, "constants_at_the_runs_parameters");
}

// hofa sweep flies the plant too, each trial's mismatched parameters in its equations, the same
// on any number of threads; its head names the plant and its --plant values (shards of another
// plant are of another sweep).
TEST_F(FlownPlant, IsWhatASweepFlies) {
  const std::string trials = " --trials 4 --duration 2 --mismatch 0.1 --json -";
  const auto model = hofa("sweep " + bicopter("", "model.yaml") + trials);
  const auto same = hofa("sweep " + bicopter("plant:\n  dynamics:\n    theta: L*(f2 - f1)/J\n", "same.yaml") + trials);
  const std::string lagged = bicopter("plant: {parameters: {tau: 0.05}, lag: {f1: tau, f2: tau}}\n", "lagged.yaml");
  const auto one = hofa("sweep " + lagged + trials), two = hofa("sweep " + lagged + trials + " --jobs 2");
  const auto slower = hofa("sweep " + lagged + trials + " --plant tau=0.08");
  for (const auto* run : {&model, &same, &one, &two, &slower}) ASSERT_EQ(run->status, 0) << run->err;
  const std::vector<double> expected = numbers_after(model.out, "\"p95\": "), flown = numbers_after(same.out, "\"p95\": ");
  ASSERT_EQ(expected.size(), 2u);
  ASSERT_EQ(flown.size(), expected.size());
  for (std::size_t o = 0; o < expected.size(); ++o) EXPECT_NEAR(flown[o], expected[o], 1e-12 + 1e-9 * expected[o]) << o;
  EXPECT_GT(std::abs(numbers_after(one.out, "\"p95\": ")[0] - expected[0]), 1e-6);
  EXPECT_EQ(two.out, one.out);
  EXPECT_NE(slower.out, one.out);
  EXPECT_NE(one.err.find(", plant "), std::string::npos) << one.err;  // the table's head
  EXPECT_NE(slower.err.find(" tau=0.08)"), std::string::npos) << slower.err;
  EXPECT_EQ(model.err.find(", plant "), std::string::npos) << model.err;
}

// docs/plants.md's rotor-lag table: its 30 ms row (the sweeps and the nominal runs, state read
// and observer) and the onsets it quotes are what bench/rotor_lag.sh's commands give now.
TEST_F(FlownPlant, TheRotorLagTableIsWhatHofaGivesNow) {
  const std::string spec = "'" + (kSource / "docs/figures/seed_rotor_lag.yaml").string() + "' --plant tau=";
  const std::string sweep = " --trials 64 --mismatch g=0.05 --noise 1e-4 --jobs 2 --json -";
  std::string row = "| 30 ms |";
  for (const std::string read : {"", " --observer"}) {
    const auto trials = hofa("sweep " + spec + "0.030" + sweep + read);
    const auto nominal = hofa("sim " + spec + "0.030 --json -" + read);
    ASSERT_EQ(trials.status, 0) << trials.err;
    ASSERT_EQ(nominal.status, 0) << nominal.err;
    char cells[96];
    const std::string x = trials.out.substr(trials.out.find("\"x\": {"));
    std::snprintf(cells, sizeof cells, " %.0f%% | %.3g | %.2g |", 100 * number_after(trials.out, "\"success_rate\": "),
                  number_after(x, "\"p95\": "),
                  number_after(nominal.out.substr(nominal.out.find("\"x\": {")), "\"max_deviation_from_linear\": "));
    row += cells;
  }
  const std::string doc = slurp(kSource / "docs/plants.md");
  EXPECT_NE(doc.find(row + "\n"), std::string::npos) << row;
  // The onsets, to the millisecond: the last lag that flies, the first that diverges.
  for (const auto& [read, flies, diverges] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"", "0.098", "0.099"}, {" --observer", "0.032", "0.033"}}) {
    EXPECT_EQ(hofa("sim " + spec + flies + read).status, 0) << read << " at " << flies;
    EXPECT_EQ(hofa("sim " + spec + diverges + read).status, 2) << read << " at " << diverges;
  }
  EXPECT_NE(doc.find("The nominal run diverges from a lag of 99 ms with the state read, 33 ms with the observer."),
            std::string::npos);
}

// Each refusal of a plant: section with its place and message, and what is flown only sampled.
TEST_F(FlownPlant, RefusesWhatItCannotFly) {
  for (const auto& [plant, message] : std::vector<std::pair<std::string, std::string>>{
           {"plant: {lags: {f1: 0.1}}\n", ":31:9: error: unknown key 'lags' in plant; did you mean 'lag'?"},
           {"plant: {dynamics: {y: x}}\n", ":31:20: error: 'y' is not a coordinate (x, z, theta)"},
           {"plant: {lag: {f3: 0.1}}\n", ":31:15: error: 'f3' is not an input (f1, f2)"},
           {"plant: {lag: {f1: -0.1}}\n", ":31:19: error: a lag is a time constant in seconds, at least 0, got '-0.1'"},
           {"plant: {states: {w: -w}, initial: {v: 1}}\n", ":31:36: error: 'v' is not a state of plant states (w)"},
           {"plant: {parameters: {m: 2}}\n", ":31:22: error: duplicate name 'm'"},
           {"plant: {states: {w: -w + q}}\n", ":31:26: error: unknown symbol 'q' in a plant state's derivative (an expression of t, the "
                                              "state, the inputs, the plant's states and parameters)"},
       }) {
    const auto run = hofa("sim " + bicopter(plant) + " --duration 1");
    EXPECT_EQ(run.status, 1) << plant;
    EXPECT_EQ(run.err.substr(run.err.find(".yaml:") + 5), message + "\n") << plant;
  }
  const auto continuous = hofa("sim " + bicopter("plant: {lag: {f1: 0.1}}\n") + " --continuous --duration 1");
  EXPECT_EQ(continuous.status, 1);
  EXPECT_EQ(continuous.err, "error: the spec's plant: section and a disturbance of the state are flown at the samples, not "
                            "with --continuous\n");
  const auto model_abs = hofa("sim " + bicopter("", "model.yaml") + " --duration 1 --disturbance \"x=abs(x')\" --continuous");
  EXPECT_EQ(model_abs.status, 1);
  EXPECT_EQ(model_abs.err, continuous.err);
  hofa_test::write_file(dir / "model_abs.yaml", hofa_test::slurp(kSource / "models/bicopter_mission.yaml").replace(
                                                   slurp(kSource / "models/bicopter_mission.yaml").find("cx*x'/m"), 7, "cx*abs(x')/m"));
  const auto in_model = hofa("derive model_abs.yaml -o out");
  EXPECT_EQ(in_model.status, 1);
  EXPECT_EQ(in_model.err.substr(in_model.err.find(".yaml:") + 5),
            ":11:34: error: abs is not available in the dynamics: it has no derivative at 0, which the derivation would take; "
            "a plant: section and a disturbance may use it\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  const auto named_t = hofa("sim " + bicopter("plant: {parameters: {t: 1}}\n") + " --duration 1");
  EXPECT_EQ(named_t.status, 1);
  EXPECT_EQ(named_t.err.substr(named_t.err.find(".yaml:") + 5),
            ":31:22: error: 't' is the time in a plant's expressions; choose another name\n");
  const auto twice = hofa("sim " + bicopter("plant: {parameters: {tau: 0.02}, lag: {f1: tau}}\n") +
                          " --duration 1 --plant tau=0.01 --plant tau=0.02");
  EXPECT_EQ(twice.status, 1);
  EXPECT_EQ(twice.err, "error: --plant: 'tau' is given twice; give each name once\n");
  const auto drawn = hofa("sweep " + bicopter("plant: {parameters: {tau: 0.02}, lag: {f1: tau}}\n") + " --trials 2 --plant m=2");
  EXPECT_EQ(drawn.status, 1);
  EXPECT_EQ(drawn.err, "error: --plant: 'm' is not a parameter of the spec's plant: section (tau); hofa sweep draws the "
                       "model's parameters with --mismatch\n");
}

}  // namespace
