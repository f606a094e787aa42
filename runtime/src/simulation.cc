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
  const int n = law.state_size(), nq = law.coordinates(), outputs = law.outputs();
  const Eigen::Map<const Eigen::MatrixXd> C(c.output_map, outputs, nq);
  const long samples = std::lround(options.duration * options.rate);
  const double h = 1.0 / options.rate;

  // Everything the loops touch is allocated here, once.
  Trajectory out;
  out.time.resize(samples + 1);
  out.state.resize(samples + 1, n);
  out.input.resize(samples + 1, law.inputs());
  out.output.resize(samples + 1, outputs);
  out.linear_output.resize(samples + 1, outputs);
  out.reference.resize(samples + 1, outputs);
  Eigen::MatrixXd r_now(outputs, c.reference_jet_count), r_half = r_now, r_next = r_now;
  Eigen::VectorXd u(law.inputs()), w(linear.size());
  long recorded = 0;
  const auto record = [&](double t, const Eigen::VectorXd& state, const Eigen::VectorXd& lin,
                          const Eigen::MatrixXd& reference) {
    const long i = recorded++;
    out.time[i] = t;
    out.state.row(i) = state.transpose();
    out.input.row(i) = u.transpose();
    for (int o = 0; o < outputs; ++o) {
      double y = 0;
      for (int j = 0; j < nq; ++j) y += C(o, j) * state[j];
      out.output(i, o) = y;
      out.reference(i, o) = reference(o, 0);
    }
    out.linear_output.row(i) = linear.outputs(lin).transpose();
  };

  // The linear loops start from the outputs' jets along the exact closed loop at t = 0.
  c.reference_jets(0, r_now.data());
  (void)c.output_jets(initial_state.data(), r_now.data(), settings.parameters.data(), settings.gains.data(),
                      settings.guard_margin, w.data());
  const auto start = std::chrono::steady_clock::now();

  if (!options.continuous) {
    // Zero-order hold: u held over each sample; plant and linear loop advanced by one RK4 step.
    Eigen::VectorXd x = initial_state, k1(n), k2(n), k3(n), k4(n), scratch(n);
    Eigen::VectorXd l1(w.size()), l2(w.size()), l3(w.size()), l4(w.size()), lscratch(w.size());
    const double* p = settings.parameters.data();
    for (long k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) * h;
      check_bounded(law, t, x, options.divergence_limit);
      controller.input(t, x, r_now, true, u);
      record(t, x, w, r_now);
      if (k == samples) break;
      c.plant(x.data(), u.data(), p, k1.data());
      scratch = x + (h / 2) * k1;
      c.plant(scratch.data(), u.data(), p, k2.data());
      scratch = x + (h / 2) * k2;
      c.plant(scratch.data(), u.data(), p, k3.data());
      scratch = x + h * k3;
      c.plant(scratch.data(), u.data(), p, k4.data());
      x += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
      c.reference_jets(t + h / 2, r_half.data());
      c.reference_jets(t + h, r_next.data());
      linear.derivative(r_now, w, l1);
      lscratch = w + (h / 2) * l1;
      linear.derivative(r_half, lscratch, l2);
      lscratch = w + (h / 2) * l2;
      linear.derivative(r_half, lscratch, l3);
      lscratch = w + h * l3;
      linear.derivative(r_next, lscratch, l4);
      w += (h / 6) * (l1 + 2 * l2 + 2 * l3 + l4);
      r_now.swap(r_next);
      if (!x.allFinite()) check_bounded(law, t + h, x, options.divergence_limit);
    }
  } else {
    Eigen::VectorXd y(n + linear.size()), state(n), lin(linear.size());
    y << initial_state, w;
    Eigen::MatrixXd r_stage = r_now;
    const Rhs rhs = [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
      dy.resize(yy.size());
      state = yy.head(n);
      c.reference_jets(t, r_stage.data());
      controller.input(t, state, r_stage, false, u);
      c.plant(state.data(), u.data(), settings.parameters.data(), dy.data());
      linear.derivative(r_stage, yy.tail(linear.size()), dy.tail(linear.size()));
    };
    std::vector<double> grid(samples + 1);
    for (long k = 0; k <= samples; ++k) grid[k] = static_cast<double>(k) * h;
    DormandPrince integrator(options.adaptive);
    integrator.integrate(
        rhs, 0, grid.back(), y, grid,
        [&](double t, const Eigen::VectorXd& yy) {
          state = yy.head(n);
          lin = yy.tail(linear.size());
          c.reference_jets(t, r_stage.data());
          controller.input(t, state, r_stage, false, u);
          record(t, state, lin, r_stage);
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
  const std::size_t outputs = static_cast<std::size_t>(trajectory.output.cols());
  std::vector<OutputMetrics> metrics(outputs);
  if (trajectory.time.empty()) return metrics;
  const double half = trajectory.time.back() / 2;
  for (std::size_t o = 0; o < outputs; ++o) {
    double sum = 0, steady_sum = 0;
    long steady_count = 0;
    OutputMetrics& m = metrics[o];
    for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
      const double e = trajectory.output(i, o) - trajectory.reference(i, o);
      sum += e * e;
      if (trajectory.time[i] >= half) steady_sum += e * e, ++steady_count;
      m.max_error = std::max(m.max_error, std::abs(e));
      m.max_deviation_from_linear =
          std::max(m.max_deviation_from_linear, std::abs(trajectory.output(i, o) - trajectory.linear_output(i, o)));
    }
    m.rms_error = std::sqrt(sum / static_cast<double>(trajectory.time.size()));
    m.steady_rms_error = steady_count ? std::sqrt(steady_sum / static_cast<double>(steady_count)) : 0;
  }
  return metrics;
}

}  // namespace hofa
