#include "cli/sim_command.h"

#include <filesystem>
#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/law.h>
#include <hofa/output_file.h>
#include <hofa/report.h>
#include <hofa/simulation.h>

#include <cmath>
#include <iostream>
#include <sstream>

#include "cli/law_cache.h"
#include "cli/plan_command.h"
#include "cli/flown_plant.h"
#include "cli/mujoco_command.h"
#include "pipeline/pipeline.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"
#include "symbolic/evaluate.h"
#include "version.h"

namespace hofa {

Eigen::VectorXd initial_state(const Pipeline& pipeline) {
  const auto names = pipeline.model.state_names();
  Eigen::VectorXd state = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(names.size()));
  Vocabulary constants;
  constants.context = "in an initial value";
  for (const auto& initial : pipeline.spec.simulation.initial) {
    const auto found = std::find(names.begin(), names.end(), initial.name.text);
    if (found == names.end()) {
      throw Error(initial.name.where, "'" + initial.name.text + "' is not a state entry (" + join(names, ", ") + ")");
    }
    const GiNaC::ex exact = parse_expression(initial.value.text, initial.value.where, constants);
    GiNaC::ex value;
    try {
      value = evaluated_precisely(exact);
    } catch (const std::exception& e) {  // CLN's overflow and underflow
      throw Error(initial.value.where, std::string("an initial value that cannot be evaluated (") + e.what() + ")");
    }
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real() ||
        !std::isfinite(GiNaC::ex_to<GiNaC::numeric>(value).to_double())) {
      throw Error(initial.value.where, "an initial value must be a real number that fits a double");
    }
    state[found - names.begin()] = GiNaC::ex_to<GiNaC::numeric>(value).to_double();
  }
  return state;
}

Pipeline watched_pipeline(const std::string& spec_path, const std::function<EmitOptions(const Spec&)>& options_for,
                          const BudgetLimits& limits) {
  struct Watchdog {
    Watchdog(const std::string& spec, const BudgetLimits& l) { Budget::arm_watchdog(spec, l); }
    ~Watchdog() { Budget::disarm_watchdog(); }
  } const watchdog(spec_path, limits);
  Spec spec = read_spec(spec_path);
  const EmitOptions options = options_for(spec);
  return Pipeline(std::move(spec), options, limits);  // built in the caller's place (no copy, no move)
}

Pipeline watched_pipeline(const std::string& spec_path, const EmitOptions& options, const BudgetLimits& limits) {
  return watched_pipeline(spec_path, [&](const Spec&) { return options; }, limits);
}

void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::pair<std::string, std::string>>& inputs) {
  for (const auto& [option, path] : outputs) {
    if (option == "--plot" && path == "-") throw Error({}, "--plot needs a file name (a PNG is not written to the terminal)");
    if (!path.empty()) check_output_path(path);
  }
  check_distinct_outputs(outputs, inputs);
}

std::string compile_note(const CompiledLaw& compiled) {
  std::ostringstream note;
  if (!compiled.rebuilt_because.empty()) {
    note << "hofa: rebuilding the cached law (" << printable(compiled.rebuilt_because) << ")\n";
  }
  note << (compiled.from_cache ? "hofa: law from cache " : "hofa: compiled law ") << printable(compiled.shared_object);
  if (!compiled.from_cache) note << " in " << compiled.compile_seconds << " s";
  if (!compiled.from_cache && compiled.code_from_cache) {
    note << (compiled.references_from_cache ? " (linked from the cached code and references)"
                                            : " (the references; the code from cache)");
  }
  return note.str() + "\n";
}

Law load_law(const Pipeline& pipeline, LawForm form) {
  CompiledLaw compiled;
  Law law = load_law(pipeline, form, compiled);
  std::cerr << compile_note(compiled);
  return law;
}

