#include "symbolic/code_block.h"


#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <hofa/error.h>

#include "symbolic/budget.h"

namespace hofa {
namespace {

using GiNaC::ex;

bool is_atom(const ex& e) {
  return GiNaC::is_exactly_a<GiNaC::symbol>(e) || GiNaC::is_exactly_a<GiNaC::numeric>(e) || GiNaC::is_a<GiNaC::constant>(e);
}

bool is_integer_power(const ex& e) {
  return GiNaC::is_exactly_a<GiNaC::power>(e) && GiNaC::is_exactly_a<GiNaC::numeric>(e.op(1)) &&
         GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_integer();
}

// The functions a law may call: GiNaC's names, which are C's (abs is fabs there).
const std::set<std::string>& math_functions() {
  static const std::set<std::string> names = {"sin",  "cos",  "tan",  "asin", "acos",  "atan",  "atan2", "sinh",
                                              "cosh", "tanh", "exp",  "log",  "abs",   "sqrt",  "pow",   "expm1",
                                              "fmin", "fmax", "hofa_smoothstep"};
  return names;
}

// "(-x)" for the negation of a printed value.
std::string negated(const std::string& text) { return "(-" + text + ")"; }

}  // namespace

std::string Dialect::function(const std::string& name) const {
  if (!math_functions().count(name)) throw std::logic_error("CodeBlock: no code for function " + name);
  const bool sine = name == "sin" || name == "cos";  // hofa/sine.h's in double, the same in every target
  if (name == "hofa_smoothstep") {  // hofa/smoothstep.h's, embedded at global scope: references only, never lanes
    if (lanes) throw std::logic_error("CodeBlock: smoothstep in a lane form");
    return c && single ? "hofa_smoothstepf" : "hofa_smoothstep";
  }
  if (!c) return (lanes || sine ? "detail::" : "std::") + name;
  if (sine && !single) return "hofa_" + name;
  const std::string base = name == "abs" ? "fabs" : name;
  return single ? base + "f" : base;
}

namespace {

// The shortest text that reads back as `value` (a double or a float), with a point or an
// exponent so that C reads it as a floating literal.
template <typename Real>
std::string shortest_literal(Real value, const char* type) {
  if (!std::isfinite(value)) throw Error({}, std::string("a constant of the derived law does not fit a ") + type);
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

std::string Dialect::literal(double value) const {
  // Below the normal floats a constant would be 0 or a subnormal (fewer digits, or flushed to 0
  // where the target runs with flush-to-zero): another number, refused as an infinite one is.
  if (single && value != 0 && std::abs(value) < std::numeric_limits<float>::min()) {
    throw Error({}, "a constant of the derived law does not fit a float");
  }
  return single ? shortest_literal(static_cast<float>(value), "float") + "f" : double_literal(value);
}

std::string double_literal(double value) { return shortest_literal(value, "double"); }

std::string cpp_identifier(const std::string& name) {
  static const std::set<std::string> keywords = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
      "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept", "const", "consteval", "constexpr",
      "constinit", "const_cast", "continue", "co_await", "co_return", "co_yield", "decltype", "default", "delete",
      "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
      "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
      "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct",
      "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename",
      "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
      "std", "Eigen", "hofa", "detail"};
  return keywords.count(name) ? name + "_" : name;
}

// GiNaC stores a sum that is a factor of a product with its sign chosen by hash order:
// (a - b) c in one run, -(b - a) c in the next. A sum is printed in its canonical sign
// (CanonicalOrder::sign) and its uses make up for it.
int CodeBlock::sign_of(const ex& e) { return order_.sign(e); }

// sign_of(e) * e: a sum and its negative are one subexpression.
ex CodeBlock::canonical(const ex& e) {
  if (sign_of(e) > 0) return e;
  if (const auto found = negated_.find(e); found != negated_.end()) return found->second;
  ex sum = 0;
  for (std::size_t i = 0; i < e.nops(); ++i) sum -= e.op(i);
  return negated_.emplace(e, sum).first->second;
}

void CodeBlock::count(const ex& e) {
  Budget::tick();
  if (!cse_) return;
  const ex c = canonical(e);
  if (available_.count(c) || is_atom(c)) return;
  if (++uses_[c] > 1) return;
  for (std::size_t i = 0; i < c.nops(); ++i) count(c.op(i));
}

// The text of one expression of a block, after the block's count(): inline when used once,
// else through its temporary.
std::string CodeBlock::root(const ex& e) {
  const ex c = canonical(e);
  if (available_.count(c) || is_atom(c) || uses_[c] >= 2) return value(e);
  // A negatively signed sum is printed as itself, not as -(its canonical form).
  const Printed p = print(e, sign_of(e) < 0);
  operations_ += p.operations;
  return p.text;
}

std::vector<std::string> CodeBlock::compute(const std::vector<ex>& expressions) {
  uses_.clear();
  for (const ex& e : expressions) count(e);
  std::vector<std::string> texts;
  for (const ex& e : expressions) texts.push_back(root(e));
  return texts;
}

void CodeBlock::define_in_order(const std::vector<std::string>& names, const std::vector<ex>& symbols,
                                const std::vector<ex>& values, const std::vector<ex>& later) {
  uses_.clear();
  for (const ex& e : values) count(e);
  for (const ex& e : later) count(e);
  for (std::size_t i = 0; i < values.size(); ++i) {
    text_ += "  const " + dialect_.real() + " " + names[i] + " = " + root(values[i]) + ";\n";
    bind(symbols[i], names[i]);
  }
}

void CodeBlock::define(const std::string& name, const ex& e) {
  text_ += "  const " + dialect_.real() + " " + name + " = " + value(e) + ";\n";
  available_[canonical(e)] = {name, sign_of(e)};
}

void CodeBlock::line(const std::string& code, int operations) {
  text_ += "  " + code + "\n";
  operations_ += operations;
}

std::string CodeBlock::value(const ex& e) {
  if (sign_of(e) < 0 && inline_sum(e)) {  // -(a - b) as (-a + b)
    const Printed p = print(canonical(e), true);
    operations_ += p.operations;
    return "(" + p.text + ")";
  }
  const std::string text = use(e);
  if (sign_of(e) > 0) return text;
  ++operations_;
  return negated(text);
}

std::string CodeBlock::use(const ex& e) {
  const ex c = canonical(e);
  if (const auto found = available_.find(c); found != available_.end()) {
    if (found->second.sign > 0) return found->second.name;
    ++operations_;
    return negated(found->second.name);
  }
  if (const auto found = declared_.find(e); found != declared_.end()) {
    const Declared d = found->second;
    declared_.erase(found);
    text_ += "  const " + dialect_.real() + " " + d.name + " = " + d.source + ";\n";
    operations_ += d.operations;
    available_[e] = {d.name, 1};
    return d.name;
  }
  if (GiNaC::is_exactly_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& x = GiNaC::ex_to<GiNaC::numeric>(e);
    if (!x.is_real()) throw std::logic_error("CodeBlock: complex constant");
    const std::string literal = dialect_.literal(x.to_double());
    return x.is_negative() ? "(" + literal + ")" : literal;
  }
  if (GiNaC::is_a<GiNaC::constant>(e)) return dialect_.literal(GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e)).to_double());
  if (GiNaC::is_exactly_a<GiNaC::symbol>(e)) {
    throw std::logic_error("CodeBlock: unbound symbol " + GiNaC::ex_to<GiNaC::symbol>(e).get_name());
  }
  const Printed p = print(c);
  operations_ += p.operations;
  if (uses_[c] >= 2) {
    const std::string name = "cse_" + std::to_string(next_temporary_++);
    text_ += "  const " + dialect_.real() + " " + name + " = " + p.text + ";\n";
    available_[c] = {name, 1};
    return name;
  }
  return p.is_sum ? "(" + p.text + ")" : p.text;
}

