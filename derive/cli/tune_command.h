// `hofa tune SPEC`: over a sweep's conditions (mismatch, noise, delay, the spec's limits), each
// loop's bandwidth and shape searched for the design that maximizes the success rate and then
// minimizes the p95 tracking error (docs/usage.md "Tuning"). Every design flies the same trials
// (the sweep's seed) on the sweep's lanes, with its gains as run-time data: one derivation, one
// compile.
#pragma once

#include <hofa/tune_report.h>

#include <functional>
#include <string>
#include <vector>

#include "cli/sweep_command.h"

namespace hofa {

struct TuneArguments {
  SweepArguments sweep;                 // the conditions, trials, seed, jobs and tolerance (its json, plot, gains unused)
  std::vector<std::string> bandwidths;  // OUT=LOW:HIGH:COUNT, geometric; unset: 0.25x to 4x the spec's, 9 points
  std::vector<std::string> shapes;      // unset: binomial, butterworth, bessel, itae
  int passes = 2;                       // over every loop in turn
  // Shards of `hofa sweep --shard K/N --json F`, each of the spec's or a design's sweep under
  // these trial options: a design whose shards are given flies none of its trials here.
  std::vector<std::string> from;
  std::string next;  // set: fly nothing, write the designs the search needs next (tune_next)
  std::string json, yaml, plot;
};

// The loops tuned in spec order, one after the other and `passes` times over, each over its grid
// of bandwidths and shapes with the others at their design so far (the spec's until chosen); a
// loop keeps its design unless a candidate beats it: more successes, or as many and a smaller
// p95 steady RMS of its output. Prints the designs tried;
// writes them as JSON (`json`), the chosen `control:` section as YAML to paste (`yaml`), the
// trade-off plot (`plot`). Returns the exit status; throws hofa::Error for bad input.
int run_tune(const TuneArguments& arguments);

// The records of every trial, in trial order, under the loops' designs `gains` (as --bandwidth
// and --shape give them): the Python module's runs them on a dask cluster.
using DesignTrials = std::function<std::vector<TrialRecord>(const GainOverrides& gains)>;

struct Tuned {
  TuneReport report;              // its control: the chosen section as YAML
  std::string table, compiled;    // what run_tune prints: the designs tried, how the law was had
  std::vector<std::string> notes;  // a loop not tuned, a choice at its grid's end
  // With `next`: the designs of the search's next round that no shard of `from` holds (each
  // loop's scan over its grid flies designs that do not depend on one another), where the
  // search stopped; empty once the shards hold every design, the report then complete.
  std::vector<GainOverrides> next;
};
// The designs as `hofa tune --next` writes them: a line each, the options of `hofa sweep` that
// fly it (--bandwidth OUT=W --shape OUT=SHAPE per loop tuned so far; empty: the spec's design).
[[nodiscard]] std::string tune_next(const std::vector<GainOverrides>& designs);

// The search run_tune prints, each design's trials from `from`'s shards, else run here
// (`trials` empty) or by `trials`.
[[nodiscard]] Tuned tune(const TuneArguments& arguments, const DesignTrials& trials = {});

}  // namespace hofa
