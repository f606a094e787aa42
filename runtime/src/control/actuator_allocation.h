// The exact law allocated within the box of actuators behind its inputs (LoopSettings::actuators,
// an MJCF model's ctrlrange): what allocated_law does within the box of the inputs, with the
// actuators' controls in place of the inputs (docs/design.md §2, "Real conditions").
//
// The controls are affine in the input at each state, c = M u + m (M = the mixer's columns, m its
// value at u = 0), so with u = P u_z the box lower <= c <= upper is the box
// lower - m <= (M P) u_z <= upper - m: u_z1 is held within the range that box allows it
// (hofa_uz1_range through M P), the command allocated in it, u_z2 first (hofa_allocate through
// M P), the z1 loop closed with the u_z1 applied (paper_law), allocated once more, and
// u = M^-1 (c - m) of the controls allocated. Heap-free after construction (but for the mixer's
// own scratch, once a thread). M and m are taken at the state the law reads (measured, delayed
// or estimated), MuJoCo mixes at the plant's: what is left outside, MuJoCo clamps.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "hofa/control/controllers.h"

namespace hofa {
namespace detail {

class ActuatorAllocation {
 public:
  // Throws hofa::Error where the law has no z1 loop or u_z1 (nothing to allocate), or the
  // actuators are not as many as the inputs.
  ActuatorAllocation(const Law& law, const LoopSettings& settings);

  // M, m and the range of u_z1 at `state`; false where M is singular there (to working
  // precision) or not finite: nothing allocates there.
  bool at(const double* state);
  [[nodiscard]] const Eigen::VectorXd& uz1_lower() const { return uz1_lower_; }
  [[nodiscard]] const Eigen::VectorXd& uz1_upper() const { return uz1_upper_; }
  // Whether the controls of u at `state` lie outside the box.
  [[nodiscard]] bool outside(const double* state, const double* u);
  // After at() returned true: the saturated law's command allocated into u; returns the worst
  // HOFA_ALLOCATION_* of the call (HOFA_ALLOCATION_UZ1_MOVED also where u_z1 was held) and adds
  // the laws' guard activations to `activations`.
  int allocate(const double* state, const double* reference, double* u, int& activations);

 private:
  int place(const double* command, Eigen::VectorXd& uz);  // hofa_allocate of M command

  const Law& law_;
  const LoopSettings& settings_;
  Eigen::MatrixXd P_, MP_, M_, work_, jets_;
  Eigen::VectorXd m_, lower_, upper_, uz1_lower_, uz1_upper_, zero_, column_, command_, controls_, applied_, uz_, uz2_, alpha_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace detail
}  // namespace hofa
