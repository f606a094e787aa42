// A plant nobody derived with hofa: the shipped specs against their MJCF models (hofa check
// --plant mujoco), the mistakes that check catches and names, the mapping's positioned errors,
// and the law flown in MuJoCo beside the own-plant run (hofa sim --plant mujoco).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <algorithm>
#include <map>
#include <sstream>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::seed_with;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kModels = fs::path(HOFA_SOURCE_DIR) / "models";

// (No std::regex here: GCC 12 warns inside it under the sanitizers' -O2.)
// `text` with `from`, which must occur, replaced once by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

// A directory holding `spec` as bad.yaml beside the MJCF model `file` of models/ (or `model`
// in its place), and its cache.
fs::path with_model(const std::string& name, const std::string& spec, const std::string& file, const std::string& model) {
  const fs::path dir = fresh_directory(name);
  write_file(dir / "bad.yaml", spec);
  write_file(dir / file, model.empty() ? slurp(kModels / file) : model);
  fs::create_directory(dir / "cache");
  fs::permissions(dir / "cache", fs::perms::owner_all);
  return dir;
}

fs::path with_seed_model(const std::string& name, const std::string& spec, const std::string& model = "") {
  return with_model(name, spec, "planar_quadrotor.xml", model);
}

// The rigid-body 6-DOF quadrotor's spec with `from` replaced by `to`, beside its MJCF model.
fs::path with_rigid_model(const std::string& name, const std::string& from, const std::string& to,
                          const std::string& model = "") {
  const std::string spec = slurp(kModels / "quadrotor_6dof_rigid.yaml");
  return with_model(name, from.empty() ? spec : replaced(spec, from, to), "quadrotor_6dof_rigid.xml", model);
}

std::string cache(const fs::path& dir) { return "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'"; }

// The number written after `marker` in `text`, from `start` on (1 where there is none).
double number_after(const std::string& text, const std::string& marker, std::size_t start = 0) {
  const std::size_t at = text.find(marker, start);
  EXPECT_NE(at, std::string::npos) << marker << " in " << text;
  return at == std::string::npos ? 1 : std::strtod(text.c_str() + at + marker.size(), nullptr);
}

// The last row of a CSV that hofa sim wrote: t, then the state, ...
std::vector<double> last_row(const std::string& csv) {
  std::istringstream last(csv.substr(csv.rfind('\n', csv.size() - 2) + 1));
  std::vector<double> row;
  for (std::string cell; std::getline(last, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
  return row;
}

// The largest relative difference that hofa check --plant mujoco printed.
double largest_difference(const std::string& out) { return number_after(out, "largest relative difference "); }

// A field of hofa sim's JSON: "max_deviation_from_linear" of the output `name`.
double deviation(const std::string& json, const std::string& name) {
  const std::size_t output = json.find("\"" + name + "\": {\"rms_error\"");
  EXPECT_NE(output, std::string::npos) << name << " in " << json;
  return number_after(json, "\"max_deviation_from_linear\": ", output == std::string::npos ? 0 : output);
}

// hofa sim of `spec` in `dir` on the own plant (own.json, own.csv) and in MuJoCo (mujoco.json,
// mujoco.csv): each output deviates from the linear loop on the own plant, and in MuJoCo by at
// most twice that (the issue's bound).
void fly_both(const fs::path& dir, const std::string& spec, const std::vector<std::string>& outputs) {
  const hofa_test::Run own = run_hofa("sim " + spec + " --json own.json --csv own.csv", dir, cache(dir));
  const hofa_test::Run mujoco = run_hofa("sim " + spec + " --plant mujoco --json mujoco.json --csv mujoco.csv", dir, cache(dir));
  ASSERT_EQ(own.status, 0) << own.err;
  ASSERT_EQ(mujoco.status, 0) << mujoco.err;
  const std::string own_json = slurp(dir / "own.json"), mujoco_json = slurp(dir / "mujoco.json");
  for (const std::string& y : outputs) {
    const double own_deviation = deviation(own_json, y);
    EXPECT_GT(own_deviation, 0) << spec << " " << y;
    EXPECT_LE(deviation(mujoco_json, y), 2 * own_deviation) << spec << " " << y;
  }
}

// The seed's MJCF model with rotors of 0 to 2.9 N (ctrlrange), where its mission asks up to 5.7 N.
std::string seed_on_rotors_of_2_9() {
  std::string model = slurp(kModels / "planar_quadrotor.xml");
  for (const std::string rotor : {"rotor1", "rotor2"}) {
    model = replaced(model, "<motor name=\"" + rotor + "\" site=\"" + rotor + "\" gear=\"0 0 1 0 0 0\"/>",
                     "<motor name=\"" + rotor + "\" site=\"" + rotor + "\" gear=\"0 0 1 0 0 0\" ctrllimited=\"true\" ctrlrange=\"0 2.9\"/>");
  }
  return model;
}

}  // namespace

TEST(Mujoco, TheShippedSpecsAreTheirMjcfModels) {
  const fs::path dir = with_seed_model("mujoco_shipped", "");
  for (const std::string model : {"planar_quadrotor", "two_link_arm", "quadrotor_6dof_rigid"}) {
    const hofa_test::Run run = run_hofa("check '" + (kModels / (model + ".yaml")).string() + "' --plant mujoco", dir, cache(dir));
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.out.rfind(model + " against the MJCF model " + model + ".xml at 2000 random states and inputs: ", 0), 0u)
        << run.out;
    EXPECT_LT(largest_difference(run.out), 1e-10) << model;  // the same dynamics, to rounding
  }
  fs::remove_all(dir);
}

TEST(Mujoco, AFlippedPitchSignIsCaughtAndNamed) {
  const fs::path dir = with_seed_model("mujoco_sign", seed_with("theta: pitch}", "theta: {joint: pitch, sign: -1}}"));
  const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("bad.yaml:30:41: error: the spec's theta'' is not the MJCF model's: "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("(relative difference 2, at most 1e-6)"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
  fs::remove_all(dir);
}

TEST(Mujoco, AnInertiaOffByTwoIsCaughtAndNamed) {
  // The mixer's J twice the model's, and then the model's J twice the mixer's.
  for (const auto& [spec, model] : {std::pair<std::string, std::string>{seed_with("J: 0.0025", "J: 0.005"), ""},
                                    {slurp(kModels / "planar_quadrotor.yaml"),
                                     replaced(slurp(kModels / "planar_quadrotor.xml"), "diaginertia=\"0.0025 0.0025",
                                              "diaginertia=\"0.0025 0.005")}}) {
    const fs::path dir = with_seed_model("mujoco_inertia", spec, model);
    const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
    EXPECT_EQ(run.status, 1);
    EXPECT_NE(run.err.find("bad.yaml:30:41: error: the spec's theta'' is not the MJCF model's: "), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(model.empty() ? "(relative difference 0.5," : "(relative difference 1,"), std::string::npos) << run.err;
    fs::remove_all(dir);
  }
}

TEST(Mujoco, MappingErrorsArePositionedAndListTheModels) {
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"theta: pitch}", "theta: pitc}", "bad.yaml:30:48: error: 'pitc' is not a joint of planar_quadrotor.xml (slide_x, slide_z, pitch)"},
      {"rotor2: m*u1/2", "rotor3: m*u1/2", "bad.yaml:31:44: error: 'rotor3' is not an actuator of planar_quadrotor.xml (rotor1, rotor2)"},
      {"rotor2: m*u1/2 - J*u2/(2*L)", "rotor2: m*u1/2 - J*u3/(2*L)", "bad.yaml:31:63: error: unknown symbol 'u3' in an actuator's control (an expression of the state, inputs, parameters, constants and quantities); did you mean 'u1'?"},
      {"model: planar_quadrotor.xml", "model: /etc/passwd", "bad.yaml:29:10: error: the model's file must be relative to the spec's directory"},
      {"model: planar_quadrotor.xml", "model: none.xml", "bad.yaml:29:10: error: cannot open the MJCF model none.xml"},
      {"z: slide_z, theta", "z: slide_x, theta", "bad.yaml:30:32: error: the joint 'slide_x' is mapped twice"},
      {"actuators: {rotor1: m*u1/2 + J*u2/(2*L), ", "actuators: {",
       "bad.yaml:31:14: error: the actuator 'rotor1' of planar_quadrotor.xml has no control"},
      {"theta: pitch}", "theta: {joint: pitch, sign: 2}}", "bad.yaml:30:69: error: a sign is 1 or -1"},
  };
  for (const auto& c : cases) {
    const fs::path dir = with_seed_model("mujoco_mapping", seed_with(c.from, c.to));
    const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
    EXPECT_EQ(run.status, 1) << c.to;
    EXPECT_EQ(run.err.substr(0, c.message.size()), c.message) << run.err;
    EXPECT_EQ(run.out, "");
    fs::remove_all(dir);
  }
}

