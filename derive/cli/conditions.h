// The real conditions of a closed loop (docs/design.md §2 "Real conditions"), from the spec's
// `limits` and the command line: --plant NAME=VALUE, --noise [NAME=]SIGMA, --seed N, --delay S,
// --disturbance COORD=EXPR, --measure state|coordinates, --observer. Each value is checked here,
// before anything is derived or run.
#pragma once

#include <hofa/controllers.h>
#include <hofa/simulation.h>

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace hofa {

struct ConditionArguments {
  std::vector<std::string> plant;        // NAME=VALUE: a plant parameter the law does not know
  std::vector<std::string> noise;        // SIGMA (every state entry) or NAME=SIGMA
  std::uint64_t seed = 0;                // of the noise
  double delay = 0;                      // seconds, a multiple of the sample period
  std::vector<std::string> disturbance;  // COORD=EXPR: an acceleration in t on the coordinate
  std::string measure;                   // what the controller reads: "state" (unset: the same) or "coordinates" (q only)
  bool observer = false;                 // the rest estimated by the spec's observer
  double duration = 0;                   // seconds the run lasts: a disturbance must be finite over them
};

// The spec's input limits at its parameter values (+-inf for an input without), or empty
// vectors where the spec has none. Throws hofa::Error at the bound that is not a real number
// or that lies above its upper one.
void read_limits(const Pipeline& pipeline, Eigen::VectorXd& lower, Eigen::VectorXd& upper);
// The spec's envelope likewise, per state entry (+-inf for an entry without); empty vectors
// where the spec has none. Throws hofa::Error at a name that is not a state entry or a bound
// that is not a finite constant, or that lies above its upper one.
void read_envelope(const Pipeline& pipeline, Eigen::VectorXd& lower, Eigen::VectorXd& upper);

// The parameters the plant's dynamics (eq. 2) read, in the spec's order.
[[nodiscard]] std::vector<std::string> dynamics_parameters(const Model& model);

// A disturbance's expression (the text after COORD= of --disturbance, at `where`): in t and the
// state (q, q', ..., q^(m-1)), with the grammar's rules. Throws hofa::Error at a name it has not.
[[nodiscard]] GiNaC::ex parse_disturbance(const Model& model, const std::string& expression, const SourceLocation& where);
// Whether `e` reads the state (then the flown plant of flown_plant.h adds it, not the loop).
[[nodiscard]] bool reads_state(const Model& model, const GiNaC::ex& e);

// The effects of the arguments at sample rate `rate` (delay in samples), with the spec's envelope. Throws hofa::Error
// naming the option for a name that is not the model's or that is given twice, a value that is
// not a finite number, a negative sigma, a delay that is not a multiple of 1 / rate, a plant
// parameter the dynamics do not read or at which they divide by zero, or a disturbance that is
// not finite at every sample and half-step of the run.
[[nodiscard]] LoopEffects read_effects(const Pipeline& pipeline, const ConditionArguments& arguments, double rate,
                                       bool continuous);

}  // namespace hofa
