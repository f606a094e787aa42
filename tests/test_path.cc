// Reference paths (docs/design.md §2 "Missions"): the minimum-derivative path through
// waypoints against its closed form and its optimality, its continuity at the knots, and the C
// evaluator (path.h) against the polynomial it holds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <random>

#include "hofa/base/error.h"
#include "hofa/law/reference_path.h"
#include "hofa/numerics/path_design.h"
#include "hofa/numerics/smoothstep.h"

namespace {

using hofa::PathCondition;
using hofa::PathProblem;
using hofa::PiecewisePolynomial;

// Waypoints at `times` with `values`, at rest through `rest` at both ends.
PathProblem through(const std::vector<double>& times, const std::vector<double>& values, int rest, int k, int degree) {
  PathProblem p;
  p.knots = times;
  p.minimized = k;
  p.continuity = 2 * k - 2;
  p.degree = degree;
  const int n = static_cast<int>(times.size()) - 1;
  for (int i = 0; i <= n; ++i) p.conditions.push_back({i, 0, values[static_cast<std::size_t>(i)]});
  for (int m = 1; m <= rest; ++m) {
    p.conditions.push_back({0, m, 0});
    p.conditions.push_back({n, m, 0});
  }
  return p;
}

double largest_jump(const PiecewisePolynomial& p, int derivative) {
  double jump = 0;
  for (int i = 1; i < p.pieces(); ++i) {
    const double t = p.knots[static_cast<std::size_t>(i)];
    // The piece before, at its end, from its own coefficients (value() at t takes the piece after).
    const double tau = t - p.knots[static_cast<std::size_t>(i) - 1];
    double before = 0;
    for (int j = p.degree; j >= derivative; --j) {
      double falling = 1;
      for (int q = 0; q < derivative; ++q) falling *= j - q;
      before = before * tau + falling * p.coefficients[static_cast<std::size_t>((i - 1) * (p.degree + 1) + j)];
    }
    const double after = p.value(t, derivative);
    jump = std::max(jump, std::abs(before - after) / (1 + std::abs(after)));
  }
  return jump;
}

}  // namespace

TEST(Path, TwoWaypointsAtRestAreTheKnownMinimumSnapSegment) {
  // From 0.3 to 2.3 over [1, 3.5], at rest through jerk: p = w0 + (w1 - w0)(35 s^4 - 84 s^5 + 70 s^6 - 20 s^7).
  const PiecewisePolynomial p = hofa::minimum_derivative_path(through({1, 3.5}, {0.3, 2.3}, 3, 4, 7));
  const double T = 2.5, delta = 2.0;
  const double expected[8] = {0.3, 0, 0, 0, 35 * delta / std::pow(T, 4), -84 * delta / std::pow(T, 5),
                              70 * delta / std::pow(T, 6), -20 * delta / std::pow(T, 7)};
  for (int j = 0; j < 8; ++j) EXPECT_NEAR(p.coefficients[static_cast<std::size_t>(j)], expected[j], 1e-12) << "c_" << j;
}

TEST(Path, MinimumJerkAndAccelerationHaveTheirClosedFormsToo) {
  // Minimum jerk at rest through acceleration: 10 s^3 - 15 s^4 + 6 s^5; acceleration: 3 s^2 - 2 s^3.
  const PiecewisePolynomial jerk = hofa::minimum_derivative_path(through({0, 2}, {0, 1}, 2, 3, 5));
  const PiecewisePolynomial acceleration = hofa::minimum_derivative_path(through({0, 2}, {0, 1}, 1, 2, 3));
  for (const double s : {0.1, 0.37, 0.5, 0.81}) {
    EXPECT_NEAR(jerk.value(2 * s), 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5), 1e-13);
    EXPECT_NEAR(acceleration.value(2 * s), 3 * s * s - 2 * s * s * s, 1e-13);
  }
}

