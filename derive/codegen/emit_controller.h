// C++ emission of a derived model: one header `<model>.h` that depends on the standard
// library and Eigen only. Every function is noexcept, allocates nothing, takes fixed-size
// Eigen inputs by const reference, and is preceded by `// operations: N` (after CSE).
// The C target (options.dialect.c): `<model>.h` and `<model>.c`, C99 with math.h and stddef.h
// only, in double or float, the same functions as plain functions over arrays
// (`int <model>_exact_law(const double* state, ..., double* input)`, law_abi.h's signatures).
#pragma once

#include <string>
#include <vector>

#include "method/derivation.h"
#include "model/limits.h"
#include "model/reference_paths.h"
#include "model/observer.h"
#include "symbolic/code_block.h"

namespace hofa {

struct GeneratedFile {
  std::string name;  // relative to the model's output directory
  std::string content;
};

struct EmittedFunction {
  std::string name;
  int operations = 0;
};

struct Emission {
  std::vector<GeneratedFile> files;
  std::vector<EmittedFunction> functions;
};

struct EmitOptions {
  bool common_subexpressions = true;  // off only to measure what CSE buys (benchmarks)
  std::string suffix;                 // appended to the namespace and file names
  Dialect dialect;                    // C++ (the header), or the C target's <model>.h and <model>.c
  std::string name;                   // in place of the model's in those names (empty: the model's)
  // hofa sim's law: the spec's parameter values, gains and digest are not embedded (the caller
  // passes them at run time), so that its text, the law cache's key, is the code alone.
  bool values_at_run_time = false;
  // The C target's reference_jets in a unit of its own, <name>_references.c (hofa sim's law: a
  // reference edit recompiles that unit only).
  bool references_apart = false;
  // Only the functions of law_abi.h's struct, which the runtime loads (hofa sim's law: psi, zeta
  // and closed_loop_uz1_jets, the C++ header's for reading the paper form, are left out).
  bool c_view_only = false;

  // The name of the files, the namespace and the C functions: <name or model><suffix>.
  [[nodiscard]] std::string file_name(const std::string& model) const { return (name.empty() ? model : name) + suffix; }
};

// The spec's observer, if any, and the derivation of the model with its disturbances (the
// rejecting law's), if it lists any.
struct ObserverEmission {
  const ObserverDesign* design = nullptr;
  const Derivation* rejecting = nullptr;
};

// `spec_name` is the spec's file name as the preamble shows it; `spec_identity` its
// canonical_text(), whose digest the law carries so that a loader can refuse a law built
// from another spec. `limits` (read_input_limits) go into the C target's header and its
// control step (none for hofa sim's law, whose limits come at run time); `paths` (the mission's
// and the CSV references', reference_paths.h) into reference_jets as data (none for hofa sim's
// law, which is given them at run time).
[[nodiscard]] Emission emit_controller(const Derivation& derivation, const std::string& spec_name,
                                       const std::string& spec_identity, const EmitOptions& options = {},
                                       const ObserverEmission& observer = {},
                                       const std::vector<std::optional<InputLimit>>& limits = {},
                                       const ReferencePaths* paths = nullptr);

// The spec's parameter values and its design's gains (per output: the characteristic
// a_0..a_{d-1}, then the numerator b_0..b_p), in the layouts of Parameters and Gains.
[[nodiscard]] std::vector<double> spec_parameter_values(const Model& model);
[[nodiscard]] std::vector<double> spec_gain_values(const Derivation& derivation);
// The same of any loops' designs (a run's, gain_overrides.h).
[[nodiscard]] std::vector<double> gain_values(const std::vector<LoopDesign>& loops);

// FNV-1a 64 of the bytes, as 16 hex digits.
[[nodiscard]] std::string spec_digest(const std::string& source);

}  // namespace hofa
