// A path through given values: the piecewise polynomial that minimizes the integral of its
// squared k-th derivative (minimum snap for k = 4) subject to values of its derivatives at the
// knots and continuity between the pieces, solved as the closed-form linear system of that
// quadratic program (its KKT conditions), not by an iterative optimizer (docs/design.md §2
// "Missions"). Waypoint missions and CSV references are both such paths.
#pragma once

#include <vector>

namespace hofa {

// p^(derivative)(knots[knot]) = value.
struct PathCondition {
  int knot = 0;
  int derivative = 0;
  double value = 0;
};

struct PathProblem {
  std::vector<double> knots;  // t_0 < t_1 < ... < t_N: N pieces
  std::vector<PathCondition> conditions;
  int minimized = 4;   // k: the integral of (p^(k))^2 over [t_0, t_N]
  // Derivatives 0..continuity equal on both sides of each inner knot, but where the knot fixes
  // its derivative j (1 <= j < minimized): there the derivative 2 minimized - 1 - j may jump,
  // as the optimum's natural conditions say (with continuity 2 minimized - 2, the path is the
  // optimum over all functions that meet the conditions).
  int continuity = 6;
  int degree = 7;  // of each piece; at least continuity + 1
};

// Per piece i, degree + 1 coefficients c_j of (t - knots[i])^j.
struct PiecewisePolynomial {
  std::vector<double> knots;
  int degree = 0;
  std::vector<double> coefficients;  // pieces x (degree + 1)

  [[nodiscard]] int pieces() const { return static_cast<int>(knots.size()) - 1; }
  // p^(derivative)(t) on [t_0, t_N] (the first or last piece's polynomial beyond).
  [[nodiscard]] double value(double t, int derivative = 0) const;
  // The integral of (p^(k))^2 over [t_0, t_N].
  [[nodiscard]] double cost(int k) const;
};

// Throws hofa::Error (without a place: the caller adds the spec's) where the knots do not increase
// or the conditions do not determine one path ("the waypoints leave the path undetermined" or
// "contradict each other").
[[nodiscard]] PiecewisePolynomial minimum_derivative_path(const PathProblem& problem);

}  // namespace hofa