TEST(Path, SixRandomWaypointsArePassedContinuouslyAndNoPerturbationCostsLess) {
  std::mt19937_64 random(20261224);
  std::uniform_real_distribution<double> uniform(-2, 2), gap(0.5, 3);
  std::vector<double> times{0}, values{uniform(random)};
  for (int i = 1; i < 6; ++i) times.push_back(times.back() + gap(random)), values.push_back(uniform(random));
  // Degree 9 where minimum snap needs 7: the freedom left is what the optimizer settles.
  const PathProblem problem = through(times, values, 3, 4, 9);
  const PiecewisePolynomial p = hofa::minimum_derivative_path(problem);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(p.value(times[i]), values[i], 1e-12) << "waypoint " << i;
  EXPECT_NEAR(p.value(times.back()), values.back(), 1e-12);
  for (int m = 0; m <= 6; ++m) EXPECT_LE(largest_jump(p, m), 1e-9) << "derivative " << m;
  // The optimum over all functions is of degree 7 in each piece: the degree-9 terms vanish.
  const PiecewisePolynomial seventh = hofa::minimum_derivative_path(through(times, values, 3, 4, 7));
  for (double t = times.front(); t <= times.back(); t += 0.173) EXPECT_NEAR(p.value(t), seventh.value(t), 1e-9);
  // Feasible perturbations: directions in the null space of the constraints (on the degree-9
  // coefficients), each at a random scale.
  const int terms = 10, pieces = p.pieces(), unknowns = pieces * terms;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(0, unknowns);
  const auto add = [&](const Eigen::RowVectorXd& row) {
    A.conservativeResize(A.rows() + 1, Eigen::NoChange);
    A.row(A.rows() - 1) = row;
  };
  const auto derivative_row = [&](int piece, double tau, int m) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(unknowns);
    for (int j = m; j < terms; ++j) {
      double falling = 1;
      for (int q = 0; q < m; ++q) falling *= j - q;
      row[piece * terms + j] = falling * std::pow(tau, j - m);
    }
    return row;
  };
  for (int i = 0; i < pieces; ++i) {
    const double T = times[static_cast<std::size_t>(i) + 1] - times[static_cast<std::size_t>(i)];
    add(derivative_row(i, 0, 0));
    add(derivative_row(i, T, 0));
    if (i + 1 < pieces) {
      for (int m = 1; m <= 6; ++m) add(derivative_row(i, T, m) - derivative_row(i + 1, 0, m));
    }
  }
  for (int m = 1; m <= 3; ++m) {
    add(derivative_row(0, 0, m));
    add(derivative_row(pieces - 1, times.back() - times[times.size() - 2], m));
  }
  const Eigen::MatrixXd kernel = Eigen::FullPivLU<Eigen::MatrixXd>(A).kernel();
  ASSERT_GT(kernel.cols(), 0);
  const double best = p.cost(4);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd direction(kernel.cols());
    for (Eigen::Index i = 0; i < direction.size(); ++i) direction[i] = normal(random);
    const Eigen::VectorXd delta = kernel * direction * std::pow(10.0, -3 + 3 * (uniform(random) + 2) / 4) / (kernel * direction).norm();
    PiecewisePolynomial q = p;
    for (int i = 0; i < unknowns; ++i) q.coefficients[static_cast<std::size_t>(i)] += delta[i];
    EXPECT_GT(q.cost(4), best * (1 + 1e-12)) << "trial " << trial;
    EXPECT_NEAR(q.value(times[2]), values[2], 1e-9);  // still feasible
  }
}

extern "C" void path_jets_lane_by_lane(const hofa_path* path, double t, double* r);  // path_lane_by_lane.c
#if defined(__GNUC__)  // this unit has the vector form that path_lane_by_lane.c is compared with
static_assert(sizeof(hofa_path_lanes) == 2 * sizeof(double), "path.h's vector form");
#endif

TEST(Path, TheCEvaluatorIsThePolynomialAndContinuesAsItsTaylorPolynomialBeyond) {
  const PiecewisePolynomial p = hofa::minimum_derivative_path(through({0, 1.5, 4, 6}, {0, 2, -1, 0.5}, 3, 4, 7));
  // Two outputs: the first on the path, the second keeping what is there.
  const hofa::ReferencePath path({p, std::nullopt}, 5);
  double r[10];
  for (const double t : {0.0, 0.2, 1.5, 2.7, 4.0, 5.99, 6.0}) {
    for (double& x : r) x = 7;
    path.jets(t, r);
    for (int k = 0; k < 5; ++k) {
      EXPECT_NEAR(r[0 + 2 * k], p.value(t, k), 1e-11 * (1 + std::abs(p.value(t, k)))) << "t " << t << " k " << k;
      EXPECT_EQ(r[1 + 2 * k], 7);
    }
  }
  // Beyond the ends (at rest through jerk), the Taylor polynomial of degree 4: the snap at the
  // end stays, the rest follows from it, r(t_N + b) = r + snap b^4 / 24.
  const double snap = p.value(6, 4), b = 1.5;
  path.jets(6 + b, r);
  EXPECT_NEAR(r[0], 0.5 + snap * std::pow(b, 4) / 24, 1e-10);
  EXPECT_NEAR(r[2], snap * std::pow(b, 3) / 6, 1e-10);
  EXPECT_NEAR(r[8], snap, 1e-10);
  // With jets through jerk only, an end at rest holds: the end point before t_0 and after t_N.
  const hofa::ReferencePath held({p}, 4);
  double s4[4];
  held.jets(9, s4);
  EXPECT_NEAR(s4[0], 0.5, 1e-12);
  for (int k = 1; k < 4; ++k) EXPECT_NEAR(s4[k], 0, 1e-12);
  held.jets(-1, s4);
  EXPECT_NEAR(s4[0], 0, 1e-12);
  // With a velocity at the end, the continuation is its Taylor polynomial: r(t) = r + r' dt + ...
  PathProblem moving = through({0, 2}, {0, 1}, 0, 4, 7);
  moving.conditions.push_back({0, 1, 0});
  moving.conditions.push_back({0, 2, 0});
  moving.conditions.push_back({0, 3, 0});
  moving.conditions.push_back({1, 1, 0.5});
  moving.conditions.push_back({1, 2, 0});
  moving.conditions.push_back({1, 3, 0});
  const PiecewisePolynomial m = hofa::minimum_derivative_path(moving);
  const hofa::ReferencePath ahead({m}, 4);
  double s[4];
  ahead.jets(3, s);
  EXPECT_NEAR(s[0], 1 + 0.5 * 1, 1e-12);
  EXPECT_NEAR(s[1], 0.5, 1e-12);
  EXPECT_NEAR(s[2], 0, 1e-12);
}