Law load_law(const Pipeline& pipeline, LawForm form, CompiledLaw& compiled) {
  compiled = compile_law(pipeline, form);
  Law law = Law::load(compiled.load_path, "", kVersion);  // law_options(): no spec digest embedded
  // The loaded law has the shapes of this spec's (the values passed at run time must fit it).
  const bool fits = law.state_size() == pipeline.model.n() * pipeline.model.order &&
                    law.c().parameters == static_cast<int>(pipeline.model.parameters.size()) &&
                    law.c().gains == static_cast<int>(spec_gain_values(pipeline.derivation).size()) &&
                    law.outputs() == static_cast<int>(pipeline.derivation.loops.size()) && law.model() == pipeline.model.name;
  if (!fits) throw Error({compiled.shared_object, 0, 0}, "the compiled law does not have the spec's sizes");
  if (pipeline.reference_paths.empty()) return law;
  // The mission's and the CSV references' paths as data: the law follows them, compiled once.
  return law.with_reference_path(std::make_shared<const ReferencePath>(pipeline.reference_paths, law.c().reference_jet_count));
}

LoopSettings spec_settings(const Pipeline& pipeline, double margin, const GainOverrides& overrides,
                           const std::string& limiting) {
  Eigen::VectorXd lower, upper;
  read_limits(pipeline, lower, upper);
  const auto vector = [](const std::vector<double>& values) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
  };
  const std::vector<double> gains =
      overrides.empty() ? spec_gain_values(pipeline.derivation) : overridden_gains(pipeline, overrides);
  for (const double g : gains) {
    if (!std::isfinite(g)) throw Error({pipeline.spec.path, 0, 0}, "a gain of the closed-loop design does not fit a double");
  }
  LoopSettings settings{vector(spec_parameter_values(pipeline.model)), vector(gains), margin, lower, upper};
  if (limiting == "saturate") settings.limiting = LoopSettings::Limiting::saturated;
  if (limiting == "clip") settings.limiting = LoopSettings::Limiting::clipped;
  return settings;
}

void require_positive(double value, const char* option) {
  if (!(std::isfinite(value) && value > 0)) {
    std::ostringstream text;
    text << option << " must be a positive finite number, got " << value;
    throw Error({}, text.str());
  }
}

namespace {

// The trajectory is recorded at the rate in both modes: bounded in samples and in memory.
// Every controller's trajectory is kept (for the table, the plot, the CSV): the bound holds for
// all of them together, 1.5 GB of doubles, so that the whole run stays within 1.6 GB
// (SECURITY.md).
void check_run_size(const Pipeline& pipeline, const SimArguments& arguments, double duration) {
  const double samples = duration * arguments.rate;
  const double controllers = 1.0 + !arguments.baseline.empty() + arguments.paper_form;
  const double recorded = controllers * samples *
                          (pipeline.model.state_names().size() + pipeline.model.r() + 3.0 * pipeline.spec.control.size());
  if (samples > 1e7 || recorded * 8 > 1.5e9) {
    std::ostringstream text;
    text << "--duration times --rate asks for " << samples << " samples (" << recorded * 8 / 1e9
         << " GB of trajectory for " << controllers << " controller" << (controllers > 1 ? "s" : "")
         << "); at most 1e7 samples and 1.5 GB";
    throw Error({}, text.str());
  }
  if (!arguments.continuous && samples < 2) {
    std::ostringstream text;
    text << "--rate " << arguments.rate << " Hz takes fewer than 2 samples in " << duration << " s";
    throw Error({}, text.str());
  }
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    std::ostringstream text;
    text << "the sample period 1/" << arguments.rate << " s does not divide the duration " << duration << " s";
    throw Error({}, text.str());
  }
}

