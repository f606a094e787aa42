#include "cli/closed_loop_evaluator.h"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include <hofa/error.h>

#include "model/design.h"

namespace hofa {
namespace {

GiNaC::ex in_q(const Derivation& d, const GiNaC::ex& e) {
  return d.partition.z_to_q.empty() ? e : e.subs(d.partition.z_to_q).expand();
}

}  // namespace

ClosedLoopEvaluator::ClosedLoopEvaluator(const Pipeline& pipeline, double guard_margin, const std::vector<double>& gains)
    : margin_(guard_margin) {
  const Derivation& d = pipeline.derivation;
  const Model& model = pipeline.model;
  const int n = model.n(), m = model.order;
  state_size_ = n * m;
  outputs_ = static_cast<int>(d.loops.size());
  jets_ = d.reference_jets;
  for (int o = 0; o < outputs_; ++o)
    if (!d.integral[static_cast<std::size_t>(o)].is_zero()) integral_outputs_.push_back(o);
  columns_ = jets_ + (integral_outputs_.empty() ? 0 : 1);
  uz1_ = d.partition.uz1_count;
  // The variables: the state, the references (column-major), the parameters and gains, then
  // the guarded inverses and the intermediates, whose values are computed in that order.
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < n; ++i) variables_.push_back(model.q[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)]);
  for (int k = 0; k < jets_; ++k)
    for (int o = 0; o < outputs_; ++o) variables_.push_back(d.reference[static_cast<std::size_t>(o)][static_cast<std::size_t>(k)]);
  for (int o = 0; o < outputs_ && columns_ > jets_; ++o) {  // the integrals (integral action), after the jets
    const GiNaC::ex& xi = d.integral[static_cast<std::size_t>(o)];
    variables_.push_back(xi.is_zero() ? GiNaC::symbol("no_integral") : GiNaC::ex_to<GiNaC::symbol>(xi));
  }
  std::vector<double> fixed = spec_parameter_values(model);
  for (const Parameter& p : model.parameters) variables_.push_back(p.symbol);
  for (std::size_t o = 0; o < d.a.size(); ++o)
    for (const auto* family : {&d.a[o], &d.b[o]})
      for (const auto& g : *family) variables_.push_back(g);
  fixed.insert(fixed.end(), gains.begin(), gains.end());
  const std::size_t first_derived = variables_.size();
  for (const Singularity& s : d.singularities) variables_.push_back(s.inverse);
  for (const auto& i : d.intermediates) variables_.push_back(i.symbol);
  values_.assign(variables_.size(), 0.0);
  for (std::size_t i = 0; i < fixed.size(); ++i) values_[static_cast<std::size_t>(state_size_ + outputs_ * columns_) + i] = fixed[i];
  const auto compiled = [&](const GiNaC::ex& e) {
    try {
      return CompiledExpression(in_q(d, e), variables_);
    } catch (const std::invalid_argument& failure) {
      throw Error({pipeline.spec.path, 0, 0}, std::string("hofa plan cannot evaluate the closed loop: ") + failure.what());
    }
  };
  std::size_t slot = first_derived;
  for (const Singularity& s : d.singularities) steps_.push_back({compiled(s.measure), slot++, true});
  for (const auto& i : d.intermediates) steps_.push_back({compiled(i.value), slot++, false});
  for (const auto& jets : d.output_jets)
    for (const GiNaC::ex& x : jets) output_jets_.push_back(compiled(x));
  if (d.partition.z1_count == 0) {  // Prop. 1: u_z = alpha
    for (const GiNaC::ex& e : d.alpha) uz_.push_back(compiled(e));
  } else {  // u_z1 = alpha (the intermediates' u_z1), Gamma u_z2 = rhs
    for (int j = 0; j < uz1_; ++j) uz_.push_back(compiled(d.partition.uz[static_cast<std::size_t>(j)][0]));
    for (const auto& row : d.Gamma)
      for (const GiNaC::ex& e : row) gamma_.push_back(compiled(e));
    for (const GiNaC::ex& e : d.exact_uz2_rhs) rhs_.push_back(compiled(e));
  }
  for (const auto& row : d.input_map) {
    input_map_.emplace_back();
    for (const GiNaC::ex& e : row) input_map_.back().push_back(compiled(e));
  }
  for (const LoopDesign& loop : d.loops) {
    references_.emplace_back();
    GiNaC::ex jet = loop.reference;
    for (int k = 0; k < jets_; ++k, jet = jet.diff(time_symbol())) {
      references_.back().emplace_back(jet, std::vector<GiNaC::symbol>{time_symbol()});
    }
  }
  if (!pipeline.reference_paths.empty()) path_ = std::make_shared<const ReferencePath>(pipeline.reference_paths, jets_);
}

void ClosedLoopEvaluator::reference_jets(double t, Eigen::MatrixXd& r) const {
  r.setZero(outputs_, columns_);
  for (int o = 0; o < outputs_; ++o)
    for (int k = 0; k < jets_; ++k) r(o, k) = references_[static_cast<std::size_t>(o)][static_cast<std::size_t>(k)](t);
  if (path_) path_->jets(t, r.data());
}

void ClosedLoopEvaluator::bind(const Eigen::VectorXd& state, const Eigen::MatrixXd& r) const {
  if (state.size() != state_size_ || r.rows() != outputs_ || r.cols() != columns_) {
    throw std::logic_error("ClosedLoopEvaluator: a state or reference of the wrong size");
  }
  for (int i = 0; i < state_size_; ++i) values_[static_cast<std::size_t>(i)] = state[i];
  for (int i = 0; i < outputs_ * columns_; ++i) values_[static_cast<std::size_t>(state_size_ + i)] = r.data()[i];
  for (const Step& s : steps_) {
    double value = s.value(values_.data());
    if (s.guarded) {  // Remark 3, as the law guards it
      if (!(std::abs(value) >= margin_)) value = value < 0 ? -margin_ : margin_;
      value = 1 / value;
    }
    values_[s.slot] = value;
  }
}

void ClosedLoopEvaluator::output_jets(const Eigen::VectorXd& state, const Eigen::MatrixXd& r, Eigen::VectorXd& w) const {
  bind(state, r);
  w.resize(output_jet_count());
  for (int i = 0; i < w.size(); ++i) w[i] = output_jets_[static_cast<std::size_t>(i)](values_.data());
}

void ClosedLoopEvaluator::exact_law(const Eigen::VectorXd& state, const Eigen::MatrixXd& r, Eigen::VectorXd& u) const {
  bind(state, r);
  const int inputs = this->inputs();
  Eigen::VectorXd uz(inputs);
  for (std::size_t j = 0; j < uz_.size(); ++j) uz[static_cast<Eigen::Index>(j)] = uz_[j](values_.data());
  if (!gamma_.empty()) {
    const int nu2 = inputs - uz1_;
    Eigen::MatrixXd gamma(nu2, nu2);
    Eigen::VectorXd rhs(nu2);
    for (int i = 0; i < nu2; ++i) {
      rhs[i] = rhs_[static_cast<std::size_t>(i)](values_.data());
      for (int j = 0; j < nu2; ++j) gamma(i, j) = gamma_[static_cast<std::size_t>(i * nu2 + j)](values_.data());
    }
    uz.tail(nu2) = gamma.partialPivLu().solve(rhs);
  }
  u.resize(inputs);
  for (int i = 0; i < inputs; ++i) {
    double value = 0;
    for (int j = 0; j < inputs; ++j) value += input_map_[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)](values_.data()) * uz[j];
    u[i] = value;
  }
}

}  // namespace hofa