TEST(Mujoco, TheLawFliesTheMjcfModelAsItFliesItsOwnPlant) {
  const std::map<std::string, std::vector<std::string>> outputs{
      {"planar_quadrotor", {"x", "z"}}, {"two_link_arm", {"q1", "q2"}}, {"quadrotor_6dof_rigid", {"x", "y", "z", "psi"}}};
  for (const auto& [model, names] : outputs) {
    const fs::path dir = with_seed_model("mujoco_flight", "");
    const std::string spec = "'" + (kModels / (model + ".yaml")).string() + "'";
    fly_both(dir, spec, names);
    const std::string own_json = slurp(dir / "own.json"), mujoco_json = slurp(dir / "mujoco.json");
    EXPECT_NE(mujoco_json.find("\"plant\": \"mujoco\""), std::string::npos);
    EXPECT_NE(mujoco_json.find("by MuJoCo 2.2.2, RK4, 1 step of 0.001 s a sample"), std::string::npos) << mujoco_json;
    EXPECT_EQ(own_json.find("\"plant\""), std::string::npos);
    for (const std::string& y : names) {
      if (model != "quadrotor_6dof_rigid") {  // the same held inputs, RK4 both, at 1 kHz
        const double own_deviation = deviation(own_json, y);
        EXPECT_NEAR(deviation(mujoco_json, y), own_deviation, 1e-3 * own_deviation) << model << " " << y;
      }
    }
    fs::remove_all(dir);
  }
}

