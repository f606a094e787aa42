// What `hofa tune` writes (docs/usage.md "Tuning"): the designs it tried, each a sweep of the
// same trials, as JSON and as the trade-off plot (bandwidth against p95 error and success).
#pragma once

#include <string>
#include <vector>

#include "hofa/sweeps/sweep.h"

namespace hofa {

// One design tried: a loop's bandwidth and shape, every other loop at the tune's choice so far;
// loop "" is the spec's own design.
struct TunedDesign {
  std::string loop;
  double bandwidth = 0;  // rad/s
  std::string shape;
  SweepSummary::Controller figures;  // the exact law's, over the trials
  bool chosen = false;               // the loop's design the tune keeps
};

struct TuneReport {
  std::string model;
  long trials = 0;
  std::string settings;  // the sweep's head
  std::vector<std::string> outputs;
  std::vector<double> tolerance;  // per output: the absolute one every design is held to
  std::vector<TunedDesign> designs;  // in the order tried: the spec's first
  std::string control;               // the chosen control: section, YAML to paste over the spec's
};

// {"model", "trials", "settings", "tolerance": {OUTPUT: bound}, "designs": [{"loop", "bandwidth",
// "shape", "success_rate", "relative_success_rate", "diverged", "p95": {OUTPUT: ...}, "chosen"}],
// "control": YAML text}
[[nodiscard]] std::string tune_json(const TuneReport& report);

// Per loop, the p95 steady RMS of its output (log scale) and the success rate against the
// bandwidth, one curve per shape, the chosen design marked: the gnuplot script, and the PNG.
[[nodiscard]] std::string tune_plot_script(const TuneReport& report);
void write_tune_plot(const std::string& path, const TuneReport& report);

}  // namespace hofa
