#include "spec/smoothstep.h"

#include <hofa/smoothstep.h>

namespace hofa {
namespace {

GiNaC::ex smoothstep_eval(const GiNaC::ex& n, const GiNaC::ex& x) {
  // At a number, where the step is flat (below 0, above 1), the exact value; else as it stands.
  if (GiNaC::is_exactly_a<GiNaC::numeric>(x) && GiNaC::ex_to<GiNaC::numeric>(x).is_real()) {
    const GiNaC::numeric& v = GiNaC::ex_to<GiNaC::numeric>(x);
    if (v <= 0) return 0;
    if (v >= 1) return n.is_zero() ? 1 : 0;
  }
  return hofa_smoothstep(n, x).hold();
}

GiNaC::ex smoothstep_evalf(const GiNaC::ex& n, const GiNaC::ex& x) {
  if (!GiNaC::is_exactly_a<GiNaC::numeric>(n) || !GiNaC::is_exactly_a<GiNaC::numeric>(x) ||
      !GiNaC::ex_to<GiNaC::numeric>(x).is_real()) {
    return hofa_smoothstep(n, x).hold();
  }
  return GiNaC::numeric(::hofa_smoothstep(GiNaC::ex_to<GiNaC::numeric>(n).to_double(), GiNaC::ex_to<GiNaC::numeric>(x).to_double()));
}

GiNaC::ex smoothstep_derivative(const GiNaC::ex& n, const GiNaC::ex& x, unsigned parameter) {
  if (parameter == 0) return 0;  // the order is an integer, not a variable
  return hofa_smoothstep(n + 1, x);
}

}  // namespace

REGISTER_FUNCTION(hofa_smoothstep,
                  eval_func(smoothstep_eval).evalf_func(smoothstep_evalf).derivative_func(smoothstep_derivative))

}  // namespace hofa
