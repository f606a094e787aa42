// spec file -> Spec -> Model -> Derivation -> Emission, in one place for the CLI, the
// tests and the benchmarks; and the atomic writing of the generated files.
#pragma once

#include <string>

#include "derivation.h"
#include "emit_controller.h"
#include "model.h"
#include "spec.h"

namespace hofa {

struct Pipeline {
  explicit Pipeline(const std::string& spec_path, const EmitOptions& options = {});
  explicit Pipeline(Spec spec, const EmitOptions& options = {});
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  Spec spec;
  Model model;
  Derivation derivation;  // refers to model
  Emission emission;
};

// Writes the files into `directory`/<model>/ atomically: all of them appear, replacing the
// previous ones, or (on any failure) the directory is left exactly as it was.
void write_generated(const std::string& directory, const std::string& model_name, const Emission& emission);

// The `hofa check` report: method, Q, P, the conditions checked, psi, zeta and the laws.
[[nodiscard]] std::string derivation_summary(const Pipeline& pipeline);

}  // namespace hofa
