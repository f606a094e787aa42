/* A reference path as data (docs/design.md §2 "Missions"): per output a piecewise polynomial of
 * t, the jets r_o^(k)(t) that the law reads computed from its coefficients, so that a mission's
 * waypoints (or a CSV's samples) reach a compiled law without compiling it. Plain C and free of the
 * heap, so that the law ABI (law_abi.h), every generated header and the C target share one
 * definition and one evaluator: each embeds the text between the markers, at global scope. */
#pragma once

#include "hofa/numerics/smoothstep.h"

// hofa:embed begin
// hofa:embed numerics/smoothstep.h
#ifndef HOFA_PATH_DEFINED
#define HOFA_PATH_DEFINED
/* Output o (of `outputs`, the law's) is on the path where pieces[o] > 0: its pieces[o] + 1
   increasing knots, then per piece degree[o] + 1 coefficients c_j of (t - its first knot)^j,
   output after output in `knots` and `coefficients`. An output with pieces[o] == 0 keeps the
   law's reference. Beyond the first and the last knot the path goes on as its Taylor polynomial
   of degree jets - 1 there: every jet it writes stays continuous, and an end at rest holds. */
typedef struct hofa_path {
  int outputs;
  int jets;                   /* r_o^(0~jets-1) written per output on the path (the law's reference_jets) */
  const int* pieces;          /* outputs */
  const int* degree;          /* outputs */
  const double* knots;        /* sum over the outputs on the path of pieces + 1 */
  const double* coefficients; /* sum over the outputs on the path of pieces (degree + 1) */
} hofa_path;

/* k! for the jets (exact in a double through 22!) */
static const double hofa_path_factorial[32] = {1, 1, 2, 6, 24, 120, 720, 5040, 40320, 362880, 3628800, 39916800,
    479001600, 6227020800.0, 87178291200.0, 1307674368000.0, 20922789888000.0, 355687428096000.0,
    6402373705728000.0, 121645100408832000.0, 2432902008176640000.0, 51090942171709440000.0,
    1124000727777607680000.0, 25852016738884976640000.0, 620448401733239439360000.0,
    15511210043330985984000000.0, 403291461126605635584000000.0, 10888869450418352160768000000.0,
    304888344611713860501504000000.0, 8841761993739701954543616000000.0,
    265252859812191058636308480000000.0, 8222838654177922817725562880000000.0};

#ifndef HOFA_PATH_SMALL /* the C target defines it: the loops alone, in less flash */
/* Jets 0..3 of a piece of degree 7 or less (minimum snap) over k!, by Estrin's scheme on each
   derivative's coefficients: a chain of three multiply-adds where the synthetic division has
   eight, so that its time is the operations' and not their latency. */
