#include "actuator_allocation.h"

#include <cmath>

#include "hofa/base/error.h"
#include "hofa/law/sampled_loop.h"
#include "hofa/numerics/allocation.h"
#include "hofa/numerics/uz1_range.h"

namespace hofa {
namespace detail {

ActuatorAllocation::ActuatorAllocation(const Law& law, const LoopSettings& settings) : law_(law), settings_(settings) {
  const hofa_law_v1& c = law.c();
  const ActuatorRanges& a = *settings.actuators;
  if (c.saturated_law == nullptr || c.paper_law == nullptr || c.input_map_at == nullptr || c.leftover_law == nullptr) {
    throw Error({}, "the law has no z1 loop or no u_z1: nothing to allocate within the actuators' ranges");
  }
  const int r = c.inputs;
  if (!a.mix || a.lower.size() != r || a.upper.size() != r || !(a.lower.array() <= a.upper.array()).all()) {
    throw Error({}, "the actuators' ranges need as many actuators as the law has inputs, lower <= upper each");
  }
  P_.resize(r, r);
  (void)c.input_map_at(settings.parameters.data(), settings.guard_margin, P_.data());
  MP_.resize(r, r);
  M_.resize(r, r);
  work_.resize(r, 2 * r);
  jets_ = Eigen::MatrixXd::Zero(c.uz1, c.order + 1);
  m_.resize(r), lower_.resize(r), upper_.resize(r), column_.resize(r), command_.resize(r), controls_.resize(r);
  applied_.resize(r), uz_.resize(r), uz2_.resize(c.uz2), alpha_.resize(c.uz1);
  zero_ = Eigen::VectorXd::Zero(r);
  uz1_lower_ = uz1_upper_ = Eigen::VectorXd::Zero(c.uz1);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(r);
}

bool ActuatorAllocation::at(const double* state) {
  const ActuatorRanges& a = *settings_.actuators;
  const Eigen::Index r = m_.size();
  a.mix(state, zero_.data(), m_.data());  // c = M u + m: m at u = 0, M's columns at the unit inputs
  for (Eigen::Index j = 0; j < r; ++j) {
    zero_[j] = 1;
    a.mix(state, zero_.data(), column_.data());
    zero_[j] = 0;
    M_.col(j) = column_ - m_;
  }
  if (!(M_.allFinite() && m_.allFinite())) return false;
  lu_.compute(M_);
  if (!(lu_.rcond() > 1e-12)) return false;  // singular to working precision
  MP_.noalias() = M_ * P_;
  lower_ = a.lower - m_;  // -+inf stay so
  upper_ = a.upper - m_;
  return hofa_uz1_range(static_cast<int>(r), static_cast<int>(uz1_lower_.size()), MP_.data(), lower_.data(),
                        upper_.data(), work_.data(), uz1_lower_.data(), uz1_upper_.data()) == 0;
}

bool ActuatorAllocation::outside(const double* state, const double* u) {
  const ActuatorRanges& a = *settings_.actuators;
  a.mix(state, u, controls_.data());
  for (Eigen::Index j = 0; j < m_.size(); ++j) {
    if (!(controls_[j] >= a.lower[j] && controls_[j] <= a.upper[j])) return true;
  }
  return false;
}

int ActuatorAllocation::place(const double* command, Eigen::VectorXd& uz) {
  const Eigen::Map<const Eigen::VectorXd> input(command, m_.size());
  controls_.noalias() = M_ * input;
  return hofa_allocate(static_cast<int>(m_.size()), static_cast<int>(alpha_.size()), MP_.data(), lower_.data(),
                       upper_.data(), controls_.data(), applied_.data(), uz.data());
}

int ActuatorAllocation::allocate(const double* state, const double* reference, double* u, int& activations) {
  const hofa_law_v1& c = law_.c();
  const LoopSettings& s = settings_;
  activations += c.saturated_law(state, reference, s.parameters.data(), s.gains.data(), uz1_lower_.data(),
                                 uz1_upper_.data(), s.guard_margin, command_.data());
  activations += c.leftover_law(state, reference, s.parameters.data(), s.gains.data(), s.guard_margin, alpha_.data());
  int worst = detail::outside(alpha_, uz1_lower_.data(), uz1_upper_.data()) ? HOFA_ALLOCATION_UZ1_MOVED : HOFA_ALLOCATION_FEASIBLE;
  int result = place(command_.data(), uz_);
  worst = result > worst ? result : worst;
  if (result != HOFA_ALLOCATION_FEASIBLE && result != HOFA_ALLOCATION_CLIPPED) {
    jets_.col(0) = uz_.head(alpha_.size());  // u_z1 as allocated, held: its derivatives 0
    activations += c.paper_law(state, jets_.data(), reference, s.parameters.data(), s.gains.data(), s.guard_margin,
                               uz2_.data());
    uz_.tail(uz2_.size()) = uz2_;
    command_.noalias() = P_ * uz_;
    if (command_.allFinite()) {
      result = place(command_.data(), uz_);
      worst = result > worst ? result : worst;
    }
  }
  Eigen::Map<Eigen::VectorXd> input(u, m_.size());
  input.noalias() = lu_.solve(applied_);  // u = M^-1 (c - m)
  return worst;
}

}  // namespace detail
}  // namespace hofa
