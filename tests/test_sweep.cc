// `hofa sweep` end to end, and its summary by hand: the same numbers for any --jobs, four shards
// merged into exactly the JSON of one run, a sweep without uncertainty equal to hofa sim's ideal
// run, the saturation of the spec's limits, and each refusal with its message.
#include <gtest/gtest.h>

#include <hofa/sweep.h>
#include <hofa/sweep_report.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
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

class Sweep : public hofa_test::CliSuite<Sweep> {
 protected:
  static std::string seed() { return "'" + (kSource / "models/planar_quadrotor.yaml").string() + "'"; }
};

}  // namespace

// Trials are drawn from their index and the seed alone: 1, 2 or 3 threads give the same bytes,
// and so do four shards merged; another seed gives other numbers.
TEST_F(Sweep, ResultsAreTheSameForAnyJobsAndForShardsMerged) {
  const std::string common = seed() + " --trials 9 --duration 2 --mismatch g=0.2 --noise 1e-3 --baseline pid --seed 3";
  for (const char* jobs : {"1", "2", "3"}) {
    const auto run = hofa("sweep " + common + " --jobs " + jobs + " --json jobs" + jobs + ".json");
    ASSERT_EQ(run.status, 0) << run.err;
  }
  const std::string one = slurp(dir / "jobs1.json");
  EXPECT_EQ(slurp(dir / "jobs2.json"), one);
  EXPECT_EQ(slurp(dir / "jobs3.json"), one);
  std::string shards;
  for (int k = 1; k <= 4; ++k) {
    const std::string file = "shard" + std::to_string(k) + ".json";
    const auto run = hofa("sweep " + common + " --shard " + std::to_string(k) + "/4 --json " + file);
    ASSERT_EQ(run.status, 0) << run.err;
    shards += " " + file;
  }
  const auto merged = hofa("sweep merge" + shards + " --json merged.json");
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(slurp(dir / "merged.json"), one);
  const auto other = hofa("sweep " + seed() + " --trials 9 --duration 2 --mismatch g=0.2 --noise 1e-3 --seed 4 --json -");
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_NE(number_after(other.out, "\"median\": "), number_after(one, "\"median\": "));
  // The summary's contract (docs/design.md §4).
  for (const char* key : {"\"model\": \"planar_quadrotor\"", "\"trials\": 9", "\"controllers\": {", "\"hofa\": {",
                          "\"pid\": {", "\"success_rate\": ", "\"diverged\": 0", "\"saturated_fraction\": {\"u1\": 0",
                          "\"steady_rms\": {", "\"x\": {\"median\": ", "\"p95\": ", "\"max\": "}) {
    EXPECT_NE(one.find(key), std::string::npos) << key << " missing in\n" << one;
  }
}

// Without uncertainty every trial is the ideal run: median, p95 and max of the steady RMS are
// hofa sim's steady_rms_error, to the last digit.
TEST_F(Sweep, WithoutUncertaintyEveryTrialIsTheIdealRun) {
  const auto sweep = hofa("sweep " + seed() + " --trials 3 --duration 2 --json -");
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  const auto sim = hofa("sim " + seed() + " --duration 2 --json -");
  ASSERT_EQ(sim.status, 0) << sim.err;
  const double ideal = number_after(sim.out, "\"steady_rms_error\": ");
  EXPECT_EQ(number_after(sweep.out, "\"median\": "), ideal);
  EXPECT_EQ(number_after(sweep.out, "\"p95\": "), ideal);
  EXPECT_EQ(number_after(sweep.out, "\"max\": "), ideal);
  EXPECT_EQ(number_after(sweep.out, "\"success_rate\": "), 1);
}

// --window START:END takes the steady RMS over those seconds: without uncertainty, the RMS of
// x - x_ref over the rows of hofa sim's CSV with t in [0.5, 1.5] (the lanes' loop); the pid's
// (the one-at-a-time loop) moves off its second half's too; the head says the window. Bad
// windows are refused.
TEST_F(Sweep, TheWindowTakesTheSteadyRmsOverItsSeconds) {
  const std::string common = "sweep " + seed() + " --trials 2 --duration 2 --baseline pid --json -";
  const auto sweep = hofa(common + " --window 0.5:1.5"), plain = hofa(common);
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(sweep.err.find(", steady 0.5 to 1.5 s)"), std::string::npos) << sweep.err;
  const auto sim = hofa("sim " + seed() + " --duration 2 --csv rows.csv");
  ASSERT_EQ(sim.status, 0) << sim.err;
  std::istringstream rows(slurp(dir / "rows.csv"));
  std::string line;
  std::getline(rows, line);  // t,x,z,theta,x',z',theta',u1,u2,x_ref,...
  double sum = 0;
  long count = 0;
  while (std::getline(rows, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) v.push_back(std::strtod(f.c_str(), nullptr));
    const double e = v.at(1) - v.at(9);
    if (v[0] >= 0.5 && v[0] <= 1.5) sum += e * e, ++count;
  }
  EXPECT_EQ(count, 1001);
  const auto x_median = [](const std::string& json, const std::string& controller) {
    return number_after(json.substr(json.find("\"" + controller + "\": {")), "\"x\": {\"median\": ");
  };
  EXPECT_NEAR(x_median(sweep.out, "hofa"), std::sqrt(sum / static_cast<double>(count)), 1e-12);
  EXPECT_GT(std::abs(x_median(sweep.out, "hofa") - x_median(plain.out, "hofa")), 1e-3);
  EXPECT_GT(std::abs(x_median(sweep.out, "pid") - x_median(plain.out, "pid")), 1e-3);
  const auto empty = hofa("sweep " + seed() + " --trials 2 --duration 2 --window 1.0001:1.0009");
  EXPECT_EQ(empty.status, 1);
  EXPECT_EQ(empty.err, "error: --window 1.0001:1.0009 holds no sample instant at 1000 Hz: widen it\n");
  for (const char* window : {"1.5:0.5", "0:3", "a:1", "1", "-1:1"}) {
    const auto bad = hofa("sweep " + seed() + " --trials 2 --duration 2 --window " + window);
    EXPECT_EQ(bad.status, 1) << window;
    EXPECT_EQ(bad.err, std::string("error: --window needs START:END in seconds with 0 <= START < END <= the duration (2 s), got '") +
                           window + "'\n");
  }
}

