#include "hofa/plants/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <sstream>

#include "hofa/base/error.h"
#include "euler_angles.h"
#include "mjcf_bundle.h"
#include "mujoco_calls.h"
#include "mujoco_load.h"

namespace hofa {
namespace {

using mujoco_calls::guarded;
using mujoco_calls::install_handlers;
using mujoco_calls::seconds_text;
using namespace euler_angles;  // NOLINT: the free joint's angles, throughout

// MuJoCo's actuator ranges lifted while it lives: the ctrlranges too where `controls`, and the
// forcerange always (the forces as they are unclamped).
class Unclamped {
 public:
  Unclamped(mjModel* model, bool controls)
      : model_(model), controls_(controls),
        ctrl_(model->actuator_ctrllimited, model->actuator_ctrllimited + model->nu),
        force_(model->actuator_forcelimited, model->actuator_forcelimited + model->nu) {
    if (controls_) std::fill(model->actuator_ctrllimited, model->actuator_ctrllimited + model->nu, mjtByte{0});
    std::fill(model->actuator_forcelimited, model->actuator_forcelimited + model->nu, mjtByte{0});
  }
  ~Unclamped() {
    std::copy(ctrl_.begin(), ctrl_.end(), model_->actuator_ctrllimited);
    std::copy(force_.begin(), force_.end(), model_->actuator_forcelimited);
  }
  Unclamped(const Unclamped&) = delete;
  Unclamped& operator=(const Unclamped&) = delete;
  [[nodiscard]] bool force_limited(int a) const { return force_[static_cast<std::size_t>(a)] != 0; }

