// One control step of a flight controller with the float C law: no Eigen, no heap.
#include <planar_quadrotor/planar_quadrotor.h>

#include <stdio.h>

// The references at t, then the law's input for the measured state; returns the guard
// activations (> 0: a divisor was clipped near the singular set, Remark 3).
static int control_step(float t, const float state[PLANAR_QUADROTOR_STATE_SIZE],
                        float input[PLANAR_QUADROTOR_INPUTS]) {
  float reference[PLANAR_QUADROTOR_REFERENCE_SIZE];
  planar_quadrotor_reference_jets(t, reference);
  return planar_quadrotor_exact_law(state, reference, planar_quadrotor_default_parameters,
                                    planar_quadrotor_default_gains,
                                    PLANAR_QUADROTOR_DEFAULT_GUARD_MARGIN, input);
}

int main(void) {
  const float rest[PLANAR_QUADROTOR_STATE_SIZE] = {0};
  float input[PLANAR_QUADROTOR_INPUTS];
  const int guard_activations = control_step(0.0f, rest, input);
  printf("u at rest: %s = %.4f, %s = %.4f (%d guard activations)\n", planar_quadrotor_input_names[0],
         (double)input[0], planar_quadrotor_input_names[1], (double)input[1], guard_activations);
  return guard_activations == 0 && input[0] > 9.8f ? 0 : 1;  // u1 = g + 8 z_ref'(0) = 17.8
}
