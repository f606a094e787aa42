// The derivation report `<model>.md` that `hofa derive` writes beside the sources: method,
// Q and P, every condition checked, the model, psi, zeta and the laws as LaTeX math, the
// singular set and the operation counts; readable on a code-hosting site.
#pragma once

#include <string>
#include <vector>

#include "codegen/emit_controller.h"
#include "method/derivation.h"

namespace hofa {

[[nodiscard]] std::string derivation_report(const Derivation& derivation, const std::string& spec_name,
                                            const std::vector<EmittedFunction>& functions);

}  // namespace hofa
