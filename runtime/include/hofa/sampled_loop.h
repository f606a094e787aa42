// The sampled closed loop under zero-order hold (docs/design.md §2 "The sampled loop"), written
// once: hofa::simulate runs it for every controller at the law's run-time sizes, and each
// generated header embeds the text between the embed markers into its namespace `detail`, where
// its `sampled_run` runs it at the law's fixed sizes (so that the compiler unrolls it).
#pragma once

#include <cmath>

namespace hofa {
namespace detail {
// hofa:embed begin
// The Gains layout and the linear loops' sizes: per output o in turn, the characteristic
// a_0..a_{d_o - 1}, then the numerator b_0..b_{p_o} (gains); y_o^(0~d_o - 1) (linear state); the
// d_o x (d_o + 4) row-major [e^(A h), input gain] (linear step, read in order).
struct GainsLayout {
  int outputs;
  const int* degrees;          // d_o
  const int* numerator_terms;  // p_o + 1
  // Offsets of output o's entries; characteristic(outputs) and linear_state(outputs) are the
  // sizes. Every output has d_o >= 1 and p_o + 1 >= 1 (as every derived law does). (Loops, not
  // recursion: at a law's fixed sizes they fold to constants.)
  constexpr int characteristic(int o) const {
    int offset = 0;
    for (int i = 0; i < o; ++i) offset += degrees[i] + numerator_terms[i];
    return offset;
  }
  constexpr int numerator(int o) const { return characteristic(o) + degrees[o]; }
  constexpr int linear_state(int o) const {
    int offset = 0;
    for (int i = 0; i < o; ++i) offset += degrees[i];
    return offset;
  }
};

// Where a run writes: row k of each column-major array of `rows` rows.
struct SampledRecord {
  long rows;
  double* states;
  double* inputs;
  double* references;      // r_o(t_k)
  double* linear_outputs;  // y_o(t_k) of the linear closed loops
};

// v_o = b_o r_o^(0~p_o) at one instant (eq. 34, 42).
template <class ReferenceJets>
inline double linear_input(const GainsLayout& layout, const double* gains, const ReferenceJets& r,
                           int o) noexcept {
  const double* b = gains + layout.numerator(o);
  double v = b[0] * r(o, 0);
#pragma GCC unroll 16
  for (int j = 1; j < layout.numerator_terms[o]; ++j) v += b[j] * r(o, j);
  return v;
}

// w(t + h) = e^(A h) w(t) + (input gain) (v at t - 2h .. t + h), per output: the linear loops'
// exact discretization (LinearClosedLoop::discretize), into `next`.
template <class Window>
inline void step_linear_loops(const GainsLayout& layout, const double* step, const Window& window,
                              const double* w, double* next) noexcept {
  // Unrolled at a law's fixed sizes (GCC and Clang): the degrees become constants, and the rows
  // straight-line code.
#pragma GCC unroll 16
  for (int o = 0, offset = 0; o < layout.outputs; offset += layout.degrees[o], ++o) {
    const int d = layout.degrees[o];
#pragma GCC unroll 16
    for (int i = 0; i < d; ++i, step += d + 4) {
      double free = step[0] * w[offset];        // e^(A h) w
      double forced = step[d] * window(o, 0);  // the input's part
#pragma GCC unroll 16
      for (int j = 1; j < d; ++j) free += step[j] * w[offset + j];
#pragma GCC unroll 4
      for (int j = 1; j < 4; ++j) forced += step[d + j] * window(o, j);
      next[offset + i] = free + forced;
    }
  }
}

// The arithmetic per sample of sampled_loop() besides the system's calls, as written there: the
// bound test (2 per state entry), v (a product per numerator term, a sum between), the linear
// step (likewise per row of each step matrix, one more sum), three RK4 stages (2 per entry each)
// and the update (7 per entry).
constexpr int sampled_loop_operations(const GainsLayout& layout, int state_size) {
  int operations = 2 * state_size + 3 * 2 * state_size + 7 * state_size;
  for (int o = 0; o < layout.outputs; ++o) {
    const int d = layout.degrees[o];
    operations += 2 * layout.numerator_terms[o] - 1 + d * (2 * (d + 4) - 1);
  }
  return operations;
}

// The sampled closed loop for k = 0..samples: at t_k = k h the system's input at its reference
// jets, held over [t_k, t_k + h) while the plant takes one RK4 step from the state (`initial`
// at t = 0), and the linear loops advanced from `linear_state` by `linear_step`. Writes row k of
// `record`; returns k at the first state with an entry beyond `limit` or NaN (its state row
// written), else samples + 1. `linear_state` ends at the last sample's.
//
// System: the types State, Input, ReferenceJets (outputs x jets), Window (outputs x 4) and
// LinearState, Eigen matrices of fixed or dynamic size; state_size(), inputs(), reference_jets(),
// layout(), gains() and
//   void reference(double t, ReferenceJets& r);     r(o, k) = r_o^(k)(t)
//   void input(double t, const State& s, const ReferenceJets& r, Input& u);   the controller
//   void plant(const State& s, const Input& u, State& ds);    ds/dt, eq. (2)
template <class System>
long sampled_loop(System& system, const typename System::State& initial, long samples, double h,
                  double limit, const double* linear_step, double* linear_state,
                  const SampledRecord& record) {  // throws what the system's calls throw
  using State = typename System::State;
  const int n = system.state_size();
  const GainsLayout& layout = system.layout();
  using ReferenceJets = typename System::ReferenceJets;
  using LinearState = typename System::LinearState;
  State state = initial, stage = State::Zero(n), k1 = stage, k2 = stage, k3 = stage, k4 = stage;
  typename System::Input u = System::Input::Zero(system.inputs());
  ReferenceJets reference = ReferenceJets::Zero(layout.outputs, system.reference_jets());
  typename System::Window window = System::Window::Zero(layout.outputs, 4);  // v, t_(k-3) .. t_k
  LinearState w = LinearState::Zero(layout.linear_state(layout.outputs)), next = w;
  for (int i = 0; i < w.size(); ++i) w[i] = linear_state[i];
  for (int column = 2; column < 4; ++column) {  // v at -2h, -h
    system.reference((column - 4) * h, reference);
    for (int o = 0; o < layout.outputs; ++o) {
      window(o, column) = linear_input(layout, system.gains(), reference, o);
    }
  }
  long k = 0;
  bool diverged = false;
  for (;; ++k) {
    const double t = static_cast<double>(k) * h;
    system.reference(t, reference);
    system.input(t, state, reference, u);
    for (int i = 0; i < n; ++i) {
      record.states[i * record.rows + k] = state[i];
      diverged = diverged || !(std::abs(state[i]) <= limit);
    }
    if (diverged) break;
    for (int i = 0; i < u.size(); ++i) record.inputs[i * record.rows + k] = u[i];
    // The linear loops' step from t_(k-1) to t_k, over v at t_(k-3) .. t_k.
    for (int column = 0; column < 3; ++column) window.col(column) = window.col(column + 1);
    for (int o = 0; o < layout.outputs; ++o) {
      window(o, 3) = linear_input(layout, system.gains(), reference, o);
    }
    if (k > 0) {
      step_linear_loops(layout, linear_step, window, w.data(), next.data());
      w = next;
    }
    for (int o = 0, offset = 0; o < layout.outputs; offset += layout.degrees[o], ++o) {
      record.references[o * record.rows + k] = reference(o, 0);
      record.linear_outputs[o * record.rows + k] = w[offset];
    }
    if (k == samples) break;
    system.plant(state, u, k1);
    for (int i = 0; i < n; ++i) stage[i] = state[i] + (h / 2) * k1[i];
    system.plant(stage, u, k2);
    for (int i = 0; i < n; ++i) stage[i] = state[i] + (h / 2) * k2[i];
    system.plant(stage, u, k3);
    for (int i = 0; i < n; ++i) stage[i] = state[i] + h * k3[i];
    system.plant(stage, u, k4);
    for (int i = 0; i < n; ++i) state[i] += (h / 6) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  for (int i = 0; i < w.size(); ++i) linear_state[i] = w[i];
  return diverged ? k : samples + 1;
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
