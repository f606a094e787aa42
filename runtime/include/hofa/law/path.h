/* A reference path as data (docs/design.md §2 "Missions"): per output a piecewise polynomial of
 * t, the jets r_o^(k)(t) that the law reads computed from its coefficients, so that a mission's
 * waypoints (or a CSV's samples) reach a compiled law without compiling it. Plain C and free of the
 * heap, so that the law ABI (law_abi.h), every generated header and the C target share one
 * definition and one evaluator: each embeds the text between the markers, at global scope. */
#pragma once

// hofa:embed begin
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

/* r(o, k) = r_o^(k)(t) into r[o + outputs k] (outputs x jets, column-major, the law's layout) for
   each output on the path; the other outputs' entries are left as they are. At most 32 jets. */
static inline void hofa_path_jets(const hofa_path* path, double t, double* r) {
  const double* knots = path->knots;
  const double* c = path->coefficients;
  const int jets = path->jets < 32 ? path->jets : 32;
  if (jets <= 0) return;
  for (int o = 0; o < path->outputs; ++o) {
    const int n = path->pieces[o], d = path->degree[o];
    if (n <= 0) continue;
    int piece = 0, high = n - 1; /* the last piece whose first knot is <= t (0 before the path) */
    while (piece < high) {
      const int middle = (piece + high + 1) / 2;
      if (knots[middle] <= t) piece = middle; else high = middle - 1;
    }
    const double* a = c + piece * (d + 1);
    /* where the polynomial is evaluated: t, or the end it is continued from */
    const double at = t < knots[0] ? knots[0] : t > knots[n] ? knots[n] : t;
    const double tau = at - knots[piece];
    double b[32], jet[32];
    const int terms = d + 1 < 32 ? d + 1 : 32;
    for (int j = 0; j < terms; ++j) b[j] = a[j];
    for (int k = 0; k < jets; ++k) { /* Horner on b, the k-th derivative's coefficients */
      const int top = terms - 1 - k;
      double value = 0;
      for (int j = top; j >= 0; --j) value = value * tau + b[j];
      jet[k] = top >= 0 ? value : 0;
      for (int j = 0; j < top; ++j) b[j] = (double)(j + 1) * b[j + 1];
    }
    const double beyond = t - at; /* 0 on the path */
    for (int k = 0; k < jets; ++k) {
      double value = jet[jets - 1]; /* the Taylor polynomial of degree jets - 1 - k in beyond, by Horner */
      for (int j = jets - 2; j >= k; --j) value = value * beyond / (double)(j - k + 1) + jet[j];
      r[o + path->outputs * k] = beyond == 0 ? jet[k] : value;
    }
    knots += n + 1;
    c += n * (d + 1);
  }
}
#endif
// hofa:embed end