 private:
  mjModel* model_;
  bool controls_;
  std::vector<mjtByte> ctrl_, force_;
};

}  // namespace

struct MujocoPlant::Model {
  std::string path, warnings;
  std::vector<std::string> files;  // the bundle's, as hofa read them
  MjcfLimits limits;
  double flight_seconds = 0;  // spent in mj_step so far
  mjModel* model = nullptr;
  mjData* data = nullptr;
  double timestep = 0;  // the model's own
  std::vector<Coordinate> coordinates;
  std::vector<int> single;  // the coordinates of slides and hinges
  struct FreeJoint {
    int joint;
    int coordinate[kFreeParts];  // of each part
  };
  std::vector<FreeJoint> free_joints;
  Mixer mixer;
  bool affine = false;  // the mixer's controls affine in the inputs
  int bad_control = -1;  // the last actuator whose control was not finite
  std::vector<std::string> contact;  // the bodies of the contact that stopped the last hold
  Model() = default;
  // The same model as loaded and mapped, with a copy of MuJoCo's model and data of its own.
  Model(const Model& other)
      : path(other.path), warnings(other.warnings), files(other.files), limits(other.limits),
        timestep(other.timestep), coordinates(other.coordinates), single(other.single),
        free_joints(other.free_joints), mixer(other.mixer), affine(other.affine) {
    try {  // a plant that cannot be had: the command's failure (PlantError), the copy freed
      guarded(path, "to copy the model", [&] {
        model = mj_copyModel(nullptr, other.model);
        if (model != nullptr) data = mj_makeData(model);
      });
      if (data == nullptr) throw PlantError({path, 0, 0}, "MuJoCo cannot copy the model and its data");
    } catch (const Error& e) {
      if (model != nullptr) mj_deleteModel(model);
      throw PlantError(e.where(), e.message());
    }
  }
  Model& operator=(const Model&) = delete;
  ~Model() {
    if (data != nullptr) mj_deleteData(data);
    if (model != nullptr) mj_deleteModel(model);
  }
  // A free joint's parts and their rates in the spec's state.
  void parts(const FreeJoint& f, const double* state, double* value, double* rate) const {
    const std::size_t n = coordinates.size();
    for (int p = 0; p < kFreeParts; ++p) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(f.coordinate[p])];
      value[p] = (state[f.coordinate[p]] - c.offset) * c.sign;
      rate[p] = state[n + static_cast<std::size_t>(f.coordinate[p])] * c.sign;
    }
  }
  // (q, q') into qpos, qvel, and the controls of u into ctrl; false where a control is not finite.
  bool set(const double* state, const double* input) {
    const int n = static_cast<int>(coordinates.size());
    for (int i : single) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(i)];
      data->qpos[model->jnt_qposadr[c.joint]] = (state[i] - c.offset) * c.sign;
      data->qvel[model->jnt_dofadr[c.joint]] = state[n + i] * c.sign;
    }
    for (const FreeJoint& f : free_joints) {
      double value[kFreeParts], rate[kFreeParts];
      parts(f, state, value, rate);
      double* qpos = data->qpos + model->jnt_qposadr[f.joint];
      double* qvel = data->qvel + model->jnt_dofadr[f.joint];
      std::copy(value, value + 3, qpos);
      quaternion_of(value + 3, qpos + 3);
      std::copy(rate, rate + 3, qvel);
      body_rates(Attitude(value + 3), rate + 3, qvel + 3);
    }
    mixer(state, input, data->ctrl);
    for (int a = 0; a < model->nu; ++a) {
      if (!std::isfinite(data->ctrl[a])) {
        bad_control = a;
        return false;
      }
    }
    data->time = 0;
    for (int w = 0; w < mjNWARNING; ++w) data->warning[w].number = 0;
    return true;
  }
  // (q, q') from qpos, qvel; `state` holds the state that set() was given, whose angles pick
  // the turn of roll and yaw.
  void get(double* state) const {
    const int n = static_cast<int>(coordinates.size());
    for (int i : single) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(i)];
      state[i] = data->qpos[model->jnt_qposadr[c.joint]] * c.sign + c.offset;
      state[n + i] = data->qvel[model->jnt_dofadr[c.joint]] * c.sign;
    }
    for (const FreeJoint& f : free_joints) {
      double near[kFreeParts], near_rate[kFreeParts], value[kFreeParts], rate[kFreeParts];
      parts(f, state, near, near_rate);  // the angles at the hold's start pick the turn
      const double* qpos = data->qpos + model->jnt_qposadr[f.joint];
      const double* qvel = data->qvel + model->jnt_dofadr[f.joint];
      std::copy(qpos, qpos + 3, value);
      euler_of(qpos + 3, near + 3, value + 3);
      std::copy(qvel, qvel + 3, rate);
      euler_rates(Attitude(value + 3), qvel + 3, rate + 3);
      scatter(f, value, rate, state);
    }
  }
  // q'' from qacc at the state set() was given.
  void accelerations(const double* state, double* result) const {
    for (int i : single) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(i)];
      result[i] = data->qacc[model->jnt_dofadr[c.joint]] * c.sign;
    }
    for (const FreeJoint& f : free_joints) {
      double value[kFreeParts], rate[kFreeParts], acceleration[kFreeParts];
      parts(f, state, value, rate);
      const double* qacc = data->qacc + model->jnt_dofadr[f.joint];
      std::copy(qacc, qacc + 3, acceleration);
      euler_accelerations(Attitude(value + 3), rate + 3, qacc + 3, acceleration + 3);
      for (int p = 0; p < kFreeParts; ++p) {
        result[f.coordinate[p]] = acceleration[p] * coordinates[static_cast<std::size_t>(f.coordinate[p])].sign;
      }
    }
  }
  // A free joint's parts and rates back into the spec's state.
  void scatter(const FreeJoint& f, const double* value, const double* rate, double* state) const {
    const std::size_t n = coordinates.size();
    for (int p = 0; p < kFreeParts; ++p) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(f.coordinate[p])];
      state[f.coordinate[p]] = value[p] * c.sign + c.offset;
      state[n + static_cast<std::size_t>(f.coordinate[p])] = rate[p] * c.sign;
    }
  }
  // hofa::Error once the flights' time in MuJoCo, with this hold's since `start`, passes the limit.
  void within_flight_time(std::chrono::steady_clock::time_point start) const {
    const double hold = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (flight_seconds + hold > limits.flight_seconds) {
      throw PlantError({path, 0, 0}, "flying the MJCF model '" + printable(path) + "' in MuJoCo took more than " +
                                    seconds_text(limits.flight_seconds) + " s");
    }
  }
  // A constraint the spec cannot have acted (contact, say): hofa::Error.
  void no_constraint_forces() const {
    if (data->nefc > 0) {
      throw Error({path, 0, 0}, "the MJCF model made " + std::to_string(data->ncon) +
                                    " contacts or constraint forces, which the spec's dynamics have not "
                                    "(hofa flies contact-free models)");
    }
  }
};

