/* The plain-C view of a generated control law (ABI version 12), CasADi style.
 * Produced by hofa from derive/codegen/law_interface.cc (a test checks this file is its text).
 *
 * A generated header defines `<model>::law_v1()` returning this struct when this header
 * is included before it, and, with HOFA_DEFINE_C_ENTRY, the entry point
 * `hofa_law_v1_entry()` that `hofa sim` loads from a shared object. Arrays are in the
 * storage order (column-major) of the generated Eigen types; sizes are the header's k*
 * constants. Each law returns the number of guard activations of that call (Remark 3). */
#ifndef HOFA_LAW_V1_DEFINED
#define HOFA_LAW_V1_DEFINED

/* The layout below. A law of another version is refused by hofa::Law::load (and rebuilt
   by hofa sim, whose cache is keyed by this text). */
#define HOFA_LAW_ABI_VERSION 12

#ifdef __cplusplus
extern "C" {
#endif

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
/* Jets 0..3 over k! of a piece of degree 7 (minimum snap; a lower degree padded with zeros) from
   its coefficients c[0..7] and h, by Estrin's scheme on each derivative's coefficients: a chain
   of three multiply-adds where the synthetic division has eight, so that its time is the
   operations' and not their latency. T: a double, or a vector of the two of a pair. */
#define HOFA_PATH_ESTRIN7(T, c, h, x) \
  do { \
    const T h2 = (h) * (h), h4 = h2 * h2; \
    x[0] = (c[0] + c[1] * h) + h2 * (c[2] + c[3] * h) + h4 * ((c[4] + c[5] * h) + h2 * (c[6] + c[7] * h)); \
    x[1] = (c[1] + 2 * c[2] * h) + h2 * (3 * c[3] + 4 * c[4] * h) + h4 * ((5 * c[5] + 6 * c[6] * h) + h2 * (7 * c[7])); \
    x[2] = (c[2] + 3 * c[3] * h) + h2 * (6 * c[4] + 10 * c[5] * h) + h4 * (15 * c[6] + 21 * c[7] * h); \
    x[3] = (c[3] + 4 * c[4] * h) + h2 * (10 * c[5] + 20 * c[6] * h) + h4 * (35 * c[7]); \
  } while (0)
#if defined(__GNUC__) && !defined(HOFA_PATH_NO_VECTOR) /* GCC and Clang: a pair side by side in one register */
#define HOFA_PATH_VECTOR
typedef double hofa_path_lanes __attribute__((vector_size(16)));
#endif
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

/* Where the last evaluation found each output's piece (the outputs on the path in their order),
   so that the next at a nearby t, a run's next sample, costs two comparisons and no search. All
   zero is a valid start; the jets do not depend on it, only the time they take. One per run. */
typedef struct hofa_path_cursor {
  int piece[16];
} hofa_path_cursor;

/* The last piece whose first knot is <= t (0 before the path, n - 1 after it, 0 for NaN): the
   hint where it still holds, else a guess from where t lies between the ends (exact for evenly
   spaced knots), corrected, and kept as the next hint. */
static inline int hofa_path_piece(const double* knots, int n, double t, int* hint) {
  int piece = *hint;
  if (piece >= 0 && piece < n && (piece == 0 || knots[piece] <= t) && (piece + 1 == n || t < knots[piece + 1]))
    return piece;
  const double span = knots[n] - knots[0], where = (t - knots[0]) / span * n;
  piece = where >= 1 ? (where < n ? (int)where : n - 1) : 0; /* NaN: 0 */
  while (piece > 0 && knots[piece] > t) --piece;
  while (piece + 1 < n && knots[piece + 1] <= t) ++piece;
  *hint = piece;
  return piece;
}

/* One output's piece at t: its coefficients, their degree, t - its first knot where it is
   evaluated (t, or the end the path is continued from) and t beyond that end. */
typedef struct hofa_path_point {
  int output, degree;
  const double* a;
  double tau, beyond;
} hofa_path_point;

/* x[k] = p^(k)(tau) / k! for k < jets, the synthetic division repeated in memory (every case
   the register forms below leave). */
static inline void hofa_path_divide(int jets, const hofa_path_point* p, double* x) {
  for (int k = 0; k < jets; ++k) x[k] = 0;
  for (int j = p->degree; j >= 0; --j) {
    for (int k = jets - 1; k >= 1; --k) x[k] = x[k] * p->tau + x[k - 1];
    x[0] = x[0] * p->tau + p->a[j];
  }
}

/* The jets x[k] / k! made r_o^(k)(t), continued beyond an end as the Taylor polynomial of degree
   jets - 1 there (Horner in each jet), into the law's column-major r. */
static inline void hofa_path_write(const hofa_path* path, int jets, const hofa_path_point* p, double* x, double* r) {
  for (int k = 2; k < jets; ++k) x[k] *= hofa_path_factorial[k];
  if (p->beyond != 0) {
    for (int k = 0; k < jets; ++k) {
      double value = x[jets - 1];
      for (int j = jets - 2; j >= k; --j) value = value * p->beyond / (double)(j - k + 1) + x[j];
      x[k] = value; /* x[k..] are read for the next k only from index k + 1 on: x[k] is free */
    }
  }
  for (int k = 0; k < jets; ++k) r[p->output + path->outputs * k] = x[k];
}

#ifndef HOFA_PATH_SMALL
/* The jets of two outputs on pieces of degree 7 or less when 4 are read (minimum snap), p's and
   q's (q == p for an odd last one), by Estrin's scheme, then as hofa_path_write makes them. */
static inline void hofa_path_snap_pair(const hofa_path* path, const hofa_path_point* p, const hofa_path_point* q,
                                       double* r) {
  double x[4], y[4];
#ifdef HOFA_PATH_VECTOR
  hofa_path_lanes c[8], v[4];
  const hofa_path_lanes h = {p->tau, q->tau};
  for (int j = 0; j < 8; ++j) {
    const hofa_path_lanes cj = {j <= p->degree ? p->a[j] : 0, j <= q->degree ? q->a[j] : 0};
    c[j] = cj;
  }
  HOFA_PATH_ESTRIN7(hofa_path_lanes, c, h, v);
  for (int k = 0; k < 4; ++k) x[k] = v[k][0], y[k] = v[k][1];
#else /* the same operations lane by lane: the same bits where the compiler fuses no multiply-add */
  double ca[8], cb[8];
  for (int j = 0; j < 8; ++j) ca[j] = j <= p->degree ? p->a[j] : 0, cb[j] = j <= q->degree ? q->a[j] : 0;
  HOFA_PATH_ESTRIN7(double, ca, p->tau, x);
  HOFA_PATH_ESTRIN7(double, cb, q->tau, y);
#endif
  hofa_path_write(path, 4, p, x, r);
  if (q != p) hofa_path_write(path, 4, q, y, r);
}
#undef HOFA_PATH_ESTRIN7
#undef HOFA_PATH_VECTOR
#endif

/* Two outputs' jets at once (q == p for an odd last one), in registers where 8 jets or fewer are
   read (the pair's chains side by side, so that their operations overlap), else in memory. */
#if defined(__GNUC__) /* kept out of line: the common case below stays small enough to inline */
__attribute__((noinline, unused)) static void
#else
static inline void
#endif
hofa_path_pair_any(const hofa_path* path, int jets, const hofa_path_point* p,
                                      const hofa_path_point* q, double* r) {
  double x[32], y[32];
#ifndef HOFA_PATH_SMALL
  if (jets <= 8) {
    const int top = p->degree > q->degree ? p->degree : q->degree;
    hofa_path_pair8(top, p->a, p->degree, p->tau, q->a, q->degree, q->tau, x, y);
  } else
#endif
  {
    hofa_path_divide(jets, p, x);
    if (q != p) hofa_path_divide(jets, q, y);
  }
  hofa_path_write(path, jets, p, x, r);
  if (q != p) hofa_path_write(path, jets, q, y, r);
}

/* The same, by Estrin's scheme for two minimum-snap pieces (the common case): an output's jets
   whatever the other's piece, inside its path or beyond it. */
static inline void hofa_path_pair(const hofa_path* path, int jets, const hofa_path_point* p, const hofa_path_point* q,
                                  double* r) {
#ifndef HOFA_PATH_SMALL
  if (jets == 4 && p->degree <= 7 && q->degree <= 7) {
    hofa_path_snap_pair(path, p, q, r);
    return;
  }
#endif
  hofa_path_pair_any(path, jets, p, q, r);
}

/* r(o, k) = r_o^(k)(t) into r[o + outputs k] (outputs x jets, column-major, the law's layout) for
   each output on the path; the other outputs' entries are left as they are. At most 16 outputs on
   the path and 32 jets. Every output's jets in one pass over its coefficients (repeated synthetic
   division, or Estrin's scheme for minimum snap), two outputs at a time. */
static inline void hofa_path_jets_at(const hofa_path* path, hofa_path_cursor* cursor, double t, double* r) {
  const int jets = path->jets < 32 ? path->jets : 32;
  if (jets <= 0) return;
  hofa_path_point held[2];
  int count = 0;
  const double* knots = path->knots;
  const double* c = path->coefficients;
  for (int o = 0; o < path->outputs && count < 16; ++o) {
    const int n = path->pieces[o], d = path->degree[o];
    if (n <= 0) continue;
    const int piece = hofa_path_piece(knots, n, t, &cursor->piece[count]);
    const double at = t < knots[0] ? knots[0] : t > knots[n] ? knots[n] : t;
    hofa_path_point* point = &held[count & 1]; /* the pair's first or second */
    point->output = o, point->degree = d < 31 ? d : 31, point->a = c + piece * (d + 1);
    point->tau = at - knots[piece], point->beyond = t - at;
    if ((++count & 1) == 0) hofa_path_pair(path, jets, &held[0], &held[1], r);
    knots += n + 1;
    c += n * (d + 1);
  }
  if (count & 1) hofa_path_pair(path, jets, &held[0], &held[0], r);
}
/* The same without a cursor: each output's piece searched afresh. */
static inline void hofa_path_jets(const hofa_path* path, double t, double* r) {
  hofa_path_cursor cursor = {{0}};
  hofa_path_jets_at(path, &cursor, t, r);
}
#endif
#ifndef HOFA_LOOP_EFFECTS_DEFINED
#define HOFA_LOOP_EFFECTS_DEFINED
/* The trials a law's sampled_lanes runs side by side: two SIMD registers of doubles (AVX-512),
   four (AVX2) or eight (SSE2), so that two chains of operations overlap. */
#define HOFA_LAW_LANES 16
/* Zero-initialized: the ideal loop. Pointers are NULL where an effect is off. */
typedef struct hofa_loop_effects {
  const double* plant_parameters; /* parameters: the plant's (NULL: the law's) */
  const double* input_lower;      /* inputs: u at the plant is clipped to [lower, upper] */
  const double* input_upper;      /* (NULL: unlimited; +-inf for one unlimited side) */
  const double* uz1_lower;        /* uz1: the range of u_z1 the limits allow; where set (and */
  const double* uz1_upper;        /* input_lower, input_upper), the law runs allocated (allocated_law) */
  long* saturated_samples;        /* inputs: samples at which each input was at a limit */
  /* 3: samples at which the exact law's loops lost authority to the limits (allocated_law): u_z1
     held or moved (the z1 loops), u_z2 scaled (the z2 loops), the input clipped (every loop; also
     the observer's rejecting law's, cut at the plant); NULL: not counted */
  long* allocation_samples;
  const double* noise_sigma;      /* state_size: Gaussian noise on the state the law reads */
  unsigned long long noise_seed;  /* the noise sequence's seed */
  long delay_samples;             /* u of t_k reaches the plant at t_(k + delay); u(t_0) before */
  double* delay_line;             /* inputs x delay_samples doubles of scratch */
  /* accelerations added to q^(m) in the plant at time t (coordinates; NULL: none) */
  void (*disturbance)(void* context, double t, double* accelerations);
  void* disturbance_context;
  double plant_tolerance; /* per plant step, RK4 with its 3rd-order estimate (0: 1e-11) */
  long* plant_steps;      /* plant steps taken, added to */
  /* inputs: each actuator's first-order lag a' = (u - a) / tau between the input applied and the
     plant's dynamics, tau in seconds (0: none), a(t_0) = u(t_0); exact over each hold. NULL: none */
  const double* input_lag;
  /* What the controller reads: 0 the state (plus noise); 1 the coordinates q only (plus their
     noise), the derivatives by backward differences; 2 (or any other value) q only, through the
     law's observer (observer_step; NaN without one), whose disturbance estimate the law cancels
     (rejecting_law) except while u_z1 is held */
  int estimator;
  const double* observer_start; /* state_size + disturbances: the first estimate (NULL: q at t_0, 0) */
  double disturbance_ramp;      /* seconds over which the law takes the estimated d in (0: at once) */
  double* estimation_error;     /* state_size: with an estimator, the largest |estimate - state| per entry */
  const hofa_path* reference_path; /* the references of the outputs on it, in place of the law's (NULL: the law's) */
  const double* envelope_lower;    /* state_size: a state outside [lower, upper] ends the run as a */
  const double* envelope_upper;    /* divergence does (NULL: no envelope; +-inf for an open side) */
  /* the instants t_k in [steady_start, steady_end] whose error a summary sums (end <= start, as both 0: the second half) */
  double steady_start;
  double steady_end;
} hofa_loop_effects;
#endif

typedef struct hofa_law_v1 {
  int abi_version; /* HOFA_LAW_ABI_VERSION */
  const char* model;
  const char* tool_version;
  const char* spec_digest; /* FNV-1a 64 of the spec's canonical text, hex */
  const char* method;
  int order; /* m */
  int coordinates; /* n */
  int inputs; /* r */
  int state_size; /* n m */
  int parameters;
  int outputs;
  int reference_jet_count;
  int gains;
  int output_jet_count;
  int uz1; /* 2r - n */
  int uz2; /* n - r */
  int singularities;
  const char* const* state_names; /* state_size */
  const char* const* input_names; /* inputs */
  const char* const* output_names; /* outputs */
  const char* const* parameter_names; /* parameters (NULL if none) */
  const char* const* gain_names; /* gains */
  const char* const* singularity_names; /* singularities (NULL if none) */
  const int* output_degrees; /* outputs: d_o, the characteristic's degree */
  const int* numerator_terms; /* outputs: p_o + 1; gains hold a_0..a_{d-1}, b_0..b_p per output */
  const double* default_parameters; /* parameters (NULL if none, or given at run time) */
  const double* default_gains; /* gains (NULL if given at run time) */
  const double* output_map; /* outputs x coordinates: y = C q */
  const double* input_map; /* inputs x inputs: u = P u_z */
  int disturbances; /* the observer's lumped disturbances' jets, d, d', ... per name (0 without one) */
  int disturbance_jets; /* jets per disturbance (0 without an observer) */
  const char* const* disturbance_names; /* disturbances / disturbance_jets: the coordinates they act on (NULL if none) */
  const double* observer_bandwidth; /* coordinates: rad/s (NULL without an observer) */
  const int* integral_action; /* outputs: 1 where the output's loop integrates its error (NULL: none; see exact_law) */
  /* ds/dt of the plant, eq. (2) */
  void (*plant)(const double* state, const double* input, const double* parameters,
                double* state_derivative);
  /* ds/dt = parts(:, 0) + parts(:, 1:) u: the plant's drift and input matrix, state_size x (inputs + 1) */
  void (*plant_parts)(const double* state, const double* parameters, double* parts);
  /* u of the exact law (docs/design.md §2); reference: outputs x reference_jets, and with
     integral_action one column more, the integrals xi_o = int_0^t (y_o - r_o) dt (0 for an output
     without): every law's reference and reference_jets' is then outputs x (reference_jets + 1) */
  int (*exact_law)(const double* state, const double* reference, const double* parameters,
                   const double* gains, double margin, double* input);
  /* u_z1 = alpha, eq. (41); NULL without u_z1 */
  int (*leftover_law)(const double* state, const double* reference, const double* parameters,
                      const double* gains, double margin, double* uz1);
  /* u_z2 of eq. (33) from given u_z1 jets (uz1 x (order + 1)); NULL without z1 */
  int (*paper_law)(const double* state, const double* uz1_jets, const double* reference,
                   const double* parameters, const double* gains, double margin, double* uz2);
  /* u of the exact law with u_z1 held within [uz1_lower, uz1_upper] (docs/design.md §2);
     NULL without z1 or u_z1 */
  int (*saturated_law)(const double* state, const double* reference, const double* parameters,
                       const double* gains, const double* uz1_lower, const double* uz1_upper,
                       double margin, double* input);
  /* the saturated law's u allocated within [input_lower, input_upper], u_z2 first, and the z1 loop
     closed with the u_z1 allocated (hofa/numerics/allocation.h, docs/design.md §2); where authority
     is not NULL, which loops lost it: 0 none, 1 u_z1 held or moved (the z1 loops), 2 u_z2 scaled
     (the z2 loops too), 3 clipped (HOFA_ALLOCATION_*, the worst of the call). NULL without z1 or
     u_z1, and in a C target whose spec has no limits */
  int (*allocated_law)(const double* state, const double* reference, const double* parameters,
                       const double* gains, const double* uz1_lower, const double* uz1_upper,
                       const double* input_lower, const double* input_upper, double margin,
                       int* authority, double* input);
  /* P of u = P u_z at the parameters, inputs x inputs; NULL without z1 or u_z1 */
  int (*input_map_at)(const double* parameters, double margin, double* input_map);
  /* r(o, k) = r_o^(k)(t), outputs x reference_jets (with integral_action one column more, of 0s) */
  void (*reference_jets)(double t, double* reference);
  /* y_o^(0~d_o-1) per output along the exact closed loop */
  int (*output_jets)(const double* state, const double* reference, const double* parameters,
                     const double* gains, double margin, double* jets);
  /* the divisors the laws guard (Remark 3) */
  void (*singularity_measures)(const double* state, const double* reference,
                               const double* parameters, const double* gains, double margin,
                               double* measures);
  /* the observer (docs/design.md §2): the estimate (state, disturbances) one sample h later, from
     q measured then and the input held over the sample; NULL without an observer */
  void (*observer_step)(const double* estimate, const double* measured, const double* input,
                        const double* parameters, double h, double* next);
  /* u of the exact law of the model with disturbances (disturbances: per name its jets) on the
     q^(m) of disturbance_names, which it cancels; NULL without observer disturbances */
  int (*rejecting_law)(const double* state, const double* reference, const double* parameters,
                       const double* gains, const double* disturbances, double margin,
                       double* input);
  /* The sampled closed loop under the exact law, fused (detail::sampled_loop at the law's sizes),
     with the effects (NULL: none): samples + 1 instants t_k = k h; rows k of the column-major
     (samples + 1)-row arrays states, inputs (as applied), references (r_o) and linear_outputs
     (y_o of the linear loops, advanced from linear_state by linear_step: per output, the
     d_o x (d_o + 4) row-major [e^(A h), input gain] of LinearClosedLoop). Returns the first k
     whose state exceeds limit, else samples + 1. */
  long (*sampled_run)(const double* initial_state, const double* parameters, const double* gains,
                      double margin, long samples, double h, double limit,
                      const hofa_loop_effects* effects, const double* linear_step,
                      double* linear_state, double* states, double* inputs, double* references,
                      double* linear_outputs, int* guard_activations);
  /* sampled_run for HOFA_LAW_LANES trials side by side (the SIMD lanes of detail::Lanes), each
     its own, keeping what a sweep reads of each run in place of its rows: lane l's initial state
     at initial_states + l state_size, its effects at effects + l; per output o, the sum of
     (y_o - r_o)^2 (y = C q) over the effects' steady window (t_k >= samples h / 2 by default),
     in the order of k, at steady_squares + l outputs + o (not of the whole window where it
     diverged); finite[l], whether every
     state, output and input applied was finite until it ended; sampled_run's result in
     finished[l], guard_activations + l counting its clips. Every lane's numbers are those of
     its trial alone. NULL: run the trials one by one. */
  void (*sampled_lanes)(const double* initial_states, const double* parameters,
                        const double* gains, double margin, long samples, double h, double limit,
                        const hofa_loop_effects* effects, double* steady_squares, int* finite,
                        long* finished, int* guard_activations);
} hofa_law_v1;

/* The entry point of a shared object built with HOFA_DEFINE_C_ENTRY. */
typedef const hofa_law_v1* (*hofa_law_v1_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* HOFA_LAW_V1_DEFINED */
