// hofa/numerics/allocation.h in float: its own translation unit, HOFA_REAL defined before it.
#include <cmath>
#define HOFA_REAL float
#define HOFA_REAL_HUGE HUGE_VALF
#include <hofa/numerics/allocation.h>

#include "allocation_in_float.h"

int allocate_in_float(int r, int uz1, const float* P, const float* lower, const float* upper, const float* command,
                      float* applied, float* uz) {
  return hofa::detail::hofa_allocate(r, uz1, P, lower, upper, command, applied, uz);
}
