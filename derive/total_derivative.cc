#include "total_derivative.h"

#include <cassert>

namespace hofa {

GiNaC::exset symbols_of(const GiNaC::ex& e) {
  GiNaC::exset found;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it) {
    if (GiNaC::is_a<GiNaC::symbol>(*it)) found.insert(*it);
  }
  return found;
}

GiNaC::ex TotalDerivative::operator()(const GiNaC::ex& e) const {
  GiNaC::ex result = 0;
  for (const GiNaC::ex& s : symbols_of(e)) {
    if (const auto bad = forbidden_.find(s); bad != forbidden_.end()) {
      bad->second();
      assert(false && "a forbid() callback must throw");
    }
    const auto rule = rules_.find(s);
    if (rule == rules_.end()) continue;
    result += e.diff(GiNaC::ex_to<GiNaC::symbol>(s)) * rule->second;
  }
  return result.expand();
}

GiNaC::ex TotalDerivative::power(const GiNaC::ex& e, int k) const {
  GiNaC::ex result = e;
  for (int i = 0; i < k; ++i) result = (*this)(result);
  return result;
}

}  // namespace hofa
