// The controllers a closed loop can run around the plant of a Law:
//   ExactController      the exact HOFA law (docs/design.md §2), as generated;
//   PaperFormController  the paper's eq. (33)/(39) with the u_z1 derivatives from backward
//                        differences of the applied u_z1, as a practitioner implements it;
//   PidController        a cascaded PD baseline for planar-quadrotor-shaped models whose
//                        linearization at hover at the first reference has the HOFA design's
//                        closed-loop poles;
//   LinearBaseline       pole placement on the linearization at the first reference, for
//                        every model (linear_baseline.h).
#pragma once

#include <Eigen/Core>

#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "hofa/numerics/guard.h"
#include "hofa/law/law.h"

namespace hofa {
namespace detail {
class ActuatorAllocation;  // actuator_allocation.h
}  // namespace detail

// What every controller reads besides the state.
// Actuators with ranges of their own behind the law's inputs (an MJCF model's ctrlrange), as
// many as the inputs, whose controls c = mix(state, u) are affine in u (docs/mujoco.md).
struct ActuatorRanges {
  std::function<void(const double* state, const double* input, double* controls)> mix;
  Eigen::VectorXd lower, upper;  // per actuator; -+inf where one has none
};

struct LoopSettings {
  Eigen::VectorXd parameters;  // of the law (and of the plant unless LoopEffects say otherwise)
  Eigen::VectorXd gains;       // characteristic and numerator coefficients, per output
  double guard_margin = detail::kDefaultGuardMargin;  // |divisor| >= margin (Remark 3)
  // The input limits, applied at the plant's input; the exact law runs saturated and allocated
  // within them (allocated_law). Empty: unlimited.
  Eigen::VectorXd input_lower = {}, input_upper = {};
  // How the exact law meets the limits: allocated (allocated_law), saturated (u_z1 held within
  // its range, saturated_law, the input clipped at the plant) or clipped (the exact law as it is,
  // clipped at the plant). A law without an allocated law runs saturated; one without u_z1 clipped.
  enum class Limiting { allocated, saturated, clipped };
  Limiting limiting = Limiting::allocated;
  // Where set (and allocated, without input limits): the exact law allocated within the
  // actuators' box instead (actuator_allocation.h), sample by sample.
  std::shared_ptr<const ActuatorRanges> actuators = nullptr;
  [[nodiscard]] bool limited() const { return input_lower.size() > 0; }
};

class Controller {
 public:
  virtual ~Controller() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // The input at time t into u (sized inputs; no allocation on the hot path), given the
  // reference jets r(o, k) at t. `sample` is true at the sample instants of a sampled loop,
  // where a controller with memory records the values it differentiates.
  virtual void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
                     Eigen::Ref<Eigen::VectorXd> u) = 0;
  // Called after each accepted step of a continuous loop, with the state's derivative.
  virtual void accepted(double /*t*/, const Eigen::VectorXd& /*state*/, const Eigen::VectorXd& /*derivative*/) {}
  // The whole zero-order-hold loop in one call, where the controller has one fused with the
  // plant for the loop's parameters and gains (law_abi.h sampled_run, whose arrays these are).
  // Returns the samples done (samples + 1) or the first diverged one, or -1 where there is none
  // and the loop runs sample by sample.
  struct SampledArrays {
    const double* linear_step;
    double *linear_state, *states, *inputs, *references, *linear_outputs;
  };
  virtual long run_sampled(const Eigen::VectorXd& /*initial_state*/, const LoopSettings& /*loop*/,
                           long /*samples*/, double /*h*/, double /*limit*/, const hofa_loop_effects& /*effects*/,
                           const SampledArrays& /*arrays*/) {
    return -1;
  }
  // HOFA_LAW_LANES runs in one call, lane l with its start (initial_states + l state_size) and
  // effects, into what a sweep keeps of it (law_abi.h sampled_lanes); false where there is no
  // such loop (nothing is run).
  struct LaneArrays {
    const double* initial_states;
    const hofa_loop_effects* effects;
    double* steady_squares;  // HOFA_LAW_LANES x outputs
    int finite[HOFA_LAW_LANES];
    long finished[HOFA_LAW_LANES];
  };
  virtual bool run_lanes(const LoopSettings& /*loop*/, long /*samples*/, double /*h*/, double /*limit*/,
                         LaneArrays& /*arrays*/) {
    return false;
  }
  [[nodiscard]] int guard_activations() const { return guard_activations_; }
  // Which loops lost authority at the last input (law_abi.h allocated_law): 0 none, 1 the z1
  // loops (u_z1 held or moved), 2 the z2 loops too (u_z2 scaled), 3 every loop (clipped).
  [[nodiscard]] int authority_lost() const { return authority_lost_; }
  // The observer's estimate of the law's disturbances (law_abi.h disturbances entries) for the
  // inputs that follow, or NULL: a controller that can cancel them does (the exact law, through
  // rejecting_law); the others ignore it.
  void estimated_disturbances(const double* d) { disturbances_ = d; }