TEST(Mujoco, OptionsThatDoNotApplyAreRefused) {
  const fs::path dir = with_seed_model("mujoco_options", "");
  const std::string spec = "'" + (kModels / "planar_quadrotor.yaml").string() + "'";
  const struct {
    std::string options, message;
  } cases[] = {
      {"--plant mujoco --continuous", "error: --plant mujoco is flown at the samples, not with --continuous\n"},
      {"--plant mujoco --plant g=10", "error: --plant mujoco has the MJCF model's own parameters and no added disturbance: drop --plant NAME=VALUE and --disturbance\n"},
      {"--plant mujoco --disturbance x=1", "error: --plant mujoco has the MJCF model's own parameters and no added disturbance: drop --plant NAME=VALUE and --disturbance\n"},
  };
  for (const auto& c : cases) {
    const hofa_test::Run run = run_hofa("sim " + spec + " " + c.options, dir, cache(dir));
    EXPECT_EQ(run.status, 1) << c.options;
    EXPECT_EQ(run.err, c.message) << c.options;
  }
  // A spec without a mujoco section says what it needs.
  write_file(dir / "plain.yaml", slurp(kModels / "flexible_joint.yaml"));
  const hofa_test::Run run = run_hofa("check plain.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err, "plain.yaml: error: --plant mujoco needs the spec's mujoco section (docs/spec.md)\n");
  fs::remove_all(dir);
}

// docs/mujoco.md's table of own plant against MuJoCo is what hofa sim prints now.
TEST(Mujoco, TheReadmeTableIsWhatHofaSimPrintsNow) {
  const std::string page = slurp(fs::path(HOFA_SOURCE_DIR) / "docs/mujoco.md");
  const fs::path dir = with_seed_model("mujoco_readme", "");
  std::map<std::string, std::pair<std::string, std::string>> runs;  // model: (own JSON, MuJoCo JSON)
  int rows = 0;
  const std::string header = "| model | output | own plant | MuJoCo |\n| --- | --- | --- | --- |\n";
  ASSERT_NE(page.find(header), std::string::npos);
  std::istringstream lines(page.substr(page.find(header) + header.size()));
  for (std::string line; std::getline(lines, line) && line.rfind("| ", 0) == 0;) {
    std::vector<std::string> cells;  // | model | output | own plant | MuJoCo |
    std::istringstream row(line.substr(1));
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(cell.substr(1, cell.size() - 2));
    ASSERT_EQ(cells.size(), 4u) << line;
    ++rows;
    const std::string& model = cells[0];
    if (runs.count(model) == 0) {
      const std::string spec = "'" + (kModels / (model + ".yaml")).string() + "'";
      EXPECT_EQ(run_hofa("sim " + spec + " --json own.json", dir, cache(dir)).status, 0);
      EXPECT_EQ(run_hofa("sim " + spec + " --plant mujoco --json mujoco.json", dir, cache(dir)).status, 0);
      runs[model] = {slurp(dir / "own.json"), slurp(dir / "mujoco.json")};
    }
    char own[32], mujoco[32];
    std::snprintf(own, sizeof own, "%.3e", deviation(runs[model].first, cells[1]));
    std::snprintf(mujoco, sizeof mujoco, "%.3e", deviation(runs[model].second, cells[1]));
    EXPECT_EQ(cells[2], own) << line;
    EXPECT_EQ(cells[3], mujoco) << line;
  }
  EXPECT_EQ(rows, 8);
  fs::remove_all(dir);
}

// A model whose conventions differ from the spec's: the pitch hinge about -y (sign -1) and the
// frame 2 m along x (offset 2). The check and the flight are the shipped model's.
TEST(Mujoco, SignsAndOffsetsMapBothWays) {
  std::string model = slurp(kModels / "planar_quadrotor.xml");
  model = replaced(model, "<body name=\"frame\">", "<body name=\"frame\" pos=\"2 0 0\">");
  model = replaced(model, "type=\"hinge\" axis=\"0 1 0\"", "type=\"hinge\" axis=\"0 -1 0\"");
  const fs::path dir = with_seed_model("mujoco_signs",
                                       seed_with("{x: slide_x, z: slide_z, theta: pitch}",
                                                 "{x: {joint: slide_x, offset: 2}, z: slide_z, theta: {joint: pitch, sign: -1}}"),
                                       model);
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_LT(largest_difference(check.out), 1e-10);
  const hofa_test::Run flight = run_hofa("sim bad.yaml --plant mujoco --json mine.json", dir, cache(dir));
  const hofa_test::Run shipped = run_hofa("sim '" + (kModels / "planar_quadrotor.yaml").string() + "' --plant mujoco --json shipped.json",
                                          dir, cache(dir));
  ASSERT_EQ(flight.status, 0) << flight.err;
  ASSERT_EQ(shipped.status, 0) << shipped.err;
  for (const std::string y : {"x", "z"}) {
    EXPECT_NEAR(deviation(slurp(dir / "mine.json"), y), deviation(slurp(dir / "shipped.json"), y),
                1e-6 * deviation(slurp(dir / "shipped.json"), y)) << y;
  }
  fs::remove_all(dir);
}

// A loop that diverges in MuJoCo (a state it resets, or past the bound) is reported as with the
// own plant, for each controller of the command, the others' results kept.
TEST(Mujoco, ADivergenceIsEachControllersAsWithTheOwnPlant) {
  const fs::path dir = with_seed_model("mujoco_divergence", "");
  const std::string spec = "'" + (kModels / "planar_quadrotor.yaml").string() + "' --rate 10 --baseline pid";
  const hofa_test::Run own = run_hofa("sim " + spec + " --json own.json", dir, cache(dir));
  const hofa_test::Run mujoco = run_hofa("sim " + spec + " --plant mujoco --json mujoco.json", dir, cache(dir));
  EXPECT_EQ(own.status, 2);
  EXPECT_EQ(mujoco.status, 2);
  const auto diverged = [](const std::string& json) {
    std::vector<std::string> times;
    const std::string marker = "\"diverged_at\": ";
    for (std::size_t at = json.find(marker); at != std::string::npos; at = json.find(marker, at + 1)) {
      const std::size_t begin = at + marker.size();
      times.push_back(json.substr(begin, json.find_first_of(",\n}", begin) - begin));
    }
    return times;
  };
  EXPECT_EQ(diverged(slurp(dir / "mujoco.json")), (std::vector<std::string>{"1", "2.8000000000000003"}));
  EXPECT_EQ(diverged(slurp(dir / "mujoco.json")), diverged(slurp(dir / "own.json")));
  fs::remove_all(dir);
}

// Every trial's steady RMS, in order, from a sweep's shard records.
std::vector<double> steady_rms_of(const std::string& records) {
  std::vector<double> all;
  const std::string marker = "\"steady_rms\": [";
  for (std::size_t at = records.find(marker); at != std::string::npos; at = records.find(marker, at + 1)) {
    const char* p = records.c_str() + at + marker.size();
    for (char* end = nullptr;; p = end + 1) {
      all.push_back(std::strtod(p, &end));
      if (*end != ',') break;
    }
  }
  return all;
}

// hofa sweep --plant mujoco flies the own plant's trials (their starts and noise) in the MJCF
// model, each on a plant of its own: on the seed's model, the same numbers within rounding; on a
// frame 20% heavier, other numbers; on any number of threads, the same records.
TEST(Mujoco, ASweepFliesTheOwnPlantsTrialsInTheMjcfModel) {
  const fs::path dir = with_seed_model("mujoco_sweep", "");
  const std::string spec = "'" + (kModels / "planar_quadrotor.yaml").string() + "' --trials 12 --noise 0.001 --shard 1/1";
  const hofa_test::Run own = run_hofa("sweep " + spec + " --json own.json", dir, cache(dir));
  const hofa_test::Run mujoco = run_hofa("sweep " + spec + " --plant mujoco --jobs 2 --json mujoco.json", dir, cache(dir));
  const hofa_test::Run one = run_hofa("sweep " + spec + " --plant mujoco --json one.json", dir, cache(dir));
  ASSERT_EQ(own.status, 0) << own.err;
  ASSERT_EQ(mujoco.status, 0) << mujoco.err;
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(slurp(dir / "one.json"), slurp(dir / "mujoco.json"));
  const std::string records = slurp(dir / "mujoco.json");
  const std::size_t head = records.find(", plant mujoco ");
  ASSERT_NE(head, std::string::npos) << records;
  EXPECT_EQ(records.substr(head + 31, 2), "\",");  // the MJCF files' digest, 16 hex digits
  const std::vector<double> in_mujoco = steady_rms_of(records), on_own = steady_rms_of(slurp(dir / "own.json"));
  ASSERT_EQ(in_mujoco.size(), 24u);
  ASSERT_EQ(on_own.size(), 24u);
  double worst = 0;
  for (std::size_t i = 0; i < on_own.size(); ++i) worst = std::max(worst, std::abs(in_mujoco[i] - on_own[i]) / on_own[i]);
  EXPECT_LT(worst, 1e-9);  // the same held inputs, RK4 both, at 1 kHz
  EXPECT_GT(*std::max_element(on_own.begin(), on_own.end()) - *std::min_element(on_own.begin(), on_own.end()), 1e-6);
  // The plant is MuJoCo's: a heavier frame there is not the spec's.
  const fs::path heavy = with_seed_model("mujoco_sweep_heavy", "",
                                         replaced(slurp(kModels / "planar_quadrotor.xml"), "mass=\"0.5\"", "mass=\"0.6\""));
  fs::copy_file(kModels / "planar_quadrotor.yaml", heavy / "seed.yaml");
  const hofa_test::Run heavier = run_hofa("sweep seed.yaml --trials 12 --noise 0.001 --shard 1/1 --plant mujoco --json heavy.json",
                                          heavy, cache(heavy));
  ASSERT_EQ(heavier.status, 0) << heavier.err;
  const std::vector<double> on_heavy = steady_rms_of(slurp(heavy / "heavy.json"));
  ASSERT_EQ(on_heavy.size(), 24u);
  for (std::size_t i = 0; i < on_own.size(); ++i) EXPECT_GT(std::abs(on_heavy[i] - on_own[i]), 1e-4 * on_own[i]) << i;
  const std::string heavy_records = slurp(heavy / "heavy.json");
  const std::size_t heavy_head = heavy_records.find(", plant mujoco ");
  ASSERT_NE(heavy_head, std::string::npos);
  EXPECT_NE(heavy_records.substr(heavy_head, 31), records.substr(head, 31));  // another model, another digest
  // A flight past its time in MuJoCo ends the sweep with the error, not as a failed trial.
  write_file(heavy / "planar_quadrotor.xml",
             replaced(slurp(kModels / "planar_quadrotor.xml"), "timestep=\"0.001\"", "timestep=\"0.00001\""));
  const hofa_test::Run slow = run_hofa("sweep seed.yaml --trials 4 --duration 2 --plant mujoco --time-limit 0.5 --json slow.json",
                                       heavy, cache(heavy));
  EXPECT_EQ(slow.status, 1);
  EXPECT_EQ(slow.err, "planar_quadrotor.xml: error: flying the MJCF model 'planar_quadrotor.xml' in MuJoCo took more than 0.5 s\n");
  EXPECT_FALSE(fs::exists(heavy / "slow.json"));
  // What MuJoCo's plant does not take is refused before anything runs.
  const struct {
    std::string options, message;
  } refused[] = {
      {"--plant mujoco --mismatch g=0.1",
       "error: --plant mujoco flies the MJCF model's own parameters, which --mismatch does not draw: drop --mismatch\n"},
      {"--plant mujoco --plant g=10", "error: --plant mujoco has the MJCF model's own parameters: drop --plant NAME=VALUE\n"},
  };
  for (const auto& c : refused) {
    const hofa_test::Run run = run_hofa("sweep " + spec + " " + c.options + " --json refused.json", dir, cache(dir));
    EXPECT_EQ(run.status, 1) << c.options;
    EXPECT_EQ(run.err, c.message) << c.options;
    EXPECT_FALSE(fs::exists(dir / "refused.json"));
  }
  fs::remove_all(dir);
  fs::remove_all(heavy);
}

// What an MJCF model may have that a spec's dynamics cannot: refused at the model's place.
TEST(Mujoco, WhatASpecCannotHaveIsRefused) {
  const std::string model = slurp(kModels / "planar_quadrotor.xml");
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"type=\"slide\" axis=\"1 0 0\"/>", "type=\"slide\" axis=\"1 0 0\" limited=\"true\" range=\"-5 5\"/>",
       "bad.yaml:29:10: error: planar_quadrotor.xml has a limited joint (slide_x), which a spec's dynamics cannot have"},
      {"<joint name=\"pitch\" type=\"hinge\" axis=\"0 1 0\"/>", "<joint name=\"pitch\" type=\"hinge\" axis=\"0 1 0\"/><joint name=\"roll\" type=\"hinge\" axis=\"1 0 0\"/>",
       "bad.yaml:29:3: error: planar_quadrotor.xml has 4 degrees of freedom, the spec 3 coordinates (unmapped joints: roll)"},
      {"<joint name=\"slide_x\" type=\"slide\" axis=\"1 0 0\"/>\n      <joint name=\"slide_z\" type=\"slide\" axis=\"0 0 1\"/>\n      <joint name=\"pitch\" type=\"hinge\" axis=\"0 1 0\"/>",
       "<joint name=\"slide_x\" type=\"free\"/>",
       "bad.yaml:30:20: error: 'slide_x' is a free joint: give the coordinate's part (x, y, z, roll, pitch or yaw)"},
      {"<joint name=\"pitch\" type=\"hinge\" axis=\"0 1 0\"/>", "<joint name=\"pitch\" type=\"ball\"/>",
       "bad.yaml:30:48: error: 'pitch' is a ball joint (a coordinate is a slide's or a hinge's position, or a part of a free joint)"},
      {"<worldbody>", "<worldbody",
       "bad.yaml:29:10: error: MuJoCo cannot load the MJCF model 'planar_quadrotor.xml': XML parse error"},
  };
  for (const auto& c : cases) {
    ASSERT_NE(model.find(c.from), std::string::npos) << c.from;
    std::string changed = model;
    changed.replace(changed.find(c.from), c.from.size(), c.to);
    const fs::path dir = with_seed_model("mujoco_refused", slurp(kModels / "planar_quadrotor.yaml"), changed);
    const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
    EXPECT_EQ(run.status, 1) << c.to;
    EXPECT_EQ(run.err.substr(0, c.message.size()), c.message) << run.err;
    fs::remove_all(dir);
  }
  // A constant that does not fit a double, and a contact in flight (a floor under the frame: the
  // run stops there, its results written, and says when and what touched).
  const fs::path dir = with_seed_model("mujoco_constant", seed_with("L: 0.15}", "L: 1e400}"));
  const hofa_test::Run constant = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(constant.status, 1);
  EXPECT_NE(constant.err.find("bad.yaml:32:"), std::string::npos) << constant.err;
  write_file(dir / "planar_quadrotor.xml",
             replaced(model, "<worldbody>", "<worldbody><geom type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 -0.05\"/>"));
  write_file(dir / "floor.yaml", slurp(kModels / "planar_quadrotor.yaml"));
  std::string box = slurp(dir / "planar_quadrotor.xml");
  write_file(dir / "planar_quadrotor.xml", replaced(box, "contype=\"0\" conaffinity=\"0\" ", ""));
  const hofa_test::Run floor = run_hofa("sim floor.yaml --plant mujoco --json floor.json", dir, cache(dir));
  EXPECT_EQ(floor.status, 2) << floor.err;
  EXPECT_NE(floor.out.find("hofa: the run stopped at t = 1.72: a contact of world and frame in the hold before, which the "
                           "spec's dynamics have not\n"),
            std::string::npos)
      << floor.out;
  const std::string json = slurp(dir / "floor.json");
  EXPECT_NE(json.find("\"diverged_at\": 1.72,\n  \"contact\": {\"t\": 1.72, \"bodies\": [\"world\", \"frame\"]}"), std::string::npos)
      << json;
  const hofa_test::Run touching = run_hofa("check floor.yaml --plant mujoco", dir, cache(dir));  // the check refuses it
  EXPECT_EQ(touching.status, 1);
  EXPECT_NE(touching.err.find("contacts or constraint forces, which the spec's dynamics have not"), std::string::npos) << touching.err;
  fs::remove_all(dir);
}

