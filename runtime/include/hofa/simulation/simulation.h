// Closed loops around the nonlinear plant of a Law, beside the linear closed loop that was
// assigned, started from the same initial output jets:
//   sampled     zero-order hold at `rate` Hz, the controller evaluated at sample instants,
//               the plant integrated over each hold by RK4 steps controlled to a tolerance, the
//               linear loops by their exact discretization (LinearClosedLoop::step), with the
//               real conditions of LoopEffects (docs/design.md §2 "Real conditions");
//   continuous  the controller inside the right-hand side, everything integrated together
//               by Dormand-Prince 5(4) at tight tolerances, recorded at `rate` Hz (the plant's
//               parameters and the limits apply; noise, delay and disturbance are sampled
//               effects).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hofa/base/error.h"
#include "hofa/control/controllers.h"
#include "hofa/numerics/integrators.h"
#include "hofa/law/law.h"

namespace hofa {

// The world the plant lives in, where it is not the law's (hofa_loop_effects); the input limits
// are the LoopSettings' (the law may know them).
// The instants over which a run's steady RMS is taken: t in [start, end]; both 0 (the default),
// the second half of the run, t >= duration / 2 (hofa sweep --window).
struct SteadyWindow {
  double start = 0, end = 0;
  [[nodiscard]] bool holds(double t, double duration) const {
    return end > start ? t >= start && t <= end : t >= duration / 2;
  }
};

struct LoopEffects {
  Eigen::VectorXd plant_parameters;  // empty: the law's
  Eigen::VectorXd noise_sigma;       // per state entry, on what the controller reads; empty: none
  std::uint64_t noise_seed = 0;
  long delay_samples = 0;  // u of t_k applied from t_(k + delay)
  // Accelerations added to q^(m) (coordinates entries, zero on entry) at time t; empty: none.
  // Called at every stage, on the thread of the run; what it throws is rethrown after the run.
  std::function<void(double t, double* accelerations)> disturbance;
  double plant_tolerance = 1e-11;  // per plant step, on RK4's third-order estimate (sampled mode)
  // Per input, the time constant tau in seconds (0: none) of a first-order lag a' = (u - a) / tau
  // between the input applied and the plant's dynamics (sampled mode, the law's model; a(t_0) =
  // u(t_0), exact over each hold: sampled_loop.h). Empty: none.
  Eigen::VectorXd input_lag;
  // What the controller reads (sampled mode): the state (kState); the coordinates q only, the
  // derivatives by backward differences (kDifferences); q only, through the law's observer, whose
  // disturbance estimate the exact law cancels (kObserver). The noise is then on q only.
  enum Estimator { kState = 0, kDifferences = 1, kObserver = 2 };
  int estimator = kState;
  Eigen::VectorXd observer_start;  // state_size + disturbances; empty: q at t_0, the rest 0
  double disturbance_ramp = 0;     // seconds over which the law takes the estimated d in
  // Where the run may go, per state entry (+-inf where an entry has no bound): a state outside
  // [lower, upper] ends the run as a divergence does (either mode). Empty: no envelope.
  Eigen::VectorXd envelope_lower, envelope_upper;
  SteadyWindow steady;  // not an effect on the loop: what a summary of the run sums, carried to the law with them
};

// What an external plant throws where it cannot go on (MuJoCo's error, its flight time past its
// limit, a copy it cannot make): the command's failure, never one trial's outcome (a sweep stops
// with it).
class PlantError : public Error {
 public:
  using Error::Error;
};

// A plant that integrates itself over a hold, in place of the law's model (the MuJoCo plant of
// mujoco_plant.h): the sampled loop and its effects are the same, only the integration differs.
class ExternalPlant {
 public:
  virtual ~ExternalPlant() = default;
  // The plant of one run at the parameters `values` (the law's layout: a sweep's trial draws
  // them), its own state at its start; null for a plant that takes no parameters (MuJoCo's),
  // which a run flies fresh().
  [[nodiscard]] virtual std::shared_ptr<ExternalPlant> for_run(const Eigen::VectorXd& values) const {
    (void)values;
    return nullptr;
  }
  // A plant like this one at its start, for a run of its own, where this one keeps state that
  // runs side by side cannot share (MuJoCo's data) and for_run gives none; null: runs share it.
  [[nodiscard]] virtual std::shared_ptr<ExternalPlant> fresh() const { return nullptr; }
  // Where this plant is the law's own model with first-order lags on its inputs and nothing else,
  // their time constants at its parameters (0 for an input without): a run then flies the model
  // with those lags (LoopEffects::input_lag) and never calls advance(). Empty: it is other.
  [[nodiscard]] virtual Eigen::VectorXd input_lags() const { return {}; }
  // The state (the law's layout: q, q', ...) h seconds later, with the input held.
  virtual void advance(const double* input, double h, double* state) = 0;
  // Where the last advance() stopped the run at a contact (its state then NaN), the bodies that
  // touched; else empty. The run's divergence names them (Divergence::contact).
  [[nodiscard]] virtual std::vector<std::string> contact() const { return {}; }
  // What the report calls it: "MuJoCo 2.2.2, RK4, 1 step of 0.001 s a sample".
  [[nodiscard]] virtual std::string description(double h) const = 0;
};

struct SimulationOptions {
  double duration = 10;
  double rate = 1000;  // Hz
  bool continuous = false;
  AdaptiveOptions adaptive{1e-12, 1e-13, 1e-4, 1e-13, 0.01};
  double divergence_limit = 1e6;  // a state entry beyond this stops the run
  LoopEffects effects;
  std::shared_ptr<ExternalPlant> plant;  // sampled mode: the plant, where not the law's model
};

// Where and why a run stopped early.
struct Divergence {
  double time = 0;
  std::string message;           // "the simulation diverged at t = ...: state x = ..."
  std::string envelope_entry;    // the state entry outside the envelope where the run left it
  double envelope_value = 0;     // ("left the envelope at t = ...: theta = ..."), its value there;
                                 // empty where the state diverged
  std::vector<std::string> contact;  // an external plant's bodies in contact, where one stopped the run
  std::string smallest_divisor;  // the guarded divisor nearest zero for its scale (its value at
  double divisor_value = 0;      // the start) at the last recorded instant (empty name where the
  double divisor_start = 0;      // law guards none), there and at the start
};

// Which of the guarded divisors is nearest zero for its scale: the smallest |last| / |start|
// (|start| at least `margin`). Divisors differ in scale: det_L at 0.997 of its start while
// det_Gamma falls from 95.6 to 3.2 is det_Gamma's doing, though 3.2 > 0.997.
[[nodiscard]] Eigen::Index nearest_zero_for_scale(const Eigen::VectorXd& start, const Eigen::VectorXd& last, double margin);

// One row per recorded instant; a run that diverged ends at the last finite one.
struct Trajectory {
  std::vector<double> time;
  Eigen::MatrixXd state, input, output, linear_output, reference;  // input: as applied; reference: r_o(t)
  int guard_activations = 0;
  std::vector<long> saturated_samples;  // per input: samples at which it was at a limit
  // 3: samples (recorded instants, continuous) at which the exact law's loops lost authority to
  // the limits (law_abi.h allocated_law): u_z1 held or moved, u_z2 scaled, the input clipped
  std::vector<long> allocation_samples;
  long plant_steps = 0;                 // sampled mode: RK4 steps of the plant
  Eigen::VectorXd estimation_error;     // with an estimator: the largest |estimate - state| per entry
  std::optional<Divergence> divergence;
  double wall_seconds = 0;  // the simulation loop only
};

// A run that diverges (or whose integration fails) returns what it simulated up to there,
// with `divergence` set. Throws hofa::Error for options out of range.
[[nodiscard]] Trajectory simulate(const Law& law, Controller& controller, const LoopSettings& settings,
                                  const Eigen::VectorXd& initial_state, const SimulationOptions& options);
// The same into `out`, reusing its storage where the sizes match (runs in a loop allocate once).
void simulate(const Law& law, Controller& controller, const LoopSettings& settings,
              const Eigen::VectorXd& initial_state, const SimulationOptions& options, Trajectory& out);

// What a sweep reads of a run (one controller in one trial).
struct RunOutcome {
  bool diverged = false;
  bool finite = true;              // every recorded number finite
  std::vector<double> steady_rms;  // per output (NaN where the run diverged: it has no steady state)
  std::vector<double> saturated_fraction;  // per input (zero without limits)
  // 3: the fractions of allocation_samples (the exact law's, with u_z1; zero for the others)
  std::vector<double> authority_lost;
};
[[nodiscard]] RunOutcome outcome(const Trajectory& run, const SteadyWindow& steady = {});
// A run that simulate() refused: diverged at once.
[[nodiscard]] RunOutcome refused_outcome(const Law& law);

// Up to HOFA_LAW_LANES runs of `controller` side by side (Controller::run_lanes), run l from
// starts[l] under options[l], into outcomes[l]: to the bit outcome(simulate(...)) of that run
// alone, without its rows, or refused_outcome() where simulate() refuses its options. The
// options' kinds of effects must be the same for all (a sweep's are). Returns false, with nothing
// run, where the controller has no lanes form or the options want one run at a time
// (--continuous, an external plant).
bool simulate_lanes(const Law& law, Controller& controller, const LoopSettings& settings,
                    const std::vector<Eigen::VectorXd>& starts, const std::vector<SimulationOptions>& options,
                    std::vector<RunOutcome>& outcomes);

// The fraction of recorded instants at which each input was clipped.
[[nodiscard]] std::vector<double> saturated_fractions(const Trajectory& trajectory);
// The fraction of recorded instants at which the loops lost authority, per kind of allocation_samples.
[[nodiscard]] std::vector<double> authority_fractions(const Trajectory& trajectory);

struct OutputMetrics {
  double rms_error = 0;         // of y - r over the whole run
  double steady_rms_error = 0;  // over the steady window (the second half)
  double linear_steady_rms_error = 0;  // of y_linear - r there: what the assigned loop itself leaves
  double max_error = 0;
  double max_deviation_from_linear = 0;  // max |y - y_linear|
  // max |y - y_design|, the same loop flown on the design model, where the plant was another
  // (the spec's plant: section); NaN otherwise
  double max_deviation_from_design = std::numeric_limits<double>::quiet_NaN();
};

[[nodiscard]] std::vector<OutputMetrics> output_metrics(const Trajectory& trajectory, const SteadyWindow& steady = {});

}  // namespace hofa
