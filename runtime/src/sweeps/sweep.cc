#include "hofa/sweeps/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "hofa/base/error.h"
#include "hofa/law/sampled_loop.h"

namespace hofa {
namespace {

// SplitMix64's finalizer: well-mixed seeds for the streams of a trial from (seed, trial, stream).
std::uint64_t mixed(std::uint64_t seed, long trial, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(trial) * 4 + stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One controller's run, into `scratch` (the trajectory's storage, reused). A start that the
// run refuses (beyond the divergence limit, where a trial's spread put it) is a trial that
// diverged at once; a plant that cannot go on (PlantError) ends the sweep.
RunOutcome run_one(const Law& law, const LoopSettings& settings, const std::string& name,
                   const ControllerFactory& make, const Eigen::VectorXd& start, const SimulationOptions& options,
                   Trajectory& scratch) {
  const std::unique_ptr<Controller> controller = make(name);
  try {
    simulate(law, *controller, settings, start, options, scratch);
  } catch (const PlantError&) {
    throw;
  } catch (const Error&) {
    return refused_outcome(law);
  }
  return outcome(scratch, options.effects.steady);
}

// The q-quantile of sorted values, linearly interpolated (R's type 7).
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double at = q * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(at));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (at - static_cast<double>(below)) * (sorted[above] - sorted[below]);
}

}  // namespace

IdealRuns ideal_runs(const Law& law, const LoopSettings& settings, const std::vector<std::string>& controllers,
                     const ControllerFactory& make, const Eigen::VectorXd& start, const SweepOptions& options) {
  SimulationOptions ideal = options.simulation;
  ideal.effects = LoopEffects{};
  ideal.effects.plant_tolerance = options.simulation.effects.plant_tolerance;
  ideal.effects.envelope_lower = options.simulation.effects.envelope_lower;  // where a run may go: no effect
  ideal.effects.envelope_upper = options.simulation.effects.envelope_upper;
  ideal.effects.steady = options.simulation.effects.steady;  // what the summary sums: no effect
  IdealRuns runs;
  Trajectory scratch;
  for (const std::string& name : controllers) {
    runs.controllers.push_back(run_one(law, settings, name, make, start, ideal, scratch));
    if (runs.design_steady_rms.empty()) {  // the first run's linear loops, where it ran (0 where it did not)
      runs.design_steady_rms.assign(static_cast<std::size_t>(law.outputs()), 0.0);
      if (runs.controllers[0].diverged) continue;
      const std::vector<OutputMetrics> metrics = output_metrics(scratch, ideal.effects.steady);
      for (std::size_t o = 0; o < metrics.size(); ++o) {
        const double rms = metrics[o].linear_steady_rms_error;
        runs.design_steady_rms[o] = std::isfinite(rms) ? rms : 0.0;
      }
    }
  }
  return runs;
}

std::vector<TrialRecord> run_trials(const Law& law, const LoopSettings& settings,
                                    const std::vector<std::string>& controllers, const ControllerFactory& make,
                                    const Eigen::VectorXd& start, const SweepOptions& options, long first, long last,
                                    int jobs, const std::atomic<bool>* cancel) {
  if (!(0 <= first && first <= last && last <= options.trials)) throw Error({}, "sweep: trials out of range");
  if (last - first > 10'000'000) throw Error({}, "sweep: at most 1e7 trials in one run (split the rest with --shard)");
  // A plant with parameters of its own (MuJoCo's) takes no draws of the law's: none to mismatch.
  const std::shared_ptr<ExternalPlant>& plant = options.simulation.plant;
  const bool drawn = plant == nullptr || plant->for_run(settings.parameters) != nullptr;
  if (!drawn && options.mismatch.size() != 0 && !options.mismatch.isZero(0)) {
    throw Error({}, "sweep: the plant has parameters of its own: no mismatch to draw");
  }
  std::vector<TrialRecord> records(static_cast<std::size_t>(last - first));
  std::atomic<long> next{first};
  // Trials go HOFA_LAW_LANES at a time to a controller with a lanes form (the lanes do not mix:
  // each trial's numbers are its own whatever its neighbours), one at a time to the others.
  const auto trials = [&] {
    Trajectory scratch;
    std::vector<RunOutcome> lanes;
    for (long group; !(cancel && *cancel) && (group = next.fetch_add(HOFA_LAW_LANES)) < last;) {
      const long end = std::min<long>(group + HOFA_LAW_LANES, last);
      std::vector<Eigen::VectorXd> starts;
      std::vector<SimulationOptions> trial_options;
      for (long trial = group; trial < end; ++trial) {
        // The trial's draws: its plant, its start, its noise sequence.
        detail::NormalSequence draws(mixed(options.seed, trial, 0));
        trial_options.push_back(options.simulation);
        LoopEffects& effects = trial_options.back().effects;
        effects.plant_parameters = settings.parameters;
        for (Eigen::Index i = 0; i < effects.plant_parameters.size(); ++i) {  // a draw each, mismatched or not
          const double fraction = i < options.mismatch.size() ? options.mismatch[i] : 0.0;
          effects.plant_parameters[i] *= 1 + fraction * (2 * draws.uniform() - 1);
        }
        if (!drawn) effects.plant_parameters.resize(0);  // the same draws: the same starts and noise
        starts.push_back(start);
        for (Eigen::Index i = 0; i < start.size(); ++i) {  // a draw each, spread or not
          starts.back()[i] += (i < options.start.size() ? options.start[i] : 0.0) * draws.next();
        }
        effects.noise_seed = mixed(options.seed, trial, 1);
        records[static_cast<std::size_t>(trial - first)].trial = trial;
      }
      for (const std::string& name : controllers) {
        const std::unique_ptr<Controller> controller = make(name);
        const bool side_by_side = simulate_lanes(law, *controller, settings, starts, trial_options, lanes);
        for (long trial = group; trial < end; ++trial) {
          const std::size_t i = static_cast<std::size_t>(trial - group);
          TrialRecord& record = records[static_cast<std::size_t>(trial - first)];
          if (!side_by_side) {
            record.controllers.push_back(run_one(law, settings, name, make, starts[i], trial_options[i], scratch));
          } else {
            record.controllers.push_back(lanes[i]);
          }
        }
      }
    }
  };
  std::mutex failed;
  std::exception_ptr failure;  // the first that a thread met, rethrown once all have joined
  const auto work = [&] {
    try {
      trials();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failed);
      if (!failure) failure = std::current_exception();
      next = last;  // the others stop at their next trial
    }
  };
  std::vector<std::thread> threads;
  try {
    for (int j = 1; j < std::max(jobs, 1); ++j) threads.emplace_back(work);
  } catch (...) {  // no thread to be had: those started finish, and this one does the rest
  }
  work();
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  return records;
}