bool CodeBlock::inline_sum(const ex& e) {
  if (!GiNaC::is_exactly_a<GiNaC::add>(e)) return false;
  const ex c = canonical(e);
  if (available_.count(c)) return false;
  const auto found = uses_.find(c);
  return found == uses_.end() || found->second < 2;
}

std::string CodeBlock::factor_text(const ex& e) {
  const std::string text = use(e);
  return (!text.empty() && text[0] == '-') ? "(" + text + ")" : text;
}

// base * base * ... (exponent factors) of the canonical-signed base; a compound base is
// computed once first. (Its sign relative to base^exponent: sign_of(base) if exponent is odd.)
std::string CodeBlock::repeated(const ex& base, long exponent, int* operations) {
  std::string b;
  if (exponent >= 2 && !is_atom(base) && !available_.count(canonical(base))) {
    const std::string name = "cse_" + std::to_string(next_temporary_++);
    const std::string text = use(base);  // canonical
    text_ += "  const " + dialect_.real() + " " + name + " = " + text + ";\n";
    available_[canonical(base)] = {name, 1};
    b = name;
  } else {
    b = factor_text(base);
  }
  std::string text = b;
  for (long i = 1; i < exponent; ++i) text += " * " + b;
  *operations += static_cast<int>(exponent - 1);
  return text;
}

