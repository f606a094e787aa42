// The spec's values and names and the index families, which both targets print.
#include "codegen/emitter.h"

#include <algorithm>

namespace hofa::codegen {

// Values as literals of the target's real type.
std::vector<std::string> Tables::literals(const std::vector<double>& values) const {
  std::vector<std::string> texts;
  for (const double x : values) texts.push_back(dialect_.literal(x));
  return texts;
}

std::vector<Tables::IndexFamily> Tables::index_families() const {
  const SpecValues v = spec_values();
  const int n = model_.n();
  std::vector<IndexFamily> families;
  const auto listed = [&](const std::string& family, const std::string& array, const std::vector<std::string>& names) {
    IndexFamily f{family, array, {}};
    for (std::size_t i = 0; i < names.size(); ++i) f.entries.emplace_back(capitals(names[i]), static_cast<int>(i));
    families.push_back(f);
  };
  listed("PARAMETER", "parameters[], in the spec's order", v.parameter_names);
  IndexFamily state{"STATE", "state[]: q, q', ...", {}};
  for (int k = 0; k < m(); ++k)
    for (int i = 0; i < n; ++i) state.entries.emplace_back(capitals(model_.coordinate_names[static_cast<std::size_t>(i)], k), k * n + i);
  families.push_back(state);
  listed("INPUT", "input[]", model_.input_names);
  listed("OUTPUT", "the controlled outputs o (the rows of reference)", v.output_names);
  IndexFamily reference{"REFERENCE", "reference[]: r_o^(k) at o + k outputs", {}};
  for (int k = 0; k < d_.reference_jets; ++k)
    for (int o = 0; o < outputs(); ++o) reference.entries.emplace_back(capitals(v.output_names[static_cast<std::size_t>(o)], k), o + k * outputs());
  families.push_back(reference);
  IndexFamily integral{"INTEGRAL", "reference[]: xi_o = int (y_o - r_o) dt after the jets (integral action)", {}};
  for (int o = 0; o < outputs(); ++o) {
    if (d_.integral[static_cast<std::size_t>(o)].is_zero()) continue;
    integral.entries.emplace_back(capitals(v.output_names[static_cast<std::size_t>(o)]), o + d_.reference_jets * outputs());
  }
  families.push_back(integral);
  listed("GAIN", "gains[]", v.gain_names);
  listed("SINGULARITY", "the singular measures (singularity_measures)", v.singularity_names);
  if (observer_.design != nullptr) {
    const int jets = observer_.design->derivatives + 1;
    IndexFamily disturbance{"DISTURBANCE", "disturbances[]: each one's jets d, d', ...", {}};
    for (std::size_t j = 0; j < v.disturbance_names.size(); ++j)
      for (int k = 0; k < jets; ++k) disturbance.entries.emplace_back(capitals(v.disturbance_names[j], k), static_cast<int>(j) * jets + k);
    families.push_back(disturbance);
  }
  families.erase(std::remove_if(families.begin(), families.end(), [](const IndexFamily& f) { return f.entries.empty(); }),
                 families.end());
  return families;
}

Tables::SpecValues Tables::spec_values() const {
  const auto& p = d_.partition;
  SpecValues v;
  v.parameters = spec_parameter_values(model_);
  v.gains = spec_gain_values(d_);
  for (const auto& par : model_.parameters) v.parameter_names.push_back(par.name);
  for (const auto& loop : d_.loops) v.output_names.push_back(loop.output);
  for (std::size_t o = 0; o < d_.a.size(); ++o)
    for (const auto* family : {&d_.a[o], &d_.b[o]})
      for (const auto& g : *family) v.gain_names.push_back(g.get_name());
  for (int i = 0; i < model_.n(); ++i)
    for (int o = 0; o < outputs(); ++o) v.output_map.push_back(spec_value(p.Q(d_.output_rows[o], i)));
  for (int j = 0; j < model_.r(); ++j)
    for (int i = 0; i < model_.r(); ++i) v.input_map.push_back(spec_value(p.P(i, j)));
  for (const Singularity& s : d_.singularities) v.singularity_names.push_back(s.name);
  if (observer_.design != nullptr) {
    for (const int i : observer_.design->disturbed) v.disturbance_names.push_back(model_.coordinate_names[static_cast<std::size_t>(i)]);
  }
  return v;
}

}  // namespace hofa::codegen
