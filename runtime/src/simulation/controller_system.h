// The sampled loop's system for any controller (simulation.cc's, internal to the runtime).
#pragma once

#include <Eigen/Core>

#include "hofa/control/controllers.h"
#include "hofa/law/error_integrals.h"
#include "hofa/law/sampled_loop.h"
#include "hofa/simulation/simulation.h"

namespace hofa {

// The sampled loop's system for any controller: the law's plant and references at run-time
// sizes, the controller's input at each sample (detail::sampled_loop, which a generated
// sampled_run runs at fixed sizes for the exact law).
struct ControllerSystem {
  using Real = double;
  using State = Eigen::VectorXd;
  using Input = Eigen::VectorXd;
  using ReferenceJets = Eigen::MatrixXd;
  using Window = Eigen::MatrixXd;
  using LinearState = Eigen::VectorXd;
  using Coordinates = Eigen::VectorXd;
  using PlantParts = Eigen::MatrixXd;
  using Estimate = Eigen::VectorXd;
  const hofa_law_v1& c;
  Controller& controller;
  const LoopSettings& settings;
  const double* plant_parameters;
  detail::GainsLayout gains_layout;
  ExternalPlant* external = nullptr;  // the plant, where not the law's model
  long* allocation_samples = nullptr;  // 3: the samples at which the loops lost authority (loop_effects.h)
  [[nodiscard]] int state_size() const { return c.state_size; }
  [[nodiscard]] int coordinates() const { return c.coordinates; }
  [[nodiscard]] int inputs() const { return c.inputs; }
  [[nodiscard]] int reference_jets() const {  // the reference array's columns (the integrals' too)
    return c.reference_jet_count + (c.integral_action != nullptr ? 1 : 0);
  }
  [[nodiscard]] int disturbances() const { return c.observer_step != nullptr ? c.disturbances : 0; }
  [[nodiscard]] const detail::GainsLayout& layout() const { return gains_layout; }
  [[nodiscard]] const double* gains() const { return settings.gains.data(); }
  void reference(double t, Eigen::MatrixXd& r) const { c.reference_jets(t, r.data()); }  // the loop adds the path
  void input(double t, const Eigen::VectorXd& state, const double* d, const Eigen::MatrixXd& r, Eigen::VectorXd& u) {
    controller.estimated_disturbances(d);
    if (c.integral_action == nullptr) {
      controller.input(t, state, r, true, u);
    } else {
      integrals.sample(t, c.integral_action, c.outputs, c.coordinates, c.output_map, state, r);
      with_integrals = r;
      integrals.into(with_integrals, c.reference_jet_count);
      controller.input(t, state, with_integrals, true, u);
      if (settings.limited()) integrals.limited(0, u, c.inputs, settings.input_lower.data(), settings.input_upper.data());
    }
    const int lost = controller.authority_lost();
    if (lost > 0 && allocation_samples != nullptr) ++allocation_samples[lost - 1];
  }
  // The law's observer, with the law's parameters (simulate() refuses estimator 2 without one).
  void observe(const Eigen::VectorXd& q, const Eigen::VectorXd& u, double h, Eigen::VectorXd& estimate) {
    next.resize(estimate.size());
    c.observer_step(estimate.data(), q.data(), u.data(), settings.parameters.data(), h, next.data());
    estimate.swap(next);
  }
  // The external plant's hold, or false for the loop's RK4 on the law's model.
  bool advance(const Eigen::VectorXd& u, double h, Eigen::VectorXd& state) {
    if (external == nullptr) return false;
    external->advance(u.data(), h, state.data());
    return true;
  }
  // ds/dt at (state, u): the law's plant (eq. 2), with the plant's parameters.
  void plant(const Eigen::VectorXd& state, const Eigen::VectorXd& u, Eigen::VectorXd& ds) {
    c.plant(state.data(), u.data(), plant_parameters, ds.data());
  }
  // From the law's plant_parts, or (a law made by hand without them) from its plant, which is
  // affine in u: at u = 0 and at each unit input.
  void plant_parts(const Eigen::VectorXd& state, Eigen::MatrixXd& parts) {
    if (c.plant_parts != nullptr) return c.plant_parts(state.data(), plant_parameters, parts.data());
    unit.setZero(c.inputs);
    c.plant(state.data(), unit.data(), plant_parameters, parts.col(0).data());
    for (int j = 0; j < c.inputs; ++j) {
      unit[j] = 1;
      c.plant(state.data(), unit.data(), plant_parameters, parts.col(1 + j).data());
      parts.col(1 + j) -= parts.col(0);
      unit[j] = 0;
    }
  }
  Eigen::VectorXd unit, next;
  detail::ErrorIntegrals<double> integrals;  // with integral action
  Eigen::MatrixXd with_integrals;
};

}  // namespace hofa
