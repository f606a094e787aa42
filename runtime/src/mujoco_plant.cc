#include "hofa/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>

#include "hofa/error.h"

namespace hofa {

struct MujocoPlant::Model {
  std::string path;
  mjModel* model = nullptr;
  mjData* data = nullptr;
  double timestep = 0;  // the model's own
  std::vector<Coordinate> coordinates;
  Mixer mixer;
  ~Model() {
    if (data != nullptr) mj_deleteData(data);
    if (model != nullptr) mj_deleteModel(model);
  }
  // (q, q') into qpos, qvel, and the controls of u into ctrl.
  void set(const double* state, const double* input) const {
    const int n = static_cast<int>(coordinates.size());
    for (int i = 0; i < n; ++i) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(i)];
      data->qpos[model->jnt_qposadr[c.joint]] = (state[i] - c.offset) * c.sign;
      data->qvel[model->jnt_dofadr[c.joint]] = state[n + i] * c.sign;
    }
    mixer(input, data->ctrl);
  }
};

MujocoPlant::MujocoPlant(const std::string& path) : model_(std::make_unique<Model>()) {
  mju_user_warning = [](const char*) {};  // a bad state is read from the warning counters (advance)
  char error[1000] = "";
  model_->path = path;
  model_->model = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (model_->model == nullptr) {
    std::string message = error;  // MuJoCo's, on lines: one line of it
    while (!message.empty() && message.back() == '\n') message.pop_back();
    for (std::size_t at; (at = message.find('\n')) != std::string::npos;) message.replace(at, 1, "; ");
    throw Error({path, 0, 0}, "MuJoCo cannot load the model: " + message);
  }
  model_->data = mj_makeData(model_->model);
  model_->timestep = model_->model->opt.timestep;
  model_->model->opt.integrator = mjINT_RK4;
}

MujocoPlant::~MujocoPlant() = default;

std::vector<std::string> MujocoPlant::joints() const {
  std::vector<std::string> names;
  for (int j = 0; j < model_->model->njnt; ++j) {
    const char* name = mj_id2name(model_->model, mjOBJ_JOINT, j);
    names.emplace_back(name != nullptr ? name : "");
  }
  return names;
}

std::vector<std::string> MujocoPlant::actuators() const {
  std::vector<std::string> names;
  for (int a = 0; a < model_->model->nu; ++a) {
    const char* name = mj_id2name(model_->model, mjOBJ_ACTUATOR, a);
    names.emplace_back(name != nullptr ? name : "");
  }
  return names;
}

bool MujocoPlant::slide_or_hinge(int joint) const {
  const int type = model_->model->jnt_type[joint];
  return type == mjJNT_SLIDE || type == mjJNT_HINGE;
}

int MujocoPlant::degrees_of_freedom() const { return model_->model->nv; }

double MujocoPlant::model_timestep() const { return model_->timestep; }

void MujocoPlant::map(std::vector<Coordinate> coordinates, Mixer mixer) {
  model_->coordinates = std::move(coordinates);
  model_->mixer = std::move(mixer);
}

void MujocoPlant::accelerations(const double* state, const double* input, double* accelerations) {
  model_->set(state, input);
  mj_forward(model_->model, model_->data);
  for (std::size_t i = 0; i < model_->coordinates.size(); ++i) {
    const Coordinate& c = model_->coordinates[i];
    accelerations[i] = model_->data->qacc[model_->model->jnt_dofadr[c.joint]] * c.sign;
  }
}

namespace {
int steps_in(double h, double timestep) { return std::max(1, static_cast<int>(std::ceil(h / timestep - 1e-9))); }
}  // namespace

void MujocoPlant::advance(const double* input, double h, double* state) {
  Model& m = *model_;
  const int steps = steps_in(h, m.timestep);
  m.model->opt.timestep = h / steps;
  m.set(state, input);
  m.data->time = 0;
  // MuJoCo resets a state that went bad (NaN or beyond 1e10) to the model's start and counts a
  // warning: that is the run's divergence, reported as a NaN state (the loop's bound test).
  const auto bad = [&] {
    return m.data->warning[mjWARN_BADQPOS].number + m.data->warning[mjWARN_BADQVEL].number +
           m.data->warning[mjWARN_BADQACC].number + m.data->warning[mjWARN_BADCTRL].number;
  };
  const int before = bad();
  for (int k = 0; k < steps; ++k) mj_step(m.model, m.data);
  const int n = static_cast<int>(m.coordinates.size());
  if (bad() != before) {
    for (int i = 0; i < 2 * n; ++i) state[i] = std::nan("");
    return;
  }
  for (int i = 0; i < n; ++i) {
    const Coordinate& c = m.coordinates[static_cast<std::size_t>(i)];
    state[i] = m.data->qpos[m.model->jnt_qposadr[c.joint]] * c.sign + c.offset;
    state[n + i] = m.data->qvel[m.model->jnt_dofadr[c.joint]] * c.sign;
  }
}

std::string MujocoPlant::description(double h) const {
  const int steps = steps_in(h, model_->timestep);
  char text[160];
  std::snprintf(text, sizeof text, "MuJoCo %s, RK4, %d step%s of %g s a sample", mj_versionString(), steps,
                steps == 1 ? "" : "s", h / steps);
  return text;
}

}  // namespace hofa
