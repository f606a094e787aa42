// Small helpers shared by the tests: relative comparison and random points.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace hofa_test {

// |a - b| / max(1, |a|, |b|): relative for large values, absolute near zero.
inline double relative_difference(double a, double b) {
  return std::abs(a - b) / std::max({1.0, std::abs(a), std::abs(b)});
}

// A figure for RecordProperty: 3 significant digits, any magnitude.
inline std::string figure(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

#define EXPECT_RELATIVELY_CLOSE(a, b, tolerance) \
  EXPECT_LE(::hofa_test::relative_difference((a), (b)), (tolerance)) << #a " = " << (a) << ", " #b " = " << (b)

// Uniform doubles from a fixed seed, so a failure reproduces.
class RandomPoints {
 public:
  explicit RandomPoints(unsigned seed = 20261213) : engine_(seed) {}
  double uniform(double low, double high) { return std::uniform_real_distribution<double>(low, high)(engine_); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace hofa_test
