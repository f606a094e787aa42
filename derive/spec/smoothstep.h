// The spec's `smoothstep(x)` as a GiNaC function, hofa_smoothstep(n, x): the n-th derivative of
// the C^6 step of runtime/include/hofa/numerics/smoothstep.h, so that D takes
// hofa_smoothstep(n, x) to hofa_smoothstep(n + 1, x) x' and the emitted code calls the runtime's
// hofa_smoothstep(n, x) (every target embeds it).
#pragma once

#include <ginac/ginac.h>

namespace hofa {

DECLARE_FUNCTION_2P(hofa_smoothstep)

}  // namespace hofa
