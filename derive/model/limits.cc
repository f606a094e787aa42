#include "model/limits.h"

#include <hofa/error.h>

#include <algorithm>
#include <sstream>

#include "model/observer.h"
#include "spec/expression_parser.h"

namespace hofa {

std::vector<std::optional<InputLimit>> read_input_limits(const Spec& spec, const Model& model) {
  std::vector<std::optional<InputLimit>> limits;
  if (spec.limits.empty()) return limits;
  limits.resize(model.input_names.size());
  const std::string context = "in a limit (limits may use the parameters)";
  Vocabulary vocabulary;
  vocabulary.context = context;
  for (const Parameter& p : model.parameters) vocabulary.add(p.name, {p.symbol});
  for (const Spec::Limit& limit : spec.limits) {
    const auto i = static_cast<std::size_t>(
        std::find(model.input_names.begin(), model.input_names.end(), limit.input.text) - model.input_names.begin());
    InputLimit& bounds = limits[i].emplace();
    bounds.lower = parse_expression(limit.lower.text, limit.lower.where, vocabulary);
    bounds.upper = parse_expression(limit.upper.text, limit.upper.where, vocabulary);
    bounds.lower_value = constant_at_spec_values(model, limit.lower, "a limit", context);
    bounds.upper_value = constant_at_spec_values(model, limit.upper, "a limit", context);
    if (!(bounds.lower_value <= bounds.upper_value)) {
      std::ostringstream text;
      text << "the lower limit of '" << limit.input.text << "' (" << bounds.lower_value << ") lies above its upper one ("
           << bounds.upper_value << ")";
      throw Error(limit.lower.where, text.str());
    }
  }
  return limits;
}

}  // namespace hofa
