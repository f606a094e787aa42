// libFuzzer target for the spec reader and the derivation front end: any bytes must end in a
// derived model or a hofa::Error, never a crash, a sanitizer report or a hang.
//
// Findings (each an abort() with a message, or an exception that escapes):
//   - hofa::UnplacedFailure: GiNaC or the standard library failed where no check of hofa's
//     placed the problem (pipeline.h);
//   - any exception other than a hofa::Error, from the pipeline or from reading the spec's
//     run-time values below;
//   - a derived model that feeds the run time a non-finite value: a default parameter, a gain,
//     a numeric literal of the emitted header, an initial value (read as `hofa sim` reads it),
//     or a reference jet at t = 0 (where every run starts). HOFA_FUZZ_REFERENCES=0 turns the
//     reference check off.
// The derivation runs under a small budget (5 s, 50,000 nodes), so that an expensive spec ends
// in a hofa::BudgetExceeded instead of a libFuzzer timeout.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "canonical_order.h"
#include "code_block.h"
#include "design.h"
#include "expression_parser.h"
#include "pipeline.h"

namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "\nFINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

bool finite(const GiNaC::ex& value) {
  if (!GiNaC::is_a<GiNaC::numeric>(value)) return false;
  const GiNaC::numeric& x = GiNaC::ex_to<GiNaC::numeric>(value);
  return x.is_real() && std::isfinite(x.to_double());
}

// The spec's `simulation.initial`, read exactly as derive/sim_command.cc's initial_state()
// reads it: hofa::Errors are the spec's fault (clean); a value that passes its checks must be
// a finite double.
void check_initial_values(const hofa::Pipeline& pipeline) {
  const auto names = pipeline.model.state_names();
  hofa::Vocabulary constants;
  constants.context = "in an initial value";
  for (const auto& initial : pipeline.spec.simulation.initial) {
    if (std::find(names.begin(), names.end(), initial.name.text) == names.end()) continue;  // an Error in hofa sim
    const GiNaC::ex value =
        GiNaC::evalf(hofa::parse_expression(initial.value.text, initial.value.where, constants));
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real()) continue;  // an Error
    const double x = GiNaC::ex_to<GiNaC::numeric>(value).to_double();
    if (!std::isfinite(x)) {
      finding("initial value '" + initial.value.text + "' of '" + initial.name.text +
              "' passes hofa sim's checks but is not a finite double");
    }
  }
}

// Every default parameter and gain as a double, finite.
void check_defaults(const hofa::Pipeline& pipeline) {
  for (const auto& p : pipeline.model.parameters) {
    if (!std::isfinite(p.value.to_double())) finding("default of parameter '" + p.name + "' is not finite");
  }
  for (const auto& loop : pipeline.derivation.loops)
    for (const auto* family : {&loop.characteristic, &loop.numerator})
      for (const auto& c : *family)
        if (!std::isfinite(c.to_double())) finding("a gain of output '" + loop.output + "' is not finite");
}

// r_o^(k)(0) for every jet the laws read: the emitted reference_jets(0.0) must give numbers.
void check_references(const hofa::Pipeline& pipeline) {
  static const bool enabled = [] {
    const char* e = std::getenv("HOFA_FUZZ_REFERENCES");
    return e == nullptr || std::string(e) != "0";
  }();
  if (!enabled) return;
  const GiNaC::symbol& t = hofa::time_symbol();
  for (const auto& loop : pipeline.derivation.loops) {
    GiNaC::ex jet = loop.reference;
    for (int k = 0; k < pipeline.derivation.reference_jets; ++k) {
      bool ok = false;
      try {
        ok = finite(GiNaC::evalf(jet.subs(t == 0)));
      } catch (const std::exception&) {  // GiNaC's pole at t = 0: the C++ gives Inf or NaN there
      }
      if (!ok) {
        finding("reference jet " + hofa::jet_name(loop.output + "_ref", k) + " = " + hofa::to_text(jet) +
                " is not finite at t = 0");
      }
      jet = jet.diff(t);
    }
  }
}

// Each numeric literal of the header (outside comments and strings) a finite double, and no
// identifier that spells a non-finite value unless it is one of the spec's names.
void check_header(const hofa::Pipeline& pipeline) {
  const std::string& h = pipeline.emission.files.at(0).content;
  std::set<std::string> names{pipeline.spec.name.text, hofa::cpp_identifier(pipeline.spec.name.text)};
  for (const auto* list : {&pipeline.spec.coordinates, &pipeline.spec.inputs})
    for (const auto& n : *list) names.insert(n.text);
  for (const auto& p : pipeline.spec.parameters) names.insert(p.name.text);
  static const std::set<std::string> non_finite{"inf", "nan", "INF", "NAN", "Inf", "NaN", "INFINITY", "HUGE_VAL",
                                                "infinity", "quiet_NaN", "signaling_NaN"};
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::size_t i = 0;
  while (i < h.size()) {
    const char c = h[i];
    if (c == '/' && i + 1 < h.size() && h[i + 1] == '/') {
      i = h.find('\n', i);
      if (i == std::string::npos) break;
    } else if (c == '"') {
      ++i;
      while (i < h.size() && h[i] != '"') i += (h[i] == '\\') ? 2 : 1;
      ++i;
    } else if (c == 'R' && h.compare(i, 2, "R\"") == 0) {  // raw string R"d(...)d"
      const std::size_t open = h.find('(', i);
      const std::string close = ")" + h.substr(i + 2, open - i - 2) + "\"";
      i = h.find(close, open);
      if (i == std::string::npos) break;
      i += close.size();
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < h.size() && std::isdigit(static_cast<unsigned char>(h[i + 1])))) {
      std::size_t j = i;
      while (j < h.size() && (word(h[j]) || h[j] == '.' ||
                              ((h[j] == '+' || h[j] == '-') && (h[j - 1] == 'e' || h[j - 1] == 'E')))) {
        ++j;
      }
      const std::string literal = h.substr(i, j - i);
      if (!std::isfinite(std::strtod(literal.c_str(), nullptr))) {
        finding("the emitted header has the non-finite literal '" + literal + "'");
      }
      i = j;
    } else if (word(c)) {
      std::size_t j = i;
      while (j < h.size() && word(h[j])) ++j;
      const std::string id = h.substr(i, j - i);
      if (non_finite.count(id) && !names.count(id)) {
        finding("the emitted header spells a non-finite value: '" + id + "' at offset " + std::to_string(i));
      }
      i = j;
    } else {
      ++i;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // specs are small; keep each run fast
  try {
    const hofa::Pipeline pipeline(hofa::parse_spec(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml"),
                                  {}, hofa::BudgetLimits{5.0, 50000});
    check_defaults(pipeline);
    check_header(pipeline);
    check_references(pipeline);
    check_initial_values(pipeline);
  } catch (const hofa::UnplacedFailure& e) {
    finding(std::string("hofa::UnplacedFailure: ") + e.what());
  } catch (const hofa::Error&) {
  }
  return 0;
}
