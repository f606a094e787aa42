// The derivatives of measured coordinates by backward differences, as the sampled loop takes
// them where the controller reads q only (--measure coordinates). Embedded in every generated
// header with the sampled loop (law/sampled_loop.h).
#pragma once

#include <type_traits>

namespace hofa {
namespace detail {
// hofa:embed begin
// The state from q measured at t_k: q^(j) by the j-th backward difference over h, the samples
// before t_0 taken as the first (so the derivatives start at zero); `history` keeps the last m
// measurements, the newest first.
template <class Coordinates, class State>
inline void estimate_by_differences(const Coordinates& q, long k, double h, State& history, State& estimate) noexcept {
  const int coordinates = static_cast<int>(q.size()), order = static_cast<int>(history.size()) / coordinates;
  for (int j = order - 1; j >= 0; --j) {
    for (int i = 0; i < coordinates; ++i) history[j * coordinates + i] = k == 0 || j == 0 ? q[i] : history[(j - 1) * coordinates + i];
  }
  double scale = 1;  // h^-j
  for (int j = 0; j < order; ++j, scale /= h) {
    for (int i = 0; i < coordinates; ++i) {
      typename std::decay<decltype(q[0])>::type difference = 0.0;  // sum over l of (-1)^l C(j, l) q(t_(k-l))
      double binomial = 1;
      for (int l = 0; l <= j; ++l) {
        difference += ((l & 1) != 0 ? -binomial : binomial) * history[l * coordinates + i];
        binomial = binomial * (j - l) / (l + 1);
      }
      estimate[j * coordinates + i] = difference * scale;
    }
  }
}

// hofa:embed end
}  // namespace detail
}  // namespace hofa
