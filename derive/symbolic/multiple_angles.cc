#include "symbolic/multiple_angles.h"

namespace hofa {

std::vector<GiNaC::ex> multiple_angles(const std::vector<GiNaC::ex>& expressions) {
  GiNaC::exset arguments;
  for (const GiNaC::ex& e : expressions) {
    for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it) {
      if (GiNaC::is_the_function<GiNaC::sin_SERIAL>(*it) || GiNaC::is_the_function<GiNaC::cos_SERIAL>(*it)) {
        arguments.insert(it->op(0));
      }
    }
  }
  GiNaC::exmap rewrite;
  for (const GiNaC::ex& a : arguments) {
    if (!GiNaC::is_a<GiNaC::mul>(a)) continue;
    const GiNaC::ex k = a.op(a.nops() - 1);  // a product's numeric coefficient comes last
    if (!k.info(GiNaC::info_flags::posint) || k < 2 || k > 8) continue;
    const GiNaC::ex x = (a / k).expand();
    if (!arguments.count(x)) continue;
    GiNaC::ex sin_previous = 0, cos_previous = 1, sin_k = GiNaC::sin(x), cos_k = GiNaC::cos(x);
    for (int j = 2; j <= GiNaC::ex_to<GiNaC::numeric>(k).to_int(); ++j) {
      const GiNaC::ex sin_next = (2 * GiNaC::cos(x) * sin_k - sin_previous).expand();
      const GiNaC::ex cos_next = (2 * GiNaC::cos(x) * cos_k - cos_previous).expand();
      sin_previous = sin_k, cos_previous = cos_k, sin_k = sin_next, cos_k = cos_next;
    }
    rewrite[GiNaC::sin(a)] = sin_k;
    rewrite[GiNaC::cos(a)] = cos_k;
  }
  if (rewrite.empty()) return expressions;
  std::vector<GiNaC::ex> result;
  for (const GiNaC::ex& e : expressions) result.push_back(e.subs(rewrite).expand());
  return result;
}

}  // namespace hofa
