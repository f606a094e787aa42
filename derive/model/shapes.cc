#include "model/shapes.h"

#include <cmath>

namespace hofa {
namespace {

// A double as the exact rational it is.
GiNaC::numeric exactly(double x) {
  int exponent = 0;
  const double mantissa = std::frexp(x, &exponent);  // x = mantissa 2^exponent, 0.5 <= |mantissa| < 1
  const auto integer = static_cast<long long>(std::ldexp(mantissa, 53));
  return GiNaC::numeric(integer) * GiNaC::numeric(2).power(exponent - 53);
}

// a_k = prod_{j=1..k} cos((j - 1) g) / sin(j g), g = pi / (2d): the Butterworth polynomial's
// coefficients in closed form, a_k for k <= d/2 and the rest mirrored (a_k = a_{d-k} exactly).
std::vector<GiNaC::numeric> butterworth(int d) {
  const long double g = 3.14159265358979323846264338327950288L / (2.0L * d);
  std::vector<GiNaC::numeric> p(static_cast<std::size_t>(d) + 1, GiNaC::numeric(1));
  long double a = 1;
  for (int k = 1; 2 * k <= d; ++k) {
    a *= std::cos((k - 1) * g) / std::sin(k * g);
    p[static_cast<std::size_t>(k)] = p[static_cast<std::size_t>(d - k)] = exactly(static_cast<double>(a));
  }
  return p;
}

// theta_d(s) = sum_k (d + k)! / (2^k k! (d - k)!) s^(d - k), then p(s) = theta_d(alpha s) / theta_d(0)
// with alpha^d = theta_d(0): p_j = c_j alpha^(j - d).
std::vector<GiNaC::numeric> bessel(int d) {
  std::vector<long double> c(static_cast<std::size_t>(d) + 1);
  for (int k = 0; k <= d; ++k) {
    long double term = 1;  // (d + k)! / (2^k k! (d - k)!), as a running product
    for (long i = d - k + 1; i <= static_cast<long>(d) + k; ++i) term *= static_cast<long double>(i);
    for (long i = 1; i <= k; ++i) term /= 2.0L * static_cast<long double>(i);
    c[static_cast<std::size_t>(d - k)] = term;
  }
  const long double alpha = std::pow(c[0], 1.0L / d);
  std::vector<GiNaC::numeric> p;
  for (int j = 0; j <= d; ++j) {
    p.push_back(j == 0 || j == d ? GiNaC::numeric(1)
                                 : exactly(static_cast<double>(c[static_cast<std::size_t>(j)] * std::pow(alpha, j - d))));
  }
  return p;
}

// Dorf and Bishop, Table 5.6: s^d + ... + w^d, p_0 first.
std::vector<GiNaC::numeric> itae(int d) {
  static const char* const table[kItaeDegrees][kItaeDegrees + 1] = {
      {"1", "1"},
      {"1", "7/5", "1"},
      {"1", "43/20", "7/4", "1"},
      {"1", "27/10", "17/5", "21/10", "1"},
      {"1", "17/5", "11/2", "5", "14/5", "1"},
      {"1", "79/20", "149/20", "43/5", "33/5", "13/4", "1"},
  };
  std::vector<GiNaC::numeric> p;
  for (int j = 0; j <= d; ++j) p.push_back(GiNaC::numeric(table[d - 1][j]));
  return p;
}

}  // namespace

std::optional<std::vector<GiNaC::numeric>> normalized_shape(const std::string& shape, int degree) {
  if (degree < 1) return std::nullopt;
  if (shape == "binomial") {
    std::vector<GiNaC::numeric> p;
    for (int j = 0; j <= degree; ++j) p.push_back(GiNaC::binomial(GiNaC::numeric(degree), GiNaC::numeric(j)));
    return p;
  }
  if (shape == "butterworth") return butterworth(degree);
  if (shape == "bessel") return bessel(degree);
  if (shape == "itae" && degree <= kItaeDegrees) return itae(degree);
  return std::nullopt;
}

std::string shape_names() { return "binomial, butterworth, bessel, itae"; }

bool is_shape(const std::string& shape) {
  return shape == "binomial" || shape == "butterworth" || shape == "bessel" || shape == "itae";
}

}  // namespace hofa