// The absolute tolerance is every controller's (0.05 beyond what the design leaves by itself),
// the relative one each controller's own, and both are reported: on the aggressive seed under 10%
// gravity error, hofa's x error is half the linear baseline's and the absolute figure says so,
// where the relative one, against each one's ideal run, reads the other way.
TEST_F(Sweep, TheAbsoluteToleranceIsEveryControllersAndTheRelativeOneIsReportedBeside) {
  const auto run = hofa("sweep '" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                        "' --trials 8 --mismatch g=0.1 --noise 1e-3 --baseline linear --jobs 2 --json -");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string hofa_part = run.out.substr(0, run.out.find("\"linear\": {")), linear = run.out.substr(run.out.find("\"linear\": {"));
  EXPECT_NEAR(number_after(hofa_part, "\"tolerance\": {\"x\": "), 0.05, 1e-6);  // the x loop follows its reference
  EXPECT_EQ(number_after(linear, "\"tolerance\": {\"x\": "), number_after(hofa_part, "\"tolerance\": {\"x\": "));
  EXPECT_EQ(number_after(hofa_part, "\"success_rate\": "), 0.5);  // docs/usage.md's figures
  EXPECT_EQ(number_after(hofa_part, "\"relative_success_rate\": "), 0);
  EXPECT_EQ(number_after(linear, "\"success_rate\": "), 0);
  EXPECT_EQ(number_after(linear, "\"relative_success_rate\": "), 1);
  EXPECT_LT(number_after(hofa_part, "\"x\": {\"median\": "), 0.5 * number_after(linear, "\"x\": {\"median\": "));
  EXPECT_NE(run.err.find(", tolerance 0.05 + the design's (z 0.0865) (relative: 10x ideal + 1e-3), steady second half"),
            std::string::npos)
      << run.err;
}

// A sweep of 2e7 samples in all compiles the fused C++ loop (its compile repaid by a third
// less time a sample); its trials are those of the C law's loop to the last digit: the first
// shard of a 2000-trial sweep holds the records of a 2-trial sweep.
TEST_F(Sweep, ALongSweepRunsTheFusedLoopWithTheSameTrials) {
  const std::string common = seed() + " --mismatch g=0.1 --noise 1e-3 --duration 10";
  const auto fused = hofa("sweep " + common + " --trials 2000 --shard 1/1000 --json fused.json");
  ASSERT_EQ(fused.status, 0) << fused.err;
  const auto plain = hofa("sweep " + common + " --trials 2 --shard 1/1 --json plain.json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto entry = [&](const std::string& err) {  // the law's cache entry, from "hofa: ... law <entry>/law.so"
    const std::size_t at = err.find(cache.string());
    return at == std::string::npos ? fs::path() : fs::path(err.substr(at, err.find("/law.so", at) - at));
  };
  ASSERT_FALSE(entry(fused.err).empty()) << fused.err;
  ASSERT_FALSE(entry(plain.err).empty()) << plain.err;
  EXPECT_TRUE(fs::exists(entry(fused.err) / "plugin.cc")) << fused.err;  // the C++ header's loop
  EXPECT_FALSE(fs::exists(entry(plain.err) / "plugin.cc")) << plain.err;
  EXPECT_TRUE(fs::exists(entry(plain.err) / "code.o")) << plain.err;     // the C law's, linked
  const auto records = [](const std::string& json) { return json.substr(json.find("\"records\"")); };
  EXPECT_EQ(records(slurp(dir / "fused.json")), records(slurp(dir / "plain.json")));
}

// The spec's limits reach every trial: a thrust-crossing reference saturates u1 at the fraction
// of samples hofa sim reports for the same run.
TEST_F(Sweep, ReportsTheSaturationOfTheSpecsLimits) {
  std::string spec = slurp(kSource / "models/planar_quadrotor.yaml");
  spec.replace(spec.find("reference: 0.5*sin(2*t)"), 23, "reference: sin(t)*sin(2*t)*sin(3*t)");
  hofa_test::write_file(dir / "limited.yaml", spec + "limits: {u1: [0.1*g, 3*g]}\n");
  const auto sweep = hofa("sweep limited.yaml --trials 2 --json -");
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  const auto sim = hofa("sim limited.yaml --json -");
  ASSERT_EQ(sim.status, 0) << sim.err;
  const double fraction = number_after(sim.out, "\"saturated_fraction\": {\"u1\": ");
  EXPECT_GT(fraction, 0);
  EXPECT_EQ(number_after(sweep.out, "\"saturated_fraction\": {\"u1\": "), fraction);
}

