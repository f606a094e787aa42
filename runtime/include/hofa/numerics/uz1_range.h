// The range of u_z1 that input limits allow (docs/design.md §2, "Real conditions"): u_z = P^-1 u,
// so u_z1j = sum_i (P^-1)_ji u_i over the box lower <= u <= upper runs from the sum of each
// term's smaller end to the sum of its larger. The saturated law holds u_z1 within it. The text
// between the embed markers is C99 and C++17 both: the runtime's ExactController and the C
// target's <model>_uz1_range run it, so that a C control step holds u_z1 at the bounds hofa sim
// holds it at, to the bit. It computes in HOFA_REAL (double unless the includer says float).
#pragma once

#include <cmath>  // HUGE_VAL

namespace hofa {
namespace detail {
// hofa:embed begin
#ifndef HOFA_REAL
#define HOFA_REAL double
#define HOFA_REAL_HUGE HUGE_VAL
#endif
/* The range [uz1_lower, uz1_upper] of the first uz1 entries of P^-1 u over the box of u within
   [lower, upper] (+-HUGE_VAL where an input has no limit), P r x r column-major; `work` holds
   2 r r numbers. P^-1 by Gauss-Jordan elimination with partial pivoting (the first largest
   pivot), a term whose coefficient is 0 left out (0 times an infinite bound). A singular P (a
   pivot of 0) leaves u_z1 unbounded and returns 1, a guard activation (Remark 3); else 0. */
static inline int hofa_uz1_range(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* lower,
                                 const HOFA_REAL* upper, HOFA_REAL* work, HOFA_REAL* uz1_lower,
                                 HOFA_REAL* uz1_upper) {
  HOFA_REAL* a = work;                /* P, reduced to the identity */
  HOFA_REAL* inverse = work + r * r;  /* the identity, turned into P^-1 */
  for (int i = 0; i < r * r; ++i) {
    a[i] = P[i];
    inverse[i] = i % (r + 1) == 0 ? 1 : 0;
  }
  for (int column = 0; column < r; ++column) {
    int pivot = column;
    for (int i = column + 1; i < r; ++i) {
      const HOFA_REAL candidate = a[i + column * r] < 0 ? -a[i + column * r] : a[i + column * r];
      const HOFA_REAL best = a[pivot + column * r] < 0 ? -a[pivot + column * r] : a[pivot + column * r];
      if (candidate > best) pivot = i;
    }
    if (!(a[pivot + column * r] != 0)) {
      for (int j = 0; j < uz1; ++j) {
        uz1_lower[j] = -HOFA_REAL_HUGE;
        uz1_upper[j] = HOFA_REAL_HUGE;
      }
      return 1;
    }
    for (int k = 0; k < r; ++k) {
      const HOFA_REAL held = a[column + k * r], held_inverse = inverse[column + k * r];
      a[column + k * r] = a[pivot + k * r];
      inverse[column + k * r] = inverse[pivot + k * r];
      a[pivot + k * r] = held;
      inverse[pivot + k * r] = held_inverse;
    }
    const HOFA_REAL divisor = a[column + column * r];
    for (int k = 0; k < r; ++k) {
      a[column + k * r] /= divisor;
      inverse[column + k * r] /= divisor;
    }
    for (int i = 0; i < r; ++i) {
      const HOFA_REAL factor = a[i + column * r];
      if (i == column || factor == 0) continue;
      for (int k = 0; k < r; ++k) {
        a[i + k * r] -= factor * a[column + k * r];
        inverse[i + k * r] -= factor * inverse[column + k * r];
      }
    }
  }
  for (int j = 0; j < uz1; ++j) {
    uz1_lower[j] = 0;
    uz1_upper[j] = 0;
    for (int i = 0; i < r; ++i) {
      const HOFA_REAL coefficient = inverse[j + i * r];
      if (coefficient == 0) continue;
      const HOFA_REAL at_lower = coefficient * lower[i], at_upper = coefficient * upper[i];
      uz1_lower[j] += at_lower < at_upper ? at_lower : at_upper;
      uz1_upper[j] += at_lower < at_upper ? at_upper : at_lower;
    }
  }
  return 0;
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
