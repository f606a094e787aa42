// The spec's `envelope:` (docs/spec.md): where a run may go, per state entry a range at the
// spec's parameter values; a run that leaves it ends as a failure (`hofa sim`, `hofa sweep`).
// Not part of the law.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "model/model.h"
#include "spec/spec.h"

namespace hofa {

// Per state entry (Model::state_names()'s order), its [lower, upper] (none where the spec bounds
// that entry not); empty where the spec has no `envelope:`. Throws hofa::Error at a name that is
// not a state entry, at a bound that is not a finite constant of the parameters, or at a lower
// bound above its upper one.
[[nodiscard]] std::vector<std::optional<std::pair<double, double>>> read_envelope(const Spec& spec, const Model& model);

}  // namespace hofa
