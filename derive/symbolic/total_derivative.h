// The total time derivative D on a jet space (docs/design.md §2).
//
// GiNaC's diff() only takes symbols, so D is the chain rule over the symbols that carry
// time: D e = sum_s (de/ds) * D(s), where D(s) is given per symbol: the next jet
// (x -> x'), a model right-hand side (x' -> f + B u in a closed loop), or any expression
// (an auxiliary symbol standing for 1/det of a block). Symbols without an entry are
// constants (parameters, gains). A symbol marked unavailable makes D throw: it is how a
// relative-degree violation is caught instead of silently differentiating it as a constant.
#pragma once

#include <ginac/ginac.h>

#include <functional>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace hofa {

class TotalDerivative {
 public:
  // D(symbol) = derivative.
  void set(const GiNaC::symbol& symbol, const GiNaC::ex& derivative) { rules_[symbol] = derivative; }
  // D must not meet this symbol; `on_meet` is called (and must throw) if it does.
  void forbid(const GiNaC::symbol& symbol, std::function<void()> on_meet) { forbidden_[symbol] = std::move(on_meet); }

  // D e, unexpanded (the chain rule over the symbols of e, visited in name order).
  [[nodiscard]] GiNaC::ex operator()(const GiNaC::ex& e) const;
  // D^k e.
  [[nodiscard]] GiNaC::ex power(const GiNaC::ex& e, int k) const;

 private:
  std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less> rules_;
  std::map<GiNaC::ex, std::function<void()>, GiNaC::ex_is_less> forbidden_;
};

// D on a free jet space: every jet of every family to the next one (x -> x' -> x'' ...), nothing
// substituted. families[i][j][k] is the k-th derivative of variable j of family i.
[[nodiscard]] TotalDerivative free_derivative(
    std::initializer_list<const std::vector<std::vector<GiNaC::symbol>>*> families);

// The symbols occurring in e, in canonical order.
[[nodiscard]] GiNaC::exset symbols_of(const GiNaC::ex& e);

}  // namespace hofa