// The factors of a product (or of one factor): numbers into the coefficient, negative integer
// powers below the line, the rest above.
CodeBlock::Factors CodeBlock::factors_of(const ex& e) {
  Factors factors;
  const std::vector<ex> operands = GiNaC::is_exactly_a<GiNaC::mul>(e) ? order_.operands(e) : std::vector<ex>{e};
  for (const ex& f : operands) {
    if (GiNaC::is_exactly_a<GiNaC::numeric>(f)) {
      factors.coefficient *= GiNaC::ex_to<GiNaC::numeric>(f);
    } else if (is_integer_power(f) && GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_negative()) {
      factors.denominator.push_back({f.op(0), -GiNaC::ex_to<GiNaC::numeric>(f.op(1)).to_long()});
    } else if (is_integer_power(f) && (f.is_equal(e) || GiNaC::is_exactly_a<GiNaC::add>(f.op(0)) || uses_[canonical(f)] < 2)) {
      // written out as a product; a shared power of a non-sum stays one temporary instead
      factors.numerator.push_back({f.op(0), GiNaC::ex_to<GiNaC::numeric>(f.op(1)).to_long()});
    } else {
      factors.numerator.push_back({f, 1});
    }
  }
  return factors;
}

std::string CodeBlock::power_text(const Power& power, int* operations) {
  if (power.exponent == 1) return factor_text(power.base);
  return repeated(power.base, power.exponent, operations);
}

// The product e, negated if `negate`; *negative gets the sign its text needs in front. If that
// sign would be written as a leading minus (`leading`) and the first factor is a sum written
// out in place, the sum's terms take the minus instead: (a - b) * c, not -(-a + b) * c.
CodeBlock::Printed CodeBlock::print_product(const ex& e, bool negate, bool leading, bool* negative) {
  const Factors factors = factors_of(e);
  const auto& numerator = factors.numerator;
  const auto& denominator = factors.denominator;
  Printed p;
  const int before = operations_;
  // The sign of the text: the coefficient's and that of each odd power of a sum printed in
  // its canonical sign.
  int sign = (factors.coefficient.is_negative() != negate) ? -1 : 1;
  for (const auto* items : {&numerator, &denominator})
    for (const Power& item : *items)
      if (sign_of(item.base) < 0 && item.exponent % 2 != 0) sign = -sign;
  const GiNaC::numeric magnitude = GiNaC::abs(factors.coefficient);
  const bool absorb = leading && sign < 0 && magnitude == 1 && !numerator.empty() && numerator[0].exponent == 1 &&
                      inline_sum(numerator[0].base);
  if (absorb) sign = 1;
  std::vector<std::string> parts;
  if (magnitude != 1 || numerator.empty()) parts.push_back(dialect_.literal(magnitude.to_double()));
  for (std::size_t i = 0; i < numerator.size(); ++i) {
    if (i == 0 && absorb) {
      const Printed first = print(canonical(numerator[0].base), true);
      operations_ += first.operations;
      parts.push_back("(" + first.text + ")");
    } else {
      parts.push_back(power_text(numerator[i], &p.operations));
    }
  }
  for (std::size_t i = 0; i < parts.size(); ++i) p.text += (i ? " * " : "") + parts[i];
  p.operations += static_cast<int>(parts.size()) - 1;
  if (!denominator.empty()) {
    std::string below;
    for (std::size_t i = 0; i < denominator.size(); ++i) below += (i ? " * " : "") + power_text(denominator[i], &p.operations);
    const bool compound = below.find_first_of("*/ ") != std::string::npos;
    p.text += " / " + (compound ? "(" + below + ")" : below);
    p.operations += static_cast<int>(denominator.size());
  }
  *negative = sign < 0;
  // Operations of factors emitted inline were added to operations_ by use(); move them here.
  p.operations += operations_ - before;
  operations_ = before;
  return p;
}

