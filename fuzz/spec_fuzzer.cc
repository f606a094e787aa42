// libFuzzer target for the spec reader and the derivation front end: any bytes must end in a
// derived model or a hofa::Error, never a crash, a sanitizer report or a hang.
//
// Findings (each an abort() with a message, or an exception that escapes):
//   - hofa::UnplacedFailure: GiNaC or the standard library failed where no check of hofa's
//     placed the problem (pipeline.h);
//   - any exception other than a hofa::Error, from the pipeline or from reading the spec's
//     run-time values below;
//   - a derived model that feeds the run time a non-finite or a wrong value: a default
//     parameter or an initial value (read as `hofa sim` reads it) that is not finite or differs
//     from the same expression evaluated at 60 digits; a gain or a numeric literal of the
//     emitted header that is not finite; a reference jet that is not finite at t = 0 (where
//     every run starts; HOFA_FUZZ_REFERENCES=0 turns this check off).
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

#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"
#include "model/design.h"
#include "spec/expression_parser.h"
#include "pipeline/pipeline.h"

namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "\nFINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// e in double arithmetic, as the emitted C++ computes it (libm for the functions), with t at
// `t`; NaN for what the C++ could not hold (another symbol, a complex number).
double in_doubles(const GiNaC::ex& e, double t) {
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& x = GiNaC::ex_to<GiNaC::numeric>(e);
    return x.is_real() ? x.to_double() : NAN;
  }
  if (GiNaC::is_a<GiNaC::symbol>(e)) return e.is_equal(hofa::time_symbol()) ? t : NAN;
  if (GiNaC::is_a<GiNaC::constant>(e)) return GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e)).to_double();
  if (GiNaC::is_a<GiNaC::add>(e)) {
    double sum = 0;
    for (std::size_t i = 0; i < e.nops(); ++i) sum += in_doubles(e.op(i), t);
    return sum;
  }
  if (GiNaC::is_a<GiNaC::mul>(e)) {
    double product = 1;
    for (std::size_t i = 0; i < e.nops(); ++i) product *= in_doubles(e.op(i), t);
    return product;
  }
  if (GiNaC::is_a<GiNaC::power>(e)) {
    const double base = in_doubles(e.op(0), t);
    if (e.op(1).is_equal(GiNaC::numeric(1, 2))) return std::sqrt(base);
    return std::pow(base, in_doubles(e.op(1), t));
  }
  if (GiNaC::is_a<GiNaC::function>(e)) {
    const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
    const double a = in_doubles(e.op(0), t);
    if (name == "atan2") return std::atan2(a, in_doubles(e.op(1), t));
    if (name == "sin") return std::sin(a);
    if (name == "cos") return std::cos(a);
    if (name == "tan") return std::tan(a);
    if (name == "asin") return std::asin(a);
    if (name == "acos") return std::acos(a);
    if (name == "atan") return std::atan(a);
    if (name == "sinh") return std::sinh(a);
    if (name == "cosh") return std::cosh(a);
    if (name == "tanh") return std::tanh(a);
    if (name == "exp") return std::exp(a);
    if (name == "log") return std::log(a);
    if (name == "abs") return std::abs(a);
  }
  return NAN;
}

