/* The plain-C view of a generated control law (ABI version 1), CasADi style.
 *
 * A generated header defines `<model>::law_v1()` returning this struct when this header
 * is included before it, and, with HOFA_DEFINE_C_ENTRY, the entry point
 * `hofa_law_v1_entry()` that `hofa sim` loads from a shared object. Arrays are in the
 * storage order (column-major) of the generated Eigen types; sizes are the header's k*
 * constants. Each law returns the number of guard activations of that call (Remark 3). */
#ifndef HOFA_LAW_V1_DEFINED
#define HOFA_LAW_V1_DEFINED

/* The layout below. 2 since `sampled_run` was added; a law of another version is refused by
   hofa::Law::load (and rebuilt by hofa sim, whose cache is keyed by this text). */
#define HOFA_LAW_ABI_VERSION 2

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hofa_law_v1 {
  int abi_version; /* HOFA_LAW_ABI_VERSION */
  const char* model;
  const char* tool_version;
  const char* spec_digest; /* FNV-1a 64 of the spec's canonical text, hex */
  const char* method;
  int order, coordinates, inputs, state_size, parameters, outputs, reference_jet_count, gains, output_jet_count, uz1, uz2,
      singularities;
  const char* const* state_names;     /* state_size */
  const char* const* input_names;     /* inputs */
  const char* const* output_names;    /* outputs */
  const char* const* parameter_names; /* parameters (NULL if none) */
  const char* const* gain_names;      /* gains */
  const int* output_degrees;          /* outputs: d_o, the characteristic's degree */
  const int* numerator_terms;         /* outputs: p_o + 1; gains hold a_0..a_{d-1}, b_0..b_p per output */
  const double* default_parameters;   /* parameters (NULL if none) */
  const double* default_gains;        /* gains */
  const double* output_map;           /* outputs x coordinates: y = C q */
  const double* input_map;            /* inputs x inputs: u = P u_z */
  void (*plant)(const double* state, const double* input, const double* parameters, double* state_derivative);
  int (*exact_law)(const double* state, const double* reference, const double* parameters, const double* gains,
                   double margin, double* input);
  /* u_z1 = alpha, eq. (41); NULL without u_z1 */
  int (*leftover_law)(const double* state, const double* reference, const double* parameters, const double* gains,
                      double margin, double* uz1);
  /* u_z2 of eq. (33) from given u_z1 jets (uz1 x (order+1)); NULL without z1 */
  int (*paper_law)(const double* state, const double* uz1_jets, const double* reference, const double* parameters,
                   const double* gains, double margin, double* uz2);
  void (*reference_jets)(double t, double* reference); /* outputs x reference_jets */
  int (*output_jets)(const double* state, const double* reference, const double* parameters, const double* gains,
                     double margin, double* jets);
  void (*singularity_measures)(const double* state, const double* reference, const double* parameters,
                               const double* gains, double margin, double* measures);
  /* The sampled closed loop under the exact law, fused (<model>::sampled_run): samples + 1
     instants t_k = k h; rows k of the column-major (samples + 1)-row arrays states, inputs,
     references (r_o) and linear_outputs (y_o of the linear loops, advanced from linear_state
     by linear_step: per output, the d_o x (d_o + 4) row-major [e^(A h), input gain] of
     LinearClosedLoop). Returns the first k whose state exceeds limit, else samples + 1. NULL in
     a law generated before it: the runtime then runs the loop sample by sample. */
  long (*sampled_run)(const double* initial_state, const double* parameters, const double* gains, double margin,
                      long samples, double h, double limit, const double* linear_step, double* linear_state,
                      double* states, double* inputs, double* references, double* linear_outputs,
                      int* guard_activations);
} hofa_law_v1;

/* The entry point of a shared object built with HOFA_DEFINE_C_ENTRY. */
typedef const hofa_law_v1* (*hofa_law_v1_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* HOFA_LAW_V1_DEFINED */
