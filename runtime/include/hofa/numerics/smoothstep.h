/* The C^6 step of the spec's `smoothstep(x)` (docs/spec.md "Expressions"), for hand-written
 * piecewise references: 0 for x <= 0, 1 for x >= 1, and between them the polynomial of degree 13
 * whose first six derivatives vanish at both ends, S(x) = x^7 (1716 - 9009 x + 20020 x^2
 * - 24024 x^3 + 16380 x^4 - 6006 x^5 + 924 x^6); hofa_smoothstep(n, x) is its n-th derivative
 * (a law's reference jets). Plain C, embedded by every generated header and the C target. */
#pragma once

// hofa:embed begin
#ifndef HOFA_SMOOTHSTEP_DEFINED
#define HOFA_SMOOTHSTEP_DEFINED
/* Its n-th derivative near 0, where the x^7 factor keeps it exact to rounding. */
static inline double hofa_smoothstep_near_0(int n, double x) {
  static const double c[7] = {1716, -9009, 20020, -24024, 16380, -6006, 924}; /* of x^7 .. x^13 */
  double value = 0; /* sum_j c_j (j)_n x^(j - n), by Horner from the top */
  for (int j = 13; j >= 7 && j >= n; --j) {
    double falling = 1;
    for (int i = 0; i < n; ++i) falling *= (double)(j - i);
    value = value * x + c[j - 7] * falling;
  }
  for (int j = (n < 7 ? 7 : n) - n; j > 0; --j) value *= x; /* x^(7 - n) below the lowest term */
  return value;
}
/* The n-th derivative of the step; above 1/2 from the mirror image, S(x) = 1 - S(1 - x), so that
   both ends are exact to rounding. */
static inline double hofa_smoothstep(double order, double x) {
  const int n = (int)order;
  if (x <= 0) return 0;
  if (x >= 1) return n == 0 ? 1 : 0;
  if (x + x <= 1) return hofa_smoothstep_near_0(n, x);
  const double mirrored = hofa_smoothstep_near_0(n, 1 - x); /* S^(n)(x) = -(-1)^n S^(n)(1 - x) */
  return n == 0 ? 1 - mirrored : n % 2 == 1 ? mirrored : -mirrored;
}
#endif
// hofa:embed end
