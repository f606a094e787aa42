// The bicopter's float law in a flight controller's loop: every 1 ms the state in, the rotor
// forces out. The airframe is stood in for by the spec's own plant, integrated by RK4 over
// each millisecond with the forces held (a zero-order hold, as hofa sim flies it).
#include <math.h>
#include <stdio.h>

#include "bicopter/bicopter.h"

#define N BICOPTER_STATE_SIZE

// One RK4 step of h seconds of the plant with the input held.
static void fly(float* state, const float* force, float h) {
  const float* p = bicopter_default_parameters;
  float k1[N], k2[N], k3[N], k4[N], s[N];
  int i;
  bicopter_plant(state, force, p, k1);
  for (i = 0; i < N; ++i) s[i] = state[i] + 0.5f * h * k1[i];
  bicopter_plant(s, force, p, k2);
  for (i = 0; i < N; ++i) s[i] = state[i] + 0.5f * h * k2[i];
  bicopter_plant(s, force, p, k3);
  for (i = 0; i < N; ++i) s[i] = state[i] + h * k3[i];
  bicopter_plant(s, force, p, k4);
  for (i = 0; i < N; ++i) state[i] += h / 6.0f * (k1[i] + 2.0f * k2[i] + 2.0f * k3[i] + k4[i]);
}

int main(void) {
  float state[N] = {0};  // at rest at the origin, level
  float force[BICOPTER_INPUTS];
  int saturated[BICOPTER_INPUTS], guards = 0, step;
  float worst = 0.0f;  // the largest |x - x_ref| over the last 5 s
  for (step = 0; step < 10000; ++step) {  // 10 s at 1 kHz
    const float t = 0.001f * (float)step;
    guards += bicopter_control_step(state, t, bicopter_default_parameters, bicopter_default_gains,
                                    BICOPTER_DEFAULT_GUARD_MARGIN, force, saturated);
    if (step == 0) {
      printf("at rest: f1 = %.3f N, f2 = %.3f N\n", (double)force[BICOPTER_INPUT_F1],
             (double)force[BICOPTER_INPUT_F2]);
    }
    fly(state, force, 0.001f);
    if (t >= 5.0f) {
      const float error = fabsf(state[BICOPTER_STATE_X] - sinf(0.5f * (t + 0.001f)));
      if (error > worst) worst = error;
    }
  }
  printf("after 10 s: x = %.4f m, z = %.4f m, theta = %.4f rad\n", (double)state[BICOPTER_STATE_X],
         (double)state[BICOPTER_STATE_Z], (double)state[BICOPTER_STATE_THETA]);
  printf("largest |x - x_ref| over the last 5 s: %.1e m, %d guard activations\n", (double)worst, guards);
  return guards == 0 && worst < 1e-3f ? 0 : 1;
}