MujocoPlant::MujocoPlant(const std::string& path, const MjcfLimits& limits) : model_(std::make_unique<Model>()) {
  install_handlers();
  Model& m = *model_;
  m.path = path;
  m.limits = limits;
  m.files = limits.read_files_first ? check_mjcf_bundle(path, limits) : std::vector<std::string>{path};
  m.model = load_isolated(path, limits, m.warnings);  // the warnings: the compiler's, on one line
  guarded(path, "to allocate its data", [&] { m.data = mj_makeData(m.model); });
  if (m.data == nullptr) throw Error({path, 0, 0}, "MuJoCo cannot allocate the model's data");
  m.timestep = m.model->opt.timestep;
  m.model->opt.integrator = mjINT_RK4;
}

MujocoPlant::MujocoPlant(std::unique_ptr<Model> model) : model_(std::move(model)) {}

MujocoPlant::~MujocoPlant() = default;

std::shared_ptr<ExternalPlant> MujocoPlant::fresh() const {
  return std::shared_ptr<MujocoPlant>(new MujocoPlant(std::make_unique<Model>(*model_)));
}

namespace {
std::vector<std::string> names(const mjModel* model, mjtObj type, int count) {
  std::vector<std::string> result;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(model, type, i);
    result.emplace_back(name != nullptr && *name != '\0' ? name : "#" + std::to_string(i));  // unnamed: by index
  }
  return result;
}
}  // namespace

std::vector<std::string> MujocoPlant::joints() const { return names(model_->model, mjOBJ_JOINT, model_->model->njnt); }

std::vector<std::string> MujocoPlant::actuators() const { return names(model_->model, mjOBJ_ACTUATOR, model_->model->nu); }

MujocoPlant::JointKind MujocoPlant::kind(int joint) const {
  switch (model_->model->jnt_type[joint]) {
    case mjJNT_FREE: return JointKind::kFree;
    case mjJNT_BALL: return JointKind::kBall;
    default: return JointKind::kSlideOrHinge;
  }
}

int MujocoPlant::degrees_of_freedom() const { return model_->model->nv; }

const std::string& MujocoPlant::warnings() const { return model_->warnings; }
const std::vector<std::string>& MujocoPlant::files() const { return model_->files; }

std::string MujocoPlant::unsupported() const {
  const mjModel* m = model_->model;
  if (m->neq > 0) return "equality constraints";
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_limited[j]) return "a limited joint (" + joints()[static_cast<std::size_t>(j)] + ")";
  }
  for (int t = 0; t < m->ntendon; ++t) {
    if (m->tendon_limited[t]) return "a limited tendon";
  }
  for (int d = 0; d < m->nv; ++d) {
    if (m->dof_frictionloss[d] > 0) return "dry friction (frictionloss)";
  }
  if (m->na > 0) return "actuators with activation dynamics";
  if (!(std::isfinite(model_->timestep) && model_->timestep > 0)) return "a time step that is not a positive number";
  return "";
}

double MujocoPlant::timestep() const { return model_->timestep; }

int MujocoPlant::steps_per_sample(double h) const {
  const double steps = std::ceil(h / model_->timestep - 1e-9);
  if (!(steps <= kMaxStepsPerSample)) {
    std::ostringstream text;
    text << "the MJCF model's timestep (" << model_->timestep << " s) asks for " << steps << " MuJoCo steps a sample of "
         << h << " s, more than " << kMaxStepsPerSample << " (a larger timestep, or a lower --rate)";
    throw Error({model_->path, 0, 0}, text.str());
  }
  return std::max(1, static_cast<int>(steps));
}

void MujocoPlant::mix(const double* state, const double* input, double* controls) const {
  model_->mixer(state, input, controls);
}

bool MujocoPlant::affine() const { return model_->affine; }

void MujocoPlant::map(std::vector<Coordinate> coordinates, Mixer mixer, bool affine) {
  Model& m = *model_;
  m.affine = affine;
  m.coordinates = std::move(coordinates);
  m.single.clear();
  m.free_joints.clear();
  for (std::size_t i = 0; i < m.coordinates.size(); ++i) {
    const Coordinate& c = m.coordinates[i];
    if (c.part < 0) {
      m.single.push_back(static_cast<int>(i));
      continue;
    }
    auto f = std::find_if(m.free_joints.begin(), m.free_joints.end(), [&](const Model::FreeJoint& j) { return j.joint == c.joint; });
    if (f == m.free_joints.end()) f = m.free_joints.insert(f, {c.joint, {-1, -1, -1, -1, -1, -1}});
    f->coordinate[c.part] = static_cast<int>(i);
  }
  for (const Model::FreeJoint& f : m.free_joints) {
    if (std::count(f.coordinate, f.coordinate + kFreeParts, -1) > 0) {
      throw Error({m.path, 0, 0}, "the free joint '" + joints()[static_cast<std::size_t>(f.joint)] + "' is mapped in part");
    }
  }
  m.mixer = std::move(mixer);
}

