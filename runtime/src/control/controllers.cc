#include "hofa/control/controllers.h"

#include "actuator_allocation.h"

#include <cmath>

#include "hofa/base/error.h"
#include "hofa/law/sampled_loop.h"
#include "hofa/control/linear_baseline.h"
#include "hofa/numerics/allocation.h"
#include "hofa/numerics/uz1_range.h"

namespace hofa {

ExactController::ExactController(const Law& law, LoopSettings settings) : law_(law), settings_(std::move(settings)) {
  const hofa_law_v1& c = law.c();
  if (settings_.actuators != nullptr && settings_.limiting == LoopSettings::Limiting::allocated) {
    if (settings_.limited()) throw Error({}, "the law allocates within the input limits or the actuators' ranges, not both");
    actuators_ = std::make_unique<detail::ActuatorAllocation>(law_, settings_);
    return;
  }
  if (!settings_.limited() || settings_.limiting == LoopSettings::Limiting::clipped || c.saturated_law == nullptr ||
      c.input_map_at == nullptr) {
    return;
  }
  // u_z1 = (P^-1 u)_j over the box of u (uz1_range.h, as the C target's control step computes it).
  Eigen::MatrixXd P(c.inputs, c.inputs), work(c.inputs, 2 * c.inputs);
  guard_activations_ += c.input_map_at(settings_.parameters.data(), settings_.guard_margin, P.data());
  uz1_lower_ = uz1_upper_ = Eigen::VectorXd::Zero(c.uz1);
  guard_activations_ += detail::hofa_uz1_range(c.inputs, c.uz1, P.data(), settings_.input_lower.data(),
                                               settings_.input_upper.data(), work.data(), uz1_lower_.data(),
                                               uz1_upper_.data());
}

ExactController::~ExactController() = default;

bool ExactController::fused() const {
  return actuators_ == nullptr && (!settings_.limited() || allocated() || law_.c().saturated_law == nullptr);
}

bool ExactController::allocated() const {
  return uz1_lower_.size() > 0 && settings_.limiting == LoopSettings::Limiting::allocated &&
         law_.c().allocated_law != nullptr;
}

void ExactController::input(double, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool,
                            Eigen::Ref<Eigen::VectorXd> u) {
  const hofa_law_v1& c = law_.c();
  authority_lost_ = 0;
  // Whether u_z1 is held (alpha outside its range), where the rejecting or the saturated law asks:
  // the observer's disturbances are cancelled, but not while it is.
  const bool rejects = disturbances_ != nullptr && c.rejecting_law != nullptr;
  bool held = false;
  if (actuators_ != nullptr) {
    actuator_input(state, reference, rejects, u);
    return;
  }
  if (uz1_lower_.size() > 0 && (rejects || !allocated())) {
    Eigen::VectorXd alpha(c.uz1);
    c.leftover_law(state.data(), reference.data(), settings_.parameters.data(), settings_.gains.data(),
                   settings_.guard_margin, alpha.data());
    held = detail::outside(alpha, uz1_lower_.data(), uz1_upper_.data());
  }
  if (rejects && !held) {
    guard_activations_ += c.rejecting_law(state.data(), reference.data(), settings_.parameters.data(),
                                          settings_.gains.data(), disturbances_, settings_.guard_margin, u.data());
  } else if (allocated()) {  // within the limits, or clipped by the allocation, which says so
    guard_activations_ += c.allocated_law(state.data(), reference.data(), settings_.parameters.data(),
                                          settings_.gains.data(), uz1_lower_.data(), uz1_upper_.data(),
                                          settings_.input_lower.data(), settings_.input_upper.data(),
                                          settings_.guard_margin, &authority_lost_, u.data());
    return;
  } else if (uz1_lower_.size() > 0) {  // saturated: u_z1 held, the input clipped at the plant
    authority_lost_ = held ? 1 : 0;
    guard_activations_ += c.saturated_law(state.data(), reference.data(), settings_.parameters.data(),
                                          settings_.gains.data(), uz1_lower_.data(), uz1_upper_.data(),
                                          settings_.guard_margin, u.data());
  } else {
    guard_activations_ += c.exact_law(state.data(), reference.data(), settings_.parameters.data(),
                                      settings_.gains.data(), settings_.guard_margin, u.data());
  }
  if (c.saturated_law != nullptr && settings_.limited() &&
      detail::outside(u, settings_.input_lower.data(), settings_.input_upper.data())) {
    authority_lost_ = HOFA_ALLOCATION_CLIPPED;  // behind the law, at the plant (a law with u_z1: fused() says why)
  }
}

// The input within the actuators' box (actuator_allocation.h); the rejecting law where u_z1 is
// within its range there, as within the input limits.
void ExactController::actuator_input(const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool rejects,
                                     Eigen::Ref<Eigen::VectorXd> u) {
  const hofa_law_v1& c = law_.c();
  const bool allocates = actuators_->at(state.data());  // else (M singular here) the law as it is
  bool held = false;
  if (rejects && allocates) {
    Eigen::VectorXd alpha(c.uz1);
    c.leftover_law(state.data(), reference.data(), settings_.parameters.data(), settings_.gains.data(),
                   settings_.guard_margin, alpha.data());
    held = detail::outside(alpha, actuators_->uz1_lower().data(), actuators_->uz1_upper().data());
  }
  if (!allocates || (rejects && !held)) {
    if (rejects) {
      guard_activations_ += c.rejecting_law(state.data(), reference.data(), settings_.parameters.data(),
                                            settings_.gains.data(), disturbances_, settings_.guard_margin, u.data());
    } else {
      guard_activations_ += c.exact_law(state.data(), reference.data(), settings_.parameters.data(),
                                        settings_.gains.data(), settings_.guard_margin, u.data());
    }
    if (actuators_->outside(state.data(), u.data())) authority_lost_ = HOFA_ALLOCATION_CLIPPED;  // the actuators clamp it
    return;
  }
  authority_lost_ = actuators_->allocate(state.data(), reference.data(), u.data(), guard_activations_);
}

namespace {

// Whether the fused loop, which evaluates the law with the controller's parameters, gains and
// limits, runs the loop's.
bool same_settings(const LoopSettings& loop, const LoopSettings& own) {
  const auto same = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && (a.array() == b.array()).all();
  };
  return same(loop.parameters, own.parameters) && same(loop.gains, own.gains) &&
         same(loop.input_lower, own.input_lower) && same(loop.input_upper, own.input_upper);
}

}  // namespace