// The loops' authority a sweep reports is hofa sim's, trial by trial: with --trials 1 (no noise
// nor mismatch, the nominal run) the summary's mean is that run's fraction: the lanes' count (the
// C++ header's) against the runtime's sample by sample (hofa sim's law, the C target, has no
// fused loop): allocated (the x loop alone), clipped behind the saturated law (every loop, the
// way named in the head), and the seed on limits it cannot keep with the observer's rejecting
// law, whose input the plant clips.
TEST_F(Sweep, ReportsWhereTheLimitsTookTheLoopsAuthority) {
  std::string seed_text = slurp(kSource / "models/planar_quadrotor.yaml");
  seed_text.replace(seed_text.find("reference: 0.5*sin(2*t)"), 23, "reference: sin(t)*sin(2*t)*sin(3*t)");
  hofa_test::write_file(dir / "limited.yaml", seed_text + "limits: {u1: [0.1*g, 3*g], u2: [-3, 3]}\n");
  const std::string bicopter = "'" + (kSource / "docs/figures/bicopter_tight.yaml").string() + "'";
  for (const std::string& run : {bicopter, bicopter + " --limits saturate", std::string("limited.yaml --observer")}) {
    const auto sweep = hofa("sweep " + run + " --trials 1 --json -");
    ASSERT_EQ(sweep.status, 0) << sweep.err;
    const auto sim = hofa("sim " + run + " --json -");
    ASSERT_EQ(sim.status, 0) << sim.err;
    ASSERT_NE(sweep.out.find("\"authority_lost\": "), std::string::npos) << sweep.out;
    const std::string lost = sweep.out.substr(sweep.out.find("\"authority_lost\": "));
    // z1: the summary adds the trial's three fractions, sim divides the sum of its counts
    EXPECT_DOUBLE_EQ(number_after(lost, "\"z1\": "), number_after(sim.out, "\"z1\": {\"loops\": [\"x\"], \"fraction\": "));
    EXPECT_EQ(number_after(lost, "\"clipped\": "), number_after(sim.out, "\"clipped\": {\"fraction\": "));
    EXPECT_EQ(number_after(lost, "\"clipped\": ") > 0, run != bicopter) << run << ": " << lost;
    EXPECT_EQ(sweep.err.find(", limits saturated") != std::string::npos, run.find("saturate") != std::string::npos);
  }
}

// A trial that leaves the spec's envelope fails, counted among the divergences: with the pitch
// within +-0.22 rad (the ideal run's peak is 0.2185 rad), 27 of 64 trials spread in their start
// leave it; without the key all 64 succeed. The envelope is a setting of the sweep (a shard of
// one merges with no shard of the other).
TEST_F(Sweep, ATrialThatLeavesTheEnvelopeFails) {
  std::string spec = slurp(kSource / "models/planar_quadrotor.yaml");
  spec.replace(spec.find("units:"), 6, "envelope: {theta: [-0.22, 0.22]}\nunits:");
  hofa_test::write_file(dir / "enveloped.yaml", spec);
  const auto with = hofa("sweep enveloped.yaml --trials 64 --start 0.02 --json with.json");
  ASSERT_EQ(with.status, 0) << with.err;
  const auto without = hofa("sweep " + seed() + " --trials 64 --start 0.02 --json without.json");
  ASSERT_EQ(without.status, 0) << without.err;
  EXPECT_EQ(number_after(slurp(dir / "without.json"), "\"success_rate\": "), 1);
  EXPECT_EQ(number_after(slurp(dir / "without.json"), "\"diverged\": "), 0);
  EXPECT_EQ(number_after(slurp(dir / "with.json"), "\"success_rate\": "), 37.0 / 64);
  EXPECT_EQ(number_after(slurp(dir / "with.json"), "\"diverged\": "), 27);
  EXPECT_NE(with.out.find(", envelope theta [-0.22, 0.22])\n"), std::string::npos) << with.out;
  EXPECT_EQ(without.out.find("envelope"), std::string::npos) << without.out;
}

// Merging checks that the shards are of one sweep and hold each trial once.
TEST_F(Sweep, MergeRefusesShardsThatDoNotMakeOneSweep) {
  const std::string common = seed() + " --trials 4 --duration 1";
  ASSERT_EQ(hofa("sweep " + common + " --shard 1/2 --json a.json").status, 0);
  ASSERT_EQ(hofa("sweep " + common + " --shard 2/2 --json b.json").status, 0);
  ASSERT_EQ(hofa("sweep " + common + " --seed 9 --shard 2/2 --json c.json").status, 0);
  hofa_test::write_file(dir / "bad.json", "[1, 2]\n");
  const auto expect = [&](const std::string& shards, const std::string& message) {
    const auto run = hofa("sweep merge " + shards + " --json out.json");
    EXPECT_EQ(run.status, 1) << shards;
    EXPECT_EQ(run.err, message + "\n") << shards;
    EXPECT_FALSE(fs::exists(dir / "out.json"));
  };
  expect("a.json", "error: the shards hold 2 of the 4 trials (trial 2 is missing)");
  expect("a.json a.json b.json", "a.json: error: trial 0 is in two shards");
  expect("a.json c.json",
         "c.json: error: a shard of another sweep (its model, trials, settings or tolerance differ from a.json's)");
  std::string short_row = slurp(dir / "b.json");
  const std::size_t tolerance = short_row.find("\"tolerance\": [[");
  ASSERT_NE(tolerance, std::string::npos);
  short_row.erase(short_row.find(',', tolerance), short_row.find(']', tolerance) - short_row.find(',', tolerance));
  hofa_test::write_file(dir / "short.json", short_row);
  expect("short.json", "short.json: error: the tolerances need a row per controller and an entry per output");
  expect("bad.json", "bad.json: error: not the records of a hofa sweep shard (hofa sweep --shard K/N --json F)");
  expect("none.json", "none.json: error: cannot open the shard's records");
  EXPECT_EQ(hofa("sweep merge a.json b.json --json out.json").status, 0);
}

