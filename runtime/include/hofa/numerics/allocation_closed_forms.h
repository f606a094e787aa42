// The allocation's closed forms (docs/design.md §2, "Real conditions"), for hofa_allocate
// (allocation.h) where P is dense: u_z1 of one entry (an interval: each pair of rows a bound on
// u_z2's factor) and of two (a polygon: each three rows a bound on the factor, by Helly's
// theorem). Both work in sigma = s - beta s0 (s0 the command's u_z1), so that u = beta command +
// P_z1 sigma needs no solve. The text between the embed markers is C99 and C++17 both, embedded
// in allocation.h's; it computes in HOFA_REAL (double unless the includer says float) and
// allocates nothing.
#pragma once

#include <cmath>  // HUGE_VAL

namespace hofa {
namespace detail {
// hofa:embed begin
#ifndef HOFA_REAL
#define HOFA_REAL double
#define HOFA_REAL_HUGE HUGE_VAL
#endif
/* The sizes the allocation holds on the stack: r inputs, u_z1 of at most 3 entries. */
#define HOFA_ALLOCATION_MOST_INPUTS 12
#define HOFA_ALLOCATION_MOST_UZ1 3
/* What hofa_allocate did, as its result. */
#define HOFA_ALLOCATION_FEASIBLE 0   /* the command lies in the box: applied as it is */
#define HOFA_ALLOCATION_UZ1_MOVED 1  /* u_z2 kept, u_z1 the nearest the box leaves with it */
#define HOFA_ALLOCATION_UZ2_SCALED 2 /* no point of the box has u_z2: it is scaled, then as 1 */
#define HOFA_ALLOCATION_CLIPPED 3    /* no scale in [0, 1] has a point, P singular: clipped */

/* beta's bound from p - beta q >= 0 (p +inf where a bound is open), into [least, most]. */
static inline void hofa_allocation_beta(HOFA_REAL p, HOFA_REAL q, HOFA_REAL* least, HOFA_REAL* most) {
  if (q > 0) {
    if (p / q < *most) *most = p / q;
  } else if (q < 0) {
    if (p / q > *least) *least = p / q;
  } else if (!(p >= 0)) {
    *least = 2; /* no beta */
  }
}

/* beta's bounds from lower <= beta c <= upper (a row without u_z1), into [least, most]: one
   division. */
static inline void hofa_allocation_within(HOFA_REAL c, HOFA_REAL lower, HOFA_REAL upper, HOFA_REAL* least,
                                          HOFA_REAL* most) {
  if (c == 0) {
    if (!(lower <= 0 && 0 <= upper)) *least = 2; /* no beta */
    return;
  }
  const HOFA_REAL inverse = 1 / c, low = (c > 0 ? lower : upper) * inverse, high = (c > 0 ? upper : lower) * inverse;
  if (low > *least) *least = low;
  if (high < *most) *most = high;
}

/* u_z1 a scalar (uz1 = 1), in sigma = s - beta s0 (s0 the command's u_z1): u = beta command + a sigma,
   a = P's first column, so the command alone gives each row's bounds and no solve is needed. Row i
   with a_i != 0 holds sigma within [lambda_i - beta e_i, eta_i - beta e_i] (its bounds and the
   command over a_i); a row without s holds beta command_i within its bounds. beta is 1 where that
   interval is not empty at 1, else the largest in [0, 1] at which it is not (each pair of rows'
   ends, affine in beta: one division a pair), and sigma the point of it nearest (1 - beta) s0
   (s nearest s0). Returns hofa_allocate's result for them (CLIPPED where no beta has a point). */
static inline int hofa_allocation_line(int r, const HOFA_REAL* a, const HOFA_REAL* command, const HOFA_REAL* lower,
                                       const HOFA_REAL* upper, HOFA_REAL s0, HOFA_REAL* sigma, HOFA_REAL* beta) {
  HOFA_REAL lambda[HOFA_ALLOCATION_MOST_INPUTS], eta[HOFA_ALLOCATION_MOST_INPUTS], e[HOFA_ALLOCATION_MOST_INPUTS];
  HOFA_REAL from = -HOFA_REAL_HUGE, to = HOFA_REAL_HUGE, least = 0, most = 1, target = 0;
  int kept = 1;
  for (int i = 0; i < r; ++i) {
    const HOFA_REAL c = command[i];
    if (a[i] == 0) { /* lower <= beta c <= upper; no bound on sigma */
      kept = kept && c >= lower[i] && c <= upper[i];
      hofa_allocation_within(c, lower[i], upper[i], &least, &most);
      lambda[i] = -HOFA_REAL_HUGE, eta[i] = HOFA_REAL_HUGE, e[i] = 0;
      continue;
    }
    const HOFA_REAL k = 1 / a[i];
    lambda[i] = (a[i] > 0 ? lower[i] : upper[i]) * k; /* -inf where that bound is open */
    eta[i] = (a[i] > 0 ? upper[i] : lower[i]) * k;
    e[i] = c * k;
    from = lambda[i] - e[i] > from ? lambda[i] - e[i] : from;
    to = eta[i] - e[i] < to ? eta[i] - e[i] : to;
  }
  *beta = 1;
  if (!kept || !(from <= to)) {
    for (int i = 0; i < r; ++i) { /* lambda_i - beta e_i <= eta_j - beta e_j: (eta_j - lambda_i) - beta (e_j - e_i) >= 0 */
      for (int j = 0; j < r; ++j) hofa_allocation_beta(eta[j] - lambda[i], e[j] - e[i], &least, &most);
    }
    if (!(least <= most)) return HOFA_ALLOCATION_CLIPPED;
    *beta = most;
    target = (1 - most) * s0;
    from = -HOFA_REAL_HUGE, to = HOFA_REAL_HUGE;
    for (int i = 0; i < r; ++i) {
      from = lambda[i] - most * e[i] > from ? lambda[i] - most * e[i] : from;
      to = eta[i] - most * e[i] < to ? eta[i] - most * e[i] : to;
    }
  }
  *sigma = from > to ? (from + to) / 2 : target < from ? from : target > to ? to : target; /* to round-off */
  return *beta == 1 ? HOFA_ALLOCATION_UZ1_MOVED : HOFA_ALLOCATION_UZ2_SCALED;
}

/* Whether rows (a0, a1) and (b0, b1) are parallel to round-off: their cross product x against
   their sizes. */
static inline int hofa_allocation_parallel(HOFA_REAL x, HOFA_REAL a0, HOFA_REAL a1, HOFA_REAL b0, HOFA_REAL b1) {
  const HOFA_REAL size = ((a0 < 0 ? -a0 : a0) + (a1 < 0 ? -a1 : a1)) * ((b0 < 0 ? -b0 : b0) + (b1 < 0 ? -b1 : b1));
  return (x < 0 ? -x : x) <= (HOFA_REAL)(sizeof(HOFA_REAL) < sizeof(1.0) ? 1e-6 : 1e-13) * size;
}

/* u_z1 of two entries (uz1 = 2): u = beta command + A sigma with A = P's first two columns
   (column-major: A0, A1) and sigma = s - beta s0. Row i's bound on side g (+1 upper, -1 lower) is
   a half-plane of sigma: g A_i sigma <= g bound_i - beta g command_i. The range [least, most] of
   beta in [0, 1] at which they meet: by Helly's theorem where every three do, and three meet
   unless a positive combination of their normals is 0 (Farkas); for rows i, j, k that combination
   is |X_jk|, |X_ki|, |X_ij| (X_ij = A_i x A_j) on one pattern of sides and on its opposite, each
   a bound on beta. A pair of parallel rows, and a row with A_i = 0, bound it alone. */
static inline void hofa_allocation_plane_scale(int r, const HOFA_REAL* A0, const HOFA_REAL* A1,
                                               const HOFA_REAL* command, const HOFA_REAL* lower,
                                               const HOFA_REAL* upper, HOFA_REAL* least, HOFA_REAL* most) {
  for (int i = 0; i < r; ++i) {
    const int zero_i = A0[i] == 0 && A1[i] == 0;
    if (zero_i) { /* lower <= beta command_i <= upper */
      hofa_allocation_within(command[i], lower[i], upper[i], least, most);
    }
    for (int j = i + 1; j < r; ++j) {
      const HOFA_REAL xij = A0[i] * A1[j] - A1[i] * A0[j];
      const int parallel_ij = hofa_allocation_parallel(xij, A0[i], A1[i], A0[j], A1[j]);
      if (parallel_ij && !zero_i && !(A0[j] == 0 && A1[j] == 0)) { /* A_j = lambda A_i */
        const HOFA_REAL lambda = (A0[i] * A0[j] + A1[i] * A1[j]) / (A0[i] * A0[i] + A1[i] * A1[i]);
        const HOFA_REAL size = lambda < 0 ? -lambda : lambda, g = lambda < 0 ? 1 : -1; /* j's side to i's upper */
        hofa_allocation_beta(size * upper[i] + (g > 0 ? upper[j] : -lower[j]), size * command[i] + g * command[j],
                             least, most);
        hofa_allocation_beta(-size * lower[i] + (g > 0 ? -lower[j] : upper[j]), -size * command[i] - g * command[j],
                             least, most);
      }
      for (int k = j + 1; k < r; ++k) {
        const HOFA_REAL xjk = A0[j] * A1[k] - A1[j] * A0[k], xki = A0[k] * A1[i] - A1[k] * A0[i];
        if (parallel_ij || hofa_allocation_parallel(xjk, A0[j], A1[j], A0[k], A1[k]) ||
            hofa_allocation_parallel(xki, A0[k], A1[k], A0[i], A1[i])) {
          continue; /* a parallel pair (or a row without sigma): its own bound, above */
        }
        const HOFA_REAL s = (xij > 0) ^ (xjk > 0) ^ (xki > 0) ? 1 : -1; /* the sign of X_ij X_jk X_ki */
        const HOFA_REAL gj = xij > 0 ? s : -s, gk = xki > 0 ? s : -s;  /* the sides to i's upper */
        const HOFA_REAL mi = xjk < 0 ? -xjk : xjk, mj = xki < 0 ? -xki : xki, mk = xij < 0 ? -xij : xij;
        const HOFA_REAL q = mi * command[i] + gj * mj * command[j] + gk * mk * command[k];
        hofa_allocation_beta(mi * upper[i] + mj * (gj > 0 ? upper[j] : -lower[j]) + mk * (gk > 0 ? upper[k] : -lower[k]),
                             q, least, most);
        hofa_allocation_beta(-mi * lower[i] + mj * (gj > 0 ? -lower[j] : upper[j]) + mk * (gk > 0 ? -lower[k] : upper[k]),
                             -q, least, most);
      }
    }
  }
}

/* The point sigma of the polygon at beta nearest t: the nearest point has a bound that t violates
   active (its optimality conditions), so it is the nearest of the points that the segments of
   those bounds' lines within the other rows have nearest t. 1 where such a segment is not empty,
   else 0 with sigma on the one nearest to being so (round-off where beta is the largest) or t. */
static inline int hofa_allocation_plane_nearest(int r, const HOFA_REAL* A0, const HOFA_REAL* A1,
                                                const HOFA_REAL* command, const HOFA_REAL* lower,
                                                const HOFA_REAL* upper, HOFA_REAL beta, const HOFA_REAL* t,
                                                HOFA_REAL* sigma) {
  const HOFA_REAL tolerance = (HOFA_REAL)(sizeof(HOFA_REAL) < sizeof(1.0) ? 1e-5 : 1e-11);
  HOFA_REAL best = HOFA_REAL_HUGE, gap_best = HOFA_REAL_HUGE;
  int found = 0;
  sigma[0] = t[0], sigma[1] = t[1];
  for (int i = 0; i < r; ++i) {
    const HOFA_REAL low_i = lower[i] - beta * command[i], high_i = upper[i] - beta * command[i];
    const HOFA_REAL v = A0[i] * t[0] + A1[i] * t[1], norm = A0[i] * A0[i] + A1[i] * A1[i];
    if (norm == 0 || (v >= low_i && v <= high_i)) continue;
    const HOFA_REAL f = ((v < low_i ? low_i : high_i) - v) / norm; /* p = t + f A_i on the line, d along it */
    const HOFA_REAL p0 = t[0] + f * A0[i], p1 = t[1] + f * A1[i], d0 = -A1[i], d1 = A0[i];
    HOFA_REAL from = -HOFA_REAL_HUGE, to = HOFA_REAL_HUGE, miss = 0;
    for (int j = 0; j < r; ++j) { /* lower_j <= A_j (p + tau d) + beta command_j <= upper_j */
      const HOFA_REAL x = A0[j] * d0 + A1[j] * d1, y = A0[j] * p0 + A1[j] * p1;
      const HOFA_REAL low = lower[j] - beta * command[j] - y, high = upper[j] - beta * command[j] - y;
      if (j == i) continue; /* p on its bound */
      if (hofa_allocation_parallel(x, A0[j], A1[j], d0, d1)) { /* row j constant along the line: its miss */
        const HOFA_REAL bc = beta * command[j], terms = 1 + (y < 0 ? -y : y) + (bc < 0 ? -bc : bc);
        const HOFA_REAL below = low - tolerance * (terms + (lower[j] < 0 ? -lower[j] : lower[j]));
        const HOFA_REAL above = -high - tolerance * (terms + (upper[j] < 0 ? -upper[j] : upper[j]));
        miss = below > miss ? below : miss; /* beyond the terms' round-off; -inf where the bound is open */
        miss = above > miss ? above : miss;
        continue;
      }
      const HOFA_REAL one = (x > 0 ? low : high) / x, other = (x > 0 ? high : low) / x;
      from = one > from ? one : from;
      to = other < to ? other : to;
    }
    const HOFA_REAL tau = from > to ? (from + to) / 2 : from > 0 ? from : to < 0 ? to : 0;
    const HOFA_REAL distance = (f * f + tau * tau) * norm, gap = (from > to ? from - to : 0) + miss;
    if (gap <= 0 ? found && !(distance < best) : found || !(gap < gap_best)) continue;
    found = found || gap <= 0;
    best = distance, gap_best = gap;
    sigma[0] = p0 + tau * d0, sigma[1] = p1 + tau * d1;
  }
  return found;
}

/* u_z1 of two entries: sigma and beta as hofa_allocation_line's, in closed form. The command's
   u_z2 first (beta = 1, sigma nearest 0) where a row without sigma allows it and a segment has a
   point; else beta the largest of hofa_allocation_plane_scale and sigma nearest (1 - beta) s0. */
static inline int hofa_allocation_plane(int r, const HOFA_REAL* P, const HOFA_REAL* command, const HOFA_REAL* lower,
                                        const HOFA_REAL* upper, const HOFA_REAL* s0, HOFA_REAL* sigma,
                                        HOFA_REAL* beta) {
  const HOFA_REAL *A0 = P, *A1 = P + r, zero[2] = {0, 0};
  HOFA_REAL least = 0, most = 1, target[2];
  int kept = 1;
  for (int i = 0; i < r; ++i) {
    kept = kept && !(A0[i] == 0 && A1[i] == 0 && !(command[i] >= lower[i] && command[i] <= upper[i]));
  }
  *beta = 1;
  if (kept && hofa_allocation_plane_nearest(r, A0, A1, command, lower, upper, 1, zero, sigma)) {
    return HOFA_ALLOCATION_UZ1_MOVED;
  }
  hofa_allocation_plane_scale(r, A0, A1, command, lower, upper, &least, &most);
  if (!(least <= most)) return HOFA_ALLOCATION_CLIPPED;
  *beta = most;
  target[0] = (1 - most) * s0[0], target[1] = (1 - most) * s0[1];
  (void)hofa_allocation_plane_nearest(r, A0, A1, command, lower, upper, most, target, sigma);
  return most == 1 ? HOFA_ALLOCATION_UZ1_MOVED : HOFA_ALLOCATION_UZ2_SCALED;
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
