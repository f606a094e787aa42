// An MJCF model as the plant of a second-order spec (docs/design.md §2 "A MuJoCo plant"):
// coordinate i is sign_i p + offset_i, where p is a slide's or a hinge's qpos, or a part of a
// free joint: a component of its position or one of the ZYX Euler angles of its quaternion
// (R = Rz(yaw) Ry(pitch) Rx(roll)). q_i' and q_i'' follow: a joint's qvel and qacc, the Euler
// rates W^-1 omega of the body rates omega, the Euler accelerations W^-1 (omega' - W' eta').
// The actuators' controls are a function of the spec's state and inputs (the mixer). hofa check
// compares its forward dynamics with the spec's; hofa sim flies the law in it, by MuJoCo's RK4
// at a step that divides the sample period.
//
// Built with MuJoCo (Debian libmujoco-dev) where CMake finds it; without, the constructor throws
// hofa::Error saying what is missing. MuJoCo's error and warning handlers are the process's:
// the first plant replaces them (errors become hofa::Error, warnings are read from the counters).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "hofa/simulation/simulation.h"

namespace hofa {

// What an MJCF model may cost (SECURITY.md, "An MJCF model"): an MJCF bundle is untrusted. hofa
// reads its files first (the model, its includes and assets: regular files of bounded size,
// the includes and the nesting bounded, the height fields' and textures' sizes bounded, an OBJ
// mesh's faces within its vertices); then MuJoCo parses and compiles it in a child process under
// the time and memory limits, which sends the compiled model back. A crash, a hang or a
// gigabyte in MuJoCo's loader ends the child, not hofa. The flights in MuJoCo are bounded in
// time too.
struct MjcfLimits {
  double seconds = 60;              // the load's wall time
  double flight_seconds = 60;       // the time all the plant's flights may spend in MuJoCo
  std::size_t megabytes = 1024;     // the load's memory (beyond what the process had)
  std::size_t file_megabytes = 64;  // each file of the model
  int include_files = 100;          // <include>s in all
  int include_depth = 10;           // files included in included files
  int element_depth = 100;          // elements nested in one another, across the includes
  double cells = 1e7;               // a height field's rows x columns, a texture's pixels
  bool read_files_first = true;     // hofa's reading of the files (false: MuJoCo's alone, in the child)
};

class MujocoPlant final : public ExternalPlant {
 public:
  // Loads the MJCF file within `limits`; throws hofa::Error naming it and the bound it passed,
  // or with MuJoCo's message, or saying how the load in the child ended (a crash by a signal,
  // past the time or the memory).
  explicit MujocoPlant(const std::string& path, const MjcfLimits& limits = {});
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // The model as loaded: its joints and actuators by name (in the model's order), a joint's kind
  // (a slide or a hinge is one coordinate, a free joint six parts, a ball joint none), and its
  // degrees of freedom in all.
  [[nodiscard]] std::vector<std::string> joints() const;
  [[nodiscard]] std::vector<std::string> actuators() const;
  enum class JointKind { kSlideOrHinge, kFree, kBall };
  [[nodiscard]] JointKind kind(int joint) const;
  [[nodiscard]] int degrees_of_freedom() const;
  // MuJoCo's compiler warnings on loading it (one line), or "".
  [[nodiscard]] const std::string& warnings() const;
  // The model's files that hofa read before MuJoCo did: the model, its includes, its assets.
  [[nodiscard]] const std::vector<std::string>& files() const;
  // What the model has that a spec's dynamics cannot (equality constraints, limited joints or
  // tendons, dry friction, activation dynamics, a time step that is not positive), in words, or
  // "". A contact ends a flight where it occurs (advance) and is refused by accelerations(). Actuators that MuJoCo
  // clamps (ctrlrange, forcerange) are flown as they are: actuation() says where they clamp.
  [[nodiscard]] std::string unsupported() const;
  // MuJoCo steps a sample of h seconds: the least n with h / n no longer than the model's
  // timestep; hofa::Error naming the timestep past kMaxStepsPerSample.
  static constexpr int kMaxStepsPerSample = 10000;
  [[nodiscard]] double timestep() const;  // the model's own
  [[nodiscard]] int steps_per_sample(double h) const;

