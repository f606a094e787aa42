#include "hofa/control/linear_baseline.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "hofa/base/error.h"
#include "hofa/numerics/pole_placement.h"

namespace hofa {
namespace {

[[noreturn]] void refuse(const std::string& why) { throw Error({}, "--baseline linear: " + why); }

// A square matrix whose rows have at most unit norm: invertible unless its smallest singular value
// is within 1e-9 of zero (round-off of the differences aside).
bool invertible(const Eigen::MatrixXd& M) {
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  return sigma.allFinite() && sigma[sigma.size() - 1] > 1e-9;
}

// Newton's method on x = (q, u): the accelerations f(q, 0, u) and C q - r(0) vanish.
class EquilibriumEquations {
 public:
  EquilibriumEquations(const Law& law, const Eigen::VectorXd& parameters)
      : law_(law), parameters_(parameters), n_(law.coordinates()), r_(law.inputs()),
        C_(Eigen::Map<const Eigen::MatrixXd>(law.c().output_map, law.outputs(), law.coordinates())),
        target_(law.reference_jets(0).col(0)) {}

  [[nodiscard]] Eigen::VectorXd state(const Eigen::VectorXd& x) const {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(law_.state_size());
    s.head(n_) = x.head(n_);
    return s;
  }
  [[nodiscard]] Eigen::VectorXd accelerations(const Eigen::VectorXd& q_and_u) const {
    return law_.plant(state(q_and_u), q_and_u.tail(r_), parameters_).tail(n_);
  }
  [[nodiscard]] Eigen::VectorXd residual(const Eigen::VectorXd& x) const {
    Eigen::VectorXd e(n_ + C_.rows());
    e << accelerations(x), C_ * x.head(n_) - target_;
    return e;
  }
  // d residual / dx: central differences in q, exact columns in u (affine).
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n_ + C_.rows(), n_ + r_);
    for (int i = 0; i < n_; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      Eigen::VectorXd plus = x, minus = x;
      plus[i] += h, minus[i] -= h;
      J.col(i).head(n_) = (accelerations(plus) - accelerations(minus)) / (2 * h);
    }
    Eigen::VectorXd no_input = x;
    no_input.tail(r_).setZero();
    const Eigen::VectorXd drift = accelerations(no_input);
    for (int i = 0; i < r_; ++i) {
      Eigen::VectorXd unit = no_input;
      unit[n_ + i] = 1;
      J.col(n_ + i).head(n_) = accelerations(unit) - drift;
    }
    J.bottomLeftCorner(C_.rows(), n_) = C_;
    return J;
  }
  // The start: q with C q = r(0) in the least-squares sense (minimum norm), u = 0.
  [[nodiscard]] Eigen::VectorXd start() const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n_ + r_);
    x.head(n_) = C_.completeOrthogonalDecomposition().solve(target_);
    return x;
  }
  // "z'' = ..." or "x = r(0)": the equation of residual entry i.
  [[nodiscard]] std::string equation(int i) const {
    if (i < n_) return law_.state_names()[i] + std::string(law_.order(), '\'') + " = 0";
    return law_.output_names()[i - n_] + " = r(0)";
  }

 private:
  const Law& law_;
  const Eigen::VectorXd& parameters_;
  int n_, r_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd target_;
};

}  // namespace

