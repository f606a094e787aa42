// `hofa sim`: derive, compile the law into a cached shared object, load it, close the loop
// around the nonlinear model beside the assigned linear one, and report.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <hofa/controllers.h>
#include <hofa/guard.h>
#include <hofa/law.h>
#include <hofa/report.h>
#include <hofa/simulation.h>
#include "cli/conditions.h"
#include "cli/gain_overrides.h"
#include "cli/law_cache.h"
#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa {

struct SimArguments {
  std::string spec_path;
  std::optional<double> duration;  // unset: the spec's, else 10 s
  double rate = 1000;
  bool continuous = false;
  std::string baseline;     // "", "pid" or "linear"
  bool paper_form = false;  // also run the paper form (eq. 33/39 with backward differences)
  std::string csv, json, plot;
  double guard_margin = detail::kDefaultGuardMargin;
  ConditionArguments conditions;  // --plant, --noise, --seed, --delay, --disturbance
  GainOverrides gains;            // --bandwidth, --characteristic
  bool mujoco = false;            // --plant mujoco: the spec's MJCF model is the plant
  bool fly_infeasible = false;    // fly a mission that hofa plan finds beyond the limits
  std::string limiting;           // --limits: "allocate" (unset: the same), "saturate" or "clip"
  BudgetLimits limits;
};

// Returns the exit status: 0, or 2 where a controller diverged (its results written up to
// there, the others' whole); throws hofa::Error for bad input.
int run_sim(const SimArguments& arguments);

// What a run takes beside the law: its options (size, rate, conditions and plant checked), the
// spec's start and the loop's settings (spec_settings with the arguments' guard margin).
struct SimulationSetup {
  SimulationOptions options;
  Eigen::VectorXd start;
  LoopSettings settings;
};

// The steps of run_sim, for a caller that keeps the law (the Python module):
// the options alone, before anything is derived or written;
void check_sim_options(const SimArguments& arguments);
// the run's setup for the spec, before anything is compiled;
[[nodiscard]] SimulationSetup simulation_setup(const Pipeline& pipeline, const SimArguments& arguments);
// the controllers it runs: hofa, then the baseline, then the paper form;
[[nodiscard]] std::vector<std::string> sim_controllers(const SimArguments& arguments);
// each controller's run under the law (load_law of the pipeline), as the report that hofa sim
// prints and writes.
[[nodiscard]] RunReport simulate_controllers(const Pipeline& pipeline, const Law& law, const SimArguments& arguments,
                                             const SimulationSetup& setup, const std::vector<std::string>& controllers);

// The spec's pipeline under the command line's watchdog (Budget::arm_watchdog), disarmed once
// it is built or has thrown.
[[nodiscard]] Pipeline watched_pipeline(const std::string& spec_path, const EmitOptions& options,
                                        const BudgetLimits& limits);
// The same with the options chosen from the spec as read (one read: the law and the run's values
// come from the same text).
[[nodiscard]] Pipeline watched_pipeline(const std::string& spec_path,
                                        const std::function<EmitOptions(const Spec&)>& options_for,
                                        const BudgetLimits& limits);

// The output files a command will write, as (option, path), checked before any work: each as
// check_output_path does, all distinct and none of the command's `inputs` (check_distinct_outputs);
// a plot is a file, never "-".
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::pair<std::string, std::string>>& inputs);

// The law of the pipeline (derived with law_options()) compiled (or from the cache) and loaded,
// saying which on stderr (compile_note).
[[nodiscard]] Law load_law(const Pipeline& pipeline, LawForm form = LawForm::c);
// The same without a word: `compiled` says how (the Python package, which prints nothing).
[[nodiscard]] Law load_law(const Pipeline& pipeline, LawForm form, CompiledLaw& compiled);
// "hofa: law from cache PATH" or "hofa: compiled law PATH in S s", a line.
[[nodiscard]] std::string compile_note(const CompiledLaw& compiled);

// The loop's settings from the spec, which the compiled law does not embed: its parameter
// values and gains (those of `overrides` where it names a loop), with the guard margin and the
// input limits (read_limits), met as `limiting` says (--limits: "allocate" or "", "saturate",
// "clip"). Throws hofa::Error for a bound that read_limits refuses, an override that
// overridden_gains refuses, or a gain that does not fit a double.
[[nodiscard]] LoopSettings spec_settings(const Pipeline& pipeline, double margin, const GainOverrides& overrides = {},
                                         const std::string& limiting = "");

// A value a user typed: finite and positive, or hofa::Error naming the option.
void require_positive(double value, const char* option);
// A value a user typed: empty or one of the choices, or hofa::Error naming the option.
void check_choice(const std::string& value, const char* option, const std::vector<std::string>& choices);

// The spec's `simulation.initial`: coordinate jets by name with primes, the rest zero. Throws
// hofa::Error at the entry that is not a state jet or not a finite real number.
[[nodiscard]] Eigen::VectorXd initial_state(const Pipeline& pipeline);

}  // namespace hofa
