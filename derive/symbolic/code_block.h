// One C++ (or C) function body built from GiNaC expressions, with common-subexpression
// elimination across every expression of the body (GiNaC has none, docs/design.md §2).
//
// Symbols must be bound to C++ names before use. compute() emits `const double cse_N = ...;`
// for each subexpression used more than once and returns the C++ text of each expression.
// (The other locals of a generated function all start with a prefix of their own, s_, p_,
// r_, k_, w_, u_, alpha_, det_, inv_, ..., so that no spec name can produce a cse_N.)
// Output is byte-identical from run to run: operands are ordered by CanonicalOrder, never by
// GiNaC's internal order. Small integer powers are written as products, rationals as
// exact-to-the-last-bit double literals, each function call once per argument. A negated sum
// written out in place has its terms' signs flipped instead, in the same order: -(-a + b) is
// written a - b, the same double (IEEE negation is exact, rounding sign-symmetric) except
// where the sum cancels exactly: -(-a + a) is -0, a - a is +0 (and a NaN's sign bit may
// differ). operations() counts the arithmetic operations and calls of everything emitted (the
// `// operations: N` figure).
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

#include "symbolic/canonical_order.h"

namespace hofa {

// The language a block is written in: C++ (std::sin, double) or C99 (sin, double; or sinf,
// float, with literals 1.5f so that nothing is promoted to double).
struct Dialect {
  bool c = false;
  bool single = false;  // float (C only)
  bool lanes = false;   // C++ over detail::Lanes, trials side by side (hofa/lanes.h)
  // The type of a temporary: for lanes `auto`, a double where every operand is one (a gain, a
  // reference), lanes where any is (the state).
  [[nodiscard]] std::string real() const { return lanes ? "auto" : single ? "float" : "double"; }
  // "exp" -> "std::exp", "exp" or "expf" ("detail::exp" for lanes); "abs" -> "std::abs", "fabs" or
  // "fabsf"; "sin" -> "detail::sin", "hofa_sin" or "sinf" (hofa/sine.h's in double).
  [[nodiscard]] std::string function(const std::string& name) const;
  // A literal of the real type that reads back as the value rounded to it: "1.5" or "1.5f".
  [[nodiscard]] std::string literal(double value) const;
};

class CodeBlock {
 public:
  // Without common_subexpressions, every expression is written out in full (for measuring).
  explicit CodeBlock(bool common_subexpressions = true, Dialect dialect = {})
      : cse_(common_subexpressions), dialect_(std::move(dialect)) {}

  // Makes `e` (a symbol, or any expression already computed) available as `cpp`.
  void bind(const GiNaC::ex& e, const std::string& cpp) { available_[canonical(e)] = {cpp, sign_of(e)}; }

  // Emits the temporaries the expressions need; returns their C++ text, in order.
  [[nodiscard]] std::vector<std::string> compute(const std::vector<GiNaC::ex>& expressions);

  // Like bind(), but `const double name = source;` is emitted only if the symbol is used.
  void declare(const GiNaC::ex& symbol, const std::string& name, const std::string& source, int operations = 0) {
    declared_[symbol] = {name, source, operations};
  }
  // `const double name = e;`, after which e is available as name.
  void define(const std::string& name, const GiNaC::ex& e);
  // `const double names[i] = values[i];` in order, binding symbols[i] to names[i] after each, so
  // that later values may use earlier symbols; CSE counts across all of them and the `later`
  // expressions the block computes next (so that a subexpression they share is named once).
  void define_in_order(const std::vector<std::string>& names, const std::vector<GiNaC::ex>& symbols,
                       const std::vector<GiNaC::ex>& values, const std::vector<GiNaC::ex>& later = {});
  // A literal line of code and the operations it performs.
  void line(const std::string& code, int operations = 0);

  [[nodiscard]] int operations() const { return operations_; }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  struct Printed {
    std::string text;
    int operations = 0;
    bool is_sum = false;  // needs parentheses as a factor
  };
  void count(const GiNaC::ex& e);
  int sign_of(const GiNaC::ex& e);
  GiNaC::ex canonical(const GiNaC::ex& e);
  std::string use(const GiNaC::ex& e);    // text of sign_of(e) * e, emitting what it needs
  std::string value(const GiNaC::ex& e);  // text of e itself
  std::string root(const GiNaC::ex& e);   // text of a top-level expression of a block
  bool inline_sum(const GiNaC::ex& e);    // a sum that use() would write out in place
  Printed print(const GiNaC::ex& e, bool negate = false);
  Printed print_sum(const GiNaC::ex& e, bool negate);
  Printed print_power(const GiNaC::ex& e);
  Printed print_function(const GiNaC::ex& e);
  // A product as a coefficient over powers of bases, above and below the line.
  struct Power {
    GiNaC::ex base;
    long exponent;
  };
  struct Factors {
    GiNaC::numeric coefficient = 1;
    std::vector<Power> numerator, denominator;
  };
  Factors factors_of(const GiNaC::ex& e);
  std::string power_text(const Power& power, int* operations);
  Printed print_product(const GiNaC::ex& e, bool negate, bool leading, bool* negative);
  std::string factor_text(const GiNaC::ex& e);
  std::string repeated(const GiNaC::ex& base, long exponent, int* operations);

  struct Named {
    std::string name;
    int sign;  // name holds sign * expression
  };
  std::map<GiNaC::ex, Named, GiNaC::ex_is_less> available_;  // by canonical()
  std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less> negated_;
  struct Declared {
    std::string name, source;
    int operations;
  };
  std::map<GiNaC::ex, Declared, GiNaC::ex_is_less> declared_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> uses_;
  CanonicalOrder order_;
  bool cse_;
  Dialect dialect_;
  std::string text_;
  int operations_ = 0;
  int next_temporary_ = 0;
};

// The shortest decimal literal that reads back as the same double: 9.8, 0.5, 1296.0.
// A finite double as a C++ literal that reads back exactly. Throws hofa::Error for inf or NaN.
[[nodiscard]] std::string double_literal(double value);
// The items with `separator` between them: join({"a", "b"}, ", ") == "a, b".
[[nodiscard]] std::string join(const std::vector<std::string>& items, const std::string& separator);
// A user's name as a C++ identifier: a keyword (or a name the header itself uses) gets a
// trailing underscore, `class` -> `class_`.
[[nodiscard]] std::string cpp_identifier(const std::string& name);

}  // namespace hofa