bool ExactController::run_lanes(const LoopSettings& loop, long samples, double h, double limit, LaneArrays& a) {
  if (law_.c().sampled_lanes == nullptr || !same_settings(loop, settings_) || !fused()) {
    return false;
  }
  hofa_loop_effects effects[HOFA_LAW_LANES];
  for (int l = 0; l < HOFA_LAW_LANES; ++l) {
    effects[l] = a.effects[l];
    if (allocated()) {  // the allocated law: the range of u_z1 and the box it allocates in
      effects[l].uz1_lower = uz1_lower_.data(), effects[l].uz1_upper = uz1_upper_.data();
      effects[l].input_lower = settings_.input_lower.data(), effects[l].input_upper = settings_.input_upper.data();
    }
  }
  int activations[HOFA_LAW_LANES] = {};
  law_.c().sampled_lanes(a.initial_states, settings_.parameters.data(), settings_.gains.data(), settings_.guard_margin,
                         samples, h, limit, effects, a.steady_squares, a.finite, a.finished, activations);
  for (const int count : activations) guard_activations_ += count;
  return true;
}

long ExactController::run_sampled(const Eigen::VectorXd& initial_state, const LoopSettings& loop, long samples,
                                  double h, double limit, const hofa_loop_effects& effects, const SampledArrays& a) {
  if (law_.c().sampled_run == nullptr || !same_settings(loop, settings_) || !fused()) {
    return -1;
  }
  hofa_loop_effects saturated = effects;
  if (allocated()) {  // the allocated law: the range of u_z1 and the box it allocates in
    saturated.uz1_lower = uz1_lower_.data(), saturated.uz1_upper = uz1_upper_.data();
    saturated.input_lower = settings_.input_lower.data(), saturated.input_upper = settings_.input_upper.data();
  }
  int activations = 0;
  const long done = law_.c().sampled_run(initial_state.data(), settings_.parameters.data(), settings_.gains.data(),
                                         settings_.guard_margin, samples, h, limit, &saturated, a.linear_step,
                                         a.linear_state, a.states, a.inputs, a.references, a.linear_outputs,
                                         &activations);
  guard_activations_ += activations;
  return done;
}

PaperFormController::PaperFormController(const Law& law, LoopSettings settings, double difference_step)
    : law_(law), settings_(std::move(settings)), h_(difference_step) {
  if (law.c().paper_law == nullptr || law.c().leftover_law == nullptr) {
    throw Error({}, "model '" + law.model() + "' has no paper form (it needs both z1 and u_z1)");
  }
}

Eigen::VectorXd PaperFormController::leftover(const Eigen::MatrixXd& reference, const Eigen::VectorXd& state) {
  Eigen::VectorXd uz1(law_.c().uz1);
  guard_activations_ += law_.c().leftover_law(state.data(), reference.data(), settings_.parameters.data(),
                                              settings_.gains.data(), settings_.guard_margin, uz1.data());
  return uz1;
}

