// The linear closed loop the user assigned, per controlled output o (eq. 34, 42):
//   y^(d) + a_{d-1} y^(d-1) + ... + a_0 y = v(t),   v = b_0 r + b_1 r' + ... + b_p r^(p),
// in companion form w = (y, y', ..., y^(d-1)), all outputs stacked.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "law.h"

namespace hofa {

class LinearClosedLoop {
 public:
  // Per output o: the characteristic's degree d_o and numerator terms p_o + 1; `gains`
  // holds a_0..a_{d-1}, b_0..b_p for each output in turn (the generated Gains layout).
  LinearClosedLoop(const std::vector<int>& degrees, const std::vector<int>& numerator_terms,
                   const Eigen::VectorXd& gains);
  LinearClosedLoop(const Law& law, const Eigen::VectorXd& gains);

  [[nodiscard]] int size() const { return size_; }
  // dw/dt for the stacked companion states, given the reference jets r(o, k) at t.
  void derivative(const Eigen::MatrixXd& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
                  Eigen::Ref<Eigen::VectorXd> dw) const;
  // y_o of the stacked state.
  [[nodiscard]] Eigen::VectorXd outputs(const Eigen::Ref<const Eigen::VectorXd>& w) const;

 private:
  struct Loop {
    int offset;
    std::vector<double> a, b;
  };
  std::vector<Loop> loops_;
  int size_ = 0;
};

}  // namespace hofa