  // The parts of a free joint, in qpos order: x, y, z, then the ZYX angles roll, pitch, yaw.
  static constexpr int kFreeParts = 6;
  struct Coordinate {
    int joint;
    double sign, offset;
    int part = -1;  // of a free joint, 0 to 5; -1 for a slide or a hinge
  };
  // ctrl (one per actuator, in the model's order) of the spec's state (q, q') and inputs.
  using Mixer = std::function<void(const double* state, const double* input, double* controls)>;
  // The spec's coordinates (every degree of freedom of the model once: a free joint's six parts
  // all) and the mixer, and whether its controls are affine in the inputs (c = M(q, q') u + m).
  void map(std::vector<Coordinate> coordinates, Mixer mixer, bool affine = false);
  // The mixer's controls of the state and the input (thread-safe), and whether they are affine.
  void mix(const double* state, const double* input, double* controls) const;
  [[nodiscard]] bool affine() const;

  // Per spec coordinate the interval of q that a flight may visit, for a check to sample beyond
  // hover: a hinge's angle and a free joint's roll and yaw within +-pi of its offset, its pitch
  // within +-1.4 (the ZYX angles end at +-pi/2); a position within +-1, as near hover.
  [[nodiscard]] std::vector<std::pair<double, double>> flight_range() const;
  // q'' at the state (q, q') under the input u (mj_forward), with the actuators' ranges lifted
  // (a spec's dynamics have none); false where a control is not finite (bad_control() says which). Throws hofa::Error where MuJoCo fails or a contact or
  // constraint acts.
  [[nodiscard]] bool accelerations(const double* state, const double* input, double* accelerations);
  // The actuator whose control was not finite in the last call that found one, or -1.
  [[nodiscard]] int bad_control() const;
  // What in the model usually makes a spec's dynamics disagree with MuJoCo's, in words (empty
  // where none is found): a free joint away from its body's centre of mass, fluid forces (the
  // medium's density or viscosity), actuators that at (q, q') under u move fewer directions
  // (the rank of d qfrc_actuator / du, by differences) than the spec has inputs.
  [[nodiscard]] std::vector<std::string> hints(const double* state, const double* input, int inputs);
  // Each actuator's range of controls (ctrlrange; -+inf where it has none), and whether MuJoCo
  // clamps it (a ctrlrange or a forcerange).
  [[nodiscard]] std::vector<bool> clamping() const;
  [[nodiscard]] std::vector<std::pair<double, double>> control_ranges() const;
  // At the state (q, q') under the input u, as a hold starts: each actuator's control as the
  // mixer computes it (before MuJoCo clamps it) into `controls`, and into `clamped` whether
  // MuJoCo clamps it there: its control outside its ctrlrange, or its force (mj_forward's,
  // unclamped) outside its forcerange, by more than rounding (1e-12 (1 + its larger bound));
  // false where a control is not finite. Contacts are not
  // refused here.
  [[nodiscard]] bool actuation(const double* state, const double* input, double* controls, bool* clamped);
  // ExternalPlant: MuJoCo's RK4 over h with the controls of u held, in steps_per_sample(h)
  // steps; a state or control gone bad, or a contact or constraint force (contact() names the
  // bodies), is returned as NaN (the loop's divergence). Throws hofa::PlantError once this
  // plant's flights have spent more than the limits' flight_seconds in MuJoCo (a run flies a
  // fresh one), and where MuJoCo fails.
  void advance(const double* input, double h, double* state) override;
  // ExternalPlant: a copy of the model as loaded and mapped, with data of its own (a sweep's
  // trials fly side by side), its flight time counted from 0; hofa::PlantError where MuJoCo
  // cannot make it.
  [[nodiscard]] std::shared_ptr<ExternalPlant> fresh() const override;
  [[nodiscard]] std::vector<std::string> contact() const override;
  [[nodiscard]] std::string description(double h) const override;

 private:
  struct Model;
  explicit MujocoPlant(std::unique_ptr<Model> model);
  std::unique_ptr<Model> model_;
};

}  // namespace hofa
