#include "hofa/linear_closed_loop.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace hofa {

LinearClosedLoop::LinearClosedLoop(const std::vector<int>& degrees, const std::vector<int>& numerator_terms,
                                   const Eigen::VectorXd& gains) {
  int index = 0;
  for (std::size_t o = 0; o < degrees.size(); ++o) {
    Loop loop;
    loop.offset = size_;
    for (int k = 0; k < degrees[o]; ++k) loop.a.push_back(gains[index++]);
    for (int k = 0; k < numerator_terms[o]; ++k) loop.b.push_back(gains[index++]);
    size_ += degrees[o];
    loops_.push_back(std::move(loop));
  }
}

LinearClosedLoop::LinearClosedLoop(const Law& law, const Eigen::VectorXd& gains)
    : LinearClosedLoop(std::vector<int>(law.c().output_degrees, law.c().output_degrees + law.outputs()),
                       std::vector<int>(law.c().numerator_terms, law.c().numerator_terms + law.outputs()), gains) {}

double LinearClosedLoop::input(std::size_t o, const Eigen::MatrixXd& reference) const {
  double sum = 0;
  for (std::size_t k = 0; k < loops_[o].b.size(); ++k) sum += loops_[o].b[k] * reference(o, k);
  return sum;
}

void LinearClosedLoop::inputs(const Eigen::MatrixXd& reference, double* v) const {
  for (std::size_t o = 0; o < loops_.size(); ++o) v[o] = input(o, reference);
}

void LinearClosedLoop::derivative(const Eigen::MatrixXd& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
                                  Eigen::Ref<Eigen::VectorXd> dw) const {
  for (std::size_t o = 0; o < loops_.size(); ++o) {
    const Loop& loop = loops_[o];
    const int d = static_cast<int>(loop.a.size());
    double highest = input(o, reference);
    for (int k = 0; k < d; ++k) highest -= loop.a[k] * w[loop.offset + k];
    for (int k = 0; k + 1 < d; ++k) dw[loop.offset + k] = w[loop.offset + k + 1];
    dw[loop.offset + d - 1] = highest;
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
  for (Loop& loop : loops_) {
    // Augmented loop (w, xi) with xi = (v, v', v'', v'''), xi' = (v', v'', v''', 0) and
    // w^(d-1)' = -a w + v: its exponential over h holds the exact response to the cubic.
    const int d = static_cast<int>(loop.a.size()), size = d + kSamples;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
    for (int k = 0; k + 1 < size; ++k) M(k, k + 1) = 1;
    for (int k = 0; k < d; ++k) M(d - 1, k) = -loop.a[k];
    const Eigen::MatrixXd E = (M * h).exp();
    Eigen::MatrixXd per_eta = E.topRightCorner(d, kSamples);  // per xi_j = eta_j / h^j
    for (int j = 1; j < kSamples; ++j) per_eta.col(j) /= std::pow(h, j);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> step(d, size);
    step << E.topLeftCorner(d, d), per_eta * eta_of_samples;
    loop.step_offset = step_matrices_.size();
    step_matrices_.insert(step_matrices_.end(), step.data(), step.data() + step.size());
  }
}

void LinearClosedLoop::step(const Eigen::MatrixXd& v_history, const Eigen::VectorXd& w, Eigen::VectorXd& next) const {
  const int samples = static_cast<int>(v_history.cols());
  for (std::size_t o = 0; o < loops_.size(); ++o) {
    const Loop& loop = loops_[o];
    const int d = static_cast<int>(loop.a.size());
    const double* row = step_matrices_.data() + loop.step_offset;
    for (int i = 0; i < d; ++i, row += d + samples) {
      double free = 0, forced = 0;  // two independent sums: e^(A h) w and the input's part
      for (int j = 0; j < d; ++j) free += row[j] * w[loop.offset + j];
      for (int j = 0; j < samples; ++j) forced += row[d + j] * v_history(o, j);
      next[loop.offset + i] = free + forced;
    }
  }
}

void LinearClosedLoop::outputs(const Eigen::Ref<const Eigen::VectorXd>& w, double* y) const {
  for (std::size_t o = 0; o < loops_.size(); ++o) y[o] = w[loops_[o].offset];
}

Eigen::VectorXd LinearClosedLoop::outputs(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd y(loops_.size());
  outputs(w, y.data());
  return y;
}

}  // namespace hofa
