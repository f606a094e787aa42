// An MJCF model as the plant of a second-order spec (docs/design.md §2 "A MuJoCo plant"):
// coordinate i is sign_i qpos_j + offset_i of a slide or hinge joint j, q_i' and q_i'' are
// sign_i times its qvel and qacc, and the actuators' controls are a function of the spec's
// inputs (the mixer). hofa check compares its forward dynamics with the spec's; hofa sim flies
// the law in it, by MuJoCo's RK4 at a step that divides the sample period.
//
// Built with MuJoCo (Debian libmujoco-dev) where CMake finds it; without, the constructor throws
// hofa::Error saying what is missing. MuJoCo's error and warning handlers are the process's:
// the first plant replaces them (errors become hofa::Error, warnings are read from the counters).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "simulation.h"

namespace hofa {

class MujocoPlant final : public ExternalPlant {
 public:
  // Loads the MJCF file; throws hofa::Error naming it with MuJoCo's message.
  explicit MujocoPlant(const std::string& path);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // The model as loaded: its joints and actuators by name (in the model's order), whether a
  // joint is a slide or a hinge (one degree of freedom, the only kinds a coordinate maps to),
  // and its degrees of freedom in all.
  [[nodiscard]] std::vector<std::string> joints() const;
  [[nodiscard]] std::vector<std::string> actuators() const;
  [[nodiscard]] bool slide_or_hinge(int joint) const;
  [[nodiscard]] int degrees_of_freedom() const;
  // MuJoCo's compiler warnings on loading it (one line), or "".
  [[nodiscard]] const std::string& warnings() const;
  // What the model has that a spec's dynamics cannot (equality constraints, limited joints or
  // tendons, dry friction, activation dynamics, actuators MuJoCo clamps, a time step that is not
  // positive), in words, or "". Contacts are refused where they occur (advance, accelerations).
  [[nodiscard]] std::string unsupported() const;
  // MuJoCo steps a sample of h seconds: the least n with h / n no longer than the model's step;
  // hofa::Error past 1e5.
  [[nodiscard]] int steps_per_sample(double h) const;

  struct Coordinate {
    int joint;
    double sign, offset;
  };
  // ctrl (one per actuator, in the model's order) of the spec's inputs.
  using Mixer = std::function<void(const double* input, double* controls)>;
  // The spec's coordinates (every degree of freedom of the model once) and the mixer.
  void map(std::vector<Coordinate> coordinates, Mixer mixer);

  // q'' at the state (q, q') under the input u (mj_forward); false where a control is not
  // finite. Throws hofa::Error where MuJoCo fails or a contact or constraint acts.
  [[nodiscard]] bool accelerations(const double* state, const double* input, double* accelerations);
  // ExternalPlant: MuJoCo's RK4 over h with the controls of u held, in steps_per_sample(h)
  // steps; a state or control gone bad is returned as NaN (the loop's divergence).
  void advance(const double* input, double h, double* state) override;
  [[nodiscard]] std::string description(double h) const override;

 private:
  struct Model;
  std::unique_ptr<Model> model_;
};

}  // namespace hofa
