// A compiled control law as the runtime sees it: the plain-C struct of law_abi.h, from a
// generated header compiled in (`Law(planar_quadrotor::law_v1())`) or from a shared object
// built by `hofa sim` (`Law::load`), with Eigen conveniences.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "hofa/law/law_abi.h"
#include "hofa/law/reference_path.h"
#include "hofa/law/sampled_loop.h"

namespace hofa {

class Law {
 public:
  explicit Law(const hofa_law_v1& law) : law_(&law) {}

  // dlopen()s `shared_object` and takes its hofa_law_v1_entry(). Throws hofa::Error if it
  // cannot be loaded, has another ABI, or was built from another spec digest or tool version.
  // A loaded law stays loaded for the life of the process (runtime/src/law/law.cc says why).
  [[nodiscard]] static Law load(const std::string& shared_object, const std::string& expected_digest,
                                const std::string& expected_tool_version);

  [[nodiscard]] const hofa_law_v1& c() const { return *law_; }
  [[nodiscard]] std::string model() const { return law_->model; }
  [[nodiscard]] int state_size() const { return law_->state_size; }
  [[nodiscard]] int inputs() const { return law_->inputs; }
  [[nodiscard]] int outputs() const { return law_->outputs; }
  [[nodiscard]] int order() const { return law_->order; }
  [[nodiscard]] int coordinates() const { return law_->coordinates; }
  [[nodiscard]] std::vector<std::string> state_names() const { return names(law_->state_names, law_->state_size); }
  [[nodiscard]] std::vector<std::string> input_names() const { return names(law_->input_names, law_->inputs); }
  [[nodiscard]] std::vector<std::string> output_names() const { return names(law_->output_names, law_->outputs); }
  [[nodiscard]] std::vector<std::string> parameter_names() const {
    return names(law_->parameter_names, law_->parameters);
  }
  [[nodiscard]] int output_degree(int o) const { return law_->output_degrees[o]; }
  // Where each output's gains, linear state and step matrix lie (sampled_loop.h).
  [[nodiscard]] detail::GainsLayout gains_layout() const {
    return {law_->outputs, law_->output_degrees, law_->numerator_terms};
  }
  // The spec's values the law embeds; throws hofa::Error for a law that embeds none (hofa sim's,
  // derived with values_at_run_time: its caller passes the spec's).
  [[nodiscard]] Eigen::VectorXd default_parameters() const;
  [[nodiscard]] Eigen::VectorXd default_gains() const;

  // The columns of a law's reference array: the jets, then, with integral action, the integrals
  // xi_o (law_abi.h integral_action).
  [[nodiscard]] int reference_columns() const {
    return law_->reference_jet_count + (law_->integral_action != nullptr ? 1 : 0);
  }
  // r_o^(k)(t), outputs x reference_columns() (the integrals 0): the law's, or its reference
  // path's where one is set.
  [[nodiscard]] Eigen::MatrixXd reference_jets(double t) const;
  void reference_jets(double t, double* r) const {
    law_->reference_jets(t, r);
    if (path_) path_->jets(t, r);
  }
  // The same law following `path` (a mission's or a CSV's, as data: nothing is compiled) for
  // the outputs on it; nullptr: the law's own references.
  [[nodiscard]] Law with_reference_path(std::shared_ptr<const ReferencePath> path) const {
    Law law = *this;
    law.path_ = std::move(path);
    return law;
  }
  // The path's C view for hofa_loop_effects, or NULL.
  [[nodiscard]] const hofa_path* reference_path() const { return path_ ? &path_->c() : nullptr; }
  // y = C q: the controlled outputs of a state.
  [[nodiscard]] Eigen::VectorXd outputs_of(const Eigen::VectorXd& state) const;
  [[nodiscard]] Eigen::VectorXd plant(const Eigen::VectorXd& state, const Eigen::VectorXd& input,
                                      const Eigen::VectorXd& parameters) const;

 private:
  void require_defaults() const;
  static std::vector<std::string> names(const char* const* list, int count);
  const hofa_law_v1* law_;
  std::shared_ptr<void> library_;  // keeps a loaded shared object open
  std::shared_ptr<const ReferencePath> path_;
};

}  // namespace hofa
