// hofa tune: the search over each loop's bandwidth and shape, on the sweep's trials.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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

class Tune : public hofa_test::CliSuite<Tune> {};

// The bicopter's mission under 10% mismatch of its parameters, noise 1e-3 and a 20 ms delay:
// the spec's design, z at (s+4)^2, succeeds in 79 of 100 trials (its height sags past the
// tolerance); the tune over z's bandwidth finds a design that succeeds in at least 95%, and the
// control: section it writes, pasted into the spec, flies the same trials to the same figures.
const char* kConditions = " --trials 100 --mismatch 0.1 --noise 1e-3 --delay 0.02 --jobs 2";

TEST_F(Tune, TheBicopterUnderMismatchNoiseAndDelayGetsADesignOf95Percent) {
  const std::string spec = (kSource / "models/bicopter_mission.yaml").string();
  const auto tune = hofa("tune '" + spec + "'" + kConditions +
                         " --shapes binomial,butterworth --bandwidths x=3:3:1 --bandwidths z=2:8:5 --passes 1"
                         " --json tune.json --yaml control.yaml --plot tune.png");
  ASSERT_EQ(tune.status, 0) << tune.err;
  const std::string json = slurp(dir / "tune.json");
  const std::size_t spec_row = json.find("{\"loop\": null");
  ASSERT_NE(spec_row, std::string::npos) << json;
  const double spec_success = number_after(json.substr(spec_row), "\"success_rate\": ");
  EXPECT_LT(spec_success, 0.95);
  ASSERT_NE(json.find("\"chosen\": true"), std::string::npos) << json;
  const std::size_t chosen = json.rfind("{\"loop\"", json.rfind("\"chosen\": true"));
  ASSERT_NE(chosen, std::string::npos) << json;
  const std::string row = json.substr(chosen, json.find("\n", chosen) - chosen);
  const double tuned_success = number_after(row, "\"success_rate\": ");
  EXPECT_GE(tuned_success, 0.95) << row;
  EXPECT_NE(row.find("\"loop\": \"z\""), std::string::npos) << row;
  std::printf("spec's design %.2f, tuned %.2f: %s\n", spec_success, tuned_success, row.c_str());
  // 2 shapes x (1 + 5) bandwidths, and the spec's row.
  std::size_t rows = 0;
  for (std::size_t at = json.find("{\"loop\""); at != std::string::npos; at = json.find("{\"loop\"", at + 1)) ++rows;
  EXPECT_EQ(rows, 13u);
  EXPECT_EQ(slurp(dir / "tune.png").substr(0, 4), "\x89PNG");

  // The YAML, pasted over the spec's control: section, is the design chosen: the same trials fly
  // to the same success.
  std::string text = slurp(spec);
  const std::size_t from = text.find("control:\n"), to = text.find("mission:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  text.replace(from, to - from, slurp(dir / "control.yaml"));
  hofa_test::write_file(dir / "tuned.yaml", text);
  const auto sweep = hofa("sweep tuned.yaml" + std::string(kConditions) + " --json -");
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  EXPECT_EQ(number_after(sweep.out, "\"success_rate\": "), tuned_success) << slurp(dir / "control.yaml");
  EXPECT_NE(slurp(dir / "control.yaml").find("\n  z: {bandwidth: "), std::string::npos) << slurp(dir / "control.yaml");
}

// The same designs and figures for any --jobs, to the byte; the table marks the chosen one. The
// aggressive seed's z loop, whose transfer 8/(s+8) fixes a factor of its characteristic, keeps
// the spec's design and says why; naming it in --bandwidths is an error.
TEST_F(Tune, IsTheSameForAnyJobs) {
  const std::string common = "tune '" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                             "' --trials 8 --duration 4 --mismatch g=0.1 --noise 1e-3 --shapes binomial"
                             " --bandwidths x=1.5:6:3";
  const auto one = hofa(common + " --jobs 1 --json one.json"), two = hofa(common + " --jobs 2 --json two.json");
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_EQ(slurp(dir / "one.json"), slurp(dir / "two.json"));
  EXPECT_EQ(one.out, two.out);
  EXPECT_NE(one.out.find("  *\n"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("\nchosen: "), std::string::npos) << one.out;
  EXPECT_NE(one.err.find("hofa: z keeps the spec's design: the transfer of 'z' times its characteristic polynomial is "
                         "not a polynomial"),
            std::string::npos)
      << one.err;
  EXPECT_EQ(one.out.find("\nz "), std::string::npos) << one.out;  // no design of z tried
  const auto yaml = hofa(common + " --jobs 2 --yaml -");  // the YAML alone on stdout, the table on stderr
  ASSERT_EQ(yaml.status, 0) << yaml.err;
  EXPECT_EQ(yaml.out.rfind("control:\n  x: {", 0), 0u) << yaml.out;
  EXPECT_NE(yaml.err.find("\nchosen: "), std::string::npos) << yaml.err;
  const auto named = hofa(common + " --bandwidths z=3:12:3");
  EXPECT_EQ(named.status, 1);
  EXPECT_NE(named.err.find("error: the transfer of 'z' times its characteristic polynomial is not a polynomial"),
            std::string::npos)
      << named.err;
}

namespace {

// The band of a loop in a tune's JSON as docs/tuning.md gives it: "LOW .. HIGH, KEPT" over the
// last `grid` designs of the loop (the last pass), %.3g each; "none" where no design reaches 95%.
std::string band(const std::string& json, const std::string& loop, std::size_t grid) {
  std::vector<std::pair<double, double>> rows;  // bandwidth, success
  double kept = 0;
  const std::string key = "{\"loop\": \"" + loop + "\"";
  for (std::size_t at = json.find(key); at != std::string::npos; at = json.find(key, at + 1)) {
    const std::string row = json.substr(at, json.find('\n', at) - at);
    rows.push_back({number_after(row, "\"bandwidth\": "), number_after(row, "\"success_rate\": ")});
    if (row.find("\"chosen\": true") != std::string::npos) kept = rows.back().first;
  }
  double low = INFINITY, high = 0;
  for (std::size_t i = rows.size() - std::min(grid, rows.size()); i < rows.size(); ++i) {
    if (rows[i].second >= 0.95) low = std::min(low, rows[i].first), high = std::max(high, rows[i].first);
  }
  char text[96];
  if (high > 0) {
    std::snprintf(text, sizeof text, "%.3g .. %.3g, %.3g", low, high, kept);
  } else {
    std::snprintf(text, sizeof text, "none, %.3g", kept);
  }
  return text;
}

}  // namespace

// docs/tuning.md's row for a 50 ms delay is what bench/tuning_guide.sh's tune gives now.
TEST_F(Tune, TheGuidesDelayRowIsWhatHofaTuneGivesNow) {
  const auto run = hofa("tune '" + (kSource / "models/bicopter_mission.yaml").string() +
                        "' --trials 50 --mismatch 0.1 --jobs 2 --shapes binomial --passes 2 --bandwidths x=0.75:48:13"
                        " --bandwidths z=1:64:13 --noise 1e-3 --delay 0.05 --json tune.json");
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string json = slurp(dir / "tune.json");
  double tuned = 0;  // the best success of a chosen row (bench/tuning_guide.sh's figure)
  for (std::size_t at = json.find("\"chosen\": true"); at != std::string::npos; at = json.find("\"chosen\": true", at + 1)) {
    tuned = std::max(tuned, number_after(json.substr(json.rfind("{\"loop\"", at)), "\"success_rate\": "));
  }
  char success[64];
  std::snprintf(success, sizeof success, "%.0f%% / %.0f%%", 100 * number_after(json, "\"success_rate\": "), 100 * tuned);
  const std::string row = "| 1 kHz, noise 1e-3, delay 50 ms | " + std::string(success) + " | " + band(json, "x", 13) +
                          " | " + band(json, "z", 13) + " |\n";
  EXPECT_NE(slurp(kSource / "docs/tuning.md").find(row), std::string::npos) << row;
}

// hofa tune on a cluster, as hofa sweep: each round's designs (`--next`: a line each, their
// hofa sweep options) flown by `hofa sweep --shard K/N` jobs, the next round asked with their
// shards `--from`, until none is left; the result from the shards alone is the local run's, to
// the byte, with no design flown twice.
TEST_F(Tune, ShardedIntoSweepsIsTheLocalRun) {
  const std::string spec = "'" + (kSource / "models/bicopter_mission.yaml").string() + "'";
  const std::string trials = " --trials 6 --mismatch 0.1 --noise 1e-3 --duration 3";
  const std::string grid = " --shapes binomial,bessel --bandwidths x=2:4:2 --bandwidths z=2:8:3 --passes 2";
  const auto local = hofa("tune " + spec + trials + grid + " --json local.json");
  ASSERT_EQ(local.status, 0) << local.err;
  std::string from;
  std::vector<std::size_t> rounds;  // designs a round
  for (int round = 1;; ++round) {
    ASSERT_LE(round, 5) << "the search asks for more rounds than it has scans";
    const auto next = hofa("tune " + spec + trials + grid + from + " --next -");
    ASSERT_EQ(next.status, 0) << next.err;
    if (next.out.empty()) {
      EXPECT_NE(next.err.find("hofa: the shards hold every design of the search: run without --next for its result\n"),
                std::string::npos)
          << next.err;
      break;
    }
    std::vector<std::string> designs;
    for (std::size_t at = 0; at < next.out.size(); at = next.out.find('\n', at) + 1) {
      designs.push_back(next.out.substr(at, next.out.find('\n', at) - at));
    }
    rounds.push_back(designs.size());
    for (std::size_t d = 0; d < designs.size(); ++d) {
      for (int k = 1; k <= 2; ++k) {
        const std::string file = "r" + std::to_string(round) + "d" + std::to_string(d) + "s" + std::to_string(k) + ".json";
        const auto shard = hofa("sweep " + spec + trials + " " + designs[d] + " --shard " + std::to_string(k) + "/2 --json " + file);
        ASSERT_EQ(shard.status, 0) << designs[d] << ": " << shard.err;
        from += " --from " + file;
      }
    }
  }
  // The spec's design (an empty line) and x's scan; z's; x's second pass but for its design kept.
  EXPECT_EQ(rounds, (std::vector<std::size_t>{5, 6, 3}));
  const auto sharded = hofa("tune " + spec + trials + grid + from + " --json sharded.json");
  ASSERT_EQ(sharded.status, 0) << sharded.err;
  EXPECT_EQ(slurp(dir / "sharded.json"), slurp(dir / "local.json"));
  EXPECT_EQ(sharded.out, local.out);
  EXPECT_NE(sharded.err.find("hofa: 14 designs' records from the shards, 0 flown here\n"), std::string::npos) << sharded.err;

  // A shard of another sweep (another seed) is of no design; one design's shards short of a trial.
  const auto other = hofa("sweep " + spec + trials + " --seed 1 --shard 1/2 --json other.json");
  ASSERT_EQ(other.status, 0) << other.err;
  const auto stray = hofa("tune " + spec + trials + grid + from + " --from other.json --json out.json");
  EXPECT_EQ(stray.status, 1);
  EXPECT_EQ(stray.err.substr(stray.err.find("other.json")),
            "other.json: error: a shard of no design this search flies (its sweep's settings differ: another spec, trial "
            "option or design)\n");
  const auto short_of = hofa("tune " + spec + trials + grid + " --from r1d0s1.json --next -");
  EXPECT_EQ(short_of.status, 1);
  EXPECT_NE(short_of.err.find("error: the shards hold 3 of the 6 trials (trial 3 is missing)\n"), std::string::npos)
      << short_of.err;
  const auto both = hofa("tune " + spec + trials + grid + " --next next.txt --json out.json");
  EXPECT_EQ(both.status, 1);
  EXPECT_NE(both.err.find("error: --next writes the designs to fly next and nothing else: give no --json, --yaml or --plot\n"),
            std::string::npos)
      << both.err;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  EXPECT_FALSE(fs::exists(dir / "next.txt"));
}

// Bad options are refused before any trial, each with its message, nothing written.
TEST_F(Tune, RefusesBadOptions) {
  const std::string spec = "'" + (kSource / "models/planar_quadrotor.yaml").string() + "' --trials 2 --json out.json";
  for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
           {" --shapes binomial,chebyshev", "error: --shapes: 'chebyshev' is not a shape (binomial, butterworth, bessel, itae)"},
           {" --bandwidths x=1:2", "error: --bandwidths needs OUTPUT=LOW:HIGH:COUNT, got 'x=1:2'"},
           {" --bandwidths y=1:2:3", "error: --bandwidths: 'y' is not a controlled output (x, z)"},
           {" --bandwidths x=2:1:3", "error: --bandwidths needs LOW <= HIGH and a COUNT of 1 (LOW = HIGH) to 1000, got 'x=2:1:3'"},
           {" --bandwidths x=0:1:3", "error: --bandwidths: LOW must be a positive number, got '0'"},
           {" --bandwidths x=1:2:3 --bandwidths x=1:2:3", "error: --bandwidths: 'x' is given twice; give each output once"},
           {" --passes 0", "error: --passes must be 1 to 10"},
           {" --baseline pid", "error: hofa tune designs the exact law's loops: give no --baseline"}}) {
    const auto run = hofa("tune " + spec + options);
    EXPECT_EQ(run.status, 1) << options;
    EXPECT_EQ(run.err.substr(run.err.find("error:")), message + "\n") << options;
    EXPECT_FALSE(fs::exists(dir / "out.json")) << options;
  }
}

// --shape OUT=SHAPE shapes --bandwidth OUT=W's design (hofa sim and sweep): refused without its
// bandwidth, twice, or for no shape, each at its option.
TEST_F(Tune, TheShapeOfABandwidthDesignIsAnOption) {
  const std::string seed = "sim '" + (kSource / "models/bicopter_mission.yaml").string() + "' --duration 1";
  const auto shaped = hofa(seed + " --bandwidth z=5 --shape z=bessel --json -");
  ASSERT_EQ(shaped.status, 0) << shaped.err;
  for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
           {" --shape z=bessel", "--shape:1:1: error: --shape z=... shapes the design of --bandwidth z=W; give it"},
           {" --bandwidth z=5 --shape z=bessel --shape z=itae",
            "--shape:1:1: error: the shape of 'z' is given twice; give each output once"},
           {" --bandwidth z=5 --shape z=bessell", "--shape:1:3: error: unknown shape 'bessell' (binomial, butterworth, bessel, itae)"}}) {
    const auto run = hofa(seed + options);
    EXPECT_EQ(run.status, 1) << options;
    EXPECT_EQ(run.err.substr(run.err.find("--shape:")), message + "\n") << options;
  }
}

}  // namespace