// A shard is read only from a regular file of at most 256 MiB: a device, a FIFO, a directory or a
// larger (sparse) file is refused unread, never read until memory runs out or waited on.
TEST_F(Sweep, MergeReadsOnlyRegularFilesOfAtMost256MiB) {
  ASSERT_EQ(::mkfifo((dir / "fifo.json").c_str(), 0600), 0);
  fs::create_directory(dir / "folder.json");
  { std::ofstream(dir / "sparse.json"); }
  fs::resize_file(dir / "sparse.json", (std::uintmax_t{256} << 20) + 1);
  for (const auto& [shard, message] : std::vector<std::pair<std::string, std::string>>{
           {"/dev/zero", "/dev/zero: error: the shard's records must be a regular file, not a character device"},
           {"fifo.json", "fifo.json: error: the shard's records must be a regular file, not a FIFO"},
           {"folder.json", "folder.json: error: the shard's records must be a regular file, not a directory"},
           {"sparse.json", "sparse.json: error: the shard is larger than 256 MiB"}}) {
    const auto run = hofa("sweep merge " + shard + " --json out.json");
    EXPECT_EQ(run.status, 1) << shard;
    EXPECT_EQ(run.err, message + "\n") << shard;
    EXPECT_FALSE(fs::exists(dir / "out.json"));
  }
}

// A shard is the JSON hofa writes and nothing more: no YAML (an anchor), no field twice or
// unknown, nothing after it, and nesting deeper than the format's is an error at its place
// (100,000 brackets; the reader never recurses on the text's nesting).
TEST_F(Sweep, MergeReadsShardsAsTheJsonHofaWrites) {
  ASSERT_EQ(hofa("sweep " + seed() + " --trials 2 --duration 1 --shard 1/1 --json a.json").status, 0);
  const std::string genuine = slurp(dir / "a.json");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = genuine;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
  };
  const auto expect = [&](const std::string& text, const std::string& message) {
    hofa_test::write_file(dir / "s.json", text);
    const auto run = hofa("sweep merge s.json --json out.json");
    EXPECT_EQ(run.status, 1) << text.substr(0, 200);
    EXPECT_EQ(run.err, message + "\n") << text.substr(0, 200);
    EXPECT_EQ(run.out, "");
    EXPECT_FALSE(fs::exists(dir / "out.json"));
  };
  expect(with("\"outputs\": [", "\"outputs\": &o ["), "s.json:8:14: error: expected '['");
  expect(with("\"trials\": 2,", "\"trials\": 2, \"trials\": 1,"), "s.json:4:16: error: the field 'trials' is given twice");
  expect(with("\"trials\": 2,", "\"trials\": 2, \"extra\": 1,"), "s.json:4:16: error: a shard has no field 'extra'");
  expect(genuine + "{}", "s.json:17:1: error: text after the shard's records");
  expect(with("\"trial\": 1,", "\"trial\": 1e0,"), "s.json:14:16: error: expected ',' or '}'");
  expect(with("\"trials\": 2,", "\"trials\": 2.5,"), "s.json:4:14: error: expected ',' or '}'");
  expect(with("\"trials\": 2,", "\"trials\": 99999999999999999999,"),
         "s.json:4:13: error: trials must be a whole number from 1 to 1000000000");
  expect(with("\"tolerance\": [[", "\"tolerance\": [[1e999, "), "s.json:10:18: error: a number beyond the range of a double");
  expect("{\"hofa_sweep_shard\": 3, \"model\": " + std::string(100000, '[') + std::string(100000, ']') + "}",
         "s.json:1:34: error: expected a string");
  expect(std::string(1000000, '['), "s.json: error: not the records of a hofa sweep shard (hofa sweep --shard K/N --json F)");
  expect(with("  \"records\"", "  \"record\""), "s.json:12:3: error: a shard has no field 'record'");
  expect(with("\"shard\": \"1/1\",\n", ""), "s.json: error: the shard has no 'shard'");
  // Numbers hofa never writes there: a negative RMS (once a success), a fraction above 1, a
  // negative tolerance.
  expect(with("\"steady_rms\": [", "\"steady_rms\": [-1e308, "),
         "s.json:13:82: error: a steady RMS must be from 0 to 1.79769e+308, got -1e+308");
  expect(with("\"saturated_fraction\": [", "\"saturated_fraction\": [5, "),
         "s.json:13:149: error: a saturated fraction must be from 0 to 1, got 5");
  expect(with("\"tolerance\": [[", "\"tolerance\": [[-1, "), "s.json:10:18: error: a tolerance must be from 0 to 1.79769e+308, got -1");
  expect(with("\"tolerance\": [[", "\"tolerance\": [[null, "), "s.json:10:18: error: expected a number");
  expect(with("\"relative_tolerance\": [[", "\"relative_tolerance\": [[-1, "),
         "s.json:11:27: error: a relative tolerance must be from 0 to 1.79769e+308, got -1");
  // A shard of the format before the relative tolerance: said so, not misread.
  expect(with("\"hofa_sweep_shard\": 3", "\"hofa_sweep_shard\": 1"),
         "s.json: error: a shard of format 1, without the relative tolerance: run the shard again");
  expect(with("\"hofa_sweep_shard\": 3", "\"hofa_sweep_shard\": 2"),
         "s.json: error: a shard of format 2, without the loops' authority: run the shard again");
  expect(with("\"authority_lost\": [", "\"authority_lost\": [2, "),
         "s.json:13:175: error: a fraction of lost authority must be from 0 to 1, got 2");
  expect(with("\"authority_lost\": [", "\"authority_lost\": [0, "), "s.json: error: trial 0 has the wrong number of entries");
  expect(with("\"authority_lost\": [0, 0, 0]", "\"authority_lost\": [0.5, 0.5, 0.5]"),
         "s.json: error: trial 0's fractions of lost authority add up to more than 1");
}

