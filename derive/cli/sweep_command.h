// `hofa sweep`: Monte Carlo trials of the closed loop under real conditions (mismatch, noise,
// delay, the spec's limits), on threads, in deterministic shards for a cluster's scheduler, and
// `hofa sweep merge` of the shards' records into the summary of the whole sweep.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <hofa/controllers.h>
#include <hofa/guard.h>
#include <hofa/law.h>
#include <hofa/sweep.h>
#include <hofa/sweep_report.h>

#include <memory>
#include <utility>

#include "cli/gain_overrides.h"
#include "cli/law_cache.h"
#include "cli/sweep_shards.h"
#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa {

struct SweepArguments {
  std::string spec_path;
  long trials = 100;
  std::vector<std::string> mismatch;  // FRACTION (the dynamics' parameters but g), NAME=FRACTION
  std::vector<std::string> plant;     // NAME=VALUE: a parameter of the spec's plant: section; mujoco: its MJCF model
  std::vector<std::string> noise;  // SIGMA (every state entry) or NAME=SIGMA, as hofa sim's
  std::optional<double> start;    // sigma of the start's spread, every entry; unset: the noise's
  double delay = 0;               // seconds
  std::string measure;            // "state" (unset: the same) or "coordinates": q only, the rest by backward differences
  bool observer = false;          // q only, the rest by the spec's observer
  std::string baseline;           // "", "pid" or "linear"
  std::uint64_t seed = 0;
  int jobs = 1;
  std::optional<double> tolerance;  // steady RMS bound for every output, in its units; unset: kDefaultTolerance
  double relative_tolerance = 10;   // the relative figure: this many times each controller's ideal run's + 1e-3
  std::string window;               // "START:END", seconds: the steady RMS's instants; "": the second half
  std::string shard;              // "K/N": trials of the K-th of N slices, records to --json
  double rate = 1000;
  std::optional<double> duration;
  double guard_margin = detail::kDefaultGuardMargin;
  std::string limiting;  // --limits: "allocate" (unset: the same), "saturate" or "clip", as hofa sim's
  std::string json, plot;
  BudgetLimits limits;
  GainOverrides gains;  // --bandwidth, --characteristic
};

// The shortest text that reads back as `value` (0.1, not 0.10000000000000001): the head's.
[[nodiscard]] std::string setting(double value);

// Returns the exit status; throws hofa::Error for bad input.
int run_sweep(const SweepArguments& arguments);

// A sweep ready to run, as run_sweep prepares it: the arguments checked, the spec derived, the
// law compiled (or from the cache) and the ideal runs done (the tolerance). The Python module
// runs its shards one by one.
class PreparedSweep {
 public:
  explicit PreparedSweep(const SweepArguments& arguments);  // throws hofa::Error for bad input
  ~PreparedSweep();
  PreparedSweep(const PreparedSweep&) = delete;
  PreparedSweep& operator=(const PreparedSweep&) = delete;

  // The trials [first, last) of shard "K/N" ("" for all of them); a shard whose records could
  // pass kMaxShardBytes is refused.
  [[nodiscard]] std::pair<long, long> trials(const std::string& shard) const;
  // Those trials' records on the arguments' jobs threads (the same for any); incomplete once
  // `*cancel` is set (run_trials).
  [[nodiscard]] std::vector<TrialRecord> run(long first, long last, const std::atomic<bool>* cancel = nullptr) const;
  [[nodiscard]] const SweepHeader& header() const { return header_; }
  // The header of the same sweep under other designs of the loops (`gains`): that of `hofa sweep`
  // with those --bandwidth, --shape and --characteristic, whose shards hofa tune --from reads.
  [[nodiscard]] SweepHeader header(const GainOverrides& gains) const;
  // The same trials under other designs of the loops (`gains`, as --bandwidth, --shape and
  // --characteristic give them, in place of the arguments'): nothing derived or compiled again
  // (hofa tune).
  [[nodiscard]] std::vector<TrialRecord> run(long first, long last, const GainOverrides& gains,
                                             const std::atomic<bool>* cancel = nullptr) const;
  // Their tolerances: the header's absolute one (the arguments' designs', one bound for every
  // design compared) and the relative one of each controller's ideal runs under `gains`.
  [[nodiscard]] Tolerances tolerance(const GainOverrides& gains) const;
  [[nodiscard]] const Pipeline& pipeline() const { return *pipeline_; }
  // How the law was had: compiled, or from the cache (the constructor says nothing).
  [[nodiscard]] const CompiledLaw& compiled() const { return compiled_; }
  // The summary of all the trials' records (hofa sweep --json), or the records of a shard
  // (hofa sweep --shard K/N --json).
  [[nodiscard]] std::string summary_json(const std::vector<TrialRecord>& records) const;
  [[nodiscard]] std::string shard_json(const std::string& shard, const std::vector<TrialRecord>& records) const;

 private:
  // The loop's settings under `gains` (spec_settings), allocated in an MJCF model's actuators'
  // ranges where it has them (allocate_in_actuators, which says so on stderr where `say`).
  [[nodiscard]] LoopSettings loop_settings(const GainOverrides& gains, bool say = false) const;
  SweepArguments arguments_;
  std::unique_ptr<const Pipeline> pipeline_;
  CompiledLaw compiled_;
  std::optional<Law> law_;
  LoopSettings settings_;
  SweepOptions options_;
  Eigen::VectorXd start_;
  std::string mismatch_;                  // the header's account of the mismatch
  std::string plant_setting_;             // ", plant mujoco DIGEST" (the MJCF files'), or ""
  std::vector<std::string> controllers_;  // "hofa", and the baseline's
  ControllerFactory make_;
  SweepHeader header_;
};

// Combines shard records (files written by `hofa sweep --shard K/N --json F`) into the summary
// of the whole sweep, exactly that of the run without shards: on stdout as a table, as JSON to
// `json` ("-" for stdout) and as the plot to `plot`.
int run_sweep_merge(const std::vector<std::string>& shards, const std::string& json, const std::string& plot);

}  // namespace hofa
