// The plant a run flies in place of the model its law was derived on (docs/spec.md "The flown plant"):
// the spec's `plant:` section, and any `--disturbance` that reads the state. Its state is the
// model's (q, q', ..., q^(m-1), coordinates fastest) and after it the plant's own: a lagged
// input's actuator each (in input order), then the section's `states:`. Over each hold, the
// input held, the whole is integrated by Dormand-Prince 5(4) to 1e-12; the run sees the model's
// part. A section of lags alone (the model's dynamics, no state of its own, no disturbance of the
// state) is the model with its inputs lagged, which the loop flies itself (input_lags()). The
// derivation is unchanged: this is the world the law meets.
#pragma once

#include <hofa/simulation.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/conditions.h"
#include "pipeline/pipeline.h"

namespace hofa {

class CompiledExpression;

class FlownPlant final : public ExternalPlant {
 public:
  // The expressions' values are, in order: t, the model's state, each input as it reaches the
  // plant's dynamics (its lag's actuator where the input is lagged, else the command), the extra
  // states, the model's parameters (the run's).
  struct Parts {
    int coordinates = 0, order = 0;
    // Of the parameters alone: per input its lag's time constant (null: none; 0 or below at a
    // run's parameters: none), per extra state its value at the start.
    std::vector<std::shared_ptr<const CompiledExpression>> lag, initial;
    std::vector<std::shared_ptr<const CompiledExpression>> accelerations;                 // q_i^(m), per coordinate
    std::vector<std::shared_ptr<const CompiledExpression>> derivatives;                   // per extra state
    std::vector<std::pair<int, std::shared_ptr<const CompiledExpression>>> disturbances;  // added to q_i^(m)
    std::function<void(double t, double* accelerations)> disturbance;  // of t only (the effects'), if any
    bool lags_only = false;  // the model's dynamics with lags: the loop flies it (input_lags())
  };
  FlownPlant(std::shared_ptr<const Parts> parts, const Eigen::VectorXd& parameters);

  [[nodiscard]] std::shared_ptr<ExternalPlant> for_run(const Eigen::VectorXd& values) const override;
  [[nodiscard]] Eigen::VectorXd input_lags() const override;
  void advance(const double* input, double h, double* state) override;
  [[nodiscard]] std::string description(double h) const override;

 private:
  std::shared_ptr<const Parts> parts_;
  Eigen::VectorXd parameters_;
  std::vector<double> lag_;  // per input, at the run's parameters
  std::vector<int> lagged_;  // the inputs with a lag
  std::vector<double> own_;  // the plant's own state: its lags', then its states'
  long holds_ = 0;
};

// The values of --plant NAME=VALUE (`given`) that name a parameter of the spec's plant: section,
// by name; throws hofa::Error for a value that is not a finite decimal number or a name given twice.
[[nodiscard]] std::map<std::string, double> plant_values(const Spec& spec, const std::vector<std::string>& given);

// Whether the spec's plant: section or the conditions' disturbances make the flown plant other
// than the model: a dynamics entry, an extra state, a lag other than 0, a disturbance of the state.
[[nodiscard]] bool flies_own_plant(const Pipeline& pipeline, const ConditionArguments& conditions);

// The flown plant of the spec and the conditions, at the model's parameters of the spec (a run
// takes its own, for_run) and the plant section's (after --plant NAME=VALUE of those), with the
// effects' disturbance of t `disturbance` (not taken where the section is lags alone: the loop's
// then, which flies the model with them). Throws hofa::Error at an expression that names what the
// plant has not, or that hofa cannot evaluate.
[[nodiscard]] std::shared_ptr<FlownPlant> flown_plant(const Pipeline& pipeline, const ConditionArguments& conditions,
                                                      std::function<void(double t, double* accelerations)> disturbance);

}  // namespace hofa
