// The spec's `limits:` (docs/spec.md): each limited input's range as expressions of the
// parameters, for the C target's <model>_input_limits and control step, and at the spec's
// parameter values (what `hofa sim` applies).
#pragma once

#include <ginac/ginac.h>

#include <optional>
#include <vector>

#include "model/model.h"
#include "spec/spec.h"

namespace hofa {

struct InputLimit {
  GiNaC::ex lower, upper;               // in the parameters' symbols
  double lower_value = 0, upper_value = 0;  // at the spec's values, exactly rounded
};

// Per input, in the inputs' order (none where the spec gives that input no limit); empty where
// the spec has no `limits:`. Throws hofa::Error at a bound that is not a constant of the
// parameters, or at a lower bound above its upper one.
[[nodiscard]] std::vector<std::optional<InputLimit>> read_input_limits(const Spec& spec, const Model& model);

}  // namespace hofa
