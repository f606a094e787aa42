/* What a sampled run adds to the ideal closed loop (docs/design.md §2, "Real conditions"): a plant
 * whose parameters differ from the law's, input limits, actuators' lags, noise on what the law reads, a delay, a
 * disturbance; what the controller measures and how it estimates the rest; where the run may go. Plain C, so that the law ABI (law_abi.h) and every generated header share one
 * definition: both embed the text between the markers, at global scope. */
#pragma once

#include "hofa/law/path.h"

// hofa:embed begin
// hofa:embed law/path.h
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
// hofa:embed end
