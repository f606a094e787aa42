// The assigned linear loops as the sampled loop (law/sampled_loop.h) steps them beside the plant:
// their gains' and states' layout, each output's input v_o, and their exact step over a hold.
// Embedded in every generated header with the sampled loop.
#pragma once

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
template <class Window, class Real>
inline void step_linear_loops(const GainsLayout& layout, const double* step, const Window& window,
                              const Real* w, Real* next) noexcept {
  // Unrolled at a law's fixed sizes (GCC and Clang): the degrees become constants, and the rows
  // straight-line code.
#pragma GCC unroll 16
  for (int o = 0, offset = 0; o < layout.outputs; offset += layout.degrees[o], ++o) {
    const int d = layout.degrees[o];
#pragma GCC unroll 16
    for (int i = 0; i < d; ++i, step += d + 4) {
      Real free = step[0] * w[offset];          // e^(A h) w
      double forced = step[d] * window(o, 0);  // the input's part, the same in every lane
#pragma GCC unroll 16
      for (int j = 1; j < d; ++j) free += step[j] * w[offset + j];
#pragma GCC unroll 4
      for (int j = 1; j < 4; ++j) forced += step[d + j] * window(o, j);
      next[offset + i] = free + forced;
    }
  }
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
