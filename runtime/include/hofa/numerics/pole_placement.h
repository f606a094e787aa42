// Linear state feedback for the linear baseline (linear_baseline.h): monic polynomials, the
// characteristic polynomial of a matrix, controllability, and MIMO pole placement.
// Polynomials are monic, their coefficients c_0..c_{d-1} lowest first (c_d = 1 implied), the
// layout of a characteristic in the Gains (sampled_loop.h GainsLayout).
#pragma once

#include <Eigen/Core>

namespace hofa {

// The monic product of two monic polynomials.
[[nodiscard]] Eigen::VectorXd polynomial_product(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

// The roots of a monic polynomial: the eigenvalues of its companion matrix.
[[nodiscard]] Eigen::VectorXcd polynomial_roots(const Eigen::VectorXd& monic);

// det(s I - M) through M's eigenvalues (symmetric functions of a cluster of eigenvalues are
// well conditioned even where each eigenvalue of a multiple root is not).
[[nodiscard]] Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixXd& M);

// The rank of [B, A B, ..., A^(N-1) B] (singular values above 1e-9 of the largest; each block
// scaled to unit norm first, so that the powers of A do not drown the rank).
[[nodiscard]] int controllability_rank(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

// K with det(s I - (A - B K)) = target, for controllable (A, B) with any number of inputs:
// a feedback F (fixed-seed random, none at the first try) that makes A - B F cyclic and a
// combination b = B g of the inputs that controls it alone, then Ackermann's formula for b,
// K = F + g e_N^T W^-1 target(A - B F), W = [b, (A - B F) b, ...]. The first try whose closed
// loop has the target's coefficients (1e-6 relative) is taken; throws hofa::Error if none does.
[[nodiscard]] Eigen::MatrixXd place_poles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                          const Eigen::VectorXd& target);

// Relative distance of two monic polynomials of one degree: max_k |a_k - b_k| / max(1, |b_k|).
[[nodiscard]] double polynomial_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

}  // namespace hofa