// Actuators that MuJoCo clamps (rotors of 0 to 2.9 N, where the seed's mission asks up to 5.7 N)
// are flown as they are (with --limits clip, the law unaware of them), and every run reports
// each actuator's controls: the CSV's columns are the mixer of the spec (m u1 / 2 -+ J u2 / (2 L))
// at each row's state and input, the JSON's
// peak their largest and its clamped fraction the rows outside 0..2.9 (and the table says both);
// hofa check compares the dynamics at every point, the ranges lifted.
TEST(Mujoco, AClampedActuatorIsFlownAndEachActuatorsControlsAreReported) {
  const std::string model = seed_on_rotors_of_2_9();
  const fs::path dir = with_seed_model("mujoco_clamped", slurp(kModels / "planar_quadrotor.yaml"), model);
  const hofa_test::Run run = run_hofa("sim bad.yaml --plant mujoco --limits clip --csv run.csv --json run.json", dir, cache(dir));
  ASSERT_EQ(run.status, 0) << run.err;
  std::istringstream csv(slurp(dir / "run.csv"));
  std::string head;
  std::getline(csv, head);
  ASSERT_NE(head.find(",x_linear,z_linear,rotor1_control,rotor2_control"), std::string::npos) << head;
  const double m = 0.5, J = 0.0025, L = 0.15;
  double peak[2] = {0, 0}, largest = 0;
  long outside[2] = {0, 0}, rows = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    std::vector<double> cells;  // t, 6 states, u1, u2, 2 references, 2 linear outputs, 2 controls
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::strtod(cell.c_str(), nullptr));
    ASSERT_EQ(cells.size(), 15u) << line;
    const double controls[2] = {m * cells[7] / 2 + J * cells[8] / (2 * L), m * cells[7] / 2 - J * cells[8] / (2 * L)};
    for (int a = 0; a < 2; ++a) {
      largest = std::max(largest, std::abs(cells[13 + a] - controls[a]) / (1 + std::abs(controls[a])));
      if (std::abs(controls[a]) > std::abs(peak[a])) peak[a] = controls[a];
      outside[a] += controls[a] < 0 || controls[a] > 2.9;
    }
  }
  EXPECT_LE(largest, 1e-15);
  const std::string json = slurp(dir / "run.json");
  for (int a = 0; a < 2; ++a) {
    const std::string name = a == 0 ? "\"rotor1\": {" : "\"rotor2\": {";
    const std::size_t at = json.find(name);
    ASSERT_NE(at, std::string::npos) << json;
    EXPECT_NEAR(number_after(json, "\"peak\": ", at), peak[a], 1e-14 * std::abs(peak[a])) << name;
    EXPECT_GT(peak[a], 5);  // the climb asks twice the range
    EXPECT_EQ(number_after(json, "\"clamped_fraction\": ", at), static_cast<double>(outside[a]) / static_cast<double>(rows)) << name;
    EXPECT_GT(outside[a], rows / 5);
  }
  EXPECT_NE(run.out.find("hofa: actuator rotor1 peaked at 5.656 (its range 0 to 2.9, clamped at 25.9% of the samples)\n"),
            std::string::npos) << run.out;
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_NE(check.out.find(" at 2000 random states and inputs: "), std::string::npos) << check.out;  // the ranges lifted
  EXPECT_LE(largest_difference(check.out), 1e-12);
  // The rotors' forces clamped to the same range in their place (a forcerange alone): the same
  // flight, and the same samples clamped.
  const std::string ranged = "ctrllimited=\"true\" ctrlrange=\"0 2.9\"", forced = "forcelimited=\"true\" forcerange=\"0 2.9\"";
  write_file(dir / "planar_quadrotor.xml", replaced(replaced(model, ranged, forced), ranged, forced));
  const hofa_test::Run force = run_hofa("sim bad.yaml --plant mujoco --json -", dir, cache(dir));
  ASSERT_EQ(force.status, 0) << force.err;
  EXPECT_EQ(number_after(force.out, "\"clamped_fraction\": "), static_cast<double>(outside[0]) / static_cast<double>(rows));
  EXPECT_EQ(number_after(force.out, "\"clamped_fraction\": ", force.out.find("\"rotor2\": {")),
            static_cast<double>(outside[1]) / static_cast<double>(rows));
  const hofa_test::Run force_table = run_hofa("sim bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_NE(force_table.out.find("hofa: actuator rotor1 peaked at 5.656 (its force clamped at 25.9% of the samples)\n"),
            std::string::npos) << force_table.out;
  // The shipped model's actuators clamp nothing: their peaks, and no range.
  write_file(dir / "planar_quadrotor.xml", slurp(kModels / "planar_quadrotor.xml"));
  const hofa_test::Run free = run_hofa("sim bad.yaml --plant mujoco --json -", dir, cache(dir));
  ASSERT_EQ(free.status, 0) << free.err;
  EXPECT_NE(free.out.find("\"rotor1\": {\"peak\": "), std::string::npos) << free.out;
  EXPECT_EQ(number_after(free.out, "\"clamped_fraction\": "), 0);
  const hofa_test::Run table = run_hofa("sim bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_NE(table.out.find("hofa: actuator rotor2 peaked at "), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("its range"), std::string::npos) << table.out;
  fs::remove_all(dir);
}