// Every string of a shard is one the sweep writes: the model's, outputs' and inputs' names are
// identifiers, the controllers hofa's, the settings a line of printable ASCII; anything else
// (a terminal's escape sequence) is refused, and shown with '?' for its control characters.
TEST_F(Sweep, MergeRefusesShardStringsThatAreNotTheSweeps) {
  ASSERT_EQ(hofa("sweep " + seed() + " --trials 2 --duration 1 --baseline pid --shard 1/1 --json a.json").status, 0);
  const std::string genuine = slurp(dir / "a.json");
  const auto expect = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string text = genuine;
    ASSERT_NE(text.find(from), std::string::npos) << from;
    hofa_test::write_file(dir / "s.json", text.replace(text.find(from), from.size(), to));
    const auto run = hofa("sweep merge s.json");
    EXPECT_EQ(run.status, 1) << to;
    EXPECT_EQ(run.err, message + "\n") << to;
    EXPECT_EQ(run.out, "") << to;
  };
  expect("\"model\": \"planar_quadrotor\"", "\"model\": \"\\u001b]0;owned\\u0007\"",
         "s.json:3:12: error: the model name '?]0;owned?' is not an identifier (letters, digits, '_')");
  expect("[\"hofa\", \"pid\"]", "[\"hofa\", \"pid\\u001b[2J\"]",
         "s.json:7:18: error: the controllers of a hofa sweep are hofa and at most one of pid and linear");
  expect("[\"x\", \"z\"]", "[\"x\", \"z\\nplanar_quadrotor: error: forged\"]",
         "s.json:8:20: error: an output 'z?planar_quadrotor: error: forged' is not an identifier (letters, digits, '_')");
  expect("\"settings\": \"spec", "\"settings\": \"\\u009b2Jspec",
         "s.json:6:16: error: a \\u escape beyond ASCII (a shard's strings are ASCII)");
  expect("\"settings\": \"spec", "\"settings\": \"\x1b[2Jspec", "s.json:6:16: error: a control character in a string (JSON escapes it)");
  expect("\"settings\": \"spec", "\"settings\": \"\\u001b[2Jspec", "s.json:6:15: error: the settings must be one line of printable ASCII");
}

// A sweep whose ideal run diverged (the spec's start beyond the divergence limit) has no
// relative tolerance: null in its shards, which merge as one sweep into the summary of the run
// without shards, and its plot marks the absolute one only (the design's own error: none, 0.05).
TEST_F(Sweep, ShardsWhoseIdealRunDivergedMerge) {
  hofa_test::write_file(dir / "far.yaml", hofa_test::seed_with("initial: {x: 0, \"x'\": 0}", "initial: {x: 0, \"x'\": 0, theta: 1e7}"));
  const std::string common = "far.yaml --trials 4 --duration 1";
  ASSERT_EQ(hofa("sweep " + common + " --json whole.json").status, 0);
  for (const char* k : {"1", "2"}) ASSERT_EQ(hofa("sweep " + common + " --shard " + k + "/2 --json " + k + ".json").status, 0);
  EXPECT_NE(slurp(dir / "1.json").find("\"relative_tolerance\": [[null, null]]"), std::string::npos) << slurp(dir / "1.json");
  EXPECT_NE(slurp(dir / "1.json").find("\"tolerance\": [[0.050000000000000003, 0.050000000000000003]]"), std::string::npos);
  const auto merged = hofa("sweep merge 1.json 2.json --json merged.json --plot merged.png");
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(slurp(dir / "merged.json"), slurp(dir / "whole.json"));
  EXPECT_NE(slurp(dir / "merged.json").find("\"diverged\": 4"), std::string::npos);
  EXPECT_EQ(slurp(dir / "merged.png").substr(0, 4), "\x89PNG");  // no tolerance marked
  // No trial finished: the table shows no distribution, not NaN.
  EXPECT_NE(merged.out.find("\nhofa           0.0%      0.0%         4            -            -            -            -"),
            std::string::npos)
      << merged.out;
  EXPECT_EQ(merged.out.find("nan"), std::string::npos) << merged.out;
}

// A shard whose records could pass the 256 MiB that merge reads is refused before its trials
// run, with the number of shards that would do (a record of the seed with a baseline takes at
// most 597 bytes: 449,639 trials a shard).
TEST_F(Sweep, AShardThatMergeCouldNotReadIsRefusedBeforeItRuns) {
  const auto run = hofa("sweep " + seed() + " --trials 1000000 --baseline pid --duration 1 --shard 1/1 --json big.json");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("error: --shard 1/1 holds 1000000 trials, whose records could pass the 256 MiB a shard may "
                         "hold (449639 trials): use at least 3 shards\n"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir / "big.json"));
}