std::vector<std::pair<double, double>> MujocoPlant::flight_range() const {
  const Model& m = *model_;
  std::vector<std::pair<double, double>> ranges;
  for (const Coordinate& c : m.coordinates) {
    const bool angle = c.part < 0 ? m.model->jnt_type[c.joint] == mjJNT_HINGE : c.part >= 3;
    const double reach = c.part == 4 ? 1.4 : M_PI;  // the pitch short of +-pi/2
    ranges.emplace_back(angle ? c.offset - reach : -1.0, angle ? c.offset + reach : 1.0);
  }
  return ranges;
}

bool MujocoPlant::accelerations(const double* state, const double* input, double* accelerations) {
  Model& m = *model_;
  if (!m.set(state, input)) return false;
  const Unclamped unclamped(m.model, true);  // the spec's dynamics have no ranges
  guarded(m.path, "in mj_forward", [&] { mj_forward(m.model, m.data); });
  m.no_constraint_forces();
  m.accelerations(state, accelerations);
  return true;
}

int MujocoPlant::bad_control() const { return model_->bad_control; }

std::vector<std::string> MujocoPlant::hints(const double* state, const double* input, int inputs) {
  Model& m = *model_;
  const mjModel* model = m.model;
  std::vector<std::string> found;
  char text[240];
  for (int j = 0; j < model->njnt; ++j) {  // a free joint away from its body's centre of mass
    if (model->jnt_type[j] != mjJNT_FREE) continue;
    const mjtNum* at = model->body_ipos + 3 * model->jnt_bodyid[j];
    const double away = std::sqrt(at[0] * at[0] + at[1] * at[1] + at[2] * at[2]);
    if (away > 1e-12) {
      std::snprintf(text, sizeof text, "the free joint '%s' is %.3g m from its body's centre of mass (its rotation then moves the centre)",
                    printable(joints()[static_cast<std::size_t>(j)]).c_str(), away);
      found.emplace_back(text);
    }
  }
  if (model->opt.density > 0 || model->opt.viscosity > 0) {
    std::snprintf(text, sizeof text, "the model's fluid forces (density %.3g, viscosity %.3g), which the spec's dynamics have not",
                  model->opt.density, model->opt.viscosity);
    found.emplace_back(text);
  }
  // The actuators' generalized forces against each input, by central differences, unclamped.
  const Unclamped unclamped(m.model, true);
  const int nv = model->nv;
  std::vector<double> u(input, input + inputs), jacobian(static_cast<std::size_t>(nv * inputs), 0.0);
  bool finite = true;
  for (int k = 0; k < inputs && finite; ++k) {
    const double step = 1e-6 * (1 + std::abs(input[k]));
    for (const double sign : {1.0, -1.0}) {
      u[static_cast<std::size_t>(k)] = input[k] + sign * step;
      finite = finite && m.set(state, u.data());
      if (!finite) break;
      guarded(m.path, "in mj_forward", [&] { mj_forward(m.model, m.data); });
      for (int d = 0; d < nv; ++d) jacobian[static_cast<std::size_t>(d + k * nv)] += sign * m.data->qfrc_actuator[d] / (2 * step);
    }
    u[static_cast<std::size_t>(k)] = input[k];
  }
  if (finite) {
    const Eigen::Map<const Eigen::MatrixXd> J(jacobian.data(), nv, inputs);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    const Eigen::VectorXd& s = svd.singularValues();
    const long rank = s.size() == 0 ? 0 : (s.array() > 1e-6 * s[0]).count();
    if (rank < inputs) {
      std::snprintf(text, sizeof text, "the actuators move %ld direction%s of the model where the spec has %d inputs (the mixer's layout)",
                    rank, rank == 1 ? "" : "s", inputs);
      found.emplace_back(text);
    }
  }
  return found;
}