// The seed's rotors of 0 to 2.9 N in its MJCF model, whose mixer is linear in u: the law
// allocates within their ranges (thrust moved, torque kept) and closes its loops with what was
// applied. The flight is that of an independent spec in rotor forces with the same box as its
// limits, flown on its own plant, to rounding; the rotors stay in range; the z1 loop's lost
// authority is reported; clipped behind the law, x leaves its linear loop 100 times as far. A
// sweep's trials are the rotor spec's too. A mixer that is not linear is clamped by MuJoCo alone.
TEST(Mujoco, TheLawAllocatesWithinTheActuatorsRanges) {
  const std::string model = seed_on_rotors_of_2_9();
  const fs::path dir = with_seed_model("mujoco_allocated", slurp(kModels / "planar_quadrotor.yaml"), model);
  write_file(dir / "rotors.yaml", R"(name: seed_rotors
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.8, m: 0.5, J: 0.0025, L: 0.15}
dynamics:
  x: (f1 + f2)*sin(theta)/m
  z: (f1 + f2)*cos(theta)/m - g
  theta: L*(f1 - f2)/J
hofa: {z1: [x], z2: [z, theta], uz1: [(f1 + f2)/m], uz2: [L*(f1 - f2)/J]}
control:
  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
limits: {f1: [0, 2.9], f2: [0, 2.9]}
)");
  const hofa_test::Run mujoco = run_hofa("sim bad.yaml --plant mujoco --csv mujoco.csv --json mujoco.json", dir, cache(dir));
  const hofa_test::Run own = run_hofa("sim rotors.yaml --csv rotors.csv --json rotors.json", dir, cache(dir));
  const hofa_test::Run clipped = run_hofa("sim bad.yaml --plant mujoco --limits clip --json clipped.json", dir, cache(dir));
  ASSERT_EQ(mujoco.status, 0) << mujoco.err;
  ASSERT_EQ(own.status, 0) << own.err;
  ASSERT_EQ(clipped.status, 0) << clipped.err;
  std::istringstream in_mujoco(slurp(dir / "mujoco.csv")), on_own(slurp(dir / "rotors.csv"));
  std::string line, other;
  std::getline(in_mujoco, line), std::getline(on_own, other);
  double state_difference = 0, below = 0, above = 0;
  long rows = 0;
  for (; std::getline(in_mujoco, line) && std::getline(on_own, other); ++rows) {
    std::vector<double> a, b;  // t, 6 states, 2 inputs, 2 references, 2 linear outputs, (2 controls)
    std::istringstream ra(line), rb(other);
    for (std::string cell; std::getline(ra, cell, ',');) a.push_back(std::strtod(cell.c_str(), nullptr));
    for (std::string cell; std::getline(rb, cell, ',');) b.push_back(std::strtod(cell.c_str(), nullptr));
    ASSERT_EQ(a.size(), 15u);
    for (std::size_t i = 1; i <= 6; ++i) state_difference = std::max(state_difference, std::abs(a[i] - b[i]));
    for (std::size_t j = 13; j <= 14; ++j) below = std::min(below, a[j]), above = std::max(above, a[j] - 2.9);
  }
  EXPECT_EQ(rows, 10001);
  EXPECT_LT(state_difference, 1e-12);
  EXPECT_GT(below, -1e-12);  // the rotors in range, to rounding
  EXPECT_LT(above, 1e-12);
  EXPECT_NE(mujoco.out.find("hofa: actuator rotor1 peaked at 2.9 (its range 0 to 2.9, clamped at 0.0% of the samples)\n"),
            std::string::npos) << mujoco.out;
  EXPECT_NE(mujoco.out.find("hofa: the z1 loop (x) lost authority to the limits at 26.6% of the samples (2.66 s in all)\n"),
            std::string::npos) << mujoco.out;
  EXPECT_NE(own.out.find("hofa: the z1 loop (x) lost authority to the limits at 26.6% of the samples (2.66 s in all)\n"),
            std::string::npos) << own.out;
  EXPECT_NE(mujoco.out.find(" by MuJoCo 2.2.2, RK4, 1 step of 0.001 s a sample), the law allocated within its actuators' ranges\n"),
            std::string::npos) << mujoco.out;
  EXPECT_NE(slurp(dir / "mujoco.json").find("\n  \"actuators_allocated\": true"), std::string::npos);
  EXPECT_EQ(slurp(dir / "clipped.json").find("actuators_allocated"), std::string::npos);
  const double allocated_x = deviation(slurp(dir / "mujoco.json"), "x"), clipped_x = deviation(slurp(dir / "clipped.json"), "x");
  EXPECT_LT(allocated_x, 4e-3);
  EXPECT_GT(clipped_x, 100 * allocated_x);
  EXPECT_EQ(clipped.out.find("lost authority"), std::string::npos) << clipped.out;  // the law did not know
  // A sweep: each trial as the rotor spec's on its own plant.
  const std::string trials = " --trials 6 --noise 0.001 --shard 1/1";
  const hofa_test::Run swept = run_hofa("sweep bad.yaml --plant mujoco --jobs 2 --json swept.json" + trials, dir, cache(dir));
  const hofa_test::Run swept_own = run_hofa("sweep rotors.yaml --json swept_own.json" + trials, dir, cache(dir));
  ASSERT_EQ(swept.status, 0) << swept.err;
  ASSERT_EQ(swept_own.status, 0) << swept_own.err;
  const std::vector<double> a = steady_rms_of(slurp(dir / "swept.json")), b = steady_rms_of(slurp(dir / "swept_own.json"));
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(b.size(), 12u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9 * b[i]) << i;
  EXPECT_NE(slurp(dir / "swept.json").find(", allocated in the MJCF actuators' ranges"), std::string::npos);  // its head
  const hofa_test::Run swept_clipped = run_hofa("sweep bad.yaml --plant mujoco --limits clip --json clipped_swept.json" + trials, dir, cache(dir));
  ASSERT_EQ(swept_clipped.status, 0) << swept_clipped.err;
  EXPECT_NE(slurp(dir / "clipped_swept.json").find(", limits clipped"), std::string::npos);  // another sweep, another head
  // A mixer that is not linear in u (a term in u1^2, 1e-9 N): MuJoCo clamps, the law unaware.
  write_file(dir / "square.yaml", replaced(slurp(kModels / "planar_quadrotor.yaml"), "rotor1: m*u1/2 + J*u2/(2*L)",
                                           "rotor1: m*u1/2 + J*u2/(2*L) + 1e-9*u1^2"));
  const hofa_test::Run square = run_hofa("sim square.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(square.status, 0) << square.err;
  EXPECT_NE(square.out.find("hofa: actuator rotor1 peaked at 5.656 (its range 0 to 2.9, clamped at 25.9% of the samples)\n"),
            std::string::npos) << square.out;
  EXPECT_NE(square.err.find("hofa: MuJoCo clamps the actuators' ranges behind the law (the mixer is not linear in the inputs)\n"),
            std::string::npos) << square.err;
  EXPECT_EQ(square.out.find("lost authority"), std::string::npos) << square.out;
  fs::remove_all(dir);
}

