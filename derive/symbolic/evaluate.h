// Constant expressions (parameter values, initial values, Q and P at the spec's values) as the
// numbers a double holds. GiNaC's evalf works at 17 digits by default, which is not enough for
// a double's worth of sin(10^14) (the phase mod 2 pi needs the argument's 14 digits on top), so
// evaluation here is at 60 digits.
#pragma once

#include <ginac/ginac.h>

namespace hofa {

// evalf at 60 digits. Throws what GiNaC and CLN throw (overflow, underflow, poles).
[[nodiscard]] GiNaC::ex evaluated_precisely(const GiNaC::ex& e);

}  // namespace hofa
