// The two safety nets of every generated law (Remark 3 of the seed paper; docs/design.md §2,
// "Numerics and guards"): a divisor kept away from zero, and no NaN or Inf leaving a law. Each
// generated header embeds the text between the embed markers into its namespace `detail` (so
// that it depends on the standard library and Eigen only); the runtime and the tests include
// this header.
#pragma once

#include <cmath>

namespace hofa {
namespace detail {
// hofa:embed begin
// The smallest |divisor| a law accepts unless told otherwise (Remark 3).
constexpr double kDefaultGuardMargin = 1e-2;

// Remark 3: keeps a divisor at least `margin` away from zero and counts each clip. A clipped
// divisor keeps its sign; a zero of either sign and NaN become +margin, so that the law does not
// depend on the sign of a zero, which the order of a sum's terms decides.
// operations: 2
inline double guard(double value, double margin, int* activations) noexcept {
  if (std::abs(value) >= margin) return value;
  if (activations != nullptr) ++*activations;
  return value < 0.0 ? -margin : margin;
}

// No NaN or Inf leaves a law: a non-finite entry becomes 0 and counts as a guard activation.
// operations: n + 1 for n entries (a sum and a test)
template <typename Vector>
inline void finite_or_zero(Vector& v, int* activations) noexcept {
  double sum = 0.0;  // scalar adds: Eigen's packet sum() reloads the entries just stored
  for (int i = 0; i < v.size(); ++i) sum += v.data()[i];
  if (std::isfinite(sum)) return;  // the common case: one test
  for (int i = 0; i < v.size(); ++i) {
    if (std::isfinite(v.data()[i])) continue;
    v.data()[i] = 0.0;
    if (activations != nullptr) ++*activations;
  }
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