 protected:
  int guard_activations_ = 0;
  int authority_lost_ = 0;
  const double* disturbances_ = nullptr;
};

// With input limits, and where the law has an allocated law, u_z1 is held within the range the
// limits allow it (the box of u through the rows of P^-1), the input allocated within the box
// with u_z2 first, and the z1 loop closed with the u_z1 applied (allocated_law); or as
// LoopSettings::limiting says (a saturated or clipped run goes sample by sample). authority_lost()
// says where the limits took authority from the loops: where u_z1 was held or moved, u_z2 scaled,
// or the input clipped at the plant. With LoopSettings::actuators, the same within their box.
class ExactController : public Controller {
 public:
  ExactController(const Law& law, LoopSettings settings);
  ~ExactController() override;
  [[nodiscard]] std::string name() const override { return "hofa"; }
  void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
             Eigen::Ref<Eigen::VectorXd> u) override;
  long run_sampled(const Eigen::VectorXd& initial_state, const LoopSettings& loop, long samples,
                   double h, double limit, const hofa_loop_effects& effects, const SampledArrays& arrays) override;
  bool run_lanes(const LoopSettings& loop, long samples, double h, double limit, LaneArrays& arrays) override;

 private:
  const Law& law_;
  LoopSettings settings_;
  [[nodiscard]] bool allocated() const;  // the limits met by allocated_law
  void actuator_input(const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool rejects,
                      Eigen::Ref<Eigen::VectorXd> u);
  // Whether the fused loops (which count authority where the allocated law or the observer's
  // rejecting law runs) may run it: without limits, allocated, or a law without u_z1 (whose loops'
  // authority is not reported).
  [[nodiscard]] bool fused() const;
  Eigen::VectorXd uz1_lower_, uz1_upper_;  // empty: the exact law
  std::unique_ptr<detail::ActuatorAllocation> actuators_;  // LoopSettings::actuators, where set
};

// u_z1^(k) ~ k-th backward difference of u_z1 = alpha with step h = 1 / rate:
//   u' ~ (u(t) - u(t-h)) / h,   u'' ~ (u(t) - 2 u(t-h) + u(t-2h)) / h^2.
// Sampled, u(t - k h) are the values applied at the previous samples; continuous, they are
// alpha at the state of t - k h, interpolated (cubic Hermite) from the accepted steps, so
// that the right-hand side stays smooth. Before t = 0 the values are u(0).
class PaperFormController : public Controller {
 public:
  // Throws hofa::Error if the law has no paper form (no z1 or no u_z1).
  PaperFormController(const Law& law, LoopSettings settings, double difference_step);
  [[nodiscard]] std::string name() const override { return "paper"; }
  void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
             Eigen::Ref<Eigen::VectorXd> u) override;
  void accepted(double t, const Eigen::VectorXd& state, const Eigen::VectorXd& derivative) override;

 private:
  Eigen::VectorXd leftover(const Eigen::MatrixXd& reference, const Eigen::VectorXd& state);
  Eigen::VectorXd past_leftover(double t);  // continuous: alpha at the interpolated state of time t
  const Law& law_;
  LoopSettings settings_;
  double h_;
  std::deque<Eigen::VectorXd> samples_;  // sampled: previous u_z1, newest first
  struct Step {
    double t;
    Eigen::VectorXd state, derivative;
  };
  std::deque<Step> steps_;  // continuous: accepted steps, oldest first
};

class PidController : public Controller {
 public:
  // Throws hofa::Error if the law is not planar-quadrotor shaped (3 coordinates, 2 inputs,
  // order 2, outputs z1 then a leftover y2, P = I, gravity on z'', u1 on z'', u2 on theta'',
  // a tilt on x''). Gravity and the input gains (a mass, an inertia) are read from the plant.
  PidController(const Law& law, LoopSettings settings);
  [[nodiscard]] std::string name() const override { return "pid"; }
  void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
             Eigen::Ref<Eigen::VectorXd> u) override;

 private:
  const Law& law_;
  LoopSettings settings_;
  int x_, z_, theta_;  // coordinate indices
  // At hover at the first reference: z'' = -g without thrust, dz''/du1, dtheta''/du2, dx''/dtheta.
  double g_, thrust_gain_, torque_gain_, tilt_gain_;
};

// "hofa", "paper" (differences with step 1 / rate), "pid" or "linear" (linear_baseline.h).
[[nodiscard]] std::unique_ptr<Controller> make_controller(const std::string& name, const Law& law,
                                                          const LoopSettings& settings, double rate);

}  // namespace hofa
