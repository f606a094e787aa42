// The state of integral action (docs/design.md §2 "Integral action"), written once: the systems of
// the sampled loop keep it (hofa::simulate's and a generated sampled_run's), and each generated
// header whose law integrates embeds the text between the embed markers into its namespace
// `detail`.
#pragma once

#include "hofa/numerics/lanes.h"

namespace hofa {
namespace detail {
// hofa:embed begin
// Per output o whose loop integrates its error (integral[o] != 0), xi_o = int_0^t (y_o - r_o) dt
// over the samples the controller has seen, by the trapezoidal rule: 0 at the first sample, then
// xi_o += (t_k - t_(k-1)) (e_o(t_(k-1)) + e_o(t_k)) / 2, with y = C q of the state as measured;
// 0 for the other outputs. Anti-windup by conditional integration: after a sample whose command
// was at or beyond a limit (limited()) the integrals keep their values to the next. Real: double,
// or Lanes for trials side by side (each lane its own).
template <class Real>
struct ErrorIntegrals {
  Real xi[16];     // per output (at most 16, as a spec has coordinates)
  Real error[16];  // e_o at the last sample
  Real open = 1.0;  // 0 where the last sample's command was at a limit (the next step holds)
  double last = 0;
  bool started = false;
  ErrorIntegrals() noexcept {
    for (int o = 0; o < 16; ++o) xi[o] = 0.0, error[o] = 0.0;
  }
  // Whether lane l's command u (inputs entries) is at or beyond [lower, upper] (as the plant's
  // clip counts it: NaN is not; no limits: never): the step to the next sample then holds. (The
  // command, not the input a delay holds at the plant: what a controller knows of its own.)
  template <class Input>
  void limited(int l, const Input& u, int inputs, const double* lower, const double* upper) noexcept {
    bool at = false;
    for (int i = 0; i < inputs && lower != nullptr; ++i) at = at || u[i] <= lower[i] || u[i] >= upper[i];
    lane(open, l) = at ? 0.0 : 1.0;
  }
  // The sample at t, the next after the last: C is outputs x coordinates, column-major; the
  // state's first entries are q.
  template <class State, class ReferenceJets>
  void sample(double t, const int* integral, int outputs, int coordinates, const double* output_map,
              const State& state, const ReferenceJets& reference) noexcept {
    for (int o = 0; o < outputs; ++o) {
      if (integral[o] == 0) continue;
      Real y = output_map[o] * state[0];
      for (int j = 1; j < coordinates; ++j) y += output_map[o + j * outputs] * state[j];
      const Real e = y - reference(o, 0);
      if (started) xi[o] = select(open > 0.0, xi[o] + (error[o] + e) * (0.5 * (t - last)), xi[o]);
      error[o] = e;
    }
    last = t, started = true;
  }
  // The integrals (lane l's) into column `jets` of a law's reference (law_abi.h integral_action).
  template <class ReferenceJets>
  void into(ReferenceJets& reference, int jets, int l = 0) const noexcept {
    for (int o = 0; o < reference.rows(); ++o) reference(o, jets) = lane(xi[o], l);
  }
};
// hofa:embed end
}  // namespace detail
}  // namespace hofa