Eigen::VectorXd PaperFormController::past_leftover(double t) {
  t = std::max(t, steps_.front().t);
  std::size_t i = 1;
  while (i + 1 < steps_.size() && steps_[i].t < t) ++i;
  const Step& a = steps_[i - 1];
  const Step& b = steps_[std::min(i, steps_.size() - 1)];
  const double dt = b.t - a.t;
  if (dt <= 0) return leftover(law_.reference_jets(t), a.state);
  const double s = (t - a.t) / dt;
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s), h01 = s * s * (3 - 2 * s),
               h11 = s * s * (s - 1);
  const Eigen::VectorXd state = h00 * a.state + h10 * dt * a.derivative + h01 * b.state + h11 * dt * b.derivative;
  return leftover(law_.reference_jets(t), state);
}

void PaperFormController::input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
                                Eigen::Ref<Eigen::VectorXd> u) {
  const int m = law_.order();
  const Eigen::VectorXd now = leftover(reference, state);
  std::vector<Eigen::VectorXd> values{now};  // u(t), u(t-h), ..., u(t-mh)
  for (int k = 1; k <= m; ++k) {
    if (sample) {
      values.push_back(samples_.empty() ? now : samples_[std::min<std::size_t>(k - 1, samples_.size() - 1)]);
    } else {
      values.push_back(steps_.empty() ? now : past_leftover(t - k * h_));
    }
  }
  if (sample) {
    samples_.push_front(now);
    if (samples_.size() > static_cast<std::size_t>(m)) samples_.pop_back();
  }
  // Backward differences: nabla^k u / h^k.
  Eigen::MatrixXd jets(now.size(), m + 1);
  std::vector<Eigen::VectorXd> table = values;
  jets.col(0) = now;
  for (int k = 1; k <= m; ++k) {
    for (int i = 0; i + k <= m; ++i) table[i] = table[i] - table[i + 1];
    jets.col(k) = table[0] / std::pow(h_, k);
  }
  Eigen::VectorXd uz2(law_.c().uz2);
  guard_activations_ += law_.c().paper_law(state.data(), jets.data(), reference.data(), settings_.parameters.data(),
                                           settings_.gains.data(), settings_.guard_margin, uz2.data());
  Eigen::VectorXd uz(law_.inputs());
  uz << now, uz2;
  const Eigen::Map<const Eigen::MatrixXd> P(law_.c().input_map, law_.inputs(), law_.inputs());
  u = P * uz;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (!std::isfinite(u[i])) u[i] = 0, ++guard_activations_;
  }
}

void PaperFormController::accepted(double t, const Eigen::VectorXd& state, const Eigen::VectorXd& derivative) {
  steps_.push_back({t, state, derivative});
  // Keep what t - m h can reach from the next steps.
  while (steps_.size() > 2 && steps_[1].t < t - (law_.order() + 1) * h_) steps_.pop_front();
}

PidController::PidController(const Law& law, LoopSettings settings) : law_(law), settings_(std::move(settings)) {
  const hofa_law_v1& c = law.c();
  const auto refuse = [&](const std::string& why) {
    throw Error({}, "--baseline pid is defined for planar-quadrotor-shaped models: " + why);
  };
  if (c.integral_action != nullptr) {
    throw Error({}, "--baseline pid: the design has integral action, which the cascaded PD baseline has not: compare "
                    "the baseline with the design without integral: true");
  }
  if (c.coordinates != 3 || c.inputs != 2 || c.order != 2 || c.outputs != 2 || c.output_degrees[0] != 4 ||
      c.output_degrees[1] != 2) {
    refuse("3 coordinates, 2 inputs, order 2, outputs x (degree 4) and z (degree 2)");
  }
  // Output rows of the output map are unit vectors picking x and z; theta is the third.
  const Eigen::Map<const Eigen::MatrixXd> C(c.output_map, 2, 3);
  x_ = z_ = -1;
  for (int i = 0; i < 3; ++i) {
    if (C(0, i) == 1) x_ = i;
    if (C(1, i) == 1) z_ = i;
  }
  if (x_ < 0 || z_ < 0) refuse("the outputs must be coordinates");
  const Eigen::Map<const Eigen::MatrixXd> P(c.input_map, 2, 2);
  if (!P.isIdentity()) refuse("the inputs must be (thrust, torque) with P = I");
  theta_ = 3 - x_ - z_;
  // What the loops need of the plant, read from it at hover at the first reference, (x, z) = r(0)
  // level and at rest (it is affine in u, so an input's column is f(s, e_i) - f(s, 0) exactly):
  // g from z'' = -g without thrust, the gains of u1 on z'' and of u2 on theta'', and x''/theta at
  // the hover thrust g / (dz''/du1) (central difference).
  const auto accelerations = [&](const Eigen::VectorXd& s, const Eigen::VectorXd& u) {
    return law.plant(s, u, settings_.parameters).tail(3).eval();
  };
  const Eigen::MatrixXd first_reference = law.reference_jets(0.0);
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(6);
  rest[x_] = first_reference(0, 0);
  rest[z_] = first_reference(1, 0);
  const Eigen::VectorXd drift = accelerations(rest, Eigen::VectorXd::Zero(2));
  g_ = -drift[z_];
  thrust_gain_ = accelerations(rest, Eigen::VectorXd::Unit(2, 0))[z_] - drift[z_];
  torque_gain_ = accelerations(rest, Eigen::VectorXd::Unit(2, 1))[theta_] - drift[theta_];
  if (!(g_ > 0 && thrust_gain_ > 0 && std::isfinite(g_ / thrust_gain_))) {
    refuse("at hover at the first reference z'' must be negative without thrust (gravity) and grow with u1");
  }
  if (!(std::abs(torque_gain_) > 0 && std::isfinite(torque_gain_))) refuse("u2 must act on theta''");
  const double step = 1e-6;
  Eigen::VectorXd tilted = rest, hover_thrust = Eigen::VectorXd::Zero(2);
  hover_thrust[0] = g_ / thrust_gain_;
  tilted[theta_] = step;
  tilt_gain_ = accelerations(tilted, hover_thrust)[x_];
  tilted[theta_] = -step;
  tilt_gain_ = (tilt_gain_ - accelerations(tilted, hover_thrust)[x_]) / (2 * step);
  if (!(std::abs(tilt_gain_) > 0 && std::isfinite(tilt_gain_))) refuse("a tilt at hover must accelerate x");
}

