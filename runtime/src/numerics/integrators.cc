#include "hofa/numerics/integrators.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hofa/base/error.h"

namespace hofa {
namespace {

[[noreturn]] void fail(double t, const std::string& what) {
  std::ostringstream message;
  message.precision(17);
  message << "integration failed at t = " << t << ": " << what;
  throw Error({}, message.str());
}

}  // namespace

Eigen::VectorXd rk4_step(const Rhs& f, double t, const Eigen::VectorXd& y, double h) {
  Eigen::VectorXd k1(y.size()), k2(y.size()), k3(y.size()), k4(y.size());
  f(t, y, k1);
  f(t + h / 2, y + h / 2 * k1, k2);
  f(t + h / 2, y + h / 2 * k2, k3);
  f(t + h, y + h * k3, k4);
  Eigen::VectorXd next = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  if (!next.allFinite()) fail(t, "non-finite state");
  return next;
}

void DormandPrince::integrate(const Rhs& f, double t0, double t1, Eigen::VectorXd& y,
                              const std::vector<double>& output_times, const Observer& observe,
                              const StepObserver& accepted) {
  // Butcher tableau of Dormand & Prince (1980); dense output of Hairer, Norsett & Wanner.
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784, a76 = 11.0 / 84;
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525,
                   e7 = -1.0 / 40;
  constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                   d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                   d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

  const Eigen::Index n = y.size();
  Eigen::VectorXd k1(n), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), next(n), error(n);
  std::size_t next_output = 0;
  while (next_output < output_times.size() && output_times[next_output] < t0) ++next_output;
  if (next_output < output_times.size() && output_times[next_output] == t0) observe(t0, y), ++next_output;

  double t = t0;
  double h = std::min(options_.initial_step, t1 - t0);
  f(t, y, k1);
  ++statistics_.evaluations;
  if (!y.allFinite() || !k1.allFinite()) fail(t, "non-finite state or derivative");
  if (accepted) accepted(t, y, k1);
  long steps = 0;
  while (t < t1) {
    if (++steps > options_.max_steps) fail(t, "too many steps");
    const double min_step = options_.min_step * std::max(1.0, std::abs(t));
    if (h < min_step) fail(t, "step size underflow (h = " + std::to_string(h) + ")");
    h = std::min({h, t1 - t, options_.max_step});
    f(t + c2 * h, y + h * (a21 * k1), k2);
    f(t + c3 * h, y + h * (a31 * k1 + a32 * k2), k3);
    f(t + c4 * h, y + h * (a41 * k1 + a42 * k2 + a43 * k3), k4);
    f(t + c5 * h, y + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4), k5);
    f(t + h, y + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5), k6);
    next = y + h * (a71 * k1 + a73 * k3 + a74 * k4 + a75 * k5 + a76 * k6);
    f(t + h, next, k7);
    statistics_.evaluations += 6;
    error = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double norm = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double scale =
          options_.absolute_tolerance + options_.relative_tolerance * std::max(std::abs(y[i]), std::abs(next[i]));
      norm += (error[i] / scale) * (error[i] / scale);
    }
    norm = std::sqrt(norm / static_cast<double>(n));
    if (!std::isfinite(norm) || !k7.allFinite()) {  // non-finite: retry smaller, fail on underflow
      ++statistics_.rejected;
      h *= 0.25;
      continue;
    }
    if (norm > 1.0) {
      ++statistics_.rejected;
      h *= std::max(0.2, 0.9 * std::pow(norm, -0.2));
      continue;
    }
    // Accepted: dense output for the output times inside (t, t + h].
    const double t_new = (t1 - (t + h) < 1e-12 * std::max(1.0, std::abs(t1))) ? t1 : t + h;
    while (next_output < output_times.size() && output_times[next_output] <= t_new) {
      const double theta = (output_times[next_output] - t) / h;
      const Eigen::VectorXd r2 = next - y;
      const Eigen::VectorXd r3 = h * k1 - r2;
      const Eigen::VectorXd r4 = r2 - h * k7 - r3;
      const Eigen::VectorXd r5 = h * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * k7);
      const Eigen::VectorXd dense = y + theta * (r2 + (1 - theta) * (r3 + theta * (r4 + (1 - theta) * r5)));
      observe(output_times[next_output], dense);
      ++next_output;
    }
    t = t_new;
    y = next;
    k1 = k7;  // first same as last
    ++statistics_.accepted;
    if (accepted) accepted(t, y, k1);
    h *= std::min(5.0, 0.9 * std::pow(std::max(norm, 1e-10), -0.2));
  }
}

}  // namespace hofa
