#include "hofa/simulation.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "hofa/error.h"
#include "hofa/linear_closed_loop.h"
#include "hofa/sampled_loop.h"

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

// The sampled loop's system for any controller: the law's plant and references at run-time
// sizes, the controller's input at each sample (detail::sampled_loop, which a generated
// sampled_run runs at fixed sizes for the exact law).
struct ControllerSystem {
  using State = Eigen::VectorXd;
  using Input = Eigen::VectorXd;
  using ReferenceJets = Eigen::MatrixXd;
  using Window = Eigen::MatrixXd;
  using LinearState = Eigen::VectorXd;
  const hofa_law_v1& c;
  Controller& controller;
  const LoopSettings& settings;
  detail::GainsLayout gains_layout;
  [[nodiscard]] int state_size() const { return c.state_size; }
  [[nodiscard]] int inputs() const { return c.inputs; }
  [[nodiscard]] int reference_jets() const { return c.reference_jet_count; }
  [[nodiscard]] const detail::GainsLayout& layout() const { return gains_layout; }
  [[nodiscard]] const double* gains() const { return settings.gains.data(); }
  void reference(double t, Eigen::MatrixXd& r) const { c.reference_jets(t, r.data()); }
  void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& r, Eigen::VectorXd& u) {
    controller.input(t, state, r, true, u);
  }
  void plant(const Eigen::VectorXd& state, const Eigen::VectorXd& u, Eigen::VectorXd& derivative) const {
    c.plant(state.data(), u.data(), settings.parameters.data(), derivative.data());
  }
};

// The controller inside the right-hand side, plant and linear loops integrated together by
// Dormand-Prince and recorded at out.time; out.output is left to the caller.
void continuous_loop(const Law& law, Controller& controller, const LoopSettings& settings,
                     const Eigen::VectorXd& initial_state, const SimulationOptions& options,
                     const LinearClosedLoop& linear, const Eigen::VectorXd& w, Trajectory& out) {
  const hofa_law_v1& c = law.c();
  const int n = law.state_size();
  Eigen::MatrixXd reference(law.outputs(), c.reference_jet_count);
  Eigen::VectorXd y(n + linear.size()), state(n), u(law.inputs()), y_linear(law.outputs());
  y << initial_state, w;
  const Rhs rhs = [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
    dy.resize(yy.size());
    state = yy.head(n);
    c.reference_jets(t, reference.data());
    controller.input(t, state, reference, false, u);
    c.plant(state.data(), u.data(), settings.parameters.data(), dy.data());
    linear.derivative(reference, yy.tail(linear.size()), dy.tail(linear.size()));
  };
  long recorded = 0;
  DormandPrince integrator(options.adaptive);
  integrator.integrate(
      rhs, 0, out.time.back(), y, out.time,
      [&](double t, const Eigen::VectorXd& yy) {
        state = yy.head(n);
        c.reference_jets(t, reference.data());
        controller.input(t, state, reference, false, u);
        const long i = recorded++;
        out.state.row(i) = state.transpose();
        out.input.row(i) = u.transpose();
        out.reference.row(i) = reference.col(0).transpose();
        linear.outputs(yy.tail(linear.size()), y_linear.data());
        out.linear_output.row(i) = y_linear.transpose();
      },
      [&](double t, const Eigen::VectorXd& yy, const Eigen::VectorXd& dy) {
        check_bounded(law, t, yy.head(n), options.divergence_limit);
        controller.accepted(t, yy.head(n), dy.head(n));
      });
}

}  // namespace

Trajectory simulate(const Law& law, Controller& controller, const LoopSettings& settings,
                    const Eigen::VectorXd& initial_state, const SimulationOptions& options) {
  Trajectory out;
  simulate(law, controller, settings, initial_state, options, out);
  return out;
}

void simulate(const Law& law, Controller& controller, const LoopSettings& settings,
              const Eigen::VectorXd& initial_state, const SimulationOptions& options, Trajectory& out) {
  const hofa_law_v1& c = law.c();
  if (!(std::isfinite(options.duration) && options.duration > 0 && std::isfinite(options.rate) && options.rate > 0 &&
        options.duration * options.rate >= 1 && options.duration * options.rate <= 1e8)) {
    throw Error({}, "simulate: the duration and the rate must be positive and finite, with 1 to 1e8 samples");
  }
  LinearClosedLoop linear(law, settings.gains);
  const int n = law.state_size(), nq = law.coordinates(), outputs = law.outputs();
  const Eigen::Map<const Eigen::MatrixXd> C(c.output_map, outputs, nq);
  const long samples = std::lround(options.duration * options.rate);
  const double h = 1.0 / options.rate;

  // Everything the loops touch is allocated here, once.
  out.time.resize(samples + 1);
  out.state.resize(samples + 1, n);
  out.input.resize(samples + 1, law.inputs());
  out.output.resize(samples + 1, outputs);
  out.linear_output.resize(samples + 1, outputs);
  out.reference.resize(samples + 1, outputs);
  for (long k = 0; k <= samples; ++k) out.time[k] = static_cast<double>(k) * h;

  // The linear loops start from the outputs' jets along the exact closed loop at t = 0.
  Eigen::MatrixXd reference(outputs, c.reference_jet_count);
  Eigen::VectorXd w(linear.size());
  c.reference_jets(0, reference.data());
  (void)c.output_jets(initial_state.data(), reference.data(), settings.parameters.data(), settings.gains.data(),
                      settings.guard_margin, w.data());
  const auto start = std::chrono::steady_clock::now();

  if (!options.continuous) {
    // Zero-order hold: u held over each sample while the plant takes one RK4 step and the linear
    // loops their exact discretization; in one call where the controller has a fused loop.
    linear.discretize(h);
    const Controller::SampledArrays arrays{linear.step_matrices().data(), w.data(), out.state.data(),
                                           out.input.data(), out.reference.data(), out.linear_output.data()};
    long done = controller.run_sampled(initial_state, settings, samples, h, options.divergence_limit, arrays);
    if (done < 0) {
      ControllerSystem system{c, controller, settings, law.gains_layout()};
      done = detail::sampled_loop(system, initial_state, samples, h, options.divergence_limit, arrays.linear_step,
                                  arrays.linear_state, {samples + 1, arrays.states, arrays.inputs, arrays.references,
                                                        arrays.linear_outputs});
    }
    if (done <= samples) {
      check_bounded(law, static_cast<double>(done) * h, out.state.row(done).transpose(), options.divergence_limit);
    }
  } else {
    continuous_loop(law, controller, settings, initial_state, options, linear, w, out);
  }
  out.output.noalias() = out.state.leftCols(nq) * C.transpose();
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.guard_activations = controller.guard_activations();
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
