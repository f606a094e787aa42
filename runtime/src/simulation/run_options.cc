// What a run's options may be (run_options.h).
#include "run_options.h"

#include <cmath>
#include <memory>
#include <string>

#include "hofa/base/error.h"

namespace hofa {

void check_options(const Law& law, const LoopSettings& settings, const Eigen::VectorXd& initial_state,
                   const SimulationOptions& options) {
  const auto refuse = [](const std::string& why) { throw Error({}, "simulate: " + why); };
  if (!(std::isfinite(options.duration) && options.duration > 0 && std::isfinite(options.rate) && options.rate > 0 &&
        options.duration * options.rate >= 1 && options.duration * options.rate <= 1e8)) {
    refuse("the duration and the rate must be positive and finite, with 1 to 1e8 samples");
  }
  const LoopEffects& e = options.effects;
  if (e.plant_parameters.size() != 0 && e.plant_parameters.size() != law.c().parameters) {
    refuse("the plant needs " + std::to_string(law.c().parameters) + " parameters");
  }
  if (e.noise_sigma.size() != 0 && (e.noise_sigma.size() != law.state_size() || !e.noise_sigma.allFinite() ||
                                    e.noise_sigma.minCoeff() < 0)) {
    refuse("the noise needs a finite, non-negative sigma per state entry");
  }
  if (e.delay_samples < 0 || e.delay_samples > 1'000'000) refuse("the delay must be 0 to 1e6 samples");
  if (!(e.plant_tolerance > 0 && e.plant_tolerance < 1)) refuse("the plant tolerance must lie in (0, 1)");
  if (e.input_lag.size() != 0 && (e.input_lag.size() != law.inputs() || !e.input_lag.allFinite() || e.input_lag.minCoeff() < 0)) {
    refuse("the input lag needs a finite time constant >= 0 per input");
  }
  if (options.continuous && (e.noise_sigma.size() != 0 || e.delay_samples != 0 || e.estimator != LoopEffects::kState ||
                             e.input_lag.size() != 0)) {
    refuse("noise, delay, lags and estimation are effects of a sampled loop, not of --continuous");
  }
  if (e.estimator < LoopEffects::kState || e.estimator > LoopEffects::kObserver) refuse("no such estimator");
  if (options.plant != nullptr &&
      (options.continuous || (e.plant_parameters.size() != 0 && options.plant->for_run(e.plant_parameters) == nullptr) ||
       e.disturbance || e.input_lag.size() != 0)) {
    refuse("an external plant is sampled, with no added disturbance or lag, and its own parameters unless it takes the law's");
  }
  if (e.estimator == LoopEffects::kObserver && law.c().observer_step == nullptr) {
    refuse("the law has no observer (the spec needs observer: {bandwidth: ...})");
  }
  const long estimate_size = law.state_size() + (law.c().observer_step != nullptr ? law.c().disturbances : 0);
  if (e.observer_start.size() != 0 && (e.observer_start.size() != estimate_size || !e.observer_start.allFinite())) {
    refuse("the observer's start needs " + std::to_string(estimate_size) + " finite entries");
  }
  if (!(e.disturbance_ramp >= 0 && std::isfinite(e.disturbance_ramp))) refuse("the disturbance ramp must be >= 0 seconds");
  if (settings.limited() && (settings.input_lower.size() != law.inputs() || settings.input_upper.size() != law.inputs() ||
                             !(settings.input_lower.array() <= settings.input_upper.array()).all())) {
    refuse("the input limits need lower <= upper per input");
  }
  const Eigen::Index lower = e.envelope_lower.size(), upper = e.envelope_upper.size();
  if ((lower != 0 || upper != 0) && (lower != law.state_size() || upper != lower ||
                                     !(e.envelope_lower.array() <= e.envelope_upper.array()).all())) {
    refuse("the envelope needs lower <= upper per state entry");
  }
  if (!(initial_state.allFinite() && initial_state.cwiseAbs().maxCoeff() <= options.divergence_limit)) {
    refuse("the initial state is beyond the divergence limit");
  }
}

std::optional<SimulationOptions> lagged_model(const LoopSettings& settings, const SimulationOptions& options) {
  const Eigen::VectorXd& given = options.effects.plant_parameters;
  // (a plant beside lags of the caller's, a continuous run, or parameters of another size: check_options refuses them)
  if (options.plant == nullptr || options.effects.input_lag.size() != 0 || options.continuous ||
      (given.size() != 0 && given.size() != settings.parameters.size())) {
    return std::nullopt;
  }
  const std::shared_ptr<ExternalPlant> own = options.plant->for_run(given.size() != 0 ? given : settings.parameters);
  const Eigen::VectorXd lags = (own != nullptr ? *own : *options.plant).input_lags();
  if (lags.size() == 0) return std::nullopt;
  SimulationOptions model = options;
  model.plant = nullptr;
  model.effects.input_lag = lags;  // zeros too: a lag of 0 is none, to the bit
  return model;
}

}  // namespace hofa