// A trial whose start the spread puts beyond the divergence limit is a trial that diverged, on
// any thread; the sweep reports it and goes on.
TEST_F(Sweep, ATrialThatCannotStartCountsAsDiverged) {
  const auto run = hofa("sweep " + seed() + " --trials 4 --duration 1 --start 1e7 --jobs 2 --json -");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(number_after(run.out, "\"success_rate\": "), 0);
  EXPECT_EQ(number_after(run.out, "\"diverged\": "), 4);
  EXPECT_NE(run.out.find("\"median\": null"), std::string::npos) << run.out;
}

TEST_F(Sweep, OptionValuesAreValidated) {
  const auto expect = [&](const std::string& arguments, const std::string& message) {
    const auto run = hofa("sweep " + arguments);
    EXPECT_EQ(run.status, 1) << arguments;
    EXPECT_EQ(run.err, message + "\n") << arguments;
  };
  expect(seed() + " --trials 0", "error: --trials must be 1 to 1e9");
  expect(seed() + " --mismatch 1", "error: --mismatch must be a fraction in [0, 1), got '1'");
  expect(seed() + " --noise -1", "error: --noise: a standard deviation cannot be negative, got -1");
  expect(seed() + " --noise 1e-3 --noise x=1e-3",
         "error: --noise 1e-3 sets every state entry: give it alone, or each entry as --noise NAME=SIGMA");
  expect(seed() + " --measure coordinates --noise x\\'=1e-3",
         "error: --noise: only the coordinates are measured (--observer, --measure coordinates), not 'x''");
  expect(seed() + " --jobs 0", "error: --jobs must be 1 to 1024");
  expect(seed() + " --trials 4 --shard 5/4 --json s.json", "error: --shard needs K/N with 1 <= K <= N <= --trials, got '5/4'");
  expect(seed() + " --shard 1/2", "error: --shard writes its trials' records: give --json");
  expect(seed() + " --rate 3 --duration 1.5", "error: --duration times --rate must be a whole number of samples, 2 to 1e7, got 4.5");
  expect("", "error: hofa sweep needs a SPEC (or: hofa sweep merge SHARD...)");
  // A seed is a whole number below 2^64 in decimal: nothing saturates, nothing is read in octal
  // or hexadecimal.
  for (const char* bad : {"18446744073709551616", "99999999999999999999999", "-1", "1.5", "1e3", "0x10", "+1", ""}) {
    const auto run = hofa("sweep " + seed() + " --seed '" + bad + "'");
    EXPECT_NE(run.status, 0) << bad;
    EXPECT_EQ(run.err, std::string("--seed: '") + bad + "' is not a whole number from 0 to 18446744073709551615\n" +
                           "Run with --help for more information.\n");
  }
}

// The largest seed is a seed of its own, and leading zeros are decimal.
TEST_F(Sweep, SeedsRunToTwoToThe64MinusOne) {
  const auto largest = hofa("sweep " + seed() + " --trials 1 --duration 1 --seed 018446744073709551615");
  ASSERT_EQ(largest.status, 0) << largest.err;
  EXPECT_NE(largest.out.find(", seed 18446744073709551615, "), std::string::npos) << largest.out;
  const auto ten = hofa("sweep " + seed() + " --trials 1 --duration 1 --seed 010");
  ASSERT_EQ(ten.status, 0) << ten.err;
  EXPECT_NE(ten.out.find(", seed 10, "), std::string::npos) << ten.out;
}

// Through the observer (the aggressive model's, with disturbances on x'' and z'') a sweep of g
// within +-10%, noise 1e-3 on q and spread starts succeeds where the law that reads the state
// mostly fails: the observer estimates the gravity error as a constant disturbance and the law
// cancels it. docs/observer.md's sweep (200 trials of 10 s): success 74.5% (relative 1.5%, 3
// trials) reading the state, p95 steady RMS of x 6.5e-2; 100% through the observer, p95 3.1e-4. The same bytes for
// any --jobs (a shorter sweep).
TEST_F(Sweep, TheObserverCancelsTheTrialsParameterErrors) {
  const std::string readme = "'" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                             "' --trials 200 --mismatch g=0.1 --noise 1e-3 --jobs 2";
  const auto sweep = [&](const std::string& options) {
    const auto run = hofa("sweep " + readme + options + " --json out.json");
    EXPECT_EQ(run.status, 0) << run.err;
    return slurp(dir / "out.json");
  };
  const std::string state = sweep(""), observed = sweep(" --observer");
  const auto p95_of_x = [](const std::string& json) {  // in "x": {"median": ..., "p95": ...}
    const std::size_t x = json.find("\"x\": {\"median\": ");
    return number_after(x == std::string::npos ? "" : json.substr(x), "\"p95\": ");
  };
  std::printf("success %.3f (relative %.3f) reading the state, %.3f (%.3f) through the observer; x's p95 steady RMS %.3g, %.3g\n",
              number_after(state, "\"success_rate\": "), number_after(state, "\"relative_success_rate\": "),
              number_after(observed, "\"success_rate\": "), number_after(observed, "\"relative_success_rate\": "),
              p95_of_x(state), p95_of_x(observed));
  EXPECT_GE(number_after(state, "\"relative_success_rate\": "), 2.0 / 200);  // 3 of 200 here: a trial near
  EXPECT_LE(number_after(state, "\"relative_success_rate\": "), 4.0 / 200);  // its tolerance may flip with the build
  EXPECT_EQ(number_after(observed, "\"relative_success_rate\": "), 1);
  EXPECT_GE(number_after(state, "\"success_rate\": "), 140.0 / 200);  // 149 of 200 within 0.05 (+ the design's)
  EXPECT_LE(number_after(state, "\"success_rate\": "), 158.0 / 200);
  EXPECT_EQ(number_after(observed, "\"success_rate\": "), 1);
  EXPECT_NEAR_FIGURE(p95_of_x(state), 6.5e-2, 0.1);
  EXPECT_NEAR_FIGURE(p95_of_x(observed), 3.1e-4, 0.1);

  const std::string common = "'" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                             "' --trials 20 --duration 6 --mismatch g=0.1 --noise 1e-3 --seed 5 --observer";
  for (const char* jobs : {"1", "2"}) {
    const auto run = hofa("sweep " + common + " --jobs " + jobs + " --json jobs" + jobs + ".json");
    ASSERT_EQ(run.status, 0) << run.err;
  }
  EXPECT_EQ(slurp(dir / "jobs2.json"), slurp(dir / "jobs1.json"));
}