// With the plant's gains at hover (the seed's: g_x = g, k_z = k_theta = 1):
// altitude: eq. (41), u1 = (g + v2 - a_z y_z^(0~1)) / (k_z cos theta) for z'' = k_z u1 cos theta - g.
// Position: theta_c = (v1 terms / kp - kd_o x' - kp_o x) / g_x with x'' = g_x theta at hover;
// attitude: u2 = (kp (theta_c - theta) - kd theta' + (b3 r''' + b4 r'''') / g_x) / k_theta.
// Gains from the x characteristic a_0..a_3 (s^4 + a3 s^3 + a2 s^2 + a1 s + a0):
// kd = a3, kp = a2, kd_o = a1 / a2, kp_o = a0 / a2, so the hover linearization has the
// HOFA poles and the HOFA transfer (for (s+6)^4: inner 24, 216; outer 4, 6).
void PidController::input(double, const Eigen::VectorXd& s, const Eigen::MatrixXd& r, bool,
                          Eigen::Ref<Eigen::VectorXd> u) {
  const detail::GainsLayout layout = law_.gains_layout();
  const double* a_x = settings_.gains.data() + layout.characteristic(0);
  const double* b_x = settings_.gains.data() + layout.numerator(0);
  const double* a_z = settings_.gains.data() + layout.characteristic(1);
  const double* b_z = settings_.gains.data() + layout.numerator(1);
  const double a0 = a_x[0], a1 = a_x[1], a2 = a_x[2], a3 = a_x[3];
  double v1_low = 0, v1_high = 0;
  for (int j = 0; j < layout.numerator_terms[0]; ++j) (j <= 2 ? v1_low : v1_high) += b_x[j] * r(0, j);
  double v2 = 0;
  for (int j = 0; j < layout.numerator_terms[1]; ++j) v2 += b_z[j] * r(1, j);
  const double x = s[x_], z = s[z_], th = s[theta_], dx = s[3 + x_], dz = s[3 + z_], dth = s[3 + theta_];
  double c = std::cos(th);
  if (std::abs(c) < settings_.guard_margin) c = std::copysign(settings_.guard_margin, c), ++guard_activations_;
  const double u1 = (g_ - a_z[0] * z - a_z[1] * dz + v2) / (thrust_gain_ * c);
  const double kd = a3, kp = a2, kd_outer = a1 / a2, kp_outer = a0 / a2;
  const double theta_command = (v1_low / kp - kd_outer * dx - kp_outer * x) / tilt_gain_;
  u[0] = u1;
  u[1] = (kp * (theta_command - th) - kd * dth + v1_high / tilt_gain_) / torque_gain_;
}

std::unique_ptr<Controller> make_controller(const std::string& name, const Law& law, const LoopSettings& settings,
                                            double rate) {
  if (name == "hofa") return std::make_unique<ExactController>(law, settings);
  if (name == "paper") return std::make_unique<PaperFormController>(law, settings, 1.0 / rate);
  if (name == "pid") return std::make_unique<PidController>(law, settings);
  if (name == "linear") return std::make_unique<LinearBaseline>(law, settings);
  throw Error({}, "unknown controller '" + name + "' (hofa, paper, pid, linear)");
}

}  // namespace hofa