static inline void hofa_path_estrin7(const double* a, int d, double h, double* x) {
  double padded[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  const double* c = a; /* a piece of degree 7 is read in place; a lower one padded with zeros */
  if (d < 7) {
    for (int j = 0; j <= d; ++j) padded[j] = a[j];
    c = padded;
  }
  const double h2 = h * h, h4 = h2 * h2;
  x[0] = (c[0] + c[1] * h) + h2 * (c[2] + c[3] * h) + h4 * ((c[4] + c[5] * h) + h2 * (c[6] + c[7] * h));
  x[1] = (c[1] + 2 * c[2] * h) + h2 * (3 * c[3] + 4 * c[4] * h) + h4 * ((5 * c[5] + 6 * c[6] * h) + h2 * (7 * c[7]));
  x[2] = (c[2] + 3 * c[3] * h) + h2 * (6 * c[4] + 10 * c[5] * h) + h4 * (15 * c[6] + 21 * c[7] * h);
  x[3] = (c[3] + 4 * c[4] * h) + h2 * (10 * c[5] + 20 * c[6] * h) + h4 * (35 * c[7]);
}
/* Eight jets of two pieces at once (p^(k)(tau) / k!), the accumulators in registers. */
static inline void hofa_path_pair8(int top, const double* a, int da, double ha, const double* b, int db, double hb,
                                   double* x, double* y) {
  double x0 = 0, x1 = 0, x2 = 0, x3 = 0, x4 = 0, x5 = 0, x6 = 0, x7 = 0;
  double y0 = 0, y1 = 0, y2 = 0, y3 = 0, y4 = 0, y5 = 0, y6 = 0, y7 = 0;
  for (int j = top; j >= 0; --j) {
    const double ca = j <= da ? a[j] : 0, cb = j <= db ? b[j] : 0;
    x7 = x7 * ha + x6, x6 = x6 * ha + x5, x5 = x5 * ha + x4, x4 = x4 * ha + x3;
    x3 = x3 * ha + x2, x2 = x2 * ha + x1, x1 = x1 * ha + x0, x0 = x0 * ha + ca;
    y7 = y7 * hb + y6, y6 = y6 * hb + y5, y5 = y5 * hb + y4, y4 = y4 * hb + y3;
    y3 = y3 * hb + y2, y2 = y2 * hb + y1, y1 = y1 * hb + y0, y0 = y0 * hb + cb;
  }
  x[0] = x0, x[1] = x1, x[2] = x2, x[3] = x3, x[4] = x4, x[5] = x5, x[6] = x6, x[7] = x7;
  y[0] = y0, y[1] = y1, y[2] = y2, y[3] = y3, y[4] = y4, y[5] = y5, y[6] = y6, y[7] = y7;
}
#endif

/* r(o, k) = r_o^(k)(t) into r[o + outputs k] (outputs x jets, column-major, the law's layout) for
   each output on the path; the other outputs' entries are left as they are. At most 16 outputs on
   the path and 32 jets. Every output's jets in one pass over its coefficients (repeated synthetic
   division), the outputs side by side so that their chains of operations overlap. */
static inline void hofa_path_jets(const hofa_path* path, double t, double* r) {
  enum { kOutputs = 16, kJets = 32 };
  const int jets = path->jets < kJets ? path->jets : kJets;
  if (jets <= 0) return;
  int on[kOutputs], degree[kOutputs], count = 0, top = 0;
  double tau[kOutputs], beyond[kOutputs];
  const double* a[kOutputs];
  const double* knots = path->knots;
  const double* c = path->coefficients;
  for (int o = 0; o < path->outputs && count < kOutputs; ++o) {
    const int n = path->pieces[o], d = path->degree[o];
    if (n <= 0) continue;
    /* the last piece whose first knot is <= t (0 before the path, n - 1 after it): a guess from
       where t lies between the ends (exact for evenly spaced knots), then corrected */
    const double span = knots[n] - knots[0], where = (t - knots[0]) / span * n;
    int piece = where >= 1 ? (where < n ? (int)where : n - 1) : 0; /* NaN: 0 */
    while (piece > 0 && knots[piece] > t) --piece;
    while (piece + 1 < n && knots[piece + 1] <= t) ++piece;
    /* where the polynomial is evaluated: t, or the end it is continued from */
    const double at = t < knots[0] ? knots[0] : t > knots[n] ? knots[n] : t;
    on[count] = o, degree[count] = d < 31 ? d : 31, tau[count] = at - knots[piece], beyond[count] = t - at;
    a[count] = c + piece * (d + 1);
    top = degree[count] > top ? degree[count] : top;
    ++count;
    knots += n + 1;
    c += n * (d + 1);
  }
  /* acc[p][k] = p^(k)(tau) / k!: per coefficient from the top, acc[k] = acc[k] tau + acc[k - 1];
     two outputs at a time in registers where 8 jets or fewer are read (the common case) */
  double acc[kOutputs][kJets];
  for (int p = 0; p < count; p += 2) {
    const int q = p + 1 < count ? p + 1 : p; /* an odd last output goes with itself */
#ifndef HOFA_PATH_SMALL
    if (jets <= 4 && top <= 7) {
      hofa_path_estrin7(a[p], degree[p], tau[p], acc[p]);
      if (q != p) hofa_path_estrin7(a[q], degree[q], tau[q], acc[q]);
    } else if (jets <= 8) {
      hofa_path_pair8(top, a[p], degree[p], tau[p], a[q], degree[q], tau[q], acc[p], acc[q]);
    } else
#endif
    { /* the same operations in the same order, the accumulators in memory */
      for (int s = p; s <= q; ++s) {
        double* x = acc[s];
        for (int k = 0; k < jets; ++k) x[k] = 0;
        for (int j = degree[s]; j >= 0; --j) {
          for (int k = jets - 1; k >= 1; --k) x[k] = x[k] * tau[s] + x[k - 1];
          x[0] = x[0] * tau[s] + a[s][j];
        }
      }
    }
  }
  for (int p = 0; p < count; ++p) {
    double* x = acc[p];
    for (int k = 2; k < jets; ++k) x[k] *= hofa_path_factorial[k];
    if (beyond[p] != 0) { /* the Taylor polynomial of degree jets - 1 at the end, by Horner in each jet */
      for (int k = 0; k < jets; ++k) {
        double value = x[jets - 1];
        for (int j = jets - 2; j >= k; --j) value = value * beyond[p] / (double)(j - k + 1) + x[j];
        x[k] = value; /* x[k..] are read for the next k only from index k + 1 on: x[k] is free */
      }
    }
    for (int k = 0; k < jets; ++k) r[on[p] + path->outputs * k] = x[k];
  }
}
#endif
// hofa:embed end
