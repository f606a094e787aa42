#include "hofa/law/linear_closed_loop.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace hofa {

LinearClosedLoop::LinearClosedLoop(const std::vector<int>& degrees, const std::vector<int>& numerator_terms,
                                   const Eigen::VectorXd& gains)
    : degrees_(degrees),
      numerator_terms_(numerator_terms),
      gains_(gains) {}

LinearClosedLoop::LinearClosedLoop(const Law& law, const Eigen::VectorXd& gains)
    : LinearClosedLoop(std::vector<int>(law.c().output_degrees, law.c().output_degrees + law.outputs()),
                       std::vector<int>(law.c().numerator_terms, law.c().numerator_terms + law.outputs()), gains) {}

void LinearClosedLoop::inputs(const Eigen::MatrixXd& reference, double* v) const {
  for (int o = 0; o < layout().outputs; ++o) v[o] = detail::linear_input(layout(), gains_.data(), reference, o);
}

void LinearClosedLoop::derivative(const Eigen::MatrixXd& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
                                  Eigen::Ref<Eigen::VectorXd> dw) const {
  for (int o = 0; o < layout().outputs; ++o) {
    const int d = degrees_[o], offset = layout().linear_state(o);
    const double* a = gains_.data() + layout().characteristic(o);
    double highest = detail::linear_input(layout(), gains_.data(), reference, o);
    for (int k = 0; k < d; ++k) highest -= a[k] * w[offset + k];
    for (int k = 0; k + 1 < d; ++k) dw[offset + k] = w[offset + k + 1];
    dw[offset + d - 1] = highest;
  }
}

void LinearClosedLoop::discretize(double h) {
  constexpr int kSamples = 4;  // the cubic's samples at t - 2h, t - h, t, t + h
  // The cubic in the scaled time s = tau / h: v = sum_j eta_j s^j / j!, eta_j = h^j v^(j)(t);
  // samples = V eta with V(i, j) = (i - 2)^j / j!.
  Eigen::MatrixXd V(kSamples, kSamples);
  for (int i = 0; i < kSamples; ++i) {
    double term = 1;
    for (int j = 0; j < kSamples; ++j) {
      V(i, j) = term;
      term *= (i - 2.0) / (j + 1);
    }
  }
  const Eigen::MatrixXd eta_of_samples = V.inverse();
  step_matrices_.clear();
  for (int o = 0; o < layout().outputs; ++o) {
    // Augmented loop (w, xi) with xi = (v, v', v'', v'''), xi' = (v', v'', v''', 0) and
    // w^(d-1)' = -a w + v: its exponential over h holds the exact response to the cubic.
    const int d = degrees_[o], size = d + kSamples;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
    for (int k = 0; k + 1 < size; ++k) M(k, k + 1) = 1;
    for (int k = 0; k < d; ++k) M(d - 1, k) = -gains_[layout().characteristic(o) + k];
    const Eigen::MatrixXd E = (M * h).exp();
    Eigen::MatrixXd per_eta = E.topRightCorner(d, kSamples);  // per xi_j = eta_j / h^j
    for (int j = 1; j < kSamples; ++j) per_eta.col(j) /= std::pow(h, j);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> step(d, size);
    step << E.topLeftCorner(d, d), per_eta * eta_of_samples;
    step_matrices_.insert(step_matrices_.end(), step.data(), step.data() + step.size());
  }
}

void LinearClosedLoop::step(const Eigen::MatrixXd& v_history, const Eigen::VectorXd& w, Eigen::VectorXd& next) const {
  detail::step_linear_loops(layout(), step_matrices_.data(), v_history, w.data(), next.data());
}

void LinearClosedLoop::outputs(const Eigen::Ref<const Eigen::VectorXd>& w, double* y) const {
  for (int o = 0; o < layout().outputs; ++o) y[o] = w[layout().linear_state(o)];
}

Eigen::VectorXd LinearClosedLoop::outputs(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd y(layout().outputs);
  outputs(w, y.data());
  return y;
}

}  // namespace hofa
