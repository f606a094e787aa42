#include "hofa/numerics/path_design.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>

#include "hofa/base/error.h"

namespace hofa {
namespace {

// j (j - 1) ... (j - m + 1): the factor of s^(j - m) in the m-th derivative of s^j.
double falling(int j, int m) {
  double f = 1;
  for (int i = 0; i < m; ++i) f *= j - i;
  return f;
}

}  // namespace

double PiecewisePolynomial::value(double t, int derivative) const {
  const int n = pieces();
  int piece = static_cast<int>(std::upper_bound(knots.begin(), knots.end() - 1, t) - knots.begin()) - 1;
  piece = std::clamp(piece, 0, n - 1);
  const double tau = t - knots[static_cast<std::size_t>(piece)];
  const double* c = coefficients.data() + static_cast<std::ptrdiff_t>(piece) * (degree + 1);
  double v = 0;
  for (int j = degree; j >= derivative; --j) v = v * tau + falling(j, derivative) * c[j];
  return v;
}

double PiecewisePolynomial::cost(int k) const {
  double total = 0;
  for (int i = 0; i < pieces(); ++i) {
    const double T = knots[static_cast<std::size_t>(i) + 1] - knots[static_cast<std::size_t>(i)];
    const double* c = coefficients.data() + static_cast<std::ptrdiff_t>(i) * (degree + 1);
    for (int j = k; j <= degree; ++j) {
      for (int l = k; l <= degree; ++l) {
        const int power = j + l - 2 * k + 1;
        total += falling(j, k) * falling(l, k) * c[j] * c[l] * std::pow(T, power) / power;
      }
    }
  }
  return total;
}

// The unknowns: per piece i the coefficients a_ij of s^j, s = (t - t_i) / T_i in [0, 1], so
// that every row is of order one whatever the pieces' lengths; p_i^(m) = T_i^-m sum_j
// (j)_m a_ij s^(j - m). The KKT system of min (1/2) a' H a subject to A a = b is
// [H A'; A 0] [a; lambda] = [0; b], sparse (each row touches one or two pieces).
PiecewisePolynomial minimum_derivative_path(const PathProblem& problem) {
  const int n = static_cast<int>(problem.knots.size()) - 1, D = problem.degree, k = problem.minimized;
  if (n < 1) throw Error({}, "a path needs two knots or more");
  if (D < problem.continuity + 1 || k < 1 || D < k || D > 31) throw Error({}, "a path's degree must exceed its continuity and its minimized derivative");
  std::vector<double> T(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    T[static_cast<std::size_t>(i)] = problem.knots[static_cast<std::size_t>(i) + 1] - problem.knots[static_cast<std::size_t>(i)];
    if (!(T[static_cast<std::size_t>(i)] > 0) || !std::isfinite(problem.knots[static_cast<std::size_t>(i) + 1])) {
      throw Error({}, "the times of a path must increase");
    }
  }
  const int terms = D + 1, unknowns = n * terms;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> rhs;
  const auto at = [&](int piece, int j) { return piece * terms + j; };
  int row = 0;
  // A row of A, scaled to its largest entry (and its value with it).
  const auto add_row = [&](std::vector<std::pair<int, double>> row_entries, double value) {
    double largest = 0;
    for (const auto& [column, x] : row_entries) largest = std::max(largest, std::abs(x));
    for (const auto& [column, x] : row_entries) {
      entries.emplace_back(unknowns + row, column, x / largest);
      entries.emplace_back(column, unknowns + row, x / largest);
    }
    rhs.push_back(value / largest);
    ++row;
  };
  for (const PathCondition& c : problem.conditions) {
    if (c.knot < 0 || c.knot > n || c.derivative < 0 || c.derivative > D || !std::isfinite(c.value)) {
      throw Error({}, "a path's condition is out of range");
    }
    const int piece = c.knot < n ? c.knot : n - 1;
    const double s = c.knot < n ? 0 : 1, Tm = std::pow(T[static_cast<std::size_t>(piece)], c.derivative);
    std::vector<std::pair<int, double>> r;
    for (int j = c.derivative; j <= D; ++j) {
      const double x = falling(j, c.derivative) * std::pow(s, j - c.derivative);
      if (x != 0) r.emplace_back(at(piece, j), x);
    }
    add_row(std::move(r), c.value * Tm);
  }
  // The orders that may jump at each inner knot: 2k - 1 - j where the knot fixes derivative j.
  std::vector<std::vector<bool>> jumps(static_cast<std::size_t>(n) + 1, std::vector<bool>(static_cast<std::size_t>(D) + 1, false));
  for (const PathCondition& c : problem.conditions) {
    const int order = 2 * k - 1 - c.derivative;
    if (c.derivative >= 1 && c.derivative < k && order <= D) jumps[static_cast<std::size_t>(c.knot)][static_cast<std::size_t>(order)] = true;
  }
  for (int knot = 1; knot < n; ++knot) {
    const double before = T[static_cast<std::size_t>(knot) - 1], after = T[static_cast<std::size_t>(knot)];
    const double scale = std::min(before, after);
    for (int m = 0; m <= problem.continuity; ++m) {
      if (jumps[static_cast<std::size_t>(knot)][static_cast<std::size_t>(m)]) continue;
      std::vector<std::pair<int, double>> r;
      for (int j = m; j <= D; ++j) r.emplace_back(at(knot - 1, j), falling(j, m) * std::pow(scale / before, m));
      r.emplace_back(at(knot, m), -falling(m, m) * std::pow(scale / after, m));
      add_row(std::move(r), 0);
    }
  }
  // H: 2 T_i^(1 - 2k) (j)_k (l)_k / (j + l - 2k + 1), scaled so that its largest entry is one.
  std::vector<Eigen::Triplet<double>> cost;
  double largest = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = k; j <= D; ++j) {
      for (int l = k; l <= D; ++l) {
        const double h = 2 * std::pow(T[static_cast<std::size_t>(i)], 1 - 2 * k) * falling(j, k) * falling(l, k) / (j + l - 2 * k + 1);
        cost.emplace_back(at(i, j), at(i, l), h);
        largest = std::max(largest, std::abs(h));
      }
    }
  }
  for (const auto& e : cost) entries.emplace_back(e.row(), e.col(), e.value() / largest);
  const int size = unknowns + row;
  Eigen::SparseMatrix<double> K(size, size);
  K.setFromTriplets(entries.begin(), entries.end());
  K.makeCompressed();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(size);
  for (int r = 0; r < row; ++r) b[unknowns + r] = rhs[static_cast<std::size_t>(r)];
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(K);
  if (lu.info() != Eigen::Success || row > unknowns) {
    throw Error({}, "the waypoints do not determine one path: a condition is missing or two contradict each other");
  }
  Eigen::VectorXd x = lu.solve(b);
  x += lu.solve(b - K * x);  // one step of refinement
  const double residual = (K * x - b).lpNorm<Eigen::Infinity>();
  if (!x.allFinite() || !(residual <= 1e-9 * (1 + b.lpNorm<Eigen::Infinity>()))) {
    throw Error({}, "the waypoints do not determine one path: a condition is missing or two contradict each other");
  }
  PiecewisePolynomial path;
  path.knots = problem.knots;
  path.degree = D;
  path.coefficients.resize(static_cast<std::size_t>(unknowns));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= D; ++j) {
      path.coefficients[static_cast<std::size_t>(at(i, j))] = x[at(i, j)] / std::pow(T[static_cast<std::size_t>(i)], j);
    }
  }
  return path;
}

}  // namespace hofa