// --mismatch FRACTION draws every parameter the dynamics read but gravity (the bicopter's m, L, J,
// cx and cz; not g, not the rotor limit fmax, which only the limits read), NAME=FRACTION that one,
// g too; the table's head says which. A plain fraction is the same trials as each of those named.
TEST_F(Sweep, AMismatchDrawsTheDynamicsParametersButGravityUnlessNamed) {
  const std::string spec = "sweep '" + (kSource / "models/bicopter_mission.yaml").string() + "' --trials 4 --duration 1";
  const auto plain = hofa(spec + " --mismatch 0.1 --json plain.json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find(", mismatch 0.1 (m, L, J, cx, cz), noise 0,"), std::string::npos) << plain.out;
  const auto named = hofa(spec + " --mismatch m=0.1 --mismatch L=0.1 --mismatch J=0.1 --mismatch cx=0.1 --mismatch cz=0.1"
                                 " --json named.json");
  ASSERT_EQ(named.status, 0) << named.err;
  EXPECT_EQ(slurp(dir / "named.json"), slurp(dir / "plain.json"));
  const auto none = hofa(spec + " --json none.json");
  ASSERT_EQ(none.status, 0) << none.err;
  EXPECT_NE(slurp(dir / "none.json"), slurp(dir / "plain.json"));
  const auto gravity = hofa(spec + " --mismatch 0.1 --mismatch g=0.05 --json gravity.json");
  ASSERT_EQ(gravity.status, 0) << gravity.err;
  EXPECT_NE(gravity.out.find(", mismatch 0.1 (m, L, J, cx, cz) g=0.05, noise 0,"), std::string::npos) << gravity.out;
  EXPECT_NE(slurp(dir / "gravity.json"), slurp(dir / "plain.json"));
  const auto named_over_plain = hofa(spec + " --mismatch m=0.3 --mismatch 0.1");  // m at its own, in the spec's order
  EXPECT_NE(named_over_plain.out.find(", mismatch 0.1 (L, J, cx, cz) m=0.3, noise 0,"), std::string::npos) << named_over_plain.out;
  // The seed's dynamics read only g: a plain fraction would draw nothing, and says so.
  const auto seed_plain = hofa("sweep " + seed() + " --trials 2 --mismatch 0.1");
  EXPECT_EQ(seed_plain.status, 1);
  EXPECT_EQ(seed_plain.err,
            "error: --mismatch 0.1 draws no parameter: the dynamics read g, gravity drawn only when named (--mismatch NAME=FRACTION)\n");
  for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
           {"--mismatch fmax=0.1", "error: --mismatch: 'fmax' is not a parameter the dynamics read (g, m, L, J, cx, cz)"},
           {"--mismatch m=1", "error: --mismatch m must be a fraction in [0, 1), got '1'"},
           {"--mismatch 0.1 --mismatch 0.2", "error: --mismatch FRACTION is given twice; give it once (and NAME=FRACTION for others)"},
           {"--mismatch m=0.1 --mismatch m=0.2", "error: --mismatch: 'm' is given twice; give each name once"},
           {"--mismatch m=0x0.1", "error: --mismatch m must be a fraction in [0, 1), got '0x0.1'"}}) {
    const auto run = hofa(spec + " " + options);
    EXPECT_EQ(run.status, 1) << options;
    EXPECT_EQ(run.err, message + "\n") << options;
  }
}

