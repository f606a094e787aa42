#include "model/envelope.h"

#include <hofa/error.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/observer.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"

namespace hofa {

std::vector<std::optional<std::pair<double, double>>> read_envelope(const Spec& spec, const Model& model) {
  std::vector<std::optional<std::pair<double, double>>> envelope;
  if (spec.envelope.empty()) return envelope;
  const std::vector<std::string> names = model.state_names();
  envelope.resize(names.size());
  const std::string context = "in an envelope (bounds may use the parameters)";
  for (const Spec::Bound& bound : spec.envelope) {
    const auto found = std::find(names.begin(), names.end(), bound.entry.text);
    if (found == names.end()) {
      throw Error(bound.entry.where, "'" + bound.entry.text + "' is not a state entry (" + join(names, ", ") + ")");
    }
    const auto value = [&](const Text& text) {
      const double v = constant_at_spec_values(model, text, "an envelope bound", context);
      if (!std::isfinite(v)) throw Error(text.where, "an envelope bound must be a real number that fits a double");
      return v;
    };
    const double lower = value(bound.lower), upper = value(bound.upper);
    if (!(lower <= upper)) {
      std::ostringstream text;
      text << "the envelope's lower bound of '" << bound.entry.text << "' (" << lower << ") lies above its upper one ("
           << upper << ")";
      throw Error(bound.lower.where, text.str());
    }
    envelope[static_cast<std::size_t>(found - names.begin())] = std::pair{lower, upper};
  }
  return envelope;
}

}  // namespace hofa