// The report's header: the model, the mode, the outputs and their units.
RunReport report_for(const Law& law, const Pipeline& pipeline, const SimulationOptions& options) {
  RunReport report;
  report.model = law.model();
  report.duration = options.duration;
  std::ostringstream mode;
  if (options.continuous) {
    mode << "continuous (Dormand-Prince 5(4), rtol " << options.adaptive.relative_tolerance << ")";
  } else {
    mode << "sampled at " << options.rate << " Hz (zero-order hold, plant by RK4 to 1e-11)";
    if (options.effects.estimator == LoopEffects::kDifferences) mode << ", q measured, derivatives by backward differences";
    if (options.effects.estimator == LoopEffects::kObserver) mode << ", q measured, the observer's estimate";
  }
  report.mode = mode.str();
  report.output_names = law.output_names();
  report.input_names = law.input_names();
  report.state_names = law.state_names();
  report.coordinate_names = pipeline.model.coordinate_names;
  if (options.effects.estimator == LoopEffects::kDifferences) report.estimator = "differences";
  if (options.effects.estimator == LoopEffects::kObserver) {
    report.estimator = "observer";
    report.observer_bandwidth = pipeline.observer->bandwidth;
  }
  // The spec's `units:` by name, "" where it gives none: the plot's axes.
  const auto unit_of = [&](const std::string& name) {
    std::string unit;
    for (const auto& [key, value] : pipeline.spec.units)
      if (key == name) unit = value;
    return unit;
  };
  for (const auto& name : report.output_names) report.units.push_back(unit_of(name));
  for (const auto& name : report.coordinate_names) report.coordinate_units.push_back(unit_of(name));
  for (const auto& name : report.input_names) report.input_units.push_back(unit_of(name));
  if (pipeline.mission) {  // the waypoints, marked on the plots
    report.waypoint_outputs = pipeline.mission->outputs;
    for (std::size_t i = 0; i < pipeline.mission->times.size(); ++i) {
      std::vector<double> row{pipeline.mission->times[i]};
      row.insert(row.end(), pipeline.mission->values[i].begin(), pipeline.mission->values[i].end());
      report.waypoints.push_back(std::move(row));
    }
  }
  return report;
}

// A reference that leaves the reals on the way (sqrt(1 - t) past t = 1) is the spec's error, at
// the reference's place: the metrics would be NaN.
void check_reference_finite(const Pipeline& pipeline, const std::string& spec_path, const Trajectory& trajectory,
                            const std::vector<std::string>& outputs) {
  for (Eigen::Index k = 0; k < trajectory.reference.rows(); ++k)
    for (Eigen::Index o = 0; o < trajectory.reference.cols(); ++o) {
      if (std::isfinite(trajectory.reference(k, o))) continue;
      const auto& control = pipeline.spec.control;
      const auto found = std::find_if(control.begin(), control.end(),
                                      [&](const Spec::Control& c) { return c.output.text == outputs[o]; });
      std::ostringstream text;
      text << "the reference of '" << outputs[o] << "' is not finite at t = " << trajectory.time[k];
      throw Error(found != control.end() && found->reference ? found->reference->where
                                                             : SourceLocation{spec_path, 0, 0},
                  text.str());
    }
}

}  // namespace

void check_choice(const std::string& value, const char* option, const std::vector<std::string>& choices) {
  if (!value.empty() && std::find(choices.begin(), choices.end(), value) == choices.end()) {
    throw Error({}, std::string(option) + " must be " + join(choices, " or ") + ", got '" + value + "'");
  }
}

void check_sim_options(const SimArguments& arguments) {
  check_choice(arguments.baseline, "--baseline", {"pid", "linear"});
  check_choice(arguments.conditions.measure, "--measure", {"state", "coordinates"});
  check_choice(arguments.limiting, "--limits", {"allocate", "saturate", "clip"});
  require_positive(arguments.rate, "--rate");
  if (arguments.duration) require_positive(*arguments.duration, "--duration");
  require_positive(arguments.guard_margin, "--guard-margin");
  check_outputs({{"--csv", arguments.csv}, {"--json", arguments.json}, {"--plot", arguments.plot}},
                {{"the spec", arguments.spec_path}});
}