Tolerances tolerances(const IdealRuns& ideal, const SweepOptions& options) {
  Tolerances result;
  for (const RunOutcome& o : ideal.controllers) {
    std::vector<double> absolute, relative;
    for (std::size_t i = 0; i < o.steady_rms.size(); ++i) {
      absolute.push_back(options.tolerance.empty() ? kDefaultTolerance + ideal.design_steady_rms[i] : options.tolerance[i]);
      relative.push_back(options.relative_tolerance * o.steady_rms[i] + 1e-3);
    }
    result.absolute.push_back(absolute);
    result.relative.push_back(relative);
  }
  return result;
}

SweepSummary summarize(const std::vector<TrialRecord>& records, const std::vector<std::string>& controllers,
                       const Tolerances& tolerance) {
  SweepSummary summary;
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    SweepSummary::Controller s;
    s.name = controllers[c];
    const std::size_t outputs = tolerance.absolute[c].size();
    std::vector<std::vector<double>> steady(outputs);
    long successes = 0, relative_successes = 0;
    for (const TrialRecord& record : records) {
      const RunOutcome& o = record.controllers[c];
      if (s.saturated_fraction.size() < o.saturated_fraction.size()) s.saturated_fraction.resize(o.saturated_fraction.size());
      for (std::size_t i = 0; i < o.saturated_fraction.size(); ++i) s.saturated_fraction[i] += o.saturated_fraction[i];
      s.authority_lost.resize(3, 0.0);
      for (std::size_t i = 0; i < o.authority_lost.size() && i < 3; ++i) s.authority_lost[i] += o.authority_lost[i];
      if (o.diverged) {
        ++s.diverged;
        continue;
      }
      bool within = o.finite, relatively = o.finite;
      for (std::size_t i = 0; i < outputs; ++i) {
        if (!std::isnan(o.steady_rms[i])) steady[i].push_back(o.steady_rms[i]);  // NaN would not sort
        within = within && o.steady_rms[i] <= tolerance.absolute[c][i];
        relatively = relatively && o.steady_rms[i] <= tolerance.relative[c][i];
      }
      successes += within ? 1 : 0;
      relative_successes += relatively ? 1 : 0;
    }
    const double trials = static_cast<double>(std::max<std::size_t>(records.size(), 1));
    s.success_rate = static_cast<double>(successes) / trials;
    s.relative_success_rate = static_cast<double>(relative_successes) / trials;
    for (double& f : s.saturated_fraction) f /= trials;
    for (double& f : s.authority_lost) f /= trials;
    for (auto& values : steady) {
      std::sort(values.begin(), values.end());
      s.steady_rms.push_back({quantile(values, 0.5), quantile(values, 0.95), values.empty() ? std::nan("") : values.back(),
                              static_cast<long>(values.size())});
    }
    summary.controllers.push_back(std::move(s));
  }
  return summary;
}

}  // namespace hofa
