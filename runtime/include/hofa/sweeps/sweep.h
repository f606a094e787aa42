// Monte Carlo sweeps of a closed loop (docs/design.md §2 "Real conditions"): trials whose plant
// parameters, noise sequence and start are drawn from the trial's index and the sweep's seed
// alone, so that any slice of the trials, on any number of threads or machines, gives the same
// records, and any partition of them the same summary.
#pragma once

#include <atomic>
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hofa/control/controllers.h"
#include "hofa/law/law.h"
#include "hofa/simulation/simulation.h"

namespace hofa {

struct SweepOptions {
  long trials = 100;
  Eigen::VectorXd mismatch;  // per parameter: its plant value uniform within +-mismatch[i] of it (relative); empty: none
  Eigen::VectorXd start;   // per state entry: sigma of each trial's start's Gaussian spread around the nominal one; empty: none
  std::uint64_t seed = 0;  // of every draw
  SimulationOptions simulation;  // duration, rate, delay, noise sigmas (effects); each trial's plant and noise seed its own
  std::vector<double> tolerance;  // per output: a trial's steady RMS bound, in its units; empty: kDefaultTolerance + the design's (IdealRuns)
  double relative_tolerance = 10;  // the relative figure's bound: this many times its controller's ideal run's + 1e-3
};

// The absolute tolerance of an output's steady RMS where none is given (metres, radians: the
// output's units) beyond what the assigned loop itself leaves, the same for every controller.
inline constexpr double kDefaultTolerance = 0.05;

struct TrialRecord {
  long trial = 0;
  std::vector<RunOutcome> controllers;  // in the sweep's order
};

// Makes a fresh controller of the given name (one per trial: controllers keep state).
using ControllerFactory = std::function<std::unique_ptr<Controller>(const std::string& name)>;

// The ideal runs (nominal plant, no noise, nominal start): each controller's steady RMS per
// output, which sets its relative tolerance, and the assigned linear loops' own along the
// reference (y_linear - r over the steady window, from the first controller's run: 0 where a loop
// follows the reference's derivatives, the seed's 0.238 in x where its transfer lags the
// sinusoid), which the absolute default adds to kDefaultTolerance.
struct IdealRuns {
  std::vector<RunOutcome> controllers;
  std::vector<double> design_steady_rms;  // per output
};
[[nodiscard]] IdealRuns ideal_runs(const Law& law, const LoopSettings& settings, const std::vector<std::string>& controllers,
                                   const ControllerFactory& make, const Eigen::VectorXd& start, const SweepOptions& options);

// Trials [first, last) on `jobs` threads, in the order of their index whatever `jobs` is. Once
// `*cancel` is set (a Ctrl-C in Python), every thread stops after its group of trials and the
// records are incomplete.
[[nodiscard]] std::vector<TrialRecord> run_trials(const Law& law, const LoopSettings& settings,
                                                  const std::vector<std::string>& controllers,
                                                  const ControllerFactory& make, const Eigen::VectorXd& start,
                                                  const SweepOptions& options, long first, long last, int jobs,
                                                  const std::atomic<bool>* cancel = nullptr);

// Per controller over all trials: the success rate (finished, finite, every output's steady RMS
// within its tolerance) by the absolute tolerance and by the relative one, the count that diverged, the mean saturated fraction per input, and
// the median, 95th percentile and maximum of the steady RMS per output over the trials that
// finished.
struct SweepSummary {
  struct Distribution {
    double median = 0, p95 = 0, max = 0;
    long count = 0;  // trials that finished
  };
  struct Controller {
    std::string name;
    double success_rate = 0;           // by the absolute tolerance
    double relative_success_rate = 0;  // by the relative one
    long diverged = 0;
    std::vector<double> saturated_fraction;  // per input
    std::vector<double> authority_lost;      // 3: the means of RunOutcome::authority_lost
    std::vector<Distribution> steady_rms;    // per output
  };
  std::vector<Controller> controllers;
};

// The bounds of a trial's steady RMS per controller and output.
struct Tolerances {
  std::vector<std::vector<double>> absolute;  // the options' (kDefaultTolerance + the design's), every controller alike
  std::vector<std::vector<double>> relative;  // relative_tolerance x the controller's ideal run's + 1e-3
};

[[nodiscard]] SweepSummary summarize(const std::vector<TrialRecord>& records, const std::vector<std::string>& controllers,
                                     const Tolerances& tolerance);

[[nodiscard]] Tolerances tolerances(const IdealRuns& ideal, const SweepOptions& options);

}  // namespace hofa