// A run's cursor (hofa_path_jets_at) changes the time a sample takes, never its jets: along a run
// forwards, backwards, with jumps, beyond both ends and at NaN, one cursor gives the bits of a
// fresh search, and the lane-by-lane form the vector form's. Three outputs on the path (a pair
// and an odd one, of degrees 7 and 5) beside one that keeps the law's reference.
TEST(Path, ACursorAndTheVectorFormChangeNoBit) {
  const PiecewisePolynomial snap = hofa::minimum_derivative_path(through({0, 1, 2.5, 3, 5}, {0, 1, -1, 2, 0}, 3, 4, 7));
  const PiecewisePolynomial jerk = hofa::minimum_derivative_path(through({0.5, 2, 4}, {1, 0, 1}, 2, 3, 5));
  const PiecewisePolynomial other = hofa::minimum_derivative_path(through({-1, 0, 6}, {0, 3, 1}, 3, 4, 7));
  std::vector<double> times;
  for (int i = -300; i <= 700; ++i) times.push_back(0.01 * i);  // a run at 100 Hz from -3 s to 7 s
  for (int i = 700; i >= -300; i -= 7) times.push_back(0.01 * i);  // backwards
  std::mt19937 random(5);
  std::uniform_real_distribution<double> anywhere(-4, 8);
  for (int i = 0; i < 500; ++i) times.push_back(anywhere(random));  // jumps
  times.push_back(std::nan(""));
  for (const int jets : {4, 3, 6}) {
    const hofa::ReferencePath path({snap, std::nullopt, jerk, other}, jets);
    hofa_path_cursor cursor{};
    for (const double t : times) {
      std::vector<double> along(4 * static_cast<std::size_t>(jets), 7.0), fresh = along, lanes = along;
      path.jets(t, along.data(), cursor);
      path.jets(t, fresh.data());
      path_jets_lane_by_lane(&path.c(), t, lanes.data());
      for (std::size_t i = 0; i < along.size(); ++i) {
        EXPECT_EQ(std::memcmp(&along[i], &fresh[i], sizeof(double)), 0) << "t " << t << " entry " << i;
        EXPECT_EQ(std::memcmp(&lanes[i], &fresh[i], sizeof(double)), 0) << "t " << t << " entry " << i;
      }
      for (int k = 0; k < jets && t >= 0.5 && t <= 4; ++k) {  // on the path, its polynomial
        const double value = jerk.value(t, k);
        EXPECT_NEAR(along[static_cast<std::size_t>(2 + 4 * k)], value, 1e-11 * (1 + std::abs(value))) << t << " " << k;
      }
      EXPECT_EQ(along[1], 7);  // off the path: the law's
    }
  }
}

TEST(Path, RefusesTimesThatDoNotIncreaseAndConditionsThatContradict) {
  EXPECT_THROW((void)hofa::minimum_derivative_path(through({0, 2, 2}, {0, 1, 2}, 3, 4, 7)), hofa::Error);
  PathProblem twice = through({0, 2}, {0, 1}, 3, 4, 7);
  twice.conditions.push_back({1, 0, 3});  // the end at 1 and at 3
  try {
    (void)hofa::minimum_derivative_path(twice);
    FAIL() << "no error";
  } catch (const hofa::Error& e) {
    EXPECT_EQ(e.message(), "the waypoints do not determine one path: a condition is missing or two contradict each other");
  }
}

