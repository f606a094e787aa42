// emit_controller(): the core (emitter.h) runs the families in the header's order and the
// target writes the files; the spec's values and its digest.
#include "codegen/emit_controller.h"

#include <cstdint>
#include <cstdio>

#include "codegen/emitter.h"

namespace hofa {
namespace codegen {

// The functions in the header's order, by family, then the target's own and its files.
Emission Emitter::run() {
  PlantFamily plant(*this);
  plant.plant();
  plant.plant_parts();
  LawFamily laws(*this);
  if (nu1() > 0) laws.leftover_law();
  laws.exact_law();
  if (n1() > 0) {
    if (!options_.c_view_only) {
      laws.psi();
      laws.zeta();
    }
    laws.paper_law();
    if (nu1() > 0) {
      if (!options_.c_view_only) JetFamily(*this).closed_loop_uz1_jets();
      laws.input_map_at();
      laws.saturated_law();
      // The C target has it where its control step limits the inputs; hofa sim's law, always.
      if (!dialect_.c || !limits_.empty() || options_.values_at_run_time) laws.allocated_law();
    }
  }
  JetFamily jets(*this);
  jets.output_jets();
  jets.singularity_measures();
  jets.reference_jets();
  ObserverFamily observer(*this);
  if (observer_.design != nullptr) observer.observer_step();
  if (observer_.rejecting != nullptr) observer.rejecting_law();
  Emission emission;
  emission.files = target()->files();
  emission.functions = functions_;
  return emission;
}

}  // namespace codegen

std::vector<double> spec_parameter_values(const Model& model) {
  std::vector<double> values;
  for (const auto& parameter : model.parameters) values.push_back(parameter.value.to_double());
  return values;
}

std::vector<double> spec_gain_values(const Derivation& derivation) { return gain_values(derivation.loops); }

std::vector<double> gain_values(const std::vector<LoopDesign>& loops) {
  std::vector<double> values;
  for (const auto& loop : loops)
    for (const auto* family : {&loop.characteristic, &loop.numerator})
      for (const auto& c : *family) values.push_back(c.to_double());
  return values;
}

std::string spec_digest(const std::string& source) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64
  for (unsigned char c : source) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

Emission emit_controller(const Derivation& derivation, const std::string& spec_name,
                         const std::string& spec_identity, const EmitOptions& options,
                         const ObserverEmission& observer, const std::vector<std::optional<InputLimit>>& limits,
                         const ReferencePaths* paths) {
  if (options.dialect.single) refuse_values_no_float_holds(*derivation.model);  // at their place, before any literal
  codegen::EmittedCode code;
  return codegen::Emitter(derivation, spec_name, spec_digest(spec_identity), options, observer, limits, paths, code).run();
}

}  // namespace hofa
