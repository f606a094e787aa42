#include "hofa/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <csetjmp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "hofa/error.h"

namespace hofa {
namespace {

// MuJoCo's errors (mju_error: a stack overflow in mj_forward, an allocation that fails) as
// hofa::Error: its default handler asks for Enter on stdout and exits. The handler jumps back to
// the guarded call of this thread, which throws; MuJoCo's warnings are read from its counters.
thread_local std::jmp_buf* guard_point = nullptr;
thread_local char guard_message[1000];

void on_error(const char* message) {
  std::snprintf(guard_message, sizeof guard_message, "%s", message);
  if (guard_point != nullptr) std::longjmp(*guard_point, 1);
  std::fprintf(stderr, "hofa: MuJoCo error outside hofa's calls: %s\n", message);
  std::abort();
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_error;
    mju_user_warning = [](const char*) {};
  });
}

// MuJoCo's text (on lines, with a trailing newline) on one line.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (std::size_t at; (at = text.find('\n')) != std::string::npos;) text.replace(at, 1, "; ");
  return text;
}

// Runs `call` (MuJoCo's C functions only: no C++ object lives across the jump), or throws
// hofa::Error with MuJoCo's message, at `path`.
template <class Call>
void guarded(const std::string& path, const char* what, Call call) {
  std::jmp_buf here;
  std::jmp_buf* const outer = guard_point;
  if (setjmp(here) != 0) {
    guard_point = outer;
    throw Error({path, 0, 0}, std::string("MuJoCo failed ") + what + ": " + one_line(guard_message));
  }
  guard_point = &here;
  call();
  guard_point = outer;
}

constexpr int kMaxStepsPerSample = 100000;

}  // namespace

struct MujocoPlant::Model {
  std::string path, warnings;
  mjModel* model = nullptr;
  mjData* data = nullptr;
  double timestep = 0;  // the model's own
  std::vector<Coordinate> coordinates;
  Mixer mixer;
  ~Model() {
    if (data != nullptr) mj_deleteData(data);
    if (model != nullptr) mj_deleteModel(model);
  }
  // (q, q') into qpos, qvel, and the controls of u into ctrl; false where a control is not finite.
  bool set(const double* state, const double* input) const {
    const int n = static_cast<int>(coordinates.size());
    for (int i = 0; i < n; ++i) {
      const Coordinate& c = coordinates[static_cast<std::size_t>(i)];
      data->qpos[model->jnt_qposadr[c.joint]] = (state[i] - c.offset) * c.sign;
      data->qvel[model->jnt_dofadr[c.joint]] = state[n + i] * c.sign;
    }
    mixer(input, data->ctrl);
    for (int a = 0; a < model->nu; ++a) {
      if (!std::isfinite(data->ctrl[a])) return false;
    }
    data->time = 0;
    for (int w = 0; w < mjNWARNING; ++w) data->warning[w].number = 0;
    return true;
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

MujocoPlant::MujocoPlant(const std::string& path) : model_(std::make_unique<Model>()) {
  install_handlers();
  Model& m = *model_;
  m.path = path;
  char error[1000] = "";
  guarded(path, "to load the model", [&] { m.model = mj_loadXML(path.c_str(), nullptr, error, sizeof error); });
  if (m.model == nullptr) throw Error({path, 0, 0}, "MuJoCo cannot load the model: " + one_line(error));
  m.warnings = one_line(error);  // on success, the compiler's warnings
  guarded(path, "to allocate its data", [&] { m.data = mj_makeData(m.model); });
  if (m.data == nullptr) throw Error({path, 0, 0}, "MuJoCo cannot allocate the model's data");
  m.timestep = m.model->opt.timestep;
  m.model->opt.integrator = mjINT_RK4;
}

MujocoPlant::~MujocoPlant() = default;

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

bool MujocoPlant::slide_or_hinge(int joint) const {
  const int type = model_->model->jnt_type[joint];
  return type == mjJNT_SLIDE || type == mjJNT_HINGE;
}

int MujocoPlant::degrees_of_freedom() const { return model_->model->nv; }

const std::string& MujocoPlant::warnings() const { return model_->warnings; }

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
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_ctrllimited[a] || m->actuator_forcelimited[a]) {
      return "a clamped actuator (" + actuators()[static_cast<std::size_t>(a)] +
             "; give the range in the spec's limits instead)";
    }
  }
  if (!(std::isfinite(model_->timestep) && model_->timestep > 0)) return "a time step that is not a positive number";
  return "";
}

int MujocoPlant::steps_per_sample(double h) const {
  const double steps = std::ceil(h / model_->timestep - 1e-9);
  if (!(steps <= kMaxStepsPerSample)) {
    throw Error({model_->path, 0, 0}, "the model's time step asks for more than " + std::to_string(kMaxStepsPerSample) +
                                          " MuJoCo steps a sample");
  }
  return std::max(1, static_cast<int>(steps));
}

void MujocoPlant::map(std::vector<Coordinate> coordinates, Mixer mixer) {
  model_->coordinates = std::move(coordinates);
  model_->mixer = std::move(mixer);
}

bool MujocoPlant::accelerations(const double* state, const double* input, double* accelerations) {
  Model& m = *model_;
  if (!m.set(state, input)) return false;
  guarded(m.path, "in mj_forward", [&] { mj_forward(m.model, m.data); });
  m.no_constraint_forces();
  for (std::size_t i = 0; i < m.coordinates.size(); ++i) {
    const Coordinate& c = m.coordinates[i];
    accelerations[i] = m.data->qacc[m.model->jnt_dofadr[c.joint]] * c.sign;
  }
  return true;
}

void MujocoPlant::advance(const double* input, double h, double* state) {
  Model& m = *model_;
  const int steps = steps_per_sample(h), n = static_cast<int>(m.coordinates.size());
  m.model->opt.timestep = h / steps;
  // A control or a state that went bad (NaN, or beyond 1e10: MuJoCo resets it to the model's
  // start and counts a warning) is the run's divergence, reported as a NaN state.
  bool bad = !m.set(state, input);
  for (int k = 0; k < steps && !bad; ++k) {
    guarded(m.path, "in mj_step", [&] { mj_step(m.model, m.data); });
    m.no_constraint_forces();
    bad = m.data->warning[mjWARN_BADQPOS].number + m.data->warning[mjWARN_BADQVEL].number +
              m.data->warning[mjWARN_BADQACC].number + m.data->warning[mjWARN_BADCTRL].number > 0;
  }
  if (bad) {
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
  const int steps = steps_per_sample(h);
  char text[160];
  std::snprintf(text, sizeof text, "MuJoCo %s, RK4, %d step%s of %g s a sample", mj_versionString(), steps,
                steps == 1 ? "" : "s", h / steps);
  return text;
}

}  // namespace hofa
