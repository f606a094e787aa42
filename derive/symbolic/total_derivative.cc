#include "symbolic/total_derivative.h"

#include <algorithm>
#include <cassert>
#include <vector>

#include "symbolic/budget.h"

namespace hofa {

GiNaC::exset symbols_of(const GiNaC::ex& e) {
  GiNaC::exset found;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it) {
    if (GiNaC::is_a<GiNaC::symbol>(*it)) found.insert(*it);
  }
  return found;
}

GiNaC::ex TotalDerivative::operator()(const GiNaC::ex& e) const {
  Budget::check();  // time only: e's size was checked when it was made (a D result, a stage's output)
  GiNaC::ex result = 0;
  // In name order, not GiNaC's hash order, so that the unexpanded result has the same shape in
  // every run.
  const GiNaC::exset found = symbols_of(e);
  std::vector<GiNaC::ex> symbols(found.begin(), found.end());
  std::sort(symbols.begin(), symbols.end(), [](const GiNaC::ex& a, const GiNaC::ex& b) {
    return GiNaC::ex_to<GiNaC::symbol>(a).get_name() < GiNaC::ex_to<GiNaC::symbol>(b).get_name();
  });
  for (const GiNaC::ex& s : symbols) {
    if (const auto bad = forbidden_.find(s); bad != forbidden_.end()) {
      bad->second();
      assert(false && "a forbid() callback must throw");
    }
    const auto rule = rules_.find(s);
    if (rule == rules_.end()) continue;
    result += e.diff(GiNaC::ex_to<GiNaC::symbol>(s)) * rule->second;
    Budget::check();
  }
  return Budget::check(result);
}

TotalDerivative free_derivative(std::initializer_list<const std::vector<std::vector<GiNaC::symbol>>*> families) {
  TotalDerivative D;
  for (const auto* family : families)
    for (const auto& jets : *family)
      for (std::size_t k = 0; k + 1 < jets.size(); ++k) D.set(jets[k], jets[k + 1]);
  return D;
}

GiNaC::ex TotalDerivative::power(const GiNaC::ex& e, int k) const {
  GiNaC::ex result = e;
  for (int i = 0; i < k; ++i) result = (*this)(result);
  return result;
}

}  // namespace hofa
