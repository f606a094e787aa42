// What `hofa sweep` writes (docs/design.md §4): the summary JSON, the per-trial records of a
// shard (which `hofa sweep merge` combines into exactly the summary of the whole sweep), and the
// distributions of the steady RMS per controller as a plot (gnuplot).
#pragma once

#include <string>
#include <vector>

#include "hofa/sweeps/sweep.h"

namespace hofa {

// What identifies a sweep: its shards must agree on all of it.
struct SweepHeader {
  std::string model;
  long trials = 0;
  std::string settings;  // the options as one canonical line: shards of one sweep have the same
  std::vector<std::string> controllers, outputs, inputs;
  Tolerances tolerance;  // per controller and output, absolute and relative
};

// {"model", "trials", "controllers": {NAME: {"success_rate", "relative_success_rate", "diverged",
// "saturated_fraction": {INPUT: mean}, for hofa "authority_lost": {"z1", "z2", "clipped"} (the
// mean fractions of samples at which those loops lost authority), "steady_rms": {OUTPUT: {"median", "p95", "max"}},
// "tolerance": {OUTPUT: bound}, "relative_tolerance": {OUTPUT: bound}}}}
[[nodiscard]] std::string sweep_json(const SweepHeader& header, const SweepSummary& summary);

// The header and the records of trials [first, last), shard `shard` ("K/N").
[[nodiscard]] std::string shard_json(const SweepHeader& header, const std::string& shard,
                                     const std::vector<TrialRecord>& records);

// The cumulative distribution of each output's steady RMS over the finished trials, one curve
// per controller, with the (absolute) tolerance marked: the gnuplot script, and the PNG it renders.
[[nodiscard]] std::string sweep_plot_script(const SweepHeader& header, const std::vector<TrialRecord>& records);
void write_sweep_plot(const std::string& path, const SweepHeader& header, const std::vector<TrialRecord>& records);

}  // namespace hofa