// The Skydio X2 as adapted in docs/figures/x2_adapted.* (Menagerie's mass, rotor layout, yaw
// coefficient and ctrlrange of 0 to 13 N) keeps its ranges and flies half a turn of yaw in about
// a second, which asks each rotor for more differential thrust than its 3.25 N of hover: the
// check holds over every point (the ranges lifted for it), the law allocates within the ranges
// (roll and pitch kept; thrust and yaw moved), the rotors stay in them and x within 0.23 m of
// its path; clamped behind the law it tumbles. Menagerie's yaw directions (rotors 1 and 4 alike,
// on one edge) tie yaw to roll: the check says the actuators move 3 directions for 4 inputs.
TEST(Mujoco, TheAdaptedSkydioX2KeepsItsRangesAndFliesAHalfTurn) {
  const fs::path figures = fs::path(HOFA_SOURCE_DIR) / "docs" / "figures";
  const fs::path dir = with_model("mujoco_x2", slurp(figures / "x2_adapted.yaml"), "x2_adapted.xml", slurp(figures / "x2_adapted.xml"));
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_EQ(check.out.rfind("x2_adapted against the MJCF model x2_adapted.xml at 2000 random states and inputs: ", 0), 0u) << check.out;
  EXPECT_LT(largest_difference(check.out), 1e-9);
  const hofa_test::Run allocated = run_hofa("sim bad.yaml --plant mujoco --csv turn.csv --json turn.json", dir, cache(dir));
  const hofa_test::Run clipped = run_hofa("sim bad.yaml --plant mujoco --limits clip --json clipped.json", dir, cache(dir));
  ASSERT_EQ(allocated.status, 0) << allocated.err;
  std::istringstream csv(slurp(dir / "turn.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_NE(line.find(",thrust1_control,thrust2_control,thrust3_control,thrust4_control"), std::string::npos) << line;
  double lowest = INFINITY, highest = -INFINITY;
  for (; std::getline(csv, line);) {
    std::vector<double> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::strtod(cell.c_str(), nullptr));
    ASSERT_GE(cells.size(), 4u);
    for (std::size_t a = cells.size() - 4; a < cells.size(); ++a) lowest = std::min(lowest, cells[a]), highest = std::max(highest, cells[a]);
  }
  EXPECT_GT(lowest, -1e-12);
  EXPECT_LT(highest, 13 + 1e-12);
  EXPECT_GT(highest, 6);  // the turn asks for it
  for (const std::string rotor : {"thrust1", "thrust2", "thrust3", "thrust4"}) {  // each its own line, none clamped
    const std::size_t at = allocated.out.find("hofa: actuator " + rotor + " peaked at ");
    ASSERT_NE(at, std::string::npos) << allocated.out;
    const std::string said = allocated.out.substr(at, allocated.out.find('\n', at) - at);
    EXPECT_NE(said.find(" (its range 0 to 13, clamped at 0.0% of the samples)"), std::string::npos) << said;
  }
  EXPECT_NE(allocated.out.find("hofa: the z1 loops (x, y) lost authority to the limits at 11.6% of the samples"), std::string::npos)
      << allocated.out;
  const std::string turn = slurp(dir / "turn.json"), tumbled = slurp(dir / "clipped.json");
  EXPECT_LT(number_after(turn, "\"max_error\": ", turn.find("\"x\": {")), 0.25) << turn;
  EXPECT_LT(number_after(turn, "\"steady_rms_error\": ", turn.find("\"psi\": {")), 0.01) << turn;
  EXPECT_GT(number_after(tumbled, "\"max_error\": ", tumbled.find("\"x\": {")), 10) << tumbled;
  // Menagerie's yaw directions: thrust3 and thrust4 turned the other way.
  std::string menagerie = replaced(slurp(figures / "x2_adapted.xml"), "site=\"thrust3\" gear=\"0 0 1 0 0 -0.0201\"",
                                   "site=\"thrust3\" gear=\"0 0 1 0 0 0.0201\"");
  menagerie = replaced(menagerie, "site=\"thrust4\" gear=\"0 0 1 0 0 0.0201\"", "site=\"thrust4\" gear=\"0 0 1 0 0 -0.0201\"");
  write_file(dir / "x2_adapted.xml", menagerie);
  const hofa_test::Run tied = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(tied.status, 1);
  EXPECT_NE(tied.err.find("; what usually causes it, and this model has: the actuators move 3 directions of the model where "
                          "the spec has 4 inputs (the mixer's layout)\n"),
            std::string::npos) << tied.err;
  fs::remove_all(dir);
}

// Where the check disagrees it says what in the model usually causes that: both rotors at the
// centre (actuators of rank 1 for 2 inputs), a medium of water's density, and the 6-DOF's free
// joint 3 cm from its body's centre of mass; none of them where the model is the spec's.
TEST(Mujoco, ADisagreementSaysWhatUsuallyCausesIt) {
  const std::string seed = slurp(kModels / "planar_quadrotor.xml");
  const struct {
    std::string from, to, hint;
  } cases[] = {
      {"<site name=\"rotor1\" pos=\"-0.15 0 0\"/>\n      <site name=\"rotor2\" pos=\"0.15 0 0\"/>",
       "<site name=\"rotor1\" pos=\"0 0 0\"/>\n      <site name=\"rotor2\" pos=\"0 0 0\"/>",
       "; what usually causes it, and this model has: the actuators move 1 direction of the model where the spec has 2 "
       "inputs (the mixer's layout)\n"},
      {"timestep=\"0.001\"/>", "timestep=\"0.001\" density=\"1000\"/>",
       "; what usually causes it, and this model has: the model's fluid forces (density 1e+03, viscosity 0), which the "
       "spec's dynamics have not\n"},
  };
  for (const auto& c : cases) {
    const fs::path dir = with_seed_model("mujoco_hint", slurp(kModels / "planar_quadrotor.yaml"), replaced(seed, c.from, c.to));
    const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
    EXPECT_EQ(run.status, 1);
    EXPECT_NE(run.err.find("is not the MJCF model's"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.substr(run.err.find("; what usually")), c.hint) << run.err;
    fs::remove_all(dir);
  }
  const std::string rigid = slurp(kModels / "quadrotor_6dof_rigid.xml");
  const fs::path dir = with_rigid_model("mujoco_hint_free", "", "",
                                        replaced(rigid, "<inertial pos=\"0 0 0\" mass=\"1.2\"", "<inertial pos=\"0.03 0 0\" mass=\"1.2\""));
  const hofa_test::Run off = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(off.status, 1);
  EXPECT_NE(off.err.find("; what usually causes it, and this model has: the free joint 'root' is 0.03 m from its body's "
                         "centre of mass (its rotation then moves the centre)\n"),
            std::string::npos)
      << off.err;
  fs::remove_all(dir);
  const fs::path flipped = with_seed_model("mujoco_hint_none", slurp(kModels / "planar_quadrotor.yaml"),
                                           replaced(seed, "axis=\"0 1 0\"", "axis=\"0 -1 0\""));
  const hofa_test::Run sign = run_hofa("check bad.yaml --plant mujoco", flipped, cache(flipped));
  EXPECT_EQ(sign.status, 1);
  EXPECT_EQ(sign.err.find("what usually causes it"), std::string::npos) << sign.err;  // a sign: no such pattern
  fs::remove_all(flipped);
}

// The check samples beyond hover: a sine's series that is within 1e-12 of it over +-1 rad (to
// theta^13) is caught at a pitch that only a flight's range reaches.
TEST(Mujoco, TheCheckSamplesTheRangeAFlightVisits) {
  const std::string series = "(theta - theta^3/6 + theta^5/120 - theta^7/5040 + theta^9/362880 - theta^11/39916800 + "
                             "theta^13/6227020800)";
  const fs::path dir = with_seed_model("mujoco_range", replaced(slurp(kModels / "planar_quadrotor.yaml"),
                                                                "x: u1*sin(theta)", "x: u1*" + series));
  const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err.find("bad.yaml:30:"), run.err.find("bad.yaml:")) << run.err;  // at x's mapping
  EXPECT_NE(run.err.find("error: the spec's x'' is not the MJCF model's: "), std::string::npos) << run.err;
  const double theta = number_after(run.err, "theta = ");
  EXPECT_GT(std::abs(theta), 2.5) << run.err;  // where the series parts from the sine by more than 1e-6
  EXPECT_LE(std::abs(theta), M_PI);
  fs::remove_all(dir);
}

// The 6-DOF rigid body on a free joint: the mistakes the check names, a part mapped wrong, and
// the approximation quadrotor_6dof.yaml makes (gyroscopic terms in Euler rates), which MuJoCo's
// rigid body is not.
TEST(Mujoco, TheSixDofRigidBodyIsCheckedThroughItsFreeJoint) {
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"psi: {joint: root, part: yaw}", "psi: {joint: root, part: yaw, sign: -1}",
       "bad.yaml:40:5: error: the spec's x'' is not the MJCF model's: "},  // the thrust turned the other way
      {"Iz: 0.0412", "Iz: 0.0824", "bad.yaml:43:5: error: the spec's phi'' is not the MJCF model's: "},
      {"c: 0.016", "c: -0.016", "bad.yaml:44:5: error: the spec's theta'' is not the MJCF model's: "},
      {"(Iz - Iy)*q*r + ", "", "bad.yaml:43:5: error: the spec's phi'' is not the MJCF model's: "},  // no gyroscope
      {"k*q\n", "0\n", "bad.yaml:45:5: error: the spec's psi'' is not the MJCF model's: "},  // no damping: W^-1 at a far attitude
      {"psi: {joint: root, part: yaw}", "psi: {joint: root, part: pitch}",
       "bad.yaml:45:30: error: the part pitch of 'root' is mapped twice"},
      {"part: yaw}", "part: heading}", "bad.yaml:45:30: error: a free joint's part is x, y, z, roll, pitch or yaw"},
      {"psi: {joint: root, part: yaw}", "psi: root", "bad.yaml:45:10: error: 'root' is a free joint: give the "
       "coordinate's part (x, y, z, roll, pitch or yaw)"},
      {"p: phi' - sin(theta)*psi'", "p: phi'' - sin(theta)*psi'", "bad.yaml:48:8: error: 'phi''' is not available in a quantity"},
      {"tau_x: Ix*p_rate", "tau_x: Ix*p_rat", "bad.yaml:54:15: error: unknown symbol 'p_rat' in a quantity (an "
       "expression of the state, inputs, parameters, constants and the quantities above it); did you mean 'p_rate'?"},
  };
  for (const auto& c : cases) {
    const fs::path dir = with_rigid_model("mujoco_rigid", c.from, c.to);
    const hofa_test::Run run = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
    EXPECT_EQ(run.status, 1) << c.to;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.to << ": " << run.err;  // after the law's compiling
    EXPECT_EQ(run.out, "");
    fs::remove_all(dir);
  }
  // A free joint mapped in part: psi on a hinge of a second body instead of the yaw.
  const fs::path dir = with_rigid_model(
      "mujoco_part", "psi: {joint: root, part: yaw}", "psi: spin",
      replaced(slurp(kModels / "quadrotor_6dof_rigid.xml"), "<site name=\"rotor1\"",
               "<body name=\"rotor\"><joint name=\"spin\" type=\"hinge\"/><inertial pos=\"0 0 0\" mass=\"0.01\" "
               "diaginertia=\"1e-5 1e-5 1e-5\"/></body><site name=\"rotor1\""));
  const hofa_test::Run part = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(part.status, 1);
  EXPECT_EQ(part.err, "bad.yaml:40:16: error: the free joint 'root' of quadrotor_6dof_rigid.xml needs all six parts mapped "
                      "(missing: yaw)\n");
  // The literature's attitude (quadrotor_6dof.yaml: phi'' = ((Iy - Iz)/Ix) theta' psi' + tau_phi/Ix,
  // its drag made the model's), its torques mixed straight into the rotors, against the rigid body.
  const std::string rigid = slurp(kModels / "quadrotor_6dof_rigid.yaml");
  const std::string six_dof = replaced(slurp(kModels / "quadrotor_6dof.yaml"), "kz: 0.15", "kz: 0.1") +
                              rigid.substr(rigid.find("mujoco:"), rigid.find("  constants:") - rigid.find("mujoco:")) +
                              R"(  constants: {L: 0.2, c: 0.016}
  actuators:
    rotor1: F/4 + tau_psi/(4*c) - tau_theta/(2*L)
    rotor2: F/4 - tau_psi/(4*c) + tau_phi/(2*L)
    rotor3: F/4 + tau_psi/(4*c) + tau_theta/(2*L)
    rotor4: F/4 - tau_psi/(4*c) - tau_phi/(2*L)
)";
  write_file(dir / "literature.yaml", six_dof);
  write_file(dir / "quadrotor_6dof_rigid.xml", slurp(kModels / "quadrotor_6dof_rigid.xml"));
  const hofa_test::Run literature = run_hofa("check literature.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(literature.status, 1);
  EXPECT_NE(literature.err.find("literature.yaml:37:5: error: the spec's theta'' is not the MJCF model's: "), std::string::npos)
      << literature.err;
  EXPECT_NE(literature.err.find("(relative difference 2.05e+03, at most 1e-6)"), std::string::npos)
      << literature.err;
  fs::remove_all(dir);
}

