// One control step of a flight controller with the float C law: no Eigen, no heap.
#include <planar_quadrotor/planar_quadrotor.h>

#include <stdio.h>

int main(void) {
  // Every array entry has its index macro, in the spec's order: state[PLANAR_QUADROTOR_STATE_X_D1]
  // is x', parameters[PLANAR_QUADROTOR_PARAMETER_G] is g, gains[PLANAR_QUADROTOR_GAIN_A_X_0] a_x_0.
  const float state[PLANAR_QUADROTOR_STATE_SIZE] = {0};  // at rest
  float input[PLANAR_QUADROTOR_INPUTS];
  int saturated[PLANAR_QUADROTOR_INPUTS];
  // One sample as hofa sim takes it: the references at t, the exact law (held within the spec's
  // limits where it has them), the input clipped to them; returns the guard activations (> 0: a
  // divisor was clipped near the singular set, Remark 3).
  const int guard_activations = planar_quadrotor_control_step(
      state, 0.0f, planar_quadrotor_default_parameters, planar_quadrotor_default_gains,
      PLANAR_QUADROTOR_DEFAULT_GUARD_MARGIN, input, saturated);
  const int u1 = PLANAR_QUADROTOR_INPUT_U1, u2 = PLANAR_QUADROTOR_INPUT_U2;
  printf("u at rest: %s = %.4f, %s = %.4f (%d guard activations, g = %.1f)\n", planar_quadrotor_input_names[u1],
         (double)input[u1], planar_quadrotor_input_names[u2], (double)input[u2], guard_activations,
         (double)planar_quadrotor_default_parameters[PLANAR_QUADROTOR_PARAMETER_G]);
  return guard_activations == 0 && !saturated[u1] && input[u1] > 9.8f ? 0 : 1;  // u1 = g + 8 z_ref'(0) = 17.8
}
