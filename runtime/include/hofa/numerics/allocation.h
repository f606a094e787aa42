// The allocation of a law's input within the limits' box, u_z2 first (docs/design.md §2, "Real
// conditions"): u = P u_z with u_z = (u_z1, u_z2); a command u outside lower <= u <= upper is
// replaced by the point of the box that keeps u_z2 (the z1 loops: a vehicle's attitude) and moves
// u_z1 (its thrust) the least, as a desaturating mixer does; where no point of the box has that
// u_z2, u_z2 is scaled towards 0 by the largest factor some point of the box allows. Solved
// exactly for the box, not by clipping: entry by entry where P is a scaled permutation (the box in
// u then a box in u_z); in closed form for u_z1 of one entry and of two
// (allocation_closed_forms.h); its faces enumerated for three. The text between the embed markers
// is C99 and C++17 both, the closed forms' in it: the generated laws' allocated_law (C++ header
// and C target) run it. It computes in HOFA_REAL (double unless the includer says float) and
// allocates nothing.
#pragma once

#include "hofa/numerics/allocation_closed_forms.h"

namespace hofa {
namespace detail {
// hofa:embed begin
// hofa:embed numerics/allocation_closed_forms.h
/* x = a^-1 b for the n x n column-major a (overwritten), b into x; partial pivoting (n <= 4 by
   Cramer's rule: the faces and vertices of u_z1's at most 3 entries, and four inputs). 1 where a is singular (a
   pivot or the determinant 0), else 0. */
static inline int hofa_allocation_solve(int n, HOFA_REAL* a, HOFA_REAL* b) {
  if (n == 1) {
    if (!(a[0] != 0)) return 1;
    b[0] /= a[0];
    return 0;
  }
  if (n == 2) {
    const HOFA_REAL determinant = a[0] * a[3] - a[2] * a[1];
    if (!(determinant != 0)) return 1;
    const HOFA_REAL first = (a[3] * b[0] - a[2] * b[1]) / determinant;
    b[1] = (a[0] * b[1] - a[1] * b[0]) / determinant;
    b[0] = first;
    return 0;
  }
  if (n == 3) { /* x = adj(a) b / det(a), the adjugate's rows from the cofactors */
    const HOFA_REAL m00 = a[0], m10 = a[1], m20 = a[2], m01 = a[3], m11 = a[4], m21 = a[5], m02 = a[6], m12 = a[7],
                    m22 = a[8];
    const HOFA_REAL i00 = m11 * m22 - m12 * m21, i01 = m02 * m21 - m01 * m22, i02 = m01 * m12 - m02 * m11;
    const HOFA_REAL i10 = m12 * m20 - m10 * m22, i11 = m00 * m22 - m02 * m20, i12 = m02 * m10 - m00 * m12;
    const HOFA_REAL i20 = m10 * m21 - m11 * m20, i21 = m01 * m20 - m00 * m21, i22 = m00 * m11 - m01 * m10;
    const HOFA_REAL determinant = m00 * i00 + m01 * i10 + m02 * i20;
    if (!(determinant != 0)) return 1;
    const HOFA_REAL x0 = (i00 * b[0] + i01 * b[1] + i02 * b[2]) / determinant;
    const HOFA_REAL x1 = (i10 * b[0] + i11 * b[1] + i12 * b[2]) / determinant;
    b[2] = (i20 * b[0] + i21 * b[1] + i22 * b[2]) / determinant;
    b[0] = x0;
    b[1] = x1;
    return 0;
  }
  if (n == 4) { /* x = adj(a) b / det(a), the cofactors from the 2 x 2 minors of rows 0, 1 (s) and 2, 3 (c) */
    const HOFA_REAL a00 = a[0], a10 = a[1], a20 = a[2], a30 = a[3], a01 = a[4], a11 = a[5], a21 = a[6], a31 = a[7];
    const HOFA_REAL a02 = a[8], a12 = a[9], a22 = a[10], a32 = a[11], a03 = a[12], a13 = a[13], a23 = a[14], a33 = a[15];
    const HOFA_REAL s0 = a00 * a11 - a10 * a01, s1 = a00 * a12 - a10 * a02, s2 = a00 * a13 - a10 * a03;
    const HOFA_REAL s3 = a01 * a12 - a11 * a02, s4 = a01 * a13 - a11 * a03, s5 = a02 * a13 - a12 * a03;
    const HOFA_REAL c5 = a22 * a33 - a32 * a23, c4 = a21 * a33 - a31 * a23, c3 = a21 * a32 - a31 * a22;
    const HOFA_REAL c2 = a20 * a33 - a30 * a23, c1 = a20 * a32 - a30 * a22, c0 = a20 * a31 - a30 * a21;
    const HOFA_REAL determinant = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
    if (!(determinant != 0)) return 1;
    const HOFA_REAL b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3];
    b[0] = ((a11 * c5 - a12 * c4 + a13 * c3) * b0 + (-a01 * c5 + a02 * c4 - a03 * c3) * b1 +
            (a31 * s5 - a32 * s4 + a33 * s3) * b2 + (-a21 * s5 + a22 * s4 - a23 * s3) * b3) / determinant;
    b[1] = ((-a10 * c5 + a12 * c2 - a13 * c1) * b0 + (a00 * c5 - a02 * c2 + a03 * c1) * b1 +
            (-a30 * s5 + a32 * s2 - a33 * s1) * b2 + (a20 * s5 - a22 * s2 + a23 * s1) * b3) / determinant;
    b[2] = ((a10 * c4 - a11 * c2 + a13 * c0) * b0 + (-a00 * c4 + a01 * c2 - a03 * c0) * b1 +
            (a30 * s4 - a31 * s2 + a33 * s0) * b2 + (-a20 * s4 + a21 * s2 - a23 * s0) * b3) / determinant;
    b[3] = ((-a10 * c3 + a11 * c1 - a12 * c0) * b0 + (a00 * c3 - a01 * c1 + a02 * c0) * b1 +
            (-a30 * s3 + a31 * s1 - a32 * s0) * b2 + (a20 * s3 - a21 * s1 + a22 * s0) * b3) / determinant;
    return 0;
  }
  for (int column = 0; column < n; ++column) {
    int pivot = column;
    for (int i = column + 1; i < n; ++i) {
      const HOFA_REAL candidate = a[i + column * n] < 0 ? -a[i + column * n] : a[i + column * n];
      const HOFA_REAL best = a[pivot + column * n] < 0 ? -a[pivot + column * n] : a[pivot + column * n];
      if (candidate > best) pivot = i;
    }
    if (!(a[pivot + column * n] != 0)) return 1;
    for (int k = column; k < n; ++k) {
      const HOFA_REAL held = a[column + k * n];
      a[column + k * n] = a[pivot + k * n];
      a[pivot + k * n] = held;
    }
    const HOFA_REAL held = b[column];
    b[column] = b[pivot];
    b[pivot] = held;
    for (int i = column + 1; i < n; ++i) {
      const HOFA_REAL factor = a[i + column * n] / a[column + column * n];
      for (int k = column; k < n; ++k) a[i + k * n] -= factor * a[column + k * n];
      b[i] -= factor * b[column];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    for (int k = i + 1; k < n; ++k) b[i] -= a[i + k * n] * b[k];
    b[i] /= a[i + i * n];
  }
  return 0;
}

/* Whether s (uz1 entries) and beta, with u = P (s, beta w) = A s + beta c, lie within the box to
   round-off: A the first uz1 columns of P (r x r, column-major), c = P (0, w). */
static inline int hofa_allocation_inside(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* c, const HOFA_REAL* lower,
                                         const HOFA_REAL* upper, const HOFA_REAL* s, HOFA_REAL beta) {
  for (int i = 0; i < r; ++i) {
    HOFA_REAL u = beta * c[i], size = 1 + (c[i] < 0 ? -c[i] : c[i]);
    for (int j = 0; j < uz1; ++j) {
      const HOFA_REAL term = P[i + j * r] * s[j];
      u += term;
      size += term < 0 ? -term : term;
    }
    const HOFA_REAL slack = (HOFA_REAL)(sizeof(HOFA_REAL) < sizeof(1.0) ? 1e-5 : 1e-11) * size;
    if (!(u >= lower[i] - slack && u <= upper[i] + slack)) return 0; /* NaN is outside */
  }
  return 1;
}

/* Constraint q of the box's 2r: row q / 2 of u, its lower bound (q even) or upper (odd). */
static inline HOFA_REAL hofa_allocation_bound(int q, const HOFA_REAL* lower, const HOFA_REAL* upper) {
  return q % 2 == 0 ? lower[q / 2] : upper[q / 2];
}

/* The next subset of `size` ascending entries of {0, ..., n - 1} in `pick` (lexicographic
   order); 0 after the last. */
static inline int hofa_allocation_next(int n, int size, int* pick) {
  int i = size - 1;
  while (i >= 0 && pick[i] == n - size + i) --i;
  if (i < 0) return 0;
  ++pick[i];
  for (int l = i + 1; l < size; ++l) pick[l] = pick[l - 1] + 1;
  return 1;
}

/* The s nearest `target` (Euclidean) with A s + c in the box: the projection of target onto each
   face's affine hull (at most uz1 of the finite bounds active, their rows of A independent) that
   lies in the box, the nearest of them. 1 and s where the box has such a point, else 0. */
static inline int hofa_allocation_nearest(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* c,
                                          const HOFA_REAL* lower, const HOFA_REAL* upper, const HOFA_REAL* target,
                                          HOFA_REAL* s) {
  int found = 0;
  HOFA_REAL best = 0;
  for (int size = 0; size <= uz1; ++size) {
    int pick[HOFA_ALLOCATION_MOST_UZ1];
    for (int i = 0; i < size; ++i) pick[i] = i;
    if (size > 2 * r) break;
    do {
      int finite = 1;
      HOFA_REAL gram[HOFA_ALLOCATION_MOST_UZ1 * HOFA_ALLOCATION_MOST_UZ1] = {0}, lambda[HOFA_ALLOCATION_MOST_UZ1] = {0};
      HOFA_REAL factors[HOFA_ALLOCATION_MOST_UZ1 * HOFA_ALLOCATION_MOST_UZ1], residual[HOFA_ALLOCATION_MOST_UZ1];
      for (int a = 0; a < size; ++a) {
        const int row = pick[a] / 2;
        const HOFA_REAL bound = hofa_allocation_bound(pick[a], lower, upper);
        finite = finite && bound - bound == 0;
        lambda[a] = bound - c[row];
        for (int j = 0; j < uz1; ++j) lambda[a] -= P[row + j * r] * target[j];
        for (int b = 0; b < size; ++b) {
          HOFA_REAL dot = 0;
          for (int j = 0; j < uz1; ++j) dot += P[row + j * r] * P[pick[b] / 2 + j * r];
          gram[a + b * size] = dot;
        }
      }
      for (int i = 0; i < size * size; ++i) factors[i] = gram[i];
      if (!finite || hofa_allocation_solve(size, factors, lambda) != 0) continue;
      HOFA_REAL candidate[HOFA_ALLOCATION_MOST_UZ1], distance = 0;
      for (int j = 0; j < uz1; ++j) {
        candidate[j] = target[j];
        for (int a = 0; a < size; ++a) candidate[j] += P[pick[a] / 2 + j * r] * lambda[a];
      }
      for (int a = 0; a < size; ++a) { /* one step of refinement: on the faces to round-off of s, not of target */
        const int row = pick[a] / 2;
        residual[a] = hofa_allocation_bound(pick[a], lower, upper) - c[row];
        for (int j = 0; j < uz1; ++j) residual[a] -= P[row + j * r] * candidate[j];
      }
      for (int i = 0; i < size * size; ++i) factors[i] = gram[i];
      if (size > 0 && hofa_allocation_solve(size, factors, residual) == 0) {
        for (int j = 0; j < uz1; ++j)
          for (int a = 0; a < size; ++a) candidate[j] += P[pick[a] / 2 + j * r] * residual[a];
      }
      for (int j = 0; j < uz1; ++j) distance += (candidate[j] - target[j]) * (candidate[j] - target[j]);
      if (!hofa_allocation_inside(r, uz1, P, c, lower, upper, candidate, 1)) continue;
      if (found && !(distance < best)) continue;
      found = 1;
      best = distance;
      for (int j = 0; j < uz1; ++j) s[j] = candidate[j];
    } while (size > 0 && hofa_allocation_next(2 * r, size, pick));
  }
  return found;
}

/* The largest beta in [0, 1] for which some s has A s + beta c in the box: the vertices of that
   polyhedron in (s, beta), uz1 + 1 of its constraints (the box's finite bounds, beta = 0,
   beta = 1) active, the largest beta among those inside. -1 where it has no vertex inside. */
static inline HOFA_REAL hofa_allocation_scale(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* c,
                                              const HOFA_REAL* lower, const HOFA_REAL* upper) {
  const int size = uz1 + 1, constraints = 2 * r + 2; /* the box's, then beta = 0 and beta = 1 */
  HOFA_REAL best = -1;
  int pick[HOFA_ALLOCATION_MOST_UZ1 + 1];
  for (int i = 0; i < size; ++i) pick[i] = i;
  if (size > constraints) return best;
  do {
    HOFA_REAL a[(HOFA_ALLOCATION_MOST_UZ1 + 1) * (HOFA_ALLOCATION_MOST_UZ1 + 1)] = {0},
                                                                             x[HOFA_ALLOCATION_MOST_UZ1 + 1] = {0};
    int finite = 1, parallel = 0; /* both bounds of one input: no vertex */
    for (int e = 1; e < size; ++e) parallel = parallel || (pick[e] < 2 * r && pick[e] / 2 == pick[e - 1] / 2);
    if (parallel) continue;
    for (int e = 0; e < size; ++e) { /* row e: (A_row, c_row) (s, beta) = bound, or beta = 0, 1 */
      const int q = pick[e];
      for (int j = 0; j <= uz1; ++j) a[e + j * size] = 0;
      if (q >= 2 * r) {
        a[e + uz1 * size] = 1;
        x[e] = q == 2 * r ? 0 : 1;
        continue;
      }
      for (int j = 0; j < uz1; ++j) a[e + j * size] = P[q / 2 + j * r];
      a[e + uz1 * size] = c[q / 2];
      x[e] = hofa_allocation_bound(q, lower, upper);
      finite = finite && x[e] - x[e] == 0;
    }
    if (!finite || hofa_allocation_solve(size, a, x) != 0) continue;
    const HOFA_REAL beta = x[uz1];
    const HOFA_REAL margin = (HOFA_REAL)(sizeof(HOFA_REAL) < sizeof(1.0) ? 1e-6 : 1e-12);
    if (!(beta >= -margin && beta <= 1 + margin) || !(beta > best)) continue;
    if (hofa_allocation_inside(r, uz1, P, c, lower, upper, x, beta)) best = beta < 0 ? 0 : beta > 1 ? 1 : beta;
  } while (hofa_allocation_next(constraints, size, pick));
  return best;
}

/* The separable case inlined into hofa_allocate where the compiler allows it: a law's r and uz1
   are constants there, so that its loops unroll (GCC's, Clang's). */
#if defined(__GNUC__)
#define HOFA_ALLOCATION_HOT static inline __attribute__((always_inline))
#else
#define HOFA_ALLOCATION_HOT static inline
#endif
/* Where P is a scaled permutation (one entry a row and a column: each input one entry of u_z
   times a factor), the box in u is a box in u_z, and the allocation goes entry by entry, in u:
   u_z2's inputs kept where each lies in its interval, else all scaled by the largest beta in
   [0, 1] that puts each in its interval; u_z1's inputs clamped to theirs (the nearest point,
   entry by entry). The input into applied and its u_z into uz (where not clipped); the result is
   hofa_allocate's, or -1 where P is not such a matrix. */
HOFA_ALLOCATION_HOT int hofa_allocation_separable(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* lower,
                                                 const HOFA_REAL* upper, const HOFA_REAL* command, HOFA_REAL* uz,
                                                 HOFA_REAL* applied) {
  int row[HOFA_ALLOCATION_MOST_INPUTS], taken[HOFA_ALLOCATION_MOST_INPUTS] = {0};
  HOFA_REAL least = 0, most = 1;
  int kept = 1;
  for (int j = 0; j < r; ++j) { /* column j's one entry, in a row of its own */
    row[j] = -1;
    for (int i = 0; i < r; ++i) {
      if (P[i + j * r] == 0) continue;
      if (row[j] >= 0 || taken[i]) return -1;
      row[j] = i;
      taken[i] = 1;
    }
    if (row[j] < 0) return -1;
  }
  for (int j = uz1; j < r; ++j) kept = kept && command[row[j]] >= lower[row[j]] && command[row[j]] <= upper[row[j]];
  for (int j = uz1; j < r && !kept; ++j) { /* beta command_i within [lower_i, upper_i] */
    hofa_allocation_within(command[row[j]], lower[row[j]], upper[row[j]], &least, &most);
  }
  if (!kept && !(least <= most)) return HOFA_ALLOCATION_CLIPPED;
  for (int j = 0; j < r; ++j) {
    const int i = row[j];
    const HOFA_REAL c = command[i];
    applied[i] = j < uz1 ? (c < lower[i] ? lower[i] : c > upper[i] ? upper[i] : c) : kept ? c : most * c;
    uz[j] = applied[i] / P[i + j * r];
  }
  return kept ? HOFA_ALLOCATION_UZ1_MOVED : HOFA_ALLOCATION_UZ2_SCALED;
}

/* applied within the box, and on a bound it meets to round-off exactly. */
static inline void hofa_allocation_clamp(int r, const HOFA_REAL* lower, const HOFA_REAL* upper, HOFA_REAL* applied) {
  for (int i = 0; i < r; ++i) {
    if (!(applied[i] == applied[i])) continue;
    const HOFA_REAL slack =
        (HOFA_REAL)(sizeof(HOFA_REAL) < sizeof(1.0) ? 1e-5 : 1e-11) * (1 + (applied[i] < 0 ? -applied[i] : applied[i]));
    if (applied[i] < lower[i] + slack) applied[i] = lower[i];
    if (applied[i] > upper[i] - slack) applied[i] = upper[i];
  }
}

/* The command `command` (r inputs; u = P u_z, P r x r column-major, u_z's first uz1 entries
   u_z1) allocated within [lower, upper] (+-HUGE_VAL where an input has no limit) into `applied`,
   with its u_z = P^-1 applied (to round-off) in `uz` where it is not the command; the result says
   how (HOFA_ALLOCATION_*, with the sizes in allocation_closed_forms.h). Where the command is
   inside, applied is the command (uz unspecified). Else u_z2 = w of the command is kept and u_z1
   is the nearest to the command's that the box allows with it; where none does, u_z2 = beta w
   with the largest beta in [0, 1] that some point of the box has, and u_z1 the nearest at it.
   applied is clamped to the box last, and set on each bound it meets to round-off (where
   allocated). It clips (uz then P^-1 of the clipped input; unspecified where P is singular, and
   the command where the sizes do not fit) where no point of the box has u_z2 = 0, where an input
   without limits leaves that set without a vertex (u_z1 of three entries: the faces'
   enumeration), where P is singular, beyond HOFA_ALLOCATION_MOST_INPUTS inputs or
   HOFA_ALLOCATION_MOST_UZ1 entries of u_z1 (or uz1 not in 1..r), and returns a command that is
   not finite as it is. */
static inline int hofa_allocate(int r, int uz1, const HOFA_REAL* P, const HOFA_REAL* lower, const HOFA_REAL* upper,
                                const HOFA_REAL* command, HOFA_REAL* applied, HOFA_REAL* uz) {
  int inside = 1, finite = 1;
  for (int i = 0; i < r; ++i) {
    applied[i] = command[i];
    inside = inside && command[i] >= lower[i] && command[i] <= upper[i];
    finite = finite && command[i] - command[i] == 0;
  }
  if (inside) return HOFA_ALLOCATION_FEASIBLE;
  if (!finite) return HOFA_ALLOCATION_CLIPPED; /* a NaN or infinite command, as it is (uz unset) */
  const int fits = r <= HOFA_ALLOCATION_MOST_INPUTS && uz1 >= 1 && uz1 <= r && uz1 <= HOFA_ALLOCATION_MOST_UZ1;
  const int separable = fits ? hofa_allocation_separable(r, uz1, P, lower, upper, command, uz, applied) : -1;
  if (separable == HOFA_ALLOCATION_UZ1_MOVED || separable == HOFA_ALLOCATION_UZ2_SCALED) {
    hofa_allocation_clamp(r, lower, upper, applied);
    return separable;
  }
  int result = HOFA_ALLOCATION_CLIPPED;
  HOFA_REAL a[HOFA_ALLOCATION_MOST_INPUTS * HOFA_ALLOCATION_MOST_INPUTS];
  for (int i = 0; i < r * r && fits && separable < 0; ++i) a[i] = P[i];
  for (int i = 0; i < r && separable < 0; ++i) uz[i] = command[i];
  const int solvable = separable >= 0 || (fits && hofa_allocation_solve(r, a, uz) == 0);
  if (separable < 0 && solvable && uz1 <= 2) { /* in closed form: u = beta command + A sigma */
    HOFA_REAL sigma[2] = {0, 0}, beta = 1;
    result = uz1 == 1 ? hofa_allocation_line(r, P, command, lower, upper, uz[0], sigma, &beta)
                      : hofa_allocation_plane(r, P, command, lower, upper, uz, sigma, &beta);
    if (result != HOFA_ALLOCATION_CLIPPED) {
      for (int j = 0; j < r; ++j) uz[j] = j < uz1 ? sigma[j] + beta * uz[j] : beta * uz[j];
      for (int i = 0; i < r; ++i) {
        applied[i] = beta * command[i];
        for (int j = 0; j < uz1; ++j) applied[i] += P[i + j * r] * sigma[j];
      }
    }
  } else if (separable < 0 && solvable) {
    HOFA_REAL c[HOFA_ALLOCATION_MOST_INPUTS] = {0}, s[HOFA_ALLOCATION_MOST_UZ1] = {0}, beta = 1;
    for (int i = 0; i < r; ++i) {
      c[i] = 0;
      for (int j = uz1; j < r; ++j) c[i] += P[i + j * r] * uz[j];
    }
    result = HOFA_ALLOCATION_UZ1_MOVED;
    if (!hofa_allocation_nearest(r, uz1, P, c, lower, upper, uz, s)) {
      beta = hofa_allocation_scale(r, uz1, P, c, lower, upper);
      for (int i = 0; i < r; ++i) c[i] *= beta;
      result = beta >= 0 && hofa_allocation_nearest(r, uz1, P, c, lower, upper, uz, s) ? HOFA_ALLOCATION_UZ2_SCALED
                                                                                       : HOFA_ALLOCATION_CLIPPED;
    }
    if (result != HOFA_ALLOCATION_CLIPPED) {
      for (int j = 0; j < uz1; ++j) uz[j] = s[j];
      for (int j = uz1; j < r; ++j) uz[j] *= beta;
      for (int i = 0; i < r; ++i) {
        applied[i] = c[i];
        for (int j = 0; j < uz1; ++j) applied[i] += P[i + j * r] * s[j];
      }
    }
  }
  hofa_allocation_clamp(r, lower, upper, applied);
  if (result == HOFA_ALLOCATION_CLIPPED && solvable) { /* u_z of what is applied */
    for (int i = 0; i < r; ++i) uz[i] = applied[i];
    for (int i = 0; i < r * r; ++i) a[i] = P[i];
    (void)hofa_allocation_solve(r, a, uz);
  }
  return result;
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