// Roll and yaw are read from the quaternion on the turn of the hold's start: a yaw reference
// past pi (a ramp to 5 rad) flies in MuJoCo as on the own plant.
TEST(Mujoco, AYawPastPiKeepsCounting) {
  const fs::path dir = with_rigid_model("mujoco_yaw", "psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}",
                                        "psi: {characteristic: (s+4)^2, reference: 0.5*t}");
  fly_both(dir, "bad.yaml", {"x", "y", "z", "psi"});
  const hofa_test::Run again = run_hofa("sim bad.yaml --plant mujoco --csv again.csv", dir, cache(dir));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(slurp(dir / "mujoco.csv"), slurp(dir / "again.csv"));  // the mixer's sums in one order in every run
  // The last row's psi (the CSV's columns: t, then the state) is the ramp's 5 rad, not 5 - 2 pi.
  const std::vector<double> row = last_row(slurp(dir / "mujoco.csv"));
  ASSERT_GE(row.size(), 7u);
  EXPECT_NEAR(row[0], 10, 1e-9);
  EXPECT_NEAR(row[6], 5, 1e-3);
  fs::remove_all(dir);
}

// The mapping's sign and offset on free parts, both ways: x mirrored (its dynamics written for
// -x) and z raised by 2 m. The check holds, and the flight is the own plant's, z and all.
TEST(Mujoco, FreePartsTakeSignsAndOffsets) {
  std::string spec = slurp(kModels / "quadrotor_6dof_rigid.yaml");
  spec = replaced(spec, "x: -(k/m)*x' + (cos(phi)", "x: -(k/m)*x' - (cos(phi)");
  spec = replaced(spec, "x: {joint: root, part: x}", "x: {joint: root, part: x, sign: -1}");
  spec = replaced(spec, "z: {joint: root, part: z}", "z: {joint: root, part: z, offset: 2}");
  const fs::path dir = with_model("mujoco_free_signs", spec, "quadrotor_6dof_rigid.xml", "");
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_LT(largest_difference(check.out), 1e-10);
  fly_both(dir, "bad.yaml", {"x", "y", "z", "psi"});
  const std::vector<double> own_end = last_row(slurp(dir / "own.csv")), mujoco_end = last_row(slurp(dir / "mujoco.csv"));
  ASSERT_GE(mujoco_end.size(), 7u);
  for (std::size_t i = 1; i <= 6; ++i) EXPECT_NEAR(mujoco_end[i], own_end[i], 1e-3) << i;
  fs::remove_all(dir);
}

