// A run-independent order for GiNaC expressions.
//
// GiNaC orders the terms of sums and products by hash values that depend on the address-
// space layout, so the same expression prints differently from one run to the next
// (measured here: five runs, five different files). Everything hofa prints (code, messages,
// reports) orders operands by canonical_key(), built from names and numbers alone.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

namespace hofa {

class CanonicalOrder {
 public:
  // A string that identifies the value of e, independent of GiNaC's internal operand order
  // and of the sign GiNaC gives a sum inside a product ((a - b) c or -(b - a) c).
  const std::string& key(const GiNaC::ex& e);
  // The canonical sign of a sum: +1 if its first term (by key, numeric factors aside) is
  // positive, else -1; +1 for anything else. sign(e) * e is the sum's canonical form.
  int sign(const GiNaC::ex& e);
  // e's operands, a sum's terms sorted by the keys of sign * term, a product's factors by
  // their canonical keys.
  std::vector<GiNaC::ex> operands(const GiNaC::ex& e, int sign = 1);

 private:
  struct Factored {
    GiNaC::numeric coefficient = 1;
    std::vector<std::string> factors;  // canonical keys
  };
  Factored factored(const GiNaC::ex& e);
  std::string factor_key(const GiNaC::ex& factor, GiNaC::numeric* coefficient);
  std::string sum_key(const GiNaC::ex& sum, int sign);
  static std::string product_key(Factored f);

  std::map<GiNaC::ex, std::string, GiNaC::ex_is_less> keys_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> signs_;
};

// e in spec syntax (`^` for powers, primes for derivatives), deterministic across runs.
[[nodiscard]] std::string to_text(const GiNaC::ex& e);
// A matrix as [[a, b], [c, d]], each entry by to_text.
[[nodiscard]] std::string to_text(const GiNaC::matrix& M);
// Greedy factoring for emission: in each sum the factor shared by the most terms (ties by
// canonical key) is taken out, recursively: a*b + a*c + d -> a*(b + c) + d.
[[nodiscard]] GiNaC::ex factor_common(const GiNaC::ex& e);
// The LaTeX of symbols whose names do not say it (a part of a closed-loop jet, a guarded
// inverse); any other symbol's LaTeX comes from its name: theta'' -> \ddot{\theta}.
using LatexNames = std::map<GiNaC::ex, std::string, GiNaC::ex_is_less>;
// e as LaTeX math (for the derivation report), deterministic in the same way.
[[nodiscard]] std::string to_latex(const GiNaC::ex& e, const LatexNames& names = {});

}  // namespace hofa