SimulationSetup simulation_setup(const Pipeline& pipeline, const SimArguments& arguments) {
  SimulationSetup setup;
  SimulationOptions& options = setup.options;
  options.duration = arguments.duration.value_or(pipeline.spec.simulation.duration.value_or(10.0));
  options.rate = arguments.rate;
  options.continuous = arguments.continuous;
  check_run_size(pipeline, arguments, options.duration);
  ConditionArguments conditions = arguments.conditions;
  conditions.duration = options.duration;
  options.effects = read_effects(pipeline, conditions, options.rate, options.continuous);
  if (arguments.mujoco && options.continuous) throw Error({}, "--plant mujoco is flown at the samples, not with --continuous");
  if (arguments.mujoco && (!conditions.plant.empty() || !conditions.disturbance.empty())) {
    throw Error({}, "--plant mujoco has the MJCF model's own parameters and no added disturbance: drop --plant NAME=VALUE and --disturbance");
  }
  if (arguments.mujoco) {  // the model loaded, its mapping and its steps checked before anything is compiled
    const std::shared_ptr<MujocoPlant> plant = mujoco_plant(pipeline, arguments.limits);
    // Its files are inputs too: no output may replace the model, an include or an asset.
    std::vector<std::pair<std::string, std::string>> files;
    for (const std::string& file : plant->files()) files.push_back({"the MJCF model's file " + file, file});
    check_outputs({{"--csv", arguments.csv}, {"--json", arguments.json}, {"--plot", arguments.plot}}, files);
    check_flight_steps(pipeline, *plant, options.rate, options.duration);
    options.plant = plant;
  }
  if (!arguments.mujoco && flies_own_plant(pipeline, conditions)) {  // its disturbances go with it
    if (options.continuous) {
      throw Error({}, "the spec's plant: section and a disturbance of the state are flown at the samples, not with --continuous");
    }
    options.plant = flown_plant(pipeline, conditions, options.effects.disturbance);
    // the flown plant's, where it integrates itself; --plant's values reach it (for_run)
    if (options.plant->input_lags().size() == 0) options.effects.disturbance = nullptr;
  }
  setup.start = initial_state(pipeline);
  setup.settings = spec_settings(pipeline, arguments.guard_margin, arguments.gains, arguments.limiting);
  allocate_in_actuators(pipeline, options.plant, setup.settings);
  return setup;
}

std::vector<std::string> sim_controllers(const SimArguments& arguments) {
  std::vector<std::string> controllers{"hofa"};
  if (!arguments.baseline.empty()) controllers.push_back(arguments.baseline);
  if (arguments.paper_form) controllers.push_back("paper");
  return controllers;
}

