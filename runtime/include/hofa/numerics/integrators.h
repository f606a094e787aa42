// Integrators for the closed loops: fixed-step classical Runge-Kutta (RK4) for sampled
// loops, and the adaptive embedded Dormand-Prince 5(4) pair with its 4th-order dense output
// for continuous ones. A failure (step size underflow, a non-finite state) throws
// hofa::Error naming the time, never hangs.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <vector>

namespace hofa {

// dy/dt = f(t, y), written into dy.
using Rhs = std::function<void(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy)>;
using Observer = std::function<void(double t, const Eigen::VectorXd& y)>;
using StepObserver = std::function<void(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& dy)>;

// One classical RK4 step of size h from (t, y).
[[nodiscard]] Eigen::VectorXd rk4_step(const Rhs& f, double t, const Eigen::VectorXd& y, double h);

struct AdaptiveOptions {
  double relative_tolerance = 1e-10;
  double absolute_tolerance = 1e-12;
  double initial_step = 1e-4;
  double min_step = 1e-13;  // relative to max(1, |t|)
  double max_step = std::numeric_limits<double>::infinity();
  long max_steps = 50'000'000;
};

struct AdaptiveStatistics {
  long accepted = 0, rejected = 0, evaluations = 0;
};

// Dormand-Prince 5(4) with error control per component, |e_i| <= atol + rtol max(|y_i|, |y_new_i|)
// in the RMS norm, and dense output between accepted steps.
class DormandPrince {
 public:
  explicit DormandPrince(AdaptiveOptions options = {}) : options_(options) {}

  // Integrates y from t0 to t1. `observe(t, y)` is called for each of `output_times`
  // (ascending, within [t0, t1]) from the dense output; `accepted(t, y, dy)` at t0 and after
  // each accepted step.
  void integrate(const Rhs& f, double t0, double t1, Eigen::VectorXd& y, const std::vector<double>& output_times,
                 const Observer& observe, const StepObserver& accepted = {});

  [[nodiscard]] const AdaptiveStatistics& statistics() const { return statistics_; }

 private:
  AdaptiveOptions options_;
  AdaptiveStatistics statistics_;
};

}  // namespace hofa
