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
  LinearClosedLoop linear(law, settings.gains);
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
  Eigen::MatrixXd r_now(outputs, c.reference_jet_count), r_next = r_now;
  Eigen::VectorXd u(law.inputs()), w(linear.size()), y_linear(outputs);
  long recorded = 0;
  const auto record = [&](double t, const Eigen::VectorXd& state, const Eigen::VectorXd& lin,
                          const Eigen::MatrixXd& reference) {
    const long i = recorded++;
    out.time[i] = t;
    out.state.row(i) = state.transpose();
    out.input.row(i) = u.transpose();
    linear.outputs(lin, y_linear.data());
    for (int o = 0; o < outputs; ++o) {
      double y = 0;
      for (int j = 0; j < nq; ++j) y += C(o, j) * state[j];
      out.output(i, o) = y;
      out.reference(i, o) = reference(o, 0);
      out.linear_output(i, o) = y_linear[o];
    }
  };

  // The linear loops start from the outputs' jets along the exact closed loop at t = 0.
  c.reference_jets(0, r_now.data());
  (void)c.output_jets(initial_state.data(), r_now.data(), settings.parameters.data(), settings.gains.data(),
                      settings.guard_margin, w.data());
  const auto start = std::chrono::steady_clock::now();

  if (!options.continuous) {
    // Zero-order hold: u held over each sample, the plant advanced by one RK4 step and the
    // linear loops by their exact discretization (v = b r^(0~p) at t - 2h .. t + h).
    linear.discretize(h);
    Eigen::MatrixXd v_history(outputs, 4);  // (o, i) = v_o(t + (i - 2) h)
    for (int i = 0; i < 2; ++i) {
      c.reference_jets((i - 2) * h, r_next.data());
      linear.inputs(r_next, v_history.col(i).data());
    }
    linear.inputs(r_now, v_history.col(2).data());
    Eigen::VectorXd x = initial_state, k1(n), k2(n), k3(n), k4(n), stage(n);
    const double* p = settings.parameters.data();
    const auto plant_at = [&](const Eigen::VectorXd& from, double step, const Eigen::VectorXd& slope,
                              Eigen::VectorXd& k) {
      for (int i = 0; i < n; ++i) stage[i] = from[i] + step * slope[i];
      c.plant(stage.data(), u.data(), p, k.data());
    };
    for (long k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) * h;
      for (int i = 0; i < n; ++i)
        if (!(std::abs(x[i]) <= options.divergence_limit)) check_bounded(law, t, x, options.divergence_limit);
      controller.input(t, x, r_now, true, u);
      record(t, x, w, r_now);
      if (k == samples) break;
      c.plant(x.data(), u.data(), p, k1.data());
      plant_at(x, h / 2, k1, k2);
      plant_at(x, h / 2, k2, k3);
      plant_at(x, h, k3, k4);
      for (int i = 0; i < n; ++i) x[i] += (h / 6) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      c.reference_jets(t + h, r_next.data());
      linear.inputs(r_next, v_history.col(3).data());
      linear.step(v_history, w);
      for (int i = 0; i < 3; ++i) v_history.col(i) = v_history.col(i + 1);
      r_now.swap(r_next);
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
