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

// `value` within `fraction` of `figure`, both ways: a figure measured or quoted, guarded where
// it is. NaN and Inf fail.
#define EXPECT_NEAR_FIGURE(value, figure, fraction) \
  EXPECT_LE(std::abs((value) / (figure) - 1), (fraction)) << #value " = " << (value) << ", the figure " << (figure) << ": "

// The larger of a running maximum and x, NaN once either is: `std::max(largest, NaN)` keeps
// `largest`, so a NaN would vanish from the maximum it was taken into.
inline double larger(double largest, double x) { return std::isnan(largest) || std::isnan(x) ? NAN : std::max(largest, x); }

// The worst of many comparisons and where it was, for every random test. A non-finite value
// on either side fails by itself: `worst = std::max(worst, d)` drops a NaN d, so a law that
// returned NaN once passed.
class Comparison {
 public:
  // relative_difference(actual, expected) at `point` (the index of the random point).
  void relative(double actual, double expected, long point) {
    add(relative_difference(actual, expected), actual, expected, point);
  }
  // |actual - expected|, for figures that are absolute by nature (deviations, known solutions).
  void absolute(double actual, double expected, long point) { add(std::abs(actual - expected), actual, expected, point); }
  // A difference the caller scaled (and the two values it came from).
  void difference(double d, double actual, double expected, long point) { add(d, actual, expected, point); }

  [[nodiscard]] double worst() const { return non_finite_ > 0 ? INFINITY : worst_; }

  // Prints and records the figure as `name`; expects every value finite and the worst <= bound.
  void expect_at_most(double bound, const std::string& name = "largest_relative_difference") const {
    expect_within(-INFINITY, bound, name);
  }

  // The same for a figure bounded on both sides, low <= worst <= high: a gap that must be there
  // (a run without the fix), or a figure the documentation quotes.
  void expect_within(double low, double high, const std::string& name) const {
    char bounds[64], line[320];
    if (std::isinf(low)) std::snprintf(bounds, sizeof bounds, "bound %.3g", high);
    else std::snprintf(bounds, sizeof bounds, "bounds [%.3g, %.3g]", low, high);
    std::snprintf(line, sizeof line, "%s = %.3g at point %ld (%.17g vs %.17g) over %ld comparisons, %s\n", name.c_str(),
                  worst_, worst_point_, worst_actual_, worst_expected_, count_, bounds);
    std::fputs(line, stdout);
    ::testing::Test::RecordProperty(name, figure(worst()));
    EXPECT_GT(count_, 0) << name << ": nothing compared";
    EXPECT_EQ(non_finite_, 0) << name << ": " << non_finite_ << " non-finite values, the first at point "
                              << first_non_finite_;
    EXPECT_GE(worst_, low) << line;
    EXPECT_LE(worst_, high) << line;
  }

 private:
  void add(double d, double actual, double expected, long point) {
    ++count_;
    if (!std::isfinite(actual) || !std::isfinite(expected) || !std::isfinite(d)) {
      if (non_finite_++ == 0) first_non_finite_ = point;
      return;
    }
    if (d > worst_ || worst_point_ < 0) worst_ = d, worst_point_ = point, worst_actual_ = actual, worst_expected_ = expected;
  }

  double worst_ = 0, worst_actual_ = 0, worst_expected_ = 0;
  long worst_point_ = -1, count_ = 0, non_finite_ = 0, first_non_finite_ = -1;
};

// Uniform doubles from a fixed seed, so a failure reproduces.
class RandomPoints {
 public:
  explicit RandomPoints(unsigned seed = 20261213) : engine_(seed) {}
  double uniform(double low, double high) { return std::uniform_real_distribution<double>(low, high)(engine_); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace hofa_test