// A free body and slides in one model: carts w and v on rails beside the quadrotor, each driven
// by its motor, w's body before the free one (whose qpos and qvel then start at 1) and v's after
// (its qpos at 8, its qvel at 7), each damped so that the check reads its velocity.
TEST(Mujoco, AFreeJointBesideASlideMapsBoth) {
  std::string spec = slurp(kModels / "quadrotor_6dof_rigid.yaml");
  spec = replaced(spec, "coordinates: [x, y, z, phi, theta, psi]", "coordinates: [x, y, z, phi, theta, psi, w, v]");
  spec = replaced(spec, "inputs: [F, nu_phi, nu_theta, nu_psi]", "inputs: [F, nu_phi, nu_theta, nu_psi, u_w, u_v]");
  spec = replaced(spec, "  psi: nu_psi\n", "  psi: nu_psi\n  w: -0.4*w' + u_w/0.5\n  v: -1.2*v' + u_v/0.25\n");
  spec = replaced(spec, "z2: [z, phi, theta, psi]", "z2: [z, phi, theta, psi, w, v]");
  spec = replaced(spec, "uz1: [F, nu_psi]", "uz1: [F, nu_psi, u_w, u_v]");
  spec = replaced(spec, "psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}",
                  "psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}\n  w: {characteristic: (s+4)^2, reference: sin(t)}\n"
                  "  v: {characteristic: (s+5)^2, reference: cos(t)}");
  spec = replaced(spec, "    psi: {joint: root, part: yaw}", "    psi: {joint: root, part: yaw}\n    w: rail\n    v: rail2");
  spec = replaced(spec, "    rotor4:", "    cart: u_w\n    cart2: u_v\n    rotor4:");
  std::string model = slurp(kModels / "quadrotor_6dof_rigid.xml");
  model = replaced(model, "<worldbody>", "<worldbody>\n    <body name=\"cart\" pos=\"0 5 0\"><joint name=\"rail\" type=\"slide\" "
                                         "axis=\"1 0 0\" damping=\"0.2\"/><inertial pos=\"0 0 0\" mass=\"0.5\" diaginertia=\"1e-3 1e-3 1e-3\"/></body>");
  model = replaced(model, "</worldbody>", "  <body name=\"cart2\" pos=\"0 -5 0\"><joint name=\"rail2\" type=\"slide\" "
                                          "axis=\"1 0 0\" damping=\"0.3\"/><inertial pos=\"0 0 0\" mass=\"0.25\" diaginertia=\"1e-3 1e-3 1e-3\"/></body>\n  </worldbody>");
  model = replaced(model, "<actuator>", "<actuator>\n    <motor name=\"cart\" joint=\"rail\"/><motor name=\"cart2\" joint=\"rail2\"/>");
  const fs::path dir = with_model("mujoco_free_slide", spec, "quadrotor_6dof_rigid.xml", model);
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_LT(largest_difference(check.out), 1e-10);
  fly_both(dir, "bad.yaml", {"x", "y", "z", "psi", "w", "v"});
  // A ball joint is refused by name, mapped or not.
  write_file(dir / "quadrotor_6dof_rigid.xml", replaced(model, "type=\"slide\" axis=\"1 0 0\" damping=\"0.2\"", "type=\"ball\""));
  const hofa_test::Run ball = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(ball.status, 1);
  EXPECT_NE(ball.err.find("error: 'rail' is a ball joint (a coordinate is a slide's or a hinge's position, or a part of a "
                          "free joint)"), std::string::npos) << ball.err;
  write_file(dir / "unmapped.yaml", slurp(kModels / "quadrotor_6dof_rigid.yaml"));
  const hofa_test::Run unmapped = run_hofa("check unmapped.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(unmapped.status, 1);
  EXPECT_EQ(unmapped.err, "unmapped.yaml:38:3: error: 'rail' of quadrotor_6dof_rigid.xml is a ball joint, which hofa does "
                          "not map (a spec names its angles: give the body hinges or a free joint)\n");
  fs::remove_all(dir);
}

// The mixer's errors: a control that is not finite names its actuator and the whole point, and
// a chain of quantities costs its length (each is evaluated once, not expanded in the next).
TEST(Mujoco, TheMixersQuantitiesAndControlsAreEvaluatedStepByStep) {
  const fs::path dir = with_rigid_model("mujoco_mixer", "rotor1: F/4", "rotor1: sqrt(x) + F/4");
  const hofa_test::Run root = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  EXPECT_EQ(root.status, 1);
  EXPECT_NE(root.err.find("bad.yaml:58:13: error: the control of 'rotor1' is not finite at x = -"), std::string::npos) << root.err;
  EXPECT_NE(root.err.find(", psi' = "), std::string::npos) << root.err;  // the state, then the inputs
  EXPECT_NE(root.err.find(", nu_psi = "), std::string::npos) << root.err;
  // h_k = h_(k-1) + sin(h_(k-1)), 40 deep: 2^40 terms expanded.
  std::string chain = "    h0: psi'\n";
  for (int k = 1; k <= 40; ++k) {
    chain += "    h" + std::to_string(k) + ": h" + std::to_string(k - 1) + " + sin(h" + std::to_string(k - 1) + ")\n";
  }
  std::string spec = replaced(slurp(kModels / "quadrotor_6dof_rigid.yaml"), "  quantities:\n", "  quantities:\n" + chain);
  spec = replaced(spec, "tau_z: Iz*r_rate", "tau_z: h40/10^30 + Iz*r_rate");
  write_file(dir / "bad.yaml", spec);
  const hofa_test::Run deep = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(deep.status, 0) << deep.err;
  EXPECT_LT(largest_difference(deep.out), 1e-10);
  fs::remove_all(dir);
}