RunReport simulate_controllers(const Pipeline& pipeline, const Law& law, const SimArguments& arguments,
                               const SimulationSetup& setup, const std::vector<std::string>& controllers) {
  const SimulationOptions& options = setup.options;
  const LoopSettings& settings = setup.settings;
  RunReport report = report_for(law, pipeline, options);
  report.limited = settings.limited();
  report.actuators_allocated = settings.actuators != nullptr;
  report.input_lower.assign(settings.input_lower.data(), settings.input_lower.data() + settings.input_lower.size());
  report.input_upper.assign(settings.input_upper.data(), settings.input_upper.data() + settings.input_upper.size());
  const Partition& partition = pipeline.derivation.partition;
  if (partition.z1_count > 0 && partition.uz1_count > 0) {
    const auto z = partition.z_names.begin();  // the loops whose authority the exact law's run reports
    report.z1_names.assign(z, z + partition.z1_count);
    report.z2_names.assign(z + partition.z1_count, partition.z_names.end());
  }
  const bool flown = dynamic_cast<const FlownPlant*>(options.plant.get()) != nullptr;
  MujocoPlant* const mujoco = dynamic_cast<MujocoPlant*>(options.plant.get());
  if (mujoco != nullptr) {  // its actuators' controls, reported per run
    report.actuator_names = mujoco->actuators();
    report.actuator_clamps = mujoco->clamping();
    for (const auto& [lower, upper] : mujoco->control_ranges()) {
      report.actuator_lower.push_back(lower);
      report.actuator_upper.push_back(upper);
    }
  }
  if (options.plant) {
    report.plant = flown ? "spec" : "mujoco";
    std::ostringstream mode;
    mode << "sampled at " << options.rate << " Hz (zero-order hold, "
         << (flown ? std::string(pipeline.spec.plant ? "the spec's plant: section" : "the model with a disturbance of the state")
                   : "the MJCF model " + printable(pipeline.spec.mujoco->model.text))
         << " by " << options.plant->description(1 / options.rate) << ")"
         << (settings.actuators != nullptr ? ", the law allocated within its actuators' ranges" : "");
    report.mode = mode.str();
  }
  std::vector<std::unique_ptr<Controller>> made;  // all made (or refused) before any runs
  for (const auto& name : controllers) made.push_back(make_controller(name, law, settings, options.rate));
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    Run run;
    run.controller = controllers[i];
    run.trajectory = simulate(law, *made[i], settings, setup.start, options);
    if (mujoco != nullptr) record_actuation(*mujoco, run);
    check_reference_finite(pipeline, arguments.spec_path, run.trajectory, report.output_names);
    run.metrics = output_metrics(run.trajectory);
    if (flown) {  // beside it, the same loop on the design model: what the plant changes
      SimulationOptions design = options;  // at the spec's parameters, undisturbed
      design.plant = nullptr;
      design.effects.plant_parameters.resize(0);
      design.effects.disturbance = nullptr;  // a lagged model's, which the loop flew
      const std::unique_ptr<Controller> same = make_controller(controllers[i], law, settings, options.rate);
      const Trajectory model_run = simulate(law, *same, settings, setup.start, design);
      const Eigen::Index rows = std::min(run.trajectory.output.rows(), model_run.output.rows());
      for (Eigen::Index o = 0; o < run.trajectory.output.cols(); ++o) {
        run.metrics[static_cast<std::size_t>(o)].max_deviation_from_design =
            (run.trajectory.output.col(o).head(rows) - model_run.output.col(o).head(rows)).cwiseAbs().maxCoeff();
      }
    }
    report.runs.push_back(std::move(run));
  }
  return report;
}

int run_sim(const SimArguments& arguments) {
  check_sim_options(arguments);
  const Pipeline pipeline = watched_pipeline(arguments.spec_path, law_options(), arguments.limits);
  const SimulationSetup setup = simulation_setup(pipeline, arguments);  // refused before the compile
  if (pipeline.mission && setup.settings.limited() && !arguments.fly_infeasible) {  // hofa plan, before the compile
    const Plan plan = plan_mission(pipeline, setup.options.duration, setup.options.rate,
                                   {setup.settings.gains.data(), setup.settings.gains.data() + setup.settings.gains.size()});
    if (!plan.feasible()) {
      throw Error(pipeline.spec.mission->where, violation_text(plan.violations.front()) +
                                                    "; hofa plan shows the mission's peaks, --fly-infeasible flies it anyway");
    }
  }
  const Law law = load_law(pipeline);
  const RunReport report = simulate_controllers(pipeline, law, arguments, setup, sim_controllers(arguments));
  table_stream({arguments.csv, arguments.json}) << metrics_table(report) << std::flush;
  if (!arguments.csv.empty()) write_csv(arguments.csv, law, report.runs[0], report.actuator_names);
  if (!arguments.json.empty()) write_output(arguments.json, metrics_json(report));
  if (!arguments.plot.empty()) write_plot(arguments.plot, report);
  const bool diverged = std::any_of(report.runs.begin(), report.runs.end(),
                                    [](const Run& run) { return run.trajectory.divergence.has_value(); });
  return diverged ? 2 : 0;
}

}  // namespace hofa
