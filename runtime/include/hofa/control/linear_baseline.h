// The linear baseline (docs/design.md §2 "Baselines"): pole placement on the Jacobian
// linearization of the plant at the equilibrium of the first reference, with the closed-loop
// poles of the HOFA design. Where the linearization is decouplable with relative degrees equal
// to the design's degrees, the law is the design's on the linearization, output by output:
//   u = u_eq + D^-1 (v - c_o A^(d_o) ds - sum_k a_k c_o A^k ds - a_0 y_eq),  ds = s - s_eq,
// (D's rows c_o A^(d_o - 1) B; so y^(d) + a y^(0~d-1) = v on the linearization, transfer and all).
// Otherwise, where (A, B) is controllable, the product of the design's characteristic
// polynomials is placed by place_poles() and a static feedforward gives the design's DC gains.
#pragma once

#include <Eigen/Core>

#include <string>

#include "hofa/control/controllers.h"
#include "hofa/law/law.h"

namespace hofa {

// The plant linearized at its equilibrium: s_eq = (q_eq, 0, ..., 0) with C q_eq = r(0) and
// zero accelerations under u_eq (Newton's method on q and u); ds' = A ds + B du there.
struct Linearization {
  Eigen::VectorXd state, input;  // s_eq, u_eq
  Eigen::MatrixXd A, B;          // A by central differences, B exactly (the plant is affine in u)
};

// Throws hofa::Error ("--baseline linear: ...") if there are not as many outputs as inputs or
// Newton's method finds no equilibrium.
[[nodiscard]] Linearization linearize_at_first_reference(const Law& law, const Eigen::VectorXd& parameters);

class LinearBaseline : public Controller {
 public:
  enum class Construction { decoupled, pole_placement };
  // Throws hofa::Error ("--baseline linear: ...") where the design's degrees do not sum to the
  // state size, there is no equilibrium, or the linearization is neither decouplable nor
  // controllable.
  LinearBaseline(const Law& law, LoopSettings settings);
  [[nodiscard]] std::string name() const override { return "linear"; }
  void input(double t, const Eigen::VectorXd& state, const Eigen::MatrixXd& reference, bool sample,
             Eigen::Ref<Eigen::VectorXd> u) override;

  [[nodiscard]] const Linearization& linearization() const { return linearization_; }
  [[nodiscard]] const Eigen::MatrixXd& feedback() const { return K_; }  // u = u_eq - K ds + ...
  [[nodiscard]] Construction construction() const { return construction_; }
  // The product of the design's characteristic polynomials (monic, lowest first).
  [[nodiscard]] const Eigen::VectorXd& target_polynomial() const { return target_; }

 private:
  LoopSettings settings_;
  Linearization linearization_;
  Construction construction_ = Construction::decoupled;
  Eigen::VectorXd target_;
  // u = u_eq - K ds + F w,  w_o = sum_j beta(o, j) r_o^(j) - gamma_o y_eq,o.
  Eigen::MatrixXd K_, F_, beta_;
  Eigen::VectorXd gamma_, y_eq_;
  Eigen::VectorXd ds_, w_;  // work space of input()
};

}  // namespace hofa