// The value hofa took for a constant of the spec (`taken`, from GiNaC's evalf at its default
// 17 digits) must be the constant's value: the same at 60 digits, and not beyond a double. CLN
// loses huge arguments silently (exp(10^64) = 1, sin(10^64) = 0 at 17 digits), and a wrong
// default parameter or initial value is silent.
void check_constant(const std::string& what, const std::string& text, double taken, const GiNaC::ex& exact) {
  char buffer[160];
  GiNaC::ex precise;
  std::string failure;
  {
    const long digits = GiNaC::Digits;
    GiNaC::Digits = 60;
    try {
      precise = GiNaC::evalf(exact);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    GiNaC::Digits = digits;
  }
  if (!failure.empty()) {
    std::snprintf(buffer, sizeof buffer, " is taken as %.17g but fails at 60 digits: ", taken);
    finding(what + " '" + text + "'" + buffer + failure);
  }
  if (!GiNaC::is_a<GiNaC::numeric>(precise) || !GiNaC::ex_to<GiNaC::numeric>(precise).is_real()) return;
  const double value = GiNaC::ex_to<GiNaC::numeric>(precise).to_double();
  const double in_c = in_doubles(exact, 0);  // what the same expression gives in C++
  if (!std::isfinite(value) || std::abs(taken - value) > 1e-9 * std::max(std::abs(taken), std::abs(value)) + 1e-300) {
    std::snprintf(buffer, sizeof buffer, " is taken as %.17g but is %.17g (60 digits; %.17g in doubles)", taken,
                  value, in_c);
    finding(what + " '" + text + "'" + buffer);
  }
}

// The spec's `simulation.initial`, read exactly as derive/cli/sim_command.cc's initial_state()
// reads it: hofa::Errors are the spec's fault (clean); a value that passes its checks must be
// a finite double, the one the expression has.
void check_initial_values(const hofa::Pipeline& pipeline) {
  const auto names = pipeline.model.state_names();
  hofa::Vocabulary constants;
  constants.context = "in an initial value";
  for (const auto& initial : pipeline.spec.simulation.initial) {
    if (std::find(names.begin(), names.end(), initial.name.text) == names.end()) continue;  // an Error in hofa sim
    const GiNaC::ex exact = hofa::parse_expression(initial.value.text, initial.value.where, constants);
    const GiNaC::ex value = GiNaC::evalf(exact);
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real()) continue;  // an Error
    const double x = GiNaC::ex_to<GiNaC::numeric>(value).to_double();
    if (!std::isfinite(x)) {
      finding("initial value '" + initial.value.text + "' of '" + initial.name.text +
              "' passes hofa sim's checks but is not a finite double");
    }
    check_constant("initial value", initial.value.text, x, exact);
  }
}

// Every default parameter and gain as a double, finite.
void check_defaults(const hofa::Pipeline& pipeline) {
  hofa::Vocabulary none;
  none.context = "in a parameter value";
  for (const auto& p : pipeline.model.parameters) {
    if (!std::isfinite(p.value.to_double())) finding("default of parameter '" + p.name + "' is not finite");
  }
  for (const auto& p : pipeline.spec.parameters) {
    const auto found = std::find_if(pipeline.model.parameters.begin(), pipeline.model.parameters.end(),
                                    [&](const hofa::Parameter& q) { return q.name == p.name.text; });
    if (found == pipeline.model.parameters.end()) continue;
    check_constant("parameter " + p.name.text, p.value.text, found->value.to_double(),
                   hofa::parse_expression(p.value.text, p.value.where, none));
  }
  for (const auto& loop : pipeline.derivation.loops)
    for (const auto* family : {&loop.characteristic, &loop.numerator})
      for (const auto& c : *family)
        if (!std::isfinite(c.to_double())) finding("a gain of output '" + loop.output + "' is not finite");
}

// r_o^(k)(0), in doubles, for every jet the laws read: the emitted reference_jets(0.0), where
// every run starts, must give numbers.
void check_references(const hofa::Pipeline& pipeline) {
  static const bool enabled = [] {
    const char* e = std::getenv("HOFA_FUZZ_REFERENCES");
    return e == nullptr || std::string(e) != "0";
  }();
  if (!enabled) return;
  for (const auto& loop : pipeline.derivation.loops) {
    GiNaC::ex jet = loop.reference;
    for (int k = 0; k < pipeline.derivation.reference_jets; ++k) {
      if (!std::isfinite(in_doubles(jet, 0.0))) {
        finding("reference jet " + hofa::jet_name(loop.output + "_ref", k) + " = " + hofa::to_text(jet) +
                " is not finite at t = 0");
      }
      jet = jet.diff(hofa::time_symbol());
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
    } else if (c == '/' && i + 1 < h.size() && h[i + 1] == '*') {  // the runtime's /* ... */ comments
      i = h.find("*/", i + 2);
      if (i == std::string::npos) break;
      i += 2;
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
      // The sampled loop's own NaN (a failed step's state, std::nan("")) is the runtime's text,
      // not a value of the law; a spec's name can never be qualified by std::.
      const bool runtime_nan = id == "nan" && i >= 5 && h.compare(i - 5, 5, "std::") == 0;
      if (non_finite.count(id) && !names.count(id) && !runtime_nan) {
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
