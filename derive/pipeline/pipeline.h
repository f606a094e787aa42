// spec file -> Spec -> Model -> Derivation -> Emission, in one place for the CLI, the
// tests and the benchmarks; and the atomic writing of the generated files.
#pragma once

#include <optional>
#include <string>

#include "codegen/emit_controller.h"
#include "method/derivation.h"
#include "model/model.h"
#include "model/mission.h"
#include "model/reference_paths.h"
#include "model/observer.h"
#include "spec/spec.h"
#include "symbolic/budget.h"

namespace hofa {

// What the pipeline throws when GiNaC or the standard library fails where no check of hofa's
// placed the problem: still a clean error for the user, but a finding for the fuzzer and the
// tests (each such case deserves a positioned message).
class UnplacedFailure : public Error {
 public:
  using Error::Error;
};

// Every stage runs under the budget `limits` (budget.h). Throws hofa::Error: at the spec's
// place where one is to blame, else naming the spec and the stage.
struct Pipeline {
  explicit Pipeline(const std::string& spec_path, const EmitOptions& options = {}, const BudgetLimits& limits = {});
  explicit Pipeline(Spec spec, const EmitOptions& options = {}, const BudgetLimits& limits = {});
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  Spec spec;
  Model model;
  Derivation derivation;  // refers to model
  std::optional<ObserverDesign> observer;  // the spec's `observer:`
  std::optional<Model> disturbed_model;    // with the observer's disturbances (with_disturbances)
  std::optional<Derivation> rejecting;     // refers to disturbed_model: the rejecting law's
  std::optional<Mission> mission;          // the spec's `mission:`, its paths for the law's outputs
  ReferencePaths reference_paths;          // the mission's and the CSV references', per output (empty: none)
  Emission emission;
  double derivation_seconds = 0;  // what the budget measured
  std::size_t peak_nodes = 0;
};

// Writes the files into `directory`/<model>/ atomically: all of them appear, replacing the
// previous ones, or (on any failure) the directory is left exactly as it was. Only a directory
// that holds nothing but the files hofa derive writes (none of them the spec at `spec_path`) is
// replaced: anything else at `directory`/<model> is refused with a hofa::Error. Returns "", or
// where the previous output was kept because a file hofa did not write appeared in it meanwhile.
std::string write_generated(const std::string& directory, const std::string& model_name, const Emission& emission,
                            const std::string& spec_path);

// The `hofa check` report: method, Q, P, the conditions checked, psi, zeta and the laws.
[[nodiscard]] std::string derivation_summary(const Pipeline& pipeline);

}  // namespace hofa