// A sum's terms in the canonical order, each with its sign (all flipped if `negate`).
CodeBlock::Printed CodeBlock::print_sum(const ex& e, bool negate) {
  Printed p;
  p.is_sum = true;
  const bool flip = (sign_of(e) < 0) != negate;
  const std::vector<ex> terms = order_.operands(e, sign_of(e));
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const ex& term = terms[i];
    bool negative = false;
    std::string text;
    if (GiNaC::is_exactly_a<GiNaC::mul>(term) || GiNaC::is_exactly_a<GiNaC::numeric>(term) || is_integer_power(term)) {
      const Printed t = print_product(term, flip, i == 0, &negative);
      text = t.text;
      p.operations += t.operations;
    } else {
      text = value(term);
      negative = flip;
    }
    if (i == 0) {
      p.text = negative ? "-" + text : text;
      if (negative) ++p.operations;
    } else {
      p.text += (negative ? " - " : " + ") + text;
      ++p.operations;
    }
  }
  return p;
}

CodeBlock::Printed CodeBlock::print_power(const ex& e) {
  const ex& base = e.op(0);
  const ex& exponent = e.op(1);
  const GiNaC::numeric* k = GiNaC::is_exactly_a<GiNaC::numeric>(exponent) ? &GiNaC::ex_to<GiNaC::numeric>(exponent) : nullptr;
  const std::string sqrt = dialect_.function("sqrt");
  if (k && *k == GiNaC::numeric(1, 2)) return {sqrt + "(" + value(base) + ")", 1};
  if (k && *k == GiNaC::numeric(-1, 2)) return {dialect_.literal(1.0) + " / " + sqrt + "(" + value(base) + ")", 2};
  return {dialect_.function("pow") + "(" + value(base) + ", " + value(exponent) + ")", 1};
}

CodeBlock::Printed CodeBlock::print_function(const ex& e) {
  const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
  Printed p{dialect_.function(name) + "(", 1};
  for (std::size_t i = 0; i < e.nops(); ++i) p.text += (i ? ", " : "") + value(e.op(i));
  p.text += ")";
  return p;
}

// The text of e, canonically signed: sign_of(e) * e, or -sign_of(e) * e if `negate` (a sum's
// terms with their signs flipped, in the same order).
CodeBlock::Printed CodeBlock::print(const ex& e, bool negate) {
  Printed p;
  const int before = operations_;
  if (GiNaC::is_exactly_a<GiNaC::add>(e)) {
    p = print_sum(e, negate);
  } else if (GiNaC::is_exactly_a<GiNaC::mul>(e) || is_integer_power(e)) {
    bool negative = false;
    const Printed t = print_product(e, negate, true, &negative);
    p.text = negative ? "-" + t.text : t.text;
    p.operations += t.operations + (negative ? 1 : 0);
  } else if (GiNaC::is_exactly_a<GiNaC::power>(e)) {
    p = print_power(e);
  } else if (GiNaC::is_a<GiNaC::function>(e)) {
    p = print_function(e);
  } else {
    p.text = use(e);
  }
  p.operations += operations_ - before;
  operations_ = before;
  return p;
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

}  // namespace hofa
