#include "hofa/simulation.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "hofa/error.h"
#include "hofa/linear_closed_loop.h"

namespace hofa {
namespace {

void check_bounded(const Law& law, double t, const Eigen::VectorXd& state, double limit) {
  if (state.allFinite() && state.cwiseAbs().maxCoeff() <= limit) return;
  std::ostringstream message;
  message.precision(6);
  message << "the simulation diverged at t = " << t << ": state";
  const auto names = law.state_names();
  for (Eigen::Index i = 0; i < state.size(); ++i) message << (i ? ", " : " ") << names[i] << " = " << state[i];
  throw Error({}, message.str());
}

}  // namespace

Trajectory simulate(const Law& law, Controller& controller, const LoopSettings& settings,
                    const Eigen::VectorXd& initial_state, const SimulationOptions& options) {
  const hofa_law_v1& c = law.c();
  const LinearClosedLoop linear(law, settings.gains);
  const int n = law.state_size();

  // The linear loops start from the outputs' jets along the exact closed loop at t = 0.
  Eigen::VectorXd w(linear.size());
  {
    const Eigen::MatrixXd r0 = law.reference_jets(0);
    int unused = 0;
    unused += c.output_jets(initial_state.data(), r0.data(), settings.parameters.data(), settings.gains.data(),
                            settings.guard_margin, w.data());
  }

  Trajectory out;
  const long samples = std::lround(options.duration * options.rate);
  const double h = 1.0 / options.rate;
  const auto record = [&](double t, const Eigen::VectorXd& state, const Eigen::VectorXd& u, const Eigen::VectorXd& lin) {
    out.time.push_back(t);
    out.state.push_back(state);
    out.input.push_back(u);
    out.output.push_back(law.outputs_of(state));
    out.linear_output.push_back(linear.outputs(lin));
    out.reference.push_back(law.reference_jets(t).col(0));
  };
  const auto start = std::chrono::steady_clock::now();

  if (!options.continuous) {
    Eigen::VectorXd x = initial_state;
    Eigen::VectorXd u;
    const Rhs linear_rhs = [&](double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
      dy.resize(y.size());
      linear.derivative(law.reference_jets(t), y, dy);
    };
    for (long k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) * h;
      check_bounded(law, t, x, options.divergence_limit);
      u = controller.input(t, x, true);
      record(t, x, u, w);
      if (k == samples) break;
      const Rhs plant_rhs = [&](double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
        dy.resize(y.size());
        c.plant(y.data(), u.data(), settings.parameters.data(), dy.data());
      };
      x = rk4_step(plant_rhs, t, x, h);
      w = rk4_step(linear_rhs, t, w, h);
    }
  } else {
    Eigen::VectorXd y(n + linear.size());
    y << initial_state, w;
    const Rhs rhs = [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
      dy.resize(yy.size());
      const Eigen::VectorXd state = yy.head(n);
      const Eigen::VectorXd u = controller.input(t, state, false);
      c.plant(state.data(), u.data(), settings.parameters.data(), dy.data());
      linear.derivative(law.reference_jets(t), yy.tail(linear.size()), dy.tail(linear.size()));
    };
    std::vector<double> grid;
    for (long k = 0; k <= samples; ++k) grid.push_back(static_cast<double>(k) * h);
    DormandPrince integrator(options.adaptive);
    integrator.integrate(
        rhs, 0, grid.back(), y, grid,
        [&](double t, const Eigen::VectorXd& yy) {
          const Eigen::VectorXd state = yy.head(n);
          record(t, state, controller.input(t, state, false), yy.tail(linear.size()));
        },
        [&](double t, const Eigen::VectorXd& yy, const Eigen::VectorXd& dy) {
          check_bounded(law, t, yy.head(n), options.divergence_limit);
          controller.accepted(t, yy.head(n), dy.head(n));
        });
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.guard_activations = controller.guard_activations();
  return out;
}

std::vector<OutputMetrics> output_metrics(const Trajectory& trajectory) {
  const std::size_t outputs = trajectory.output.empty() ? 0 : static_cast<std::size_t>(trajectory.output[0].size());
  std::vector<OutputMetrics> metrics(outputs);
  if (trajectory.time.empty()) return metrics;
  const double half = trajectory.time.back() / 2;
  for (std::size_t o = 0; o < outputs; ++o) {
    double sum = 0, steady_sum = 0;
    long steady_count = 0;
    OutputMetrics& m = metrics[o];
    for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
      const double e = trajectory.output[i][o] - trajectory.reference[i][o];
      sum += e * e;
      if (trajectory.time[i] >= half) steady_sum += e * e, ++steady_count;
      m.max_error = std::max(m.max_error, std::abs(e));
      m.max_deviation_from_linear =
          std::max(m.max_deviation_from_linear, std::abs(trajectory.output[i][o] - trajectory.linear_output[i][o]));
    }
    m.rms_error = std::sqrt(sum / static_cast<double>(trajectory.time.size()));
    m.steady_rms_error = steady_count ? std::sqrt(steady_sum / static_cast<double>(steady_count)) : 0;
  }
  return metrics;
}

}  // namespace hofa