Linearization linearize_at_first_reference(const Law& law, const Eigen::VectorXd& parameters) {
  if (law.outputs() != law.inputs()) {
    std::ostringstream text;
    text << "the equilibrium needs as many controlled outputs as inputs (outputs: " << law.outputs()
         << ", inputs: " << law.inputs() << ")";
    refuse(text.str());
  }
  // Newton's method with minimum-norm steps (the Jacobian is singular at u = 0 for a thrust
  // that tilts: x'' = u1 sin(theta)) and step halving while the residual grows.
  const EquilibriumEquations equations(law, parameters);
  Eigen::VectorXd x = equations.start();
  Eigen::VectorXd e = equations.residual(x);
  const double scale = std::max(1.0, e.cwiseAbs().maxCoeff());
  constexpr int kSteps = 50;
  for (int step = 0; step < kSteps && e.allFinite() && e.cwiseAbs().maxCoeff() > 1e-13 * scale; ++step) {
    const Eigen::VectorXd dx = equations.jacobian(x).completeOrthogonalDecomposition().solve(-e);
    double length = 1;
    Eigen::VectorXd next = x + dx, e_next = equations.residual(next);
    for (int halving = 0; halving < 30 && !(e_next.allFinite() && e_next.norm() < e.norm()); ++halving) {
      length /= 2;
      next = x + length * dx;
      e_next = equations.residual(next);
    }
    if (!(e_next.allFinite() && e_next.norm() < e.norm())) break;
    x = next, e = e_next;
  }
  Eigen::Index worst = 0;
  const double residual = e.allFinite() ? e.cwiseAbs().maxCoeff(&worst) : INFINITY;
  if (!(residual <= 1e-9 * scale)) {
    std::ostringstream text;
    text << "no equilibrium at the first reference (Newton's method from u = 0 ends with a residual of " << residual
         << " in " << equations.equation(static_cast<int>(worst)) << ")";
    refuse(text.str());
  }

  Linearization lin;
  lin.state = equations.state(x);
  lin.input = x.tail(law.inputs());
  const int N = law.state_size(), r = law.inputs();
  lin.A.resize(N, N);
  for (int j = 0; j < N; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(lin.state[j]));
    Eigen::VectorXd plus = lin.state, minus = lin.state;
    plus[j] += h, minus[j] -= h;
    lin.A.col(j) = (law.plant(plus, lin.input, parameters) - law.plant(minus, lin.input, parameters)) / (2 * h);
  }
  const Eigen::VectorXd drift = law.plant(lin.state, Eigen::VectorXd::Zero(r), parameters);
  lin.B.resize(N, r);
  for (int i = 0; i < r; ++i) lin.B.col(i) = law.plant(lin.state, Eigen::VectorXd::Unit(r, i), parameters) - drift;
  return lin;
}

