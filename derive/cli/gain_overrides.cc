#include "cli/gain_overrides.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "codegen/emit_controller.h"
#include "model/design.h"
#include "symbolic/code_block.h"

namespace hofa {

std::vector<double> overridden_gains(const Pipeline& pipeline, const GainOverrides& overrides, std::string* described) {
  std::vector<LoopDesign> loops = pipeline.derivation.loops;
  std::vector<std::string> outputs, given;
  for (const LoopDesign& loop : loops) outputs.push_back(loop.output);
  std::vector<bool> replaced(loops.size(), false);
  std::map<std::string, Text> shapes;  // --shape OUT=SHAPE, for --bandwidth OUT=W
  for (const std::string& text : overrides.shape) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) throw Error({"--shape", 1, 1}, "--shape needs OUTPUT=SHAPE, got '" + text + "'");
    const std::string name = text.substr(0, equals);
    if (!shapes.emplace(name, Text{text.substr(equals + 1), {"--shape", 1, static_cast<int>(equals) + 2}}).second) {
      throw Error({"--shape", 1, 1}, "the shape of '" + name + "' is given twice; give each output once");
    }
    const auto given_bandwidth = [&](const std::string& b) { return b.rfind(name + "=", 0) == 0; };
    if (std::none_of(overrides.bandwidth.begin(), overrides.bandwidth.end(), given_bandwidth)) {
      throw Error({"--shape", 1, 1}, "--shape " + name + "=... shapes the design of --bandwidth " + name + "=W; give it");
    }
  }
  const auto replace = [&](const std::string& option, const std::string& text, bool from_bandwidth) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) throw Error({option, 1, 1}, option + " needs OUTPUT=VALUE, got '" + text + "'");
    const std::string name = text.substr(0, equals), value = text.substr(equals + 1);
    const SourceLocation at_name{option, 1, 1}, where{option, 1, static_cast<int>(equals) + 2};
    const auto found = std::find(outputs.begin(), outputs.end(), name);
    if (found == outputs.end()) throw Error(at_name, "'" + name + "' is not a controlled output (" + join(outputs, ", ") + ")");
    if (std::find(given.begin(), given.end(), name) != given.end()) {
      throw Error(at_name, "the design of '" + name + "' is given twice; give each output once");
    }
    given.push_back(name);
    const std::size_t o = static_cast<std::size_t>(found - outputs.begin());
    LoopDesign& loop = loops[o];
    Spec::Control control = *std::find_if(pipeline.spec.control.begin(), pipeline.spec.control.end(),
                                          [&](const Spec::Control& c) { return c.output.text == name; });
    if (from_bandwidth) {
      char* end = nullptr;
      const double w = std::strtod(value.c_str(), &end);
      if (value.empty() || value.find_first_not_of("0123456789.eE+-") != std::string::npos || *end != '\0' ||
          !(w > 0) || !std::isfinite(w)) {
        throw Error(where, "the bandwidth of '" + name + "' must be a positive number (rad/s), got '" + value + "'");
      }
      control.bandwidth = Text{value, where};
      control.characteristic = Text{"", where};
      if (const auto shape = shapes.find(name); shape != shapes.end()) control.shape = shape->second;
    } else {
      control.characteristic = Text{value, where};
      control.bandwidth.reset();
      control.shape.reset();
    }
    LoopDesign design;
    try {
      design = read_loop_design(control, loop.degree());
    } catch (const Error& e) {  // one of the spec's, met with this design (its transfer): said with the option
      if (e.where().file == option || e.where().file == "--shape") throw;
      throw Error(where, e.message() + " (" + printable(e.where().file) + ":" + std::to_string(e.where().line) + ":" +
                             std::to_string(e.where().column) + ")");
    }
    if (design.degree() != loop.degree()) {
      throw Error(where, "the characteristic polynomial of '" + name + "' has degree " + std::to_string(design.degree()) +
                             "; the law's loop has degree " + std::to_string(loop.degree()) +
                             (loop.integral ? " (order " + std::to_string(loop.order()) + ", plus one for its integrator)" : ""));
    }
    // n = transfer * characteristic has the law's terms: the transfer is the spec's, the degree the law's
    loop.characteristic = design.characteristic;
    loop.numerator = design.numerator;
    replaced[o] = true;
  };
  for (const std::string& text : overrides.bandwidth) replace("--bandwidth", text, true);
  for (const std::string& text : overrides.characteristic) replace("--characteristic", text, false);
  if (described) {  // each replaced loop by its polynomial, whichever option and spelling gave it
    described->clear();
    for (std::size_t o = 0; o < loops.size(); ++o) {
      if (!replaced[o]) continue;
      std::string polynomial = "s^" + std::to_string(loops[o].degree());
      for (int k = loops[o].degree() - 1; k >= 0; --k) {
        std::ostringstream c;
        c << printable_coefficient(loops[o].characteristic[static_cast<std::size_t>(k)]);
        polynomial += " + " + c.str() + (k > 1 ? "*s^" + std::to_string(k) : k == 1 ? "*s" : "");
      }
      *described += (described->empty() ? "" : ", ") + loops[o].output + ": " + polynomial;
    }
  }
  return gain_values(loops);
}

}  // namespace hofa
