// Characteristic polynomials from a bandwidth (docs/design.md §2 "Designs from a bandwidth").
// Every shape gives the monic polynomial of degree d whose constant term is w^d, w^d p(s / w),
// from its normalized polynomial p (p(0) = 1, leading coefficient 1): so w is the geometric mean
// of the roots' magnitudes and every shape has the high-frequency asymptote w^d / s^d.
//   binomial     (s + 1)^d: every root at -w, no overshoot (the default)
//   butterworth  the roots evenly on the left half of the circle of radius w
//   bessel       the reverse Bessel polynomial scaled to p(0) = 1 (SciPy's norm='phase')
//   itae         the ITAE-optimal step responses (Dorf and Bishop, Modern Control Systems,
//                Table 5.6), degree 1 to 6
#pragma once

#include <ginac/ginac.h>

#include <optional>
#include <string>
#include <vector>

namespace hofa {

// p_0 .. p_d of the shape named `shape` at degree d >= 1: exact where the shape's coefficients
// are rational (binomial, itae), else the exact value of the nearest doubles. nullopt for a
// name that is no shape or an ITAE degree past the table's.
[[nodiscard]] std::optional<std::vector<GiNaC::numeric>> normalized_shape(const std::string& shape, int degree);

// "binomial, butterworth, bessel, itae": what a message lists.
[[nodiscard]] std::string shape_names();
[[nodiscard]] bool is_shape(const std::string& shape);
inline constexpr int kItaeDegrees = 6;

}  // namespace hofa
