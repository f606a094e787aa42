// The sine and cosine of every generated double-precision law, C++ and C alike (docs/design.md
// §2, "The sampled loop"): a trial's numbers are then the same to the last bit whether its law
// runs alone, in the lanes of a sweep, or from the C target. The text between the embed markers
// is C99 and C++17 both: each generated header embeds it into its namespace `detail` (lanes.h
// wraps it), and each double-precision C target into its source.
#pragma once

namespace hofa {
namespace detail {
// hofa:embed begin
/* sin and cos of a with |a| <= 2^19 pi/2 (hofa_sine_reaches): a reduced by pi/2 in three parts
   (Cody and Waite, 119 bits of pi/2, as fdlibm's second round) to n pi/2 + y + yy, the kernels
   of fdlibm (Sun Microsystems, 1993) on y and its tail yy, then the quadrant's swap and signs;
   within 1 ulp of the correctly rounded value (tests/test_lanes.cc). hofa_sin_cos_reduced has no
   branch and no bit cast, so that a loop over trials computes it in SIMD lanes;
   hofa_sin_cos_near gives the same bits with a branch where n = 0 (|a| < pi/4: y = a, yy = +0
   exactly), which one run's chain of RK4 stages waits on. */
#ifndef HOFA_SINE_INLINE
#if defined(__GNUC__)
#define HOFA_SINE_INLINE __attribute__((always_inline)) static inline
#else
#define HOFA_SINE_INLINE static inline
#endif
#endif
HOFA_SINE_INLINE int hofa_sine_reaches(double a) { /* (&, not &&: no branch) */
  return (a <= 823549.6) & (a >= -823549.6);
}
HOFA_SINE_INLINE double hofa_sine_quadrant(double a) { /* n = round(a 2/pi) */
  return (a * 6.36619772367581382433e-01 + 0x1.8p52) - 0x1.8p52;
}
HOFA_SINE_INLINE void hofa_sin_cos_kernel(double y, double yy, double n, double* sine,
                                          double* cosine) {
  const double q = n - 4.0 * ((n * 0.25 + 0x1.8p52) - 0x1.8p52); /* n mod 4, in -2..2 */
  const double z = y * y, v = z * y;
  /* the kernels' polynomials (fdlibm's S2..S6 and C1..C6), by Estrin's scheme: half the
     chain of Horner's, which one run's RK4 stages wait on */
  const double z2 = z * z, z4 = z2 * z2;
  const double s_poly = (8.33333333332248946124e-03 + z * -1.98412698298579493134e-04) +
                        z2 * ((2.75573137070700676789e-06 + z * -2.50507602534068634195e-08) +
                              z2 * 1.58969099521155010221e-10);
  const double s = y - ((z * (0.5 * yy - v * s_poly) - yy) - v * -1.66666666666666324348e-01);
  const double cr = z * ((4.16666666666666019037e-02 + z * -1.38888888888741095749e-03) +
                         z2 * (2.48015872894767294178e-05 + z * -2.75573143513906633035e-07) +
                         z4 * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11));
  /* fdlibm's qx: 0 below 0.3, 0.28125 above 0.78125, else |y|/4 to a multiple of 2^-21 (so
     that 1 - qx is exact) */
  const double ay = y < 0 ? -y : y, quarter = (0.25 * ay + 0x1.0p31) - 0x1.0p31;
  const double qx = ay < 0.3 ? 0.0 : ay > 0.78125 ? 0.28125 : quarter;
  const double c = (1.0 - qx) - ((0.5 * z - qx) - (z * cr - y * yy));
  /* quadrants 1 and 3 swap sine and cosine; 2 (and -2) turns both */
  const int swap = (q == 1.0) | (q == -1.0), half_turn = (q == 2.0) | (q == -2.0);
  const double s1 = swap ? c : s, c1 = swap ? s : c;
  *sine = (q == -1.0) | half_turn ? -s1 : s1;
  *cosine = (q == 1.0) | half_turn ? -c1 : c1;
}
HOFA_SINE_INLINE void hofa_sin_cos_reduced(double a, double* sine, double* cosine) {
  const double n = hofa_sine_quadrant(a);
  /* y + yy = a - n pi/2, with pi/2 = p1 + p2 + p2t (p1 and p2 of 33 bits: n p1, n p2 exact) */
  const double t = a - n * 1.57079632673412561417e+00, w = n * 6.07710050630396597660e-11;
  const double r = t - w, tail = n * 2.02226624879595063154e-21 - ((t - r) - w);
  const double y = r - tail, yy = (r - y) - tail;
  hofa_sin_cos_kernel(y, yy, n, sine, cosine);
}
HOFA_SINE_INLINE void hofa_sin_cos_near(double a, double* sine, double* cosine) {
  if (hofa_sine_quadrant(a) == 0.0) {
    hofa_sin_cos_kernel(a, 0.0, 0.0, sine, cosine);
  } else {
    hofa_sin_cos_reduced(a, sine, cosine);
  }
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
