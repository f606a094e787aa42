// What a run's trajectory says: the metrics of hofa sim's table and a sweep's outcome.
#include <algorithm>
#include <cmath>

#include "hofa/simulation/simulation.h"

namespace hofa {
namespace {

// The larger of a running maximum and x, NaN once either is (std::max would drop a NaN x, and a
// metric would hide the NaN it was taken over).
double larger(double largest, double x) { return std::isnan(largest) || std::isnan(x) ? NAN : std::max(largest, x); }

}  // namespace

RunOutcome outcome(const Trajectory& run, const SteadyWindow& steady) {
  RunOutcome o;
  o.diverged = run.divergence.has_value();
  o.finite = run.state.allFinite() && run.input.allFinite() && run.output.allFinite();
  for (const OutputMetrics& m : output_metrics(run, steady)) o.steady_rms.push_back(o.diverged ? std::nan("") : m.steady_rms_error);
  o.saturated_fraction = saturated_fractions(run);
  o.authority_lost = authority_fractions(run);
  return o;
}

RunOutcome refused_outcome(const Law& law) {
  RunOutcome failed;
  failed.diverged = true;
  failed.finite = false;
  failed.steady_rms.assign(static_cast<std::size_t>(law.outputs()), std::nan(""));
  failed.saturated_fraction.assign(static_cast<std::size_t>(law.inputs()), 0.0);
  failed.authority_lost.assign(3, 0.0);
  return failed;
}

std::vector<OutputMetrics> output_metrics(const Trajectory& trajectory, const SteadyWindow& steady) {
  const std::size_t outputs = static_cast<std::size_t>(trajectory.output.cols());
  std::vector<OutputMetrics> metrics(outputs);
  if (trajectory.time.empty()) return metrics;
  const double duration = trajectory.time.back();
  for (std::size_t o = 0; o < outputs; ++o) {
    double sum = 0, steady_sum = 0, linear_sum = 0;
    long steady_count = 0;
    OutputMetrics& m = metrics[o];
    for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
      const double e = trajectory.output(i, o) - trajectory.reference(i, o);
      sum += e * e;
      if (steady.holds(trajectory.time[i], duration)) {
        const double linear = trajectory.linear_output(i, o) - trajectory.reference(i, o);
        steady_sum += e * e, linear_sum += linear * linear, ++steady_count;
      }
      m.max_error = larger(m.max_error, std::abs(e));
      m.max_deviation_from_linear =
          larger(m.max_deviation_from_linear, std::abs(trajectory.output(i, o) - trajectory.linear_output(i, o)));
    }
    m.rms_error = std::sqrt(sum / static_cast<double>(trajectory.time.size()));
    m.steady_rms_error = steady_count ? std::sqrt(steady_sum / static_cast<double>(steady_count)) : 0;
    m.linear_steady_rms_error = steady_count ? std::sqrt(linear_sum / static_cast<double>(steady_count)) : 0;
  }
  return metrics;
}

}  // namespace hofa
