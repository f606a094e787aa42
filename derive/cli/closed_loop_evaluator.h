// The exact closed loop as the derivation's expressions, evaluated in doubles at the spec's
// values without compiling anything (symbolic/compiled_expression.h): the references and their
// jets (closed forms and the spec's paths), the outputs' jets along the closed loop (eq. 34, 42)
// and the exact law (docs/design.md §2). What `hofa plan` reads the mission's demands from.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include <hofa/reference_path.h>

#include "pipeline/pipeline.h"
#include "symbolic/compiled_expression.h"

namespace hofa {

class ClosedLoopEvaluator {
 public:
  // Throws hofa::Error where an expression holds what CompiledExpression cannot evaluate.
  // The loops' gains in spec_gain_values' layout (the spec's, or a run's overridden_gains).
  ClosedLoopEvaluator(const Pipeline& pipeline, double guard_margin, const std::vector<double>& gains);

  [[nodiscard]] int state_size() const { return state_size_; }
  [[nodiscard]] int outputs() const { return outputs_; }
  [[nodiscard]] int reference_jets() const { return jets_; }
  // The reference's columns: the jets, then with integral action the integrals.
  [[nodiscard]] int reference_columns() const { return columns_; }
  [[nodiscard]] int output_jet_count() const { return static_cast<int>(output_jets_.size()); }
  [[nodiscard]] int inputs() const { return static_cast<int>(input_map_.size()); }
  // The outputs whose loops integrate their error (their xi_o in the reference's last column).
  [[nodiscard]] const std::vector<int>& integral_outputs() const { return integral_outputs_; }

  // r(o, k) = r_o^(k)(t), outputs x reference_jets, then with integral action a column of the
  // integrals xi_o (0 here; the caller sets them).
  void reference_jets(double t, Eigen::MatrixXd& r) const;
  // y_o^(k) along the closed loop from the state, output by output (the law's output_jets).
  void output_jets(const Eigen::VectorXd& state, const Eigen::MatrixXd& r, Eigen::VectorXd& w) const;
  // u of the exact law at the state.
  void exact_law(const Eigen::VectorXd& state, const Eigen::MatrixXd& r, Eigen::VectorXd& u) const;

 private:
  // values_ at the state and the references, then the guarded inverses and the intermediates.
  void bind(const Eigen::VectorXd& state, const Eigen::MatrixXd& r) const;

  int state_size_ = 0, outputs_ = 0, jets_ = 0, columns_ = 0, uz1_ = 0;
  std::vector<int> integral_outputs_;
  double margin_;
  std::vector<GiNaC::symbol> variables_;
  mutable std::vector<double> values_;
  struct Step {
    CompiledExpression value;
    std::size_t slot;
    bool guarded;  // a singular measure, whose guarded inverse goes into the slot
  };
  std::vector<Step> steps_;
  std::vector<CompiledExpression> output_jets_, uz_, gamma_, rhs_;  // uz_: alpha (u_z1, or all of u_z)
  std::vector<std::vector<CompiledExpression>> input_map_;
  std::vector<std::vector<CompiledExpression>> references_;  // per output, per jet: in t
  std::shared_ptr<const ReferencePath> path_;
};

}  // namespace hofa
