// `--plant mujoco` of hofa check, sim and sweep: the spec's `mujoco` section resolved against its
// MJCF model (docs/spec.md "mujoco"), and the check of the spec's dynamics against MuJoCo's.
#pragma once

#include <hofa/controllers.h>
#include <hofa/law.h>
#include <hofa/mujoco_plant.h>
#include <hofa/report.h>

#include <memory>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa {

// The spec's MJCF model with its coordinates and mixer mapped. Throws hofa::Error at the entry
// at fault: no mujoco section, an order other than 2, a file MuJoCo cannot load, a joint or an
// actuator the model lacks (listing the model's), a ball joint, a free joint without its part or
// with a part missing, a degree of freedom or an actuator left unmapped, a quantity or a control
// that is not an expression of the state, inputs, parameters, constants and quantities above.
// MuJoCo's compiler warnings go to stderr. The model is loaded within MjcfLimits
// (mujoco_plant.h), its time the derivation's `limits.seconds` (--time-limit), and so is each
// flight in it.
[[nodiscard]] std::shared_ptr<MujocoPlant> mujoco_plant(const Pipeline& pipeline, const BudgetLimits& limits);

// The random points of hofa check --plant mujoco (check_against_mujoco).
inline constexpr int kCheckPoints = 2000;

// The MJCF model's actuators as the law's allocation takes them (LoopSettings::actuators):
// where one has a ctrlrange, the mixer is affine in the inputs, the actuators are as many as the
// inputs and the partition has z1 and u_z1; else null (MuJoCo clamps, the law unaware), with
// the reason in `why` where there are ranges.
[[nodiscard]] std::shared_ptr<const ActuatorRanges> actuator_ranges(const Pipeline& pipeline,
                                                                    std::shared_ptr<const MujocoPlant> plant,
                                                                    std::string* why = nullptr);

// Where `plant` is MuJoCo's, the law allocates (settings.limiting) and the spec has no limits of
// its own: settings.actuators = actuator_ranges, so that the law allocates within their box;
// where the model has ranges that it cannot allocate within, a line on stderr says why (`say`).
void allocate_in_actuators(const Pipeline& pipeline, const std::shared_ptr<ExternalPlant>& plant, LoopSettings& settings,
                           bool say = true);

// The digest (FNV-1a 64, 16 hex digits) of the MJCF model's files' contents as read now, in order: a
// sweep's head, so that shards of other models are not merged.
[[nodiscard]] std::string mjcf_digest(const MujocoPlant& plant);

// MuJoCo steps a flight may take: at most MujocoPlant::kMaxStepsPerSample a sample, and
// kMaxStepsPerFlight in all (1e8, some minutes of MuJoCo's RK4 on a small model).
inline constexpr double kMaxStepsPerFlight = 1e8;
// hofa::Error at the spec's `model` naming the MJCF model's timestep where a run of `duration`
// seconds at `rate` Hz passes either.
void check_flight_steps(const Pipeline& pipeline, const MujocoPlant& plant, double rate, double duration);

// A run flown in the MJCF model: at each of its recorded samples each actuator's control as the
// mixer computes it from the state and the input applied (what MuJoCo held over the sample's
// hold), and per actuator the samples at which MuJoCo clamped it (MujocoPlant::actuation) into
// run.controls and run.clamped_samples; a control that is not finite is NaN.
void record_actuation(MujocoPlant& plant, Run& run);

// `hofa check --plant mujoco`: q'' = f + B u of the law (plant) against MuJoCo's forward
// dynamics at kCheckPoints random states, half near hover (every entry within [-1, 1]), half
// over the range a flight may visit (q within MujocoPlant::flight_range: angles to +-pi, a free
// joint's pitch to +-1.4; q' within +-3), and inputs (near hover the exact law's there, spread
// by half its size plus one half; far from it within +-the largest of those; or uniform within
// the limits): the largest relative difference and where it is, or hofa::Error at the mapping
// of the coordinate whose relative difference exceeds 1e-6. MuJoCo's actuator ranges are
// lifted for the comparison (MujocoPlant::accelerations): the dynamics are compared, not the clamps.
struct MujocoComparison {
  double largest = 0;              // relative difference, |spec - MuJoCo| / max(1, |MuJoCo|)
  std::string acceleration;        // where: "theta''"
  std::vector<double> state, input;  // at
  std::string text;                // hofa check's line
};
[[nodiscard]] MujocoComparison check_against_mujoco(const Pipeline& pipeline, MujocoPlant& plant, const Law& law,
                                                    const LoopSettings& settings);
// The same from the spec's file: derived and compiled as hofa sim does (load_law).
[[nodiscard]] MujocoComparison check_against_mujoco(const std::string& spec_path, const BudgetLimits& limits);

}  // namespace hofa
