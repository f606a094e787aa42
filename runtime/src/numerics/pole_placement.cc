#include "hofa/numerics/pole_placement.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <random>
#include <sstream>

#include "hofa/base/error.h"

namespace hofa {

Eigen::VectorXd polynomial_product(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  // Full coefficient vectors with the leading 1, multiplied, the leading 1 dropped.
  Eigen::VectorXd fa(a.size() + 1), fb(b.size() + 1);
  fa << a, 1;
  fb << b, 1;
  Eigen::VectorXd product = Eigen::VectorXd::Zero(fa.size() + fb.size() - 1);
  for (Eigen::Index i = 0; i < fa.size(); ++i)
    for (Eigen::Index j = 0; j < fb.size(); ++j) product[i + j] += fa[i] * fb[j];
  return product.head(product.size() - 1);
}

Eigen::VectorXcd polynomial_roots(const Eigen::VectorXd& monic) {
  const Eigen::Index d = monic.size();
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(d, d);
  for (Eigen::Index k = 0; k + 1 < d; ++k) companion(k, k + 1) = 1;
  companion.row(d - 1) = -monic.transpose();
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
}

Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd roots = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  Eigen::VectorXcd full = Eigen::VectorXcd::Zero(roots.size() + 1);  // lowest first, leading last
  full[0] = 1;
  for (Eigen::Index i = 0; i < roots.size(); ++i) {  // multiply by (s - root_i)
    for (Eigen::Index k = i + 1; k > 0; --k) full[k] = full[k - 1] - roots[i] * full[k];
    full[0] *= -roots[i];
  }
  return full.head(roots.size()).real();
}

double polynomial_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double worst = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / std::max(1.0, std::abs(b[k])));
  return worst;
}

int controllability_rank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index N = A.rows(), r = B.cols();
  Eigen::MatrixXd W(N, N * r);
  Eigen::MatrixXd block = B;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double norm = block.norm();
    if (norm > 0) block /= norm;
    W.middleCols(k * r, r) = block;
    block = A * block;
  }
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(W).singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) rank += sigma[i] > 1e-9 * sigma[0];
  return rank;
}

namespace {

// p(M) = M^N + c_{N-1} M^(N-1) + ... + c_0 I by Horner's rule.
Eigen::MatrixXd evaluated(const Eigen::VectorXd& monic, const Eigen::MatrixXd& M) {
  Eigen::MatrixXd value = Eigen::MatrixXd::Identity(M.rows(), M.cols());
  for (Eigen::Index k = monic.size() - 1; k >= 0; --k) {
    value = M * value;
    value.diagonal().array() += monic[k];
  }
  return value;
}

// Ackermann's formula for the single input b: k with det(s I - (M - b k)) = target.
Eigen::RowVectorXd ackermann(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& target) {
  const Eigen::Index N = M.rows();
  Eigen::MatrixXd W(N, N);
  W.col(0) = b;
  for (Eigen::Index k = 1; k < N; ++k) W.col(k) = M * W.col(k - 1);
  const Eigen::RowVectorXd last = Eigen::RowVectorXd::Unit(N, N - 1);
  // e_N^T W^-1, as the solution of W^T x = e_N.
  const Eigen::RowVectorXd row = W.transpose().colPivHouseholderQr().solve(last.transpose()).transpose();
  return row * evaluated(target, M);
}

}  // namespace

Eigen::MatrixXd place_poles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& target) {
  const Eigen::Index N = A.rows(), r = B.cols();
  std::mt19937 engine(20261213);  // fixed seed: the same K on every run and machine
  const auto uniform = [&] { return 2.0 * (engine() / 4294967296.0) - 1.0; };  // [-1, 1)
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff()) / std::max(1e-300, B.cwiseAbs().maxCoeff());
  double best = INFINITY;
  constexpr int kTries = 16;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(r, N);
    if (attempt > 0)
      for (Eigen::Index i = 0; i < F.size(); ++i) F.data()[i] = scale * uniform();
    Eigen::VectorXd g(r);
    for (Eigen::Index i = 0; i < r; ++i) g[i] = uniform();
    const Eigen::MatrixXd M = A - B * F;
    const Eigen::MatrixXd K = F + g * ackermann(M, B * g, target);
    if (!K.allFinite()) continue;
    const double distance = polynomial_distance(characteristic_polynomial(A - B * K), target);
    if (distance <= 1e-6) return K;
    best = std::min(best, distance);
  }
  std::ostringstream text;
  text << "pole placement failed: no try of " << kTries << " gave the closed loop the target polynomial "
       << "(best relative coefficient error " << best << ")";
  throw Error({}, text.str());
}

}  // namespace hofa
