// The linear closed loop the user assigned, per controlled output o (eq. 34, 42):
//   y^(d) + a_{d-1} y^(d-1) + ... + a_0 y = v(t),   v = b_0 r + b_1 r' + ... + b_p r^(p),
// in companion form w = (y, y', ..., y^(d-1)), all outputs stacked.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "hofa/law/law.h"
#include "hofa/law/sampled_loop.h"

namespace hofa {

class LinearClosedLoop {
 public:
  // Per output o: the characteristic's degree d_o and numerator terms p_o + 1; `gains`
  // holds a_0..a_{d-1}, b_0..b_p for each output in turn (the generated Gains layout).
  LinearClosedLoop(const std::vector<int>& degrees, const std::vector<int>& numerator_terms,
                   const Eigen::VectorXd& gains);
  LinearClosedLoop(const Law& law, const Eigen::VectorXd& gains);

  [[nodiscard]] int size() const { return layout().linear_state(layout().outputs); }
  // Over this object's sizes (valid while it lives).
  [[nodiscard]] detail::GainsLayout layout() const {
    return {static_cast<int>(degrees_.size()), degrees_.data(), numerator_terms_.data()};
  }
  // dw/dt for the stacked companion states, given the reference jets r(o, k) at t.
  void derivative(const Eigen::MatrixXd& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
                  Eigen::Ref<Eigen::VectorXd> dw) const;
  // y_o of the stacked state, into y (no allocation) or returned.
  void outputs(const Eigen::Ref<const Eigen::VectorXd>& w, double* y) const;
  [[nodiscard]] Eigen::VectorXd outputs(const Eigen::Ref<const Eigen::VectorXd>& w) const;

  // v_o = b_0 r_o + ... + b_p r_o^(p) at one instant, into v (outputs entries).
  void inputs(const Eigen::MatrixXd& reference, double* v) const;

  // Sampled stepping: prepares step() for the period h by the exact discretization of each loop
  // (the matrix exponential of the loop augmented with a cubic input), with v taken as the cubic
  // through its samples at t - 2h, t - h, t, t + h (interpolation error O(h^4), like RK4's).
  void discretize(double h);
  // next = w(t + h) from w = w(t); v_history(o, i) = v_o(t + (i - 2) h), i = 0..3
  // (detail::step_linear_loops, the step of the sampled loop).
  void step(const Eigen::MatrixXd& v_history, const Eigen::VectorXd& w, Eigen::VectorXd& next) const;
  // What step() multiplies by, for each output o in turn: the d_o x (d_o + 4) row-major
  // [e^(A h), input gain], w(t + h) = [e^(A h), input gain] (w(t), v_history(o, :)) (law_abi.h).
  [[nodiscard]] const std::vector<double>& step_matrices() const { return step_matrices_; }

 private:
  std::vector<int> degrees_, numerator_terms_;
  Eigen::VectorXd gains_;
  std::vector<double> step_matrices_;  // discretize()
};

}  // namespace hofa
