// Closed loops around the nonlinear plant of a Law, beside the linear closed loop that was
// assigned, started from the same initial output jets:
//   sampled     zero-order hold at `rate` Hz, the controller evaluated at sample instants,
//               the plant advanced by one RK4 step per sample, the linear loops by their
//               exact discretization (LinearClosedLoop::step);
//   continuous  the controller inside the right-hand side, everything integrated together
//               by Dormand-Prince 5(4) at tight tolerances, recorded at `rate` Hz.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "controllers.h"
#include "integrators.h"
#include "law.h"

namespace hofa {

struct SimulationOptions {
  double duration = 10;
  double rate = 1000;  // Hz
  bool continuous = false;
  AdaptiveOptions adaptive{1e-12, 1e-13, 1e-4, 1e-13, 0.01};
  double divergence_limit = 1e6;  // a state entry beyond this stops the run
};

// One row per recorded instant.
struct Trajectory {
  std::vector<double> time;
  Eigen::MatrixXd state, input, output, linear_output, reference;  // reference: r_o(t)
  int guard_activations = 0;
  double wall_seconds = 0;  // the simulation loop only
};

// Throws hofa::Error when the integration fails or the state diverges (naming the time and
// the state).
[[nodiscard]] Trajectory simulate(const Law& law, Controller& controller, const LoopSettings& settings,
                                  const Eigen::VectorXd& initial_state, const SimulationOptions& options);
// The same into `out`, reusing its storage where the sizes match (runs in a loop allocate once).
void simulate(const Law& law, Controller& controller, const LoopSettings& settings,
              const Eigen::VectorXd& initial_state, const SimulationOptions& options, Trajectory& out);

struct OutputMetrics {
  double rms_error = 0;         // of y - r over the whole run
  double steady_rms_error = 0;  // over the second half
  double max_error = 0;
  double max_deviation_from_linear = 0;  // max |y - y_linear|
};

[[nodiscard]] std::vector<OutputMetrics> output_metrics(const Trajectory& trajectory);

}  // namespace hofa
