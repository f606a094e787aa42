// What simulate() and simulate_lanes() take of a run's options before it runs
// (simulation.cc): their checks, and a lagged model's plant as the effects it is.
#pragma once

#include <optional>

#include "hofa/simulation/simulation.h"

namespace hofa {

// Throws hofa::Error ("simulate: ...") for options that no run can take with this law, these
// settings and this initial state.
void check_options(const Law& law, const LoopSettings& settings, const Eigen::VectorXd& initial_state,
                   const SimulationOptions& options);

// Where the options' plant is the law's model with lags on its inputs (ExternalPlant::input_lags)
// at the run's parameters, the same run as the model flown with those lags (a lag of 0 is none,
// to the bit); else nothing: the options as they are (check_options refuses what no run takes).
[[nodiscard]] std::optional<SimulationOptions> lagged_model(const LoopSettings& settings, const SimulationOptions& options);

}  // namespace hofa
