// `hofa check --plant mujoco`: the spec's dynamics against its MJCF model's (mujoco_command.h).
#include "cli/mujoco_command.h"

#include <hofa/error.h>
#include <hofa/sampled_loop.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "cli/conditions.h"
#include "cli/law_cache.h"
#include "cli/sim_command.h"
#include "symbolic/evaluate.h"

namespace hofa {
namespace {

// A state and an input by name, for a message: "x = 0.1, ..., u2 = 3".
std::string described(const Law& law, const Eigen::VectorXd& state, const Eigen::VectorXd& input) {
  const std::vector<std::string> states = law.state_names(), inputs = law.input_names();
  std::ostringstream text;
  text.precision(6);
  for (Eigen::Index i = 0; i < state.size(); ++i) text << (i ? ", " : "") << states[static_cast<std::size_t>(i)] << " = " << state[i];
  for (Eigen::Index j = 0; j < input.size(); ++j) text << ", " << inputs[static_cast<std::size_t>(j)] << " = " << input[j];
  return text.str();
}


}  // namespace

void record_actuation(MujocoPlant& plant, Run& run) {
  const Trajectory& tr = run.trajectory;
  const std::size_t actuators = plant.actuators().size();
  run.controls.resize(tr.state.rows(), static_cast<Eigen::Index>(actuators));
  run.clamped_samples.assign(actuators, 0);
  std::unique_ptr<bool[]> clamped(new bool[actuators + 1]);
  Eigen::VectorXd controls(static_cast<Eigen::Index>(actuators));
  for (Eigen::Index k = 0; k < tr.state.rows(); ++k) {
    const Eigen::VectorXd state = tr.state.row(k).transpose(), input = tr.input.row(k).transpose();
    if (!plant.actuation(state.data(), input.data(), controls.data(), clamped.get())) {
      run.controls.row(k).setConstant(std::nan(""));
      continue;
    }
    run.controls.row(k) = controls.transpose();
    for (std::size_t a = 0; a < actuators; ++a) run.clamped_samples[a] += clamped[a] ? 1 : 0;
  }
}

MujocoComparison check_against_mujoco(const Pipeline& pipeline, MujocoPlant& plant, const Law& law,
                                      const LoopSettings& settings) {
  const int n = law.coordinates(), r = law.inputs(), size = law.state_size();
  const double duration = pipeline.spec.simulation.duration.value_or(10.0);
  // 1000 points near hover (every state entry within [-1, 1]), then 1000 over the range a
  // flight may visit (MujocoPlant::flight_range, the rates within +-3), each from its own draws.
  detail::NormalSequence near(20261215), far(20261225);
  const std::vector<std::pair<double, double>> range = plant.flight_range();
  Eigen::VectorXd state(size), input(r), derivative(size), mujoco(n), u(r);
  Eigen::VectorXd hover_scale = Eigen::VectorXd::Ones(r);  // the largest |u_j| of the points near hover
  double worst = -1;
  int worst_coordinate = 0;
  Eigen::VectorXd worst_state, worst_input;
  double worst_spec = 0, worst_mujoco = 0;
  for (int trial = 0; trial < kCheckPoints; ++trial) {
    const bool wide = trial >= kCheckPoints / 2;
    detail::NormalSequence& random = wide ? far : near;
    for (int i = 0; i < size; ++i) {
      const double x = random.uniform();
      if (!wide) {
        state[i] = 2 * x - 1;
      } else if (i < n) {
        state[i] = range[static_cast<std::size_t>(i)].first + x * (range[static_cast<std::size_t>(i)].second - range[static_cast<std::size_t>(i)].first);
      } else {
        state[i] = 3 * (2 * x - 1);
      }
    }
    if (!wide) {
      const Eigen::MatrixXd reference = law.reference_jets(duration * random.uniform());
      (void)law.c().exact_law(state.data(), reference.data(), settings.parameters.data(), settings.gains.data(),
                              settings.guard_margin, u.data());
    }
    for (int j = 0; j < r; ++j) {
      const double spread = 2 * random.uniform() - 1;
      if (settings.limited() && std::isfinite(settings.input_lower[j]) && std::isfinite(settings.input_upper[j])) {
        input[j] = settings.input_lower[j] + (settings.input_upper[j] - settings.input_lower[j]) * (spread + 1) / 2;
      } else if (wide) {  // on the scale of the inputs near hover: a flight's, not the law's far from its reference
        input[j] = spread * hover_scale[j];
      } else {
        input[j] = u[j] + spread * (std::abs(u[j]) + 1) / 2;
        if (std::isfinite(input[j])) hover_scale[j] = std::max(hover_scale[j], std::abs(input[j]));
      }
    }
    law.c().plant(state.data(), input.data(), settings.parameters.data(), derivative.data());
    const bool finite = plant.accelerations(state.data(), input.data(), mujoco.data());  // refuses contacts
    if (!finite) {
      const std::string actuator = plant.actuators()[static_cast<std::size_t>(plant.bad_control())];
      const auto& actuators = pipeline.spec.mujoco->actuators;
      const auto mapped = std::find_if(actuators.begin(), actuators.end(),
                                       [&](const Spec::Mujoco::Actuator& a) { return a.name.text == actuator; });
      throw Error(mapped->control.where, "the control of '" + printable(actuator) + "' is not finite at " + described(law, state, input));
    }
    for (int i = 0; i < n; ++i) {
      const double spec = derivative[n + i], difference = std::abs(spec - mujoco[i]) / std::max(1.0, std::abs(mujoco[i]));
      if (!(difference <= worst)) {  // NaN is the worst
        worst = std::isnan(difference) ? INFINITY : difference, worst_coordinate = i;
        worst_state = state, worst_input = input, worst_spec = spec, worst_mujoco = mujoco[i];
      }
    }
  }
  const std::string at = described(law, worst_state, worst_input);
  const std::string name = law.state_names()[n + worst_coordinate] + "'";  // q_i''
  const Spec::Mujoco& m = *pipeline.spec.mujoco;
  std::ostringstream text;
  text.precision(3);
  if (!(worst <= 1e-6)) {
    const auto mapped = std::find_if(m.coordinates.begin(), m.coordinates.end(), [&](const Spec::Mujoco::Coordinate& c) {
      return c.coordinate.text == pipeline.model.coordinate_names[static_cast<std::size_t>(worst_coordinate)];
    });
    text << "the spec's " << name << " is not the MJCF model's: " << worst_spec << " against MuJoCo's " << worst_mujoco
         << " (relative difference " << worst << ", at most 1e-6) at " << at;
    const std::vector<std::string> hints = plant.hints(worst_state.data(), worst_input.data(), r);
    if (!hints.empty()) text << "; what usually causes it, and this model has: " << join(hints, "; ");
    throw Error(mapped->coordinate.where, text.str());
  }
  text << law.model() << " against the MJCF model " << printable(m.model.text) << " at " << kCheckPoints
       << " random states and inputs"
       << ": largest relative difference " << worst << " (" << name << " at " << at << "), within 1e-6\n";
  MujocoComparison result{worst, name, {}, {}, text.str()};
  result.state.assign(worst_state.data(), worst_state.data() + worst_state.size());
  result.input.assign(worst_input.data(), worst_input.data() + worst_input.size());
  return result;
}

MujocoComparison check_against_mujoco(const std::string& spec_path, const BudgetLimits& limits) {
  const Pipeline pipeline = watched_pipeline(spec_path, law_options(), limits);
  const std::shared_ptr<MujocoPlant> plant = mujoco_plant(pipeline, limits);  // checked before the law is compiled
  const LoopSettings settings = spec_settings(pipeline, detail::kDefaultGuardMargin);
  const Law law = load_law(pipeline);
  return check_against_mujoco(pipeline, *plant, law, settings);
}

}  // namespace hofa