LinearBaseline::LinearBaseline(const Law& law, LoopSettings settings) : settings_(std::move(settings)) {
  const detail::GainsLayout layout = law.gains_layout();
  const int N = law.state_size(), outputs = law.outputs();
  int degrees = 0;
  target_.resize(0);
  for (int o = 0; o < outputs; ++o) {
    degrees += layout.degrees[o];
    target_ = polynomial_product(target_, settings_.gains.segment(layout.characteristic(o), layout.degrees[o]));
  }
  if (law.c().integral_action != nullptr) {  // its poles need integrator states the plant has not
    refuse("the design has integral action, whose poles the baseline's state feedback cannot place "
           "(it has no integrators): compare the baseline with the design without integral: true");
  }
  if (degrees != N) {
    std::ostringstream text;
    text << "the design's closed-loop degrees sum to " << degrees << " but the state has " << N
         << " entries (the baseline places exactly the design's poles)";
    refuse(text.str());
  }
  linearization_ = linearize_at_first_reference(law, settings_.parameters);
  const Eigen::MatrixXd& A = linearization_.A;
  const Eigen::MatrixXd& B = linearization_.B;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(outputs, N);
  C.leftCols(law.coordinates()) = Eigen::Map<const Eigen::MatrixXd>(law.c().output_map, outputs, law.coordinates());
  y_eq_ = C * linearization_.state;

  // Per output, the rows c_o A^k, k = 0..d_o, and its relative degree on the linearization.
  std::vector<Eigen::MatrixXd> powers;
  Eigen::MatrixXd D(outputs, law.inputs());
  std::string not_decouplable;
  const double b_scale = B.cwiseAbs().maxCoeff();
  for (int o = 0; o < outputs; ++o) {
    const int d = layout.degrees[o];
    Eigen::MatrixXd rows(d + 1, N);
    rows.row(0) = C.row(o);
    for (int k = 1; k <= d; ++k) rows.row(k) = rows.row(k - 1) * A;
    powers.push_back(rows);
    int relative_degree = 0;  // 0: beyond the design degree
    for (int k = 0; k < d && relative_degree == 0; ++k) {
      const Eigen::RowVectorXd gain = rows.row(k) * B;
      if (gain.cwiseAbs().maxCoeff() > 1e-7 * rows.row(k).cwiseAbs().maxCoeff() * b_scale) relative_degree = k + 1;
    }
    if (relative_degree != d && not_decouplable.empty()) {
      std::ostringstream text;
      text << "output '" << law.output_names()[o] << "' has relative degree "
           << (relative_degree ? std::to_string(relative_degree) : "above " + std::to_string(d))
           << " on it, its design degree " << d;
      not_decouplable = text.str();
    }
    D.row(o) = rows.row(d - 1) * B;
  }
  if (not_decouplable.empty() && !invertible(D.rowwise().normalized())) {
    not_decouplable = "its decoupling matrix is singular";
  }

  // Feedforward w_o = sum_j beta(o, j) r_o^(j) - gamma_o y_eq,o: the design's v and the offset of
  // the equilibrium (decoupled), or the design's DC gain b_0 / a_0 (pole placement).
  int terms = 1;
  for (int o = 0; o < outputs; ++o) terms = std::max(terms, layout.numerator_terms[o]);
  beta_ = Eigen::MatrixXd::Zero(outputs, terms);
  gamma_.resize(outputs);
  const Eigen::VectorXd& gains = settings_.gains;
  if (not_decouplable.empty()) {
    construction_ = Construction::decoupled;
    Eigen::MatrixXd M(outputs, N);  // rows c_o A^(d_o) + sum_k a_k c_o A^k
    for (int o = 0; o < outputs; ++o) {
      const int d = layout.degrees[o];
      M.row(o) = powers[o].row(d);
      for (int k = 0; k < d; ++k) M.row(o) += gains[layout.characteristic(o) + k] * powers[o].row(k);
      for (int j = 0; j < layout.numerator_terms[o]; ++j) beta_(o, j) = gains[layout.numerator(o) + j];
      gamma_[o] = gains[layout.characteristic(o)];
    }
    F_ = D.inverse();
    K_ = F_ * M;
  } else {
    const int rank = controllability_rank(A, B);
    if (rank < N) {
      std::ostringstream text;
      text << "the linearization at the first reference is neither decouplable (" << not_decouplable
           << ") nor controllable (rank " << rank << " of " << N << ")";
      refuse(text.str());
    }
    construction_ = Construction::pole_placement;
    try {
      K_ = place_poles(A, B, target_);
    } catch (const Error& e) {
      refuse(e.message());
    }
    // The static feedforward: y - y_eq -> G F w at rest, G = -C (A - B K)^-1 B, so F = G^-1.
    const Eigen::MatrixXd X = (A - B * K_).partialPivLu().solve(B);  // the state at rest per unit w
    const Eigen::MatrixXd G = -C * X;
    const Eigen::VectorXd row_scale = C.rowwise().norm() * X.norm();
    if (!invertible(row_scale.cwiseInverse().asDiagonal() * G)) {
      refuse("the linearization's DC gain is singular (a zero at s = 0): no static feedforward tracks the reference");
    }
    F_ = G.inverse();
    for (int o = 0; o < outputs; ++o) {
      beta_(o, 0) = gains[layout.numerator(o)] / gains[layout.characteristic(o)];
      gamma_[o] = 1;
    }
  }
  ds_.resize(N);
  w_.resize(outputs);
}

void LinearBaseline::input(double, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool,
                           Eigen::Ref<Eigen::VectorXd> u) {
  ds_ = state - linearization_.state;
  const Eigen::Index terms = std::min(beta_.cols(), reference.cols());
  for (Eigen::Index o = 0; o < w_.size(); ++o) {
    double w = -gamma_[o] * y_eq_[o];
    for (Eigen::Index j = 0; j < terms; ++j) w += beta_(o, j) * reference(o, j);
    w_[o] = w;
  }
  u = linearization_.input;
  u.noalias() -= K_ * ds_;
  u.noalias() += F_ * w_;
}

}  // namespace hofa