// --noise NAME=SIGMA as in hofa sim: each entry named with the sigma of the plain form is the
// plain form's sweep, the same draws; the head names the entries, and the start's spread
// follows the noise's unless --start gives it.
TEST_F(Sweep, NoiseIsGivenPerStateEntryAsInHofaSim) {
  const std::string common = "sweep " + seed() + " --trials 6 --duration 2 --seed 2";
  const auto plain = hofa(common + " --noise 1e-3 --json plain.json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find(", noise 0.001, start 0.001,"), std::string::npos) << plain.out;
  const auto each = hofa(common + " --noise x=1e-3 --noise z=1e-3 --noise theta=1e-3 --noise x\\'=1e-3"
                                  " --noise z\\'=1e-3 --noise theta\\'=1e-3 --json each.json");
  ASSERT_EQ(each.status, 0) << each.err;
  EXPECT_EQ(slurp(dir / "each.json"), slurp(dir / "plain.json"));
  const auto some = hofa(common + " --noise x=1e-3 --noise theta=2e-3 --json some.json");
  ASSERT_EQ(some.status, 0) << some.err;
  EXPECT_NE(some.out.find(", noise x=0.001 theta=0.002, start x=0.001 theta=0.002,"), std::string::npos) << some.out;
  EXPECT_NE(slurp(dir / "some.json"), slurp(dir / "plain.json"));
  const auto started = hofa(common + " --noise x=1e-3 --start 0");
  EXPECT_NE(started.out.find(", noise x=0.001, start 0,"), std::string::npos) << started.out;
}

// The summary by hand: success counts trials that finished finite within every tolerance, the
// absolute and the relative one each; the distribution is over the trials that finished (median
// and p95 interpolated).
TEST(SweepSummary, CountsSuccessesAndInterpolatesTheQuantiles) {
  std::vector<hofa::TrialRecord> records;
  const std::vector<double> steady = {0.5, 0.1, 0.4, 0.2, 0.3};
  for (long i = 0; i < 6; ++i) {
    hofa::TrialRecord r;
    r.trial = i;
    hofa::RunOutcome o;
    o.diverged = i == 5;
    o.steady_rms = {i < 5 ? steady[static_cast<std::size_t>(i)] : 7.0};
    o.saturated_fraction = {0.1 * static_cast<double>(i)};
    r.controllers.push_back(o);
    records.push_back(r);
  }
  const hofa::SweepSummary s = hofa::summarize(records, {"hofa"}, {{{0.35}}, {{0.25}}});
  const auto& c = s.controllers.at(0);
  EXPECT_EQ(c.diverged, 1);
  EXPECT_DOUBLE_EQ(c.success_rate, 3.0 / 6.0);           // 0.1, 0.2, 0.3
  EXPECT_DOUBLE_EQ(c.relative_success_rate, 2.0 / 6.0);  // 0.1, 0.2
  EXPECT_DOUBLE_EQ(c.saturated_fraction[0], 1.5 / 6.0);
  EXPECT_EQ(c.steady_rms[0].count, 5);
  EXPECT_DOUBLE_EQ(c.steady_rms[0].median, 0.3);
  EXPECT_DOUBLE_EQ(c.steady_rms[0].p95, 0.4 + 0.8 * 0.1);  // at 0.95 * 4 = 3.8
  EXPECT_DOUBLE_EQ(c.steady_rms[0].max, 0.5);
}

// The plot draws the tolerances where the summary puts them: as data of the plot, so that the
// autoscaled axis holds them (a gnuplot arrow at 0.866 was drawn near 0.016), the absolute one
// once and each controller's relative one dotted in its colour; the JSON reports the same bounds.
TEST_F(Sweep, ThePlotDrawsTheTolerancesTheSummaryReports) {
  const auto run = hofa("sweep " + seed() + " --trials 3 --duration 2 --mismatch g=0.1 --baseline pid --json s.json");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string json = slurp(dir / "s.json");
  const std::string pid = json.substr(json.find("\"pid\""));
  const double x_relative = number_after(pid, "\"relative_tolerance\": {\"x\": ");
  EXPECT_GT(x_relative, 0.02);
  // The absolute one, the same for both: 0.05 beyond what the seed's x design leaves by itself.
  EXPECT_GT(number_after(pid, "\"tolerance\": {\"x\": "), hofa::kDefaultTolerance + 0.1);
  EXPECT_EQ(number_after(pid, "\"tolerance\": {\"x\": "), number_after(json, "\"tolerance\": {\"x\": "));
  hofa::SweepHeader header{"m", 2, "settings", {"hofa", "pid"}, {"x"}, {"u"}, {{{0.05}, {0.05}}, {{0.25}, {x_relative}}}};
  const hofa::RunOutcome near{false, true, {0.09}, {0.0}, {0, 0, 0}}, diverged{true, true, {std::nan("")}, {0.0}, {0, 0, 0}};
  const std::vector<hofa::TrialRecord> records{{0, {near, near}}, {1, {near, diverged}}};
  const std::string script = hofa::sweep_plot_script(header, records);
  char expected[96];
  std::snprintf(expected, sizeof expected, "$r1o0 << EOD\n%.17g 0\n%.17g 1\nEOD\n", x_relative, x_relative);
  EXPECT_NE(script.find(expected), std::string::npos) << script;
  EXPECT_NE(script.find("$r1o0 using 1:2 with lines lw 1 dt 3 lc rgb '#d62728' title 'pid relative tolerance'"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("$t0 << EOD\n0.050000000000000003 0\n0.050000000000000003 1\nEOD\n"), std::string::npos) << script;
  EXPECT_NE(script.find(", $t0 using 1:2 with lines lw 2 dt 2 lc rgb 'black' title 'tolerance'"), std::string::npos) << script;
  EXPECT_EQ(script.find("set arrow"), std::string::npos) << script;
  // The curves: the finished trials' RMS, at the fraction of all trials (the diverged never arrive).
  EXPECT_NE(script.find("$c1o0 << EOD\n0.089999999999999997 0.5\nEOD\n"), std::string::npos) << script;
}

// Every baseline's plot renders: the linear one's dashed style once met a dash type of the
// tolerance's and gnuplot refused the script.
TEST_F(Sweep, EveryBaselinePlotRenders) {
  for (const char* baseline : {"pid", "linear"}) {
    const std::string png = std::string(baseline) + ".png";
    const auto run = hofa("sweep " + seed() + " --trials 2 --duration 1 --baseline " + baseline + " --plot " + png);
    ASSERT_EQ(run.status, 0) << baseline << ": " << run.err;
    EXPECT_EQ(slurp(dir / png).substr(0, 4), "\x89PNG") << baseline;
  }
}