std::vector<std::pair<double, double>> MujocoPlant::control_ranges() const {
  const mjModel* m = model_->model;
  std::vector<std::pair<double, double>> ranges;
  for (int a = 0; a < m->nu; ++a) {
    ranges.emplace_back(m->actuator_ctrllimited[a] ? m->actuator_ctrlrange[2 * a] : -INFINITY,
                        m->actuator_ctrllimited[a] ? m->actuator_ctrlrange[2 * a + 1] : INFINITY);
  }
  return ranges;
}

bool MujocoPlant::actuation(const double* state, const double* input, double* controls, bool* clamped) {
  Model& m = *model_;
  mjModel* model = m.model;
  if (!m.set(state, input)) return false;
  std::copy(m.data->ctrl, m.data->ctrl + model->nu, controls);
  const Unclamped unclamped(model, false);  // the forces as they would be unclamped
  guarded(m.path, "in mj_forward", [&] { mj_forward(m.model, m.data); });
  for (int a = 0; a < model->nu; ++a) {
    const double* control = model->actuator_ctrlrange + 2 * a;
    const double* force = model->actuator_forcerange + 2 * a;
    const double f = m.data->actuator_force[a];
    // beyond a bound by more than rounding (an allocation's controls land on it to round-off)
    const auto within = [](double x, const double* range) {
      const double slack = 1e-12 * (1 + std::max(std::abs(range[0]), std::abs(range[1])));
      return x >= range[0] - slack && x <= range[1] + slack;
    };
    clamped[a] = (model->actuator_ctrllimited[a] && !within(controls[a], control)) ||
                 (unclamped.force_limited(a) && !within(f, force));
  }
  return true;
}

std::vector<bool> MujocoPlant::clamping() const {
  const mjModel* m = model_->model;
  std::vector<bool> clamps;
  for (int a = 0; a < m->nu; ++a) clamps.push_back(m->actuator_ctrllimited[a] || m->actuator_forcelimited[a]);
  return clamps;
}

void MujocoPlant::advance(const double* input, double h, double* state) try {
  Model& m = *model_;
  const int steps = steps_per_sample(h), n = static_cast<int>(m.coordinates.size());
  m.model->opt.timestep = h / steps;
  // A control or a state that went bad (NaN, or beyond 1e10: MuJoCo resets it to the model's
  // start and counts a warning) is the run's divergence, reported as a NaN state.
  bool bad = !m.set(state, input);
  m.contact.clear();
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps && !bad; ++k) {
    guarded(m.path, "in mj_step", [&] { mj_step(m.model, m.data); });
    if (m.data->nefc > 0) {  // a contact (or another constraint) acts: the flight ends here
      for (int c = 0; c < m.data->ncon; ++c) {
        for (const int geom : {m.data->contact[c].geom1, m.data->contact[c].geom2}) {
          const int body = m.model->geom_bodyid[geom];
          const char* name = mj_id2name(m.model, mjOBJ_BODY, body);
          const std::string named = name != nullptr && *name != '\0' ? printable(name) : "#" + std::to_string(body);
          if (std::find(m.contact.begin(), m.contact.end(), named) == m.contact.end()) m.contact.push_back(named);
        }
      }
      if (m.contact.empty()) m.contact.push_back("a constraint");
      bad = true;
    }
    bad = bad || m.data->warning[mjWARN_BADQPOS].number + m.data->warning[mjWARN_BADQVEL].number +
                     m.data->warning[mjWARN_BADQACC].number + m.data->warning[mjWARN_BADCTRL].number > 0;
    m.within_flight_time(start);
  }
  m.flight_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (bad) {
    for (int i = 0; i < 2 * n; ++i) state[i] = std::nan("");
    return;
  }
  m.get(state);
} catch (const PlantError&) {
  throw;
} catch (const Error& e) {  // MuJoCo's error in flight: the command's, not the run's outcome
  throw PlantError(e.where(), e.message());
}

std::vector<std::string> MujocoPlant::contact() const { return model_->contact; }

std::string MujocoPlant::description(double h) const {
  const int steps = steps_per_sample(h);
  char text[160];
  std::snprintf(text, sizeof text, "MuJoCo %s, RK4, %d step%s of %g s a sample", mj_versionString(), steps,
                steps == 1 ? "" : "s", h / steps);
  return text;
}

}  // namespace hofa
