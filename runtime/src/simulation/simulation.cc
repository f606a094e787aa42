#include "hofa/simulation/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <optional>
#include <sstream>

#include "hofa/base/error.h"
#include "hofa/law/linear_closed_loop.h"
#include "hofa/law/sampled_loop.h"
#include "controller_system.h"
#include "run_options.h"

namespace hofa {
namespace {

std::string divergence_message(const Law& law, double t, const Eigen::VectorXd& state) {
  std::ostringstream message;
  message.precision(6);
  message << "the simulation diverged at t = " << t << ": state";
  const auto names = law.state_names();
  for (Eigen::Index i = 0; i < state.size(); ++i) message << (i ? ", " : " ") << names[i] << " = " << state[i];
  return message.str();
}

// Each input's saturated samples over the run's recorded instants.
std::vector<double> fractions_of(const std::vector<long>& saturated_samples, long instants) {
  std::vector<double> fractions;
  for (const long count : saturated_samples) {
    fractions.push_back(static_cast<double>(count) / static_cast<double>(std::max<long>(instants, 1)));
  }
  return fractions;
}

bool bounded(const Eigen::VectorXd& state, double limit) {
  return state.allFinite() && state.cwiseAbs().maxCoeff() <= limit;
}

// The first state entry outside the effects' envelope, or -1 (none, or no envelope).
Eigen::Index outside_envelope(const LoopEffects& e, const Eigen::VectorXd& state) {
  for (Eigen::Index i = 0; i < e.envelope_lower.size(); ++i) {
    if (!(state[i] >= e.envelope_lower[i] && state[i] <= e.envelope_upper[i])) return i;
  }
  return -1;
}

// Why a run stopped at t with `state`: it left the envelope where the state is finite and within
// the divergence limit, else it diverged.
Divergence stopped(const Law& law, const SimulationOptions& options, double t, const Eigen::VectorXd& state) {
  Divergence divergence;
  divergence.time = t;
  const Eigen::Index i = bounded(state, options.divergence_limit) ? outside_envelope(options.effects, state) : -1;
  if (i < 0) {
    divergence.message = divergence_message(law, t, state);
    return divergence;
  }
  divergence.envelope_entry = law.state_names()[static_cast<std::size_t>(i)];
  divergence.envelope_value = state[i];
  std::ostringstream message;
  message << "left the envelope at t = " << t << ": " << divergence.envelope_entry << " = " << state[i] << " (envelope ["
          << options.effects.envelope_lower[i] << ", " << options.effects.envelope_upper[i] << "])";
  divergence.message = message.str();
  return divergence;
}

// The C view of a run's effects (law_abi.h hofa_loop_effects), over storage it owns.
class EffectsView {
 public:
  EffectsView(const Law& law, const LoopSettings& settings, const LoopEffects& effects, Trajectory& out)
      : effects_(effects),
        delay_line_(static_cast<std::size_t>(effects.delay_samples * law.inputs())),
        coordinates_(law.coordinates()) {
    c_.plant_parameters = effects.plant_parameters.size() > 0 ? effects.plant_parameters.data() : nullptr;
    if (settings.limited()) c_.input_lower = settings.input_lower.data(), c_.input_upper = settings.input_upper.data();
    out.saturated_samples.assign(static_cast<std::size_t>(law.inputs()), 0);
    c_.saturated_samples = out.saturated_samples.data();
    out.allocation_samples.assign(3, 0);
    c_.allocation_samples = out.allocation_samples.data();
    c_.noise_sigma = effects.noise_sigma.size() > 0 ? effects.noise_sigma.data() : nullptr;
    c_.noise_seed = effects.noise_seed;
    c_.delay_samples = effects.delay_samples;
    c_.delay_line = delay_line_.data();
    if (effects.disturbance) c_.disturbance = &EffectsView::disturb, c_.disturbance_context = this;
    c_.plant_tolerance = effects.plant_tolerance;
    c_.input_lag = effects.input_lag.size() > 0 ? effects.input_lag.data() : nullptr;
    c_.estimator = effects.estimator;
    c_.observer_start = effects.observer_start.size() > 0 ? effects.observer_start.data() : nullptr;
    c_.disturbance_ramp = effects.disturbance_ramp;
    out.estimation_error.resize(effects.estimator > 0 ? law.state_size() : 0);
    c_.estimation_error = effects.estimator > 0 ? out.estimation_error.data() : nullptr;
    out.plant_steps = 0;
    c_.plant_steps = &out.plant_steps;
    c_.reference_path = law.reference_path();
    c_.steady_start = effects.steady.start, c_.steady_end = effects.steady.end;
    if (effects.envelope_lower.size() > 0) c_.envelope_lower = effects.envelope_lower.data(), c_.envelope_upper = effects.envelope_upper.data();
  }
  [[nodiscard]] const hofa_loop_effects& c() const { return c_; }
  void rethrow_failure() const {
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  // Called from the loop, which may be a noexcept sampled_run: a disturbance that throws makes
  // the accelerations NaN (the run stops there) and its exception is rethrown after the run.
  static void disturb(void* context, double t, double* accelerations) noexcept {
    auto& self = *static_cast<EffectsView*>(context);
    for (int i = 0; i < self.coordinates_; ++i) accelerations[i] = 0;
    try {
      if (!self.failure_) self.effects_.disturbance(t, accelerations);
    } catch (...) {
      self.failure_ = std::current_exception();
    }
    if (self.failure_) {
      for (int i = 0; i < self.coordinates_; ++i) accelerations[i] = std::nan("");
    }
  }
  const LoopEffects& effects_;
  std::exception_ptr failure_;
  std::vector<double> delay_line_;
  int coordinates_;  // entries of a disturbance's accelerations
  hofa_loop_effects c_{};
};

// Whether an entry of u (clipped) is at a limit.
bool limited_input(const LoopSettings& settings, const Eigen::VectorXd& u) {
  if (!settings.limited()) return false;
  return ((u.array() <= settings.input_lower.array()) || (u.array() >= settings.input_upper.array())).any();
}

// u within the limits, counting the entries at a limit.
void clip(const LoopSettings& settings, Eigen::VectorXd& u, std::vector<long>* saturated) {
  if (!settings.limited()) return;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    const bool bound = detail::limit_input(u[i], settings.input_lower[i], settings.input_upper[i]);
    if (bound && saturated != nullptr) ++(*saturated)[static_cast<std::size_t>(i)];
  }
}

// The controller inside the right-hand side, plant and linear loops integrated together by
// Dormand-Prince and recorded at out.time; returns the rows recorded (all of them, or up to a
// failure, whose divergence it sets). out.output is left to the caller.
long continuous_loop(const Law& law, Controller& controller, const LoopSettings& settings,
                     const Eigen::VectorXd& initial_state, const SimulationOptions& options,
                     const LinearClosedLoop& linear, const Eigen::VectorXd& w, Trajectory& out) {
  const hofa_law_v1& c = law.c();
  const int n = law.state_size();
  const double* plant_parameters = options.effects.plant_parameters.size() > 0
                                       ? options.effects.plant_parameters.data()
                                       : settings.parameters.data();
  // With integral action the integrals xi_o are integrated with the plant (after the linear
  // loops), xi_o' = y_o - r_o, and the law reads them after the reference jets (law_abi.h).
  const int outputs = law.outputs(), integrals = c.integral_action != nullptr ? outputs : 0;
  const Eigen::Map<const Eigen::MatrixXd> C(c.output_map, outputs, law.coordinates());
  Eigen::MatrixXd reference = Eigen::MatrixXd::Zero(outputs, law.reference_columns());
  Eigen::VectorXd y(n + linear.size() + integrals), state(n), u(law.inputs()), y_linear(outputs);
  Eigen::VectorXd disturbance = Eigen::VectorXd::Zero(law.coordinates());
  out.saturated_samples.assign(static_cast<std::size_t>(law.inputs()), 0);
  out.allocation_samples.assign(3, 0);
  out.plant_steps = 0;
  y << initial_state, w, Eigen::VectorXd::Zero(integrals);
  const auto references_at = [&](double t, const Eigen::VectorXd& yy) {
    law.reference_jets(t, reference.data());
    for (int o = 0; o < integrals; ++o) {
      reference(o, c.reference_jet_count) = c.integral_action[o] != 0 ? yy[n + linear.size() + o] : 0.0;
    }
  };
  const Rhs rhs = [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
    dy.resize(yy.size());
    state = yy.head(n);
    references_at(t, yy);
    controller.input(t, state, reference, false, u);
    clip(settings, u, nullptr);
    c.plant(state.data(), u.data(), plant_parameters, dy.data());
    if (options.effects.disturbance) {
      disturbance.setZero();
      options.effects.disturbance(t, disturbance.data());
      dy.segment(n - law.coordinates(), law.coordinates()) += disturbance;
    }
    linear.derivative(reference, yy.segment(n, linear.size()), dy.segment(n, linear.size()));
    const bool hold = integrals > 0 && limited_input(settings, u);  // anti-windup (error_integrals.h)
    for (int o = 0; o < integrals; ++o) {
      const bool integrates = c.integral_action[o] != 0 && !hold;
      dy[n + linear.size() + o] = integrates ? C.row(o).dot(state.head(law.coordinates())) - reference(o, 0) : 0.0;
    }
  };
  long recorded = 0;
  std::optional<Divergence> left;  // where the state left the envelope, at a step's end or a row
  const auto leave = [&](double t, const Eigen::VectorXd& s) {
    if (!bounded(s, options.divergence_limit) || outside_envelope(options.effects, s) < 0) return;
    left = stopped(law, options, t, s);
    throw Error({}, left->message);
  };
  DormandPrince integrator(options.adaptive);
  try {
    integrator.integrate(
        rhs, 0, out.time.back(), y, out.time,
        [&](double t, const Eigen::VectorXd& yy) {
          leave(t, yy.head(n));
          state = yy.head(n);
          references_at(t, yy);
          controller.input(t, state, reference, false, u);
          if (controller.authority_lost() > 0) ++out.allocation_samples[controller.authority_lost() - 1];
          clip(settings, u, &out.saturated_samples);
          const long i = recorded++;
          out.state.row(i) = state.transpose();
          out.input.row(i) = u.transpose();
          out.reference.row(i) = reference.col(0).transpose();
          linear.outputs(yy.segment(n, linear.size()), y_linear.data());
          out.linear_output.row(i) = y_linear.transpose();
        },
        [&](double t, const Eigen::VectorXd& yy, const Eigen::VectorXd& dy) {
          if (!bounded(yy.head(n), options.divergence_limit)) throw Error({}, divergence_message(law, t, yy.head(n)));
          leave(t, yy.head(n));
          controller.accepted(t, yy.head(n), dy.head(n));
        });
  } catch (const Error& e) {  // the step size underflowed, or the state left every bound (or the envelope)
    Divergence divergence = left.value_or(Divergence{});
    if (!left) {
      divergence.time = recorded < static_cast<long>(out.time.size()) ? out.time[recorded] : out.time.back();
      divergence.message = e.message();
    }
    out.divergence = divergence;
  }
  return recorded;
}

// Where the run stopped: the guarded divisor nearest zero for its scale at the last recorded instant.
void describe_divergence(const Law& law, const LoopSettings& settings, long rows, Divergence& divergence,
                         const Trajectory& out) {
  const hofa_law_v1& c = law.c();
  if (rows == 0 || c.singularities == 0 || !divergence.envelope_entry.empty() || !divergence.contact.empty()) return;
  const auto measures_at = [&](long row) {
    const Eigen::VectorXd state = out.state.row(row).transpose();
    Eigen::MatrixXd reference = law.reference_jets(out.time[static_cast<std::size_t>(row)]);  // integrals 0
    Eigen::VectorXd measures(c.singularities);
    c.singularity_measures(state.data(), reference.data(), settings.parameters.data(), settings.gains.data(),
                           settings.guard_margin, measures.data());
    return measures;
  };
  const Eigen::VectorXd last = measures_at(rows - 1), first = measures_at(0);
  const Eigen::Index smallest = nearest_zero_for_scale(first, last, settings.guard_margin);
  divergence.smallest_divisor = c.singularity_names[smallest];
  divergence.divisor_value = last[smallest];
  divergence.divisor_start = first[smallest];
}

// Keeps the first `rows` instants.
void truncate(Trajectory& out, long rows) {
  out.time.resize(static_cast<std::size_t>(rows));
  out.state.conservativeResize(rows, Eigen::NoChange);
  out.input.conservativeResize(rows, Eigen::NoChange);
  out.linear_output.conservativeResize(rows, Eigen::NoChange);
  out.reference.conservativeResize(rows, Eigen::NoChange);
}

}  // namespace

Eigen::Index nearest_zero_for_scale(const Eigen::VectorXd& start, const Eigen::VectorXd& last, double margin) {
  const Eigen::ArrayXd scale = start.cwiseAbs().array().max(margin);
  Eigen::Index nearest = 0;
  (void)(last.cwiseAbs().array() / scale).minCoeff(&nearest);
  return nearest;
}

Trajectory simulate(const Law& law, Controller& controller, const LoopSettings& settings,
                    const Eigen::VectorXd& initial_state, const SimulationOptions& options) {
  Trajectory out;
  simulate(law, controller, settings, initial_state, options, out);
  return out;
}

void simulate(const Law& law, Controller& controller, const LoopSettings& settings,
              const Eigen::VectorXd& initial_state, const SimulationOptions& options, Trajectory& out) {
  if (const std::optional<SimulationOptions> model = lagged_model(settings, options)) {
    simulate(law, controller, settings, initial_state, *model, out);
    return;
  }
  const hofa_law_v1& c = law.c();
  check_options(law, settings, initial_state, options);
  if (options.continuous && c.integral_action != nullptr && controller.name() == "paper") {
    // its differences read alpha at past instants, whose integrals the continuous loop does not keep
    throw Error({}, "simulate: the paper form runs sampled with integral action (its differences need past integrals)");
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
  out.linear_output.resize(samples + 1, outputs);
  out.reference.resize(samples + 1, outputs);
  out.divergence.reset();
  for (long k = 0; k <= samples; ++k) out.time[k] = static_cast<double>(k) * h;

  // The linear loops start from the outputs' jets along the exact closed loop at t = 0.
  const Eigen::MatrixXd reference = law.reference_jets(0);  // the integrals 0 at t = 0
  Eigen::VectorXd w(linear.size());
  (void)c.output_jets(initial_state.data(), reference.data(), settings.parameters.data(), settings.gains.data(),
                      settings.guard_margin, w.data());
  const auto start = std::chrono::steady_clock::now();

  long rows = samples + 1;
  if (!options.continuous) {
    // Zero-order hold: u held over each sample while the plant is integrated and the linear
    // loops take their exact discretization; in one call where the controller has a fused loop.
    linear.discretize(h);
    EffectsView effects(law, settings, options.effects, out);  // not const: a disturbance failure is kept
    const Controller::SampledArrays arrays{linear.step_matrices().data(), w.data(), out.state.data(),
                                           out.input.data(), out.reference.data(), out.linear_output.data()};
    long done = options.plant != nullptr ? -1  // the fused loop integrates the law's model
                                          : controller.run_sampled(initial_state, settings, samples, h,
                                                                   options.divergence_limit, effects.c(), arrays);
    std::vector<std::string> contact;  // where the external plant stopped the run
    if (done < 0) {
      std::shared_ptr<ExternalPlant> plant = options.plant;  // the run's own, at its parameters or fresh
      if (plant != nullptr) {
        std::shared_ptr<ExternalPlant> own =
            plant->for_run(options.effects.plant_parameters.size() != 0 ? options.effects.plant_parameters : settings.parameters);
        if (own == nullptr) own = plant->fresh();
        if (own != nullptr) plant = std::move(own);
      }
      ControllerSystem system{c, controller, settings,
                              effects.c().plant_parameters ? effects.c().plant_parameters : settings.parameters.data(),
                              law.gains_layout(), plant.get(), effects.c().allocation_samples, {}, {}, {}, {}};
      done = detail::sampled_loop(system, initial_state, samples, h, options.divergence_limit, effects.c(),
                                  arrays.linear_step, arrays.linear_state,
                                  {samples + 1, arrays.states, arrays.inputs, arrays.references, arrays.linear_outputs});
      controller.estimated_disturbances(nullptr);  // the loop's estimate is gone with it
      if (plant != nullptr) contact = plant->contact();
    }
    effects.rethrow_failure();
    if (done <= samples) {
      out.divergence = stopped(law, options, static_cast<double>(done) * h, out.state.row(done).transpose());
      rows = done;
      if (!contact.empty()) {
        std::ostringstream message;
        message << "the run stopped at t = " << out.divergence->time << ": a contact of ";
        for (std::size_t i = 0; i < contact.size(); ++i) message << (i ? " and " : "") << contact[i];
        message << " in the hold before, which the spec's dynamics have not";
        out.divergence->message = message.str();
        out.divergence->contact = contact;
      }
    }
  } else {
    rows = continuous_loop(law, controller, settings, initial_state, options, linear, w, out);
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out.divergence) {
    truncate(out, rows);
    describe_divergence(law, settings, rows, *out.divergence, out);
  }
  out.output.resize(out.state.rows(), C.rows());
  for (Eigen::Index k = 0; k < out.state.rows(); ++k) {  // y = C q in the order of sampled_loop's summary
    for (Eigen::Index o = 0; o < C.rows(); ++o) {
      double y = C(o, 0) * out.state(k, 0);
      for (Eigen::Index j = 1; j < nq; ++j) y += C(o, j) * out.state(k, j);
      out.output(k, o) = y;
    }
  }
  out.guard_activations = controller.guard_activations();
}

bool simulate_lanes(const Law& law, Controller& controller, const LoopSettings& settings,
                    const std::vector<Eigen::VectorXd>& starts, const std::vector<SimulationOptions>& given,
                    std::vector<RunOutcome>& outcomes) {
  std::vector<SimulationOptions> lagged;  // a lagged model's runs as the model's with their lags
  for (const SimulationOptions& run : given) {
    std::optional<SimulationOptions> model = lagged_model(settings, run);
    if (!model) break;
    lagged.push_back(std::move(*model));
  }
  const std::vector<SimulationOptions>& options = lagged.size() == given.size() && !given.empty() ? lagged : given;
  const std::size_t runs = starts.size();
  if (runs == 0 || runs > HOFA_LAW_LANES || options.size() != runs || law.c().sampled_lanes == nullptr ||
      options[0].continuous || options[0].plant != nullptr) {
    return false;
  }
  const int n = law.state_size(), outputs = law.outputs();
  const long samples = std::lround(options[0].duration * options[0].rate);
  const double h = 1.0 / options[0].rate;
  std::vector<bool> ok(HOFA_LAW_LANES, false);  // lane l runs run l, or (refused, or past runs) a start at rest
  Eigen::MatrixXd start = Eigen::MatrixXd::Zero(n, HOFA_LAW_LANES);
  std::vector<Trajectory> counts(HOFA_LAW_LANES);  // what the effects count (saturated samples)
  std::vector<std::unique_ptr<EffectsView>> views;
  std::vector<hofa_loop_effects> effects(HOFA_LAW_LANES);
  for (std::size_t l = 0; l < HOFA_LAW_LANES; ++l) {
    if (l < runs) {
      try {
        check_options(law, settings, starts[l], options[l]);
        ok[l] = true;
      } catch (const Error&) {
      }
    }
    if (ok[l]) start.col(static_cast<Eigen::Index>(l)) = starts[l];
    views.push_back(std::make_unique<EffectsView>(law, settings, options[ok[l] ? l : 0].effects, counts[l]));
    effects[l] = views.back()->c();
  }
  Eigen::MatrixXd squares(outputs, HOFA_LAW_LANES);
  Controller::LaneArrays arrays{};
  arrays.initial_states = start.data();
  arrays.effects = effects.data();
  arrays.steady_squares = squares.data();
  if (!controller.run_lanes(settings, samples, h, options[0].divergence_limit, arrays)) return false;
  long steady_count = 0;  // the instants of the steady window, as output_metrics counts them
  for (long k = 0; k <= samples; ++k) {
    steady_count += options[0].effects.steady.holds(static_cast<double>(k) * h, static_cast<double>(samples) * h);
  }
  outcomes.assign(runs, RunOutcome{});
  for (std::size_t run = 0; run < runs; ++run) {
    try {
      views[run]->rethrow_failure();
    } catch (const Error&) {
      ok[run] = false;
    }
    if (!ok[run]) {
      outcomes[run] = refused_outcome(law);
      continue;
    }
    RunOutcome& o = outcomes[run];
    const long rows = std::min(arrays.finished[run], samples + 1);
    o.diverged = arrays.finished[run] <= samples;
    o.finite = arrays.finite[run] != 0;
    for (int i = 0; i < outputs; ++i) {
      o.steady_rms.push_back(o.diverged ? std::nan("") : std::sqrt(squares(i, static_cast<Eigen::Index>(run)) / static_cast<double>(steady_count)));
    }
    o.saturated_fraction = fractions_of(counts[run].saturated_samples, rows);
    o.authority_lost = fractions_of(counts[run].allocation_samples, rows);
  }
  return true;
}

std::vector<double> saturated_fractions(const Trajectory& trajectory) {
  return fractions_of(trajectory.saturated_samples, static_cast<long>(trajectory.time.size()));
}

std::vector<double> authority_fractions(const Trajectory& trajectory) {
  std::vector<double> fractions = fractions_of(trajectory.allocation_samples, static_cast<long>(trajectory.time.size()));
  fractions.resize(3, 0.0);
  return fractions;
}

}  // namespace hofa