// A stop inside the path (derivatives 1..k-1 fixed at an inner knot): the derivatives k..2k-2
// may jump there, as the optimum's natural conditions say, and nothing else does. Without that
// freedom the conditions overdetermine the path; with continuity forced past the stops, minimum
// snap of degree 9 takes y through 0, 0, 0, 4, 0, 0 to -35.
TEST(Path, AStopInsideLetsOnlyTheNaturalDerivativesJump) {
  PathProblem p;
  p.knots = {0, 3, 7, 11, 15, 18};
  const double y[] = {0, 0, 0, 4, 0, 0};
  const bool stop[] = {true, false, true, true, false, true};
  p.minimized = 5, p.continuity = 8, p.degree = 9;
  for (int i = 0; i < 6; ++i) {
    p.conditions.push_back({i, 0, y[i]});
    for (int m = 1; m <= 4 && stop[i]; ++m) p.conditions.push_back({i, m, 0});
  }
  const PiecewisePolynomial path = hofa::minimum_derivative_path(p);
  double lowest = 0, highest = 0;  // through the free knot at 15 it swings below 0, as the optimum does
  for (double t = 0; t <= 18; t += 0.01) lowest = std::min(lowest, path.value(t)), highest = std::max(highest, path.value(t));
  EXPECT_GT(lowest, -0.5);
  EXPECT_NEAR(highest, 4, 1e-9);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(path.value(p.knots[static_cast<std::size_t>(i)]), y[i], 1e-12);
  // Continuous through the 4th derivative at every knot (a law that reads the 4th needs it);
  // through the 8th at the free knot 3; at the stop 7 the 5th jumps.
  for (int m = 0; m <= 4; ++m) EXPECT_LE(largest_jump(path, m), 1e-9) << m;
  PiecewisePolynomial first_two = path;
  first_two.knots = {0, 3, 7};  // pieces 0 and 1: the free knot at 3 alone
  first_two.coefficients.resize(20);
  for (int m = 5; m <= 8; ++m) EXPECT_LE(largest_jump(first_two, m), 1e-8) << m;
  PiecewisePolynomial at_stop = path;
  at_stop.knots = {3, 7, 11};  // pieces 1 and 2: the stop at 7
  at_stop.coefficients.assign(path.coefficients.begin() + 10, path.coefficients.begin() + 30);
  EXPECT_GT(largest_jump(at_stop, 5), 1e-6);
}

// The spec's smoothstep: 0 below 0, 1 above 1, symmetric about 1/2, its first six derivatives
// vanishing at both ends (C^6), each derivative the difference quotient of the one before.
TEST(Smoothstep, IsASixTimesContinuousStep) {
  EXPECT_EQ(hofa_smoothstep(0, -0.5), 0);
  EXPECT_EQ(hofa_smoothstep(0, 0), 0);
  EXPECT_EQ(hofa_smoothstep(0, 1), 1);
  EXPECT_EQ(hofa_smoothstep(0, 7), 1);
  EXPECT_NEAR(hofa_smoothstep(0, 0.5), 0.5, 1e-15);
  for (const double x : {0.1, 0.3, 0.77}) EXPECT_NEAR(hofa_smoothstep(0, x) + hofa_smoothstep(0, 1 - x), 1, 1e-14);
  // Near an end the n-th derivative is of order e^(7 - n): 1716 7!/(7 - n)! e^(7 - n) and less.
  const double e = 1e-3;
  for (int n = 1; n <= 6; ++n) {
    double bound = 1716 * std::pow(e, 7 - n);
    for (int i = 7 - n + 1; i <= 7; ++i) bound *= i;
    EXPECT_LE(std::abs(hofa_smoothstep(n, e)), bound) << n;
    EXPECT_LE(std::abs(hofa_smoothstep(n, 1 - e)), bound) << n;
    EXPECT_EQ(hofa_smoothstep(n, 1.5), 0);
  }
  EXPECT_GT(std::abs(hofa_smoothstep(7, 1e-9)), 1e3);  // the 7th jumps: C^6, not C^7
  for (int n = 1; n <= 7; ++n) {
    for (const double x : {0.2, 0.5, 0.9}) {
      const double h = 1e-6, quotient = (hofa_smoothstep(n - 1, x + h) - hofa_smoothstep(n - 1, x - h)) / (2 * h);
      EXPECT_NEAR(hofa_smoothstep(n, x), quotient, 1e-5 * (1 + std::abs(hofa_smoothstep(n - 1, x)) + std::abs(quotient)))
          << n << " at " << x;
    }
  }
  double previous = 0;
  for (double x = 0; x <= 1; x += 1e-3) EXPECT_GE(hofa_smoothstep(0, x), previous), previous = hofa_smoothstep(0, x);
}
