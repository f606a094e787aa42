#include "cli/sweep_command.h"

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/output_file.h>
#include <hofa/sweep_report.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "cli/conditions.h"
#include "cli/law_cache.h"
#include "cli/flown_plant.h"
#include "cli/mujoco_command.h"
#include "cli/sim_command.h"
#include "cli/sweep_shards.h"
#include "pipeline/pipeline.h"
#include "symbolic/code_block.h"

namespace hofa {
namespace {

// K/N with 1 <= K <= N: trials [(K-1) T / N, K T / N).
std::pair<long, long> shard_range(const std::string& shard, long trials) {
  long k = 0, n = 0;
  char slash = 0, rest = 0;
  std::istringstream in(shard);
  if (!(in >> k >> slash >> n) || slash != '/' || (in >> rest) || k < 1 || n < 1 || k > n || n > trials) {
    throw Error({}, "--shard needs K/N with 1 <= K <= N <= --trials, got '" + shard + "'");
  }
  return {(k - 1) * trials / n, k * trials / n};
}

void check_options(const SweepArguments& a) {
  check_choice(a.baseline, "--baseline", {"pid", "linear"});
  check_choice(a.measure, "--measure", {"state", "coordinates"});
  check_choice(a.limiting, "--limits", {"allocate", "saturate", "clip"});
  if (a.trials < 1 || a.trials > 1'000'000'000) throw Error({}, "--trials must be 1 to 1e9");
  if (a.start && !(std::isfinite(*a.start) && *a.start >= 0)) {
    throw Error({}, "--start must be a non-negative finite sigma");
  }
  if (a.jobs < 1 || a.jobs > 1024) throw Error({}, "--jobs must be 1 to 1024");
  if (a.tolerance) require_positive(*a.tolerance, "--tolerance");
  if (!(a.relative_tolerance > 0 && a.relative_tolerance <= 1e6)) throw Error({}, "--relative-tolerance must be positive, at most 1e6");
  require_positive(a.rate, "--rate");
  if (a.duration) require_positive(*a.duration, "--duration");
  require_positive(a.guard_margin, "--guard-margin");
  check_outputs({{"--json", a.json}, {"--plot", a.plot}}, {{"the spec", a.spec_path}});
  if (!a.shard.empty()) {
    (void)shard_range(a.shard, a.trials);
    if (a.json.empty()) throw Error({}, "--shard writes its trials' records: give --json");
    if (!a.plot.empty()) throw Error({}, "--plot draws the whole sweep: run it on the merged shards, not on one");
  }
}

// --window START:END within [0, duration], START < END (decimal seconds), holding a sample
// instant k / rate.
SteadyWindow steady_window(const std::string& text, double duration, double rate) {
  if (text.empty()) return {};
  const auto seconds = [&](const std::string& part, double& value) {
    char* end = nullptr;
    value = std::strtod(part.c_str(), &end);
    return !part.empty() && part.find_first_not_of("0123456789.eE+-") == std::string::npos && *end == '\0';
  };
  const std::size_t colon = text.find(':');
  SteadyWindow window;
  if (colon == std::string::npos || !seconds(text.substr(0, colon), window.start) ||
      !seconds(text.substr(colon + 1), window.end) || !(0 <= window.start && window.start < window.end) ||
      window.end > duration) {
    throw Error({}, "--window needs START:END in seconds with 0 <= START < END <= the duration (" + setting(duration) +
                        " s), got '" + text + "'");
  }
  const long samples = std::lround(duration * rate);
  bool holds = false;
  for (long k = static_cast<long>(std::floor(window.start * rate)); k <= samples && !holds; ++k) {
    holds = window.holds(static_cast<double>(k) * (1.0 / rate), duration);  // the loop's t_k = k h
  }
  if (!holds) throw Error({}, "--window " + text + " holds no sample instant at " + setting(rate) + " Hz: widen it");
  return window;
}

// The absolute tolerance as the head says it: "0.01" (--tolerance), or the default and the
// design's own steady RMS it adds, where any is 1e-6 or more ("0.05 + the design's (x 0.238, z 0.0865)").
std::string tolerance_text(const IdealRuns& ideal, const std::vector<std::string>& outputs, const SweepArguments& a) {
  if (a.tolerance) return setting(*a.tolerance);
  std::vector<std::string> parts;
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.3g", ideal.design_steady_rms[o]);
    if (ideal.design_steady_rms[o] >= 1e-6) parts.push_back(outputs[o] + " " + figure);
  }
  const std::string base = setting(kDefaultTolerance);
  return parts.empty() ? base : base + " + the design's (" + join(parts, ", ") + ")";
}

// Gravity's names: a physical constant that a plain --mismatch leaves alone (named, it is drawn).
bool is_gravity(const std::string& name) { return name == "g" || name == "g0" || name == "gravity"; }

// Per parameter its mismatch fraction from --mismatch FRACTION (every parameter the dynamics
// read but gravity) and --mismatch NAME=FRACTION (that one, gravity too); `described` gets what
// the header says ("0.1 (m, J)", "m=0.2 g=0.05", "0.1 (m, J) g=0.05"; "0" for none).
Eigen::VectorXd parameter_mismatch(const Model& model, const std::vector<std::string>& given, std::string& described) {
  const std::vector<std::string> read = dynamics_parameters(model);
  const auto reads = [&](const std::string& name) { return std::find(read.begin(), read.end(), name) != read.end(); };
  const auto value = [](const std::string& option, const std::string& text) {
    char* end = nullptr;
    const double f = std::strtod(text.c_str(), &end);
    if (text.empty() || text.find_first_not_of("0123456789.eE+-") != std::string::npos || *end != '\0' ||
        !(f >= 0 && f < 1)) {  // a decimal number: no hex, no blanks, no inf
      throw Error({}, option + " must be a fraction in [0, 1), got '" + text + "'");
    }
    return f;
  };
  const std::size_t count = model.parameters.size();
  std::vector<std::optional<double>> named(count);
  std::optional<double> plain;
  for (const std::string& text : given) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) {
      if (plain) throw Error({}, "--mismatch FRACTION is given twice; give it once (and NAME=FRACTION for others)");
      plain = value("--mismatch", text);
      continue;
    }
    const std::string name = text.substr(0, equals);
    if (!reads(name)) throw Error({}, "--mismatch: '" + name + "' is not a parameter the dynamics read (" + join(read, ", ") + ")");
    std::size_t i = 0;
    while (model.parameters[i].name != name) ++i;
    if (named[i]) throw Error({}, "--mismatch: '" + name + "' is given twice; give each name once");
    named[i] = value("--mismatch " + name, text.substr(equals + 1));
  }
  Eigen::VectorXd fraction = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(count));
  std::vector<std::string> drawn, parts;
  for (std::size_t i = 0; i < count; ++i) {  // in the spec's order: one sweep, one head, however it is written
    const std::string& name = model.parameters[i].name;
    if (named[i]) {
      fraction[static_cast<Eigen::Index>(i)] = *named[i];
      parts.push_back(name + "=" + setting(*named[i]));
    } else if (plain && reads(name) && !is_gravity(name)) {
      fraction[static_cast<Eigen::Index>(i)] = *plain;
      drawn.push_back(name);
    }
  }
  if (plain && *plain > 0) {
    if (drawn.empty() && parts.empty()) {
      throw Error({}, "--mismatch " + setting(*plain) + " draws no parameter: the dynamics read " + join(read, ", ") +
                          ", gravity drawn only when named (--mismatch NAME=FRACTION)");
    }
    if (!drawn.empty()) parts.insert(parts.begin(), setting(*plain) + " (" + join(drawn, ", ") + ")");
  }
  described = parts.empty() ? "0" : join(parts, " ");
  return fraction;
}

// Per state entry sigmas as the head says them: "0" (none), "0.001" (every entry alike) or
// "x=0.001 z=0.002" (those not zero).
std::string sigmas(const Eigen::VectorXd& sigma, const std::vector<std::string>& names) {
  if (sigma.size() == 0 || sigma.isZero(0)) return "0";
  if (sigma.isConstant(sigma[0], 0)) return setting(sigma[0]);
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    if (sigma[i] != 0) parts.push_back(names[static_cast<std::size_t>(i)] + "=" + setting(sigma[i]));
  return join(parts, " ");
}

// A number of the table: "-" where no trial finished (NaN).
std::string cell(double value) {
  char text[32];
  if (std::isnan(value)) {
    std::snprintf(text, sizeof text, " %12s", "-");
  } else {
    std::snprintf(text, sizeof text, " %12.3e", value);
  }
  return text;
}

// The table: success, divergences and the steady RMS distribution per controller and output.
// Its names may come from shards (untrusted): shown through printable (error.h).
std::string sweep_table(const SweepHeader& header, const SweepSummary& summary) {
  std::ostringstream out;
  out << printable(header.model) << ": " << header.trials << " trials (" << printable(header.settings) << ")\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %9s %9s", "controller", "success", "relative", "diverged");
  out << line;
  for (const std::string& name : header.outputs) {
    const std::string o = printable(name);
    std::snprintf(line, sizeof line, " %12s %12s %12s", (o + " median").c_str(), (o + " p95").c_str(),
                  (o + " max").c_str());
    out << line;
  }
  out << "\n";
  for (const SweepSummary::Controller& c : summary.controllers) {
    std::snprintf(line, sizeof line, "%-10s %7.1f%% %8.1f%% %9ld", printable(c.name).c_str(), 100 * c.success_rate,
                  100 * c.relative_success_rate, c.diverged);
    out << line;
    for (const SweepSummary::Distribution& d : c.steady_rms) out << cell(d.median) << cell(d.p95) << cell(d.max);
    out << "\n";
  }
  return out.str();
}

// A shard's records must fit what merge reads (kMaxShardBytes), checked before its trials run.
void check_shard_size(const SweepHeader& header, const std::string& shard, long trials) {
  if (max_shard_bytes(header, shard, trials) <= kMaxShardBytes) return;
  const std::size_t room = kMaxShardBytes - std::min(kMaxShardBytes, max_shard_bytes(header, shard, 0));
  const std::size_t record = max_shard_bytes(header, shard, 1) - max_shard_bytes(header, shard, 0);
  const long fit = static_cast<long>(room / record);  // trials a shard can hold
  const std::string limit = std::to_string(kMaxShardBytes >> 20) + " MiB";
  if (fit == 0) throw Error({}, "--shard: one trial's records could pass the " + limit + " a shard may hold");
  throw Error({}, "--shard " + shard + " holds " + std::to_string(trials) + " trials, whose records could pass the " +
                      limit + " a shard may hold (" + std::to_string(fit) + " trials): use at least " +
                      std::to_string((header.trials + fit - 1) / fit) + " shards");
}

void write_results(const SweepHeader& header, const std::vector<TrialRecord>& records, const std::string& json,
                   const std::string& plot) {
  const SweepSummary summary = summarize(records, header.controllers, header.tolerance);
  table_stream({json}) << sweep_table(header, summary) << std::flush;
  if (!json.empty()) write_output(json, sweep_json(header, summary));
  if (!plot.empty()) write_sweep_plot(plot, header, records);
}

// The samples in all from which a sweep compiles the fused loop (LawForm::fused): 2000 trials
// of 10 s at 1 kHz.
constexpr double kFusedSamples = 2e7;

// Makes each trial's controller of `name` for the law under `settings` (a copy: designs differ).
ControllerFactory factory(const Law& law, const LoopSettings& settings, double rate) {
  return [&law, settings, rate](const std::string& name) { return make_controller(name, law, settings, rate); };
}

}  // namespace

std::string setting(double value) {
  std::string shortest;
  for (int digits = 17; digits >= 1; --digits) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
    if (std::strtod(buffer, nullptr) == value && (shortest.empty() || std::strlen(buffer) <= shortest.size())) {
      shortest = buffer;
    }
  }
  return shortest;
}

PreparedSweep::PreparedSweep(const SweepArguments& arguments) : arguments_(arguments) {
  check_options(arguments);
  // A long sweep repays the fused loop's compile (about 2 s more for a third less time a
  // sample): from kFusedSamples samples in all, the whole sweep's, so that its shards agree. The
  // spec's duration decides, in the one read of it that gives the law and the run's values.
  LawForm form = LawForm::c;
  pipeline_.reset(new Pipeline(watched_pipeline(
      arguments.spec_path,
      [&](const Spec& spec) {
        const double duration = arguments.duration.value_or(spec.simulation.duration.value_or(10.0));
        if (static_cast<double>(arguments.trials) * duration * arguments.rate >= kFusedSamples) form = LawForm::fused;
        return law_options(form);
      },
      arguments.limits)));
  const Pipeline& pipeline = *pipeline_;

  options_.trials = arguments.trials;
  options_.mismatch = parameter_mismatch(pipeline.model, arguments.mismatch, mismatch_);
  options_.seed = arguments.seed;
  options_.simulation.duration = arguments.duration.value_or(pipeline.spec.simulation.duration.value_or(10.0));
  options_.simulation.rate = arguments.rate;
  const double samples = options_.simulation.duration * options_.simulation.rate;
  if (samples < 2 || samples > 1e7 || std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    throw Error({}, "--duration times --rate must be a whole number of samples, 2 to 1e7, got " + setting(samples));
  }
  const SteadyWindow steady = steady_window(arguments.window, options_.simulation.duration, options_.simulation.rate);
  ConditionArguments conditions;
  conditions.noise = arguments.noise;
  conditions.plant = arguments.plant;  // --plant mujoco, apart from --plant NAME=VALUE
  const auto mujoco = std::remove(conditions.plant.begin(), conditions.plant.end(), "mujoco");
  const bool in_mujoco = mujoco != conditions.plant.end();
  conditions.plant.erase(mujoco, conditions.plant.end());
  if (in_mujoco && !conditions.plant.empty()) throw Error({}, "--plant mujoco has the MJCF model's own parameters: drop --plant NAME=VALUE");
  for (const std::string& text : conditions.plant) {  // the model's are drawn (--mismatch)
    const std::string name = text.substr(0, text.find('='));
    const auto own = pipeline.spec.plant ? pipeline.spec.plant->parameters : std::vector<Spec::Parameter>{};
    if (std::none_of(own.begin(), own.end(), [&](const Spec::Parameter& p) { return p.name.text == name; })) {
      std::vector<std::string> names;
      for (const Spec::Parameter& p : own) names.push_back(p.name.text);
      throw Error({}, "--plant: '" + name + "' is not a parameter of the spec's plant: section (" +
                          (names.empty() ? std::string("none") : join(names, ", ")) +
                          "); hofa sweep draws the model's parameters with --mismatch");
    }
  }
  conditions.delay = arguments.delay;
  conditions.measure = arguments.measure;
  conditions.observer = arguments.observer;
  options_.simulation.effects = read_effects(pipeline, conditions, options_.simulation.rate, false);
  if (in_mujoco) {  // the model loaded, its mapping and its steps checked before anything is compiled
    if (!options_.mismatch.isZero(0)) {
      throw Error({}, "--plant mujoco flies the MJCF model's own parameters, which --mismatch does not draw: drop --mismatch");
    }
    const std::shared_ptr<MujocoPlant> plant = mujoco_plant(pipeline, arguments.limits);
    std::vector<std::pair<std::string, std::string>> files;  // no output may replace one of its files
    for (const std::string& file : plant->files()) files.push_back({"the MJCF model's file " + file, file});
    check_outputs({{"--json", arguments.json}, {"--plot", arguments.plot}}, files);
    check_flight_steps(pipeline, *plant, options_.simulation.rate, options_.simulation.duration);
    plant_setting_ = ", plant mujoco " + mjcf_digest(*plant);
    options_.simulation.plant = plant;
  } else if (flies_own_plant(pipeline, conditions)) {
    options_.simulation.plant = flown_plant(pipeline, conditions, nullptr);
  }
  options_.simulation.effects.steady = steady;
  if (options_.simulation.effects.noise_sigma.isZero(0)) options_.simulation.effects.noise_sigma.resize(0);  // none drawn
  const Eigen::VectorXd& noise = options_.simulation.effects.noise_sigma;
  options_.start = arguments.start ? Eigen::VectorXd::Constant(pipeline.model.n() * pipeline.model.order, *arguments.start) : noise;
  start_ = initial_state(pipeline);
  settings_ = loop_settings(arguments.gains, true);  // refused before the compile
  law_.emplace(load_law(pipeline, form, compiled_));
  const Law& law = *law_;
  if (arguments.tolerance) options_.tolerance.assign(static_cast<std::size_t>(law.outputs()), *arguments.tolerance);
  options_.relative_tolerance = arguments.relative_tolerance;

  controllers_ = {"hofa"};
  if (!arguments.baseline.empty()) controllers_.push_back(arguments.baseline);
  make_ = factory(*law_, settings_, options_.simulation.rate);
  for (const std::string& name : controllers_) (void)make_(name);  // refused before any run
  header_ = header(arguments.gains);
}

SweepHeader PreparedSweep::header(const GainOverrides& gains) const {
  const Pipeline& pipeline = *pipeline_;
  const Law& law = *law_;
  const SweepArguments& arguments = arguments_;
  const LoopSettings settings = loop_settings(gains);
  const IdealRuns ideal = ideal_runs(law, settings, controllers_, factory(law, settings, options_.simulation.rate), start_, options_);
  SweepHeader head;
  head.model = law.model();
  head.trials = options_.trials;
  head.controllers = controllers_;
  head.outputs = law.output_names();
  head.inputs = law.input_names();
  head.settings = "spec " + spec_digest(canonical_text(pipeline.spec)) + ", " + setting(options_.simulation.duration) +
                     " s at " + setting(options_.simulation.rate) + " Hz, mismatch " + mismatch_ +
                     ", noise " + sigmas(options_.simulation.effects.noise_sigma, pipeline.model.state_names()) + ", start " +
                     sigmas(options_.start, pipeline.model.state_names()) + ", delay " +
                     setting(arguments.delay) + " s, " +
                     (arguments.observer ? "q measured, observer"
                                         : "measuring " + (arguments.measure.empty() ? std::string("state") : arguments.measure)) +
                     ", seed " + std::to_string(options_.seed) + ", guard margin " + setting(arguments.guard_margin) +
                     ", tolerance " + tolerance_text(ideal, law.output_names(), arguments) + " (relative: " +
                     setting(arguments.relative_tolerance) + "x ideal + 1e-3), steady " +
                     (arguments.window.empty() ? std::string("second half")
                                               : setting(options_.simulation.effects.steady.start) + " to " +
                                                     setting(options_.simulation.effects.steady.end) + " s");
  if (settings.actuators != nullptr) head.settings += ", allocated in the MJCF actuators' ranges";
  if (settings.limiting != LoopSettings::Limiting::allocated && (settings.limited() || !plant_setting_.empty())) {  // the default unsaid
    head.settings += settings.limiting == LoopSettings::Limiting::saturated ? ", limits saturated" : ", limits clipped";
  }
  if (!gains.empty()) {  // the designs by their polynomials: one sweep, one head
    std::string designs;
    (void)overridden_gains(pipeline, gains, &designs);
    head.settings += ", designs " + designs;
  }
  head.settings += plant_setting_;
  if (options_.simulation.plant && plant_setting_.empty()) {  // flown_plant.h
    head.settings += ", plant " + spec_digest(plant_text(pipeline.spec));
    const std::map<std::string, double> given = plant_values(pipeline.spec, arguments.plant);
    for (const Spec::Parameter& p : pipeline.spec.plant.value_or(Spec::Plant{}).parameters) {  // in the section's order, each value's shortest text
      if (const auto value = given.find(p.name.text); value != given.end()) head.settings += " " + value->first + "=" + setting(value->second);
    }
  }
  const LoopEffects& effects = options_.simulation.effects;  // the spec's envelope: a trial that leaves it fails
  for (Eigen::Index i = 0; i < effects.envelope_lower.size(); ++i) {
    if (std::isinf(effects.envelope_lower[i]) && std::isinf(effects.envelope_upper[i])) continue;
    head.settings += ", envelope " + law.state_names()[static_cast<std::size_t>(i)] + " [" +
                        setting(effects.envelope_lower[i]) + ", " + setting(effects.envelope_upper[i]) + "]";
  }
  head.tolerance = tolerances(ideal, options_);
  return head;
}

LoopSettings PreparedSweep::loop_settings(const GainOverrides& gains, bool say) const {
  LoopSettings settings = spec_settings(*pipeline_, arguments_.guard_margin, gains, arguments_.limiting);
  allocate_in_actuators(*pipeline_, options_.simulation.plant, settings, say);  // an MJCF model's ranges
  return settings;
}

PreparedSweep::~PreparedSweep() = default;

std::pair<long, long> PreparedSweep::trials(const std::string& shard) const {
  if (shard.empty()) return {0, options_.trials};
  const auto [first, last] = shard_range(shard, options_.trials);
  check_shard_size(header_, shard, last - first);
  return {first, last};
}

std::vector<TrialRecord> PreparedSweep::run(long first, long last, const std::atomic<bool>* cancel) const {
  return run_trials(*law_, settings_, header_.controllers, make_, start_, options_, first, last, arguments_.jobs, cancel);
}

std::vector<TrialRecord> PreparedSweep::run(long first, long last, const GainOverrides& gains,
                                            const std::atomic<bool>* cancel) const {
  const LoopSettings settings = loop_settings(gains);
  const ControllerFactory make = factory(*law_, settings, options_.simulation.rate);
  return run_trials(*law_, settings, header_.controllers, make, start_, options_, first, last, arguments_.jobs, cancel);
}

Tolerances PreparedSweep::tolerance(const GainOverrides& gains) const {
  const LoopSettings settings = loop_settings(gains);
  const ControllerFactory make = factory(*law_, settings, options_.simulation.rate);
  Tolerances tolerance = tolerances(ideal_runs(*law_, settings, header_.controllers, make, start_, options_), options_);
  tolerance.absolute = header_.tolerance.absolute;
  return tolerance;
}

std::string PreparedSweep::summary_json(const std::vector<TrialRecord>& records) const {
  return sweep_json(header_, summarize(records, header_.controllers, header_.tolerance));
}

std::string PreparedSweep::shard_json(const std::string& shard, const std::vector<TrialRecord>& records) const {
  return hofa::shard_json(header_, shard, records);
}

int run_sweep(const SweepArguments& arguments) {
  const PreparedSweep sweep(arguments);
  std::cerr << compile_note(sweep.compiled());
  const auto [first, last] = sweep.trials(arguments.shard);
  const auto began = std::chrono::steady_clock::now();
  const std::vector<TrialRecord> records = sweep.run(first, last);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  std::cerr << "hofa: " << (last - first) << " trials x " << sweep.header().controllers.size() << " controllers in "
            << wall << " s on " << arguments.jobs << " thread(s)\n";
  if (!arguments.shard.empty()) {
    write_output(arguments.json, sweep.shard_json(arguments.shard, records));
    std::cerr << "hofa: wrote the records of trials " << first << " to " << last - 1 << " (shard " << arguments.shard
              << ") to " << printable(arguments.json) << "\n";
    return 0;
  }
  write_results(sweep.header(), records, arguments.json, arguments.plot);
  return 0;
}

int run_sweep_merge(const std::vector<std::string>& shards, const std::string& json, const std::string& plot) {
  std::vector<std::pair<std::string, std::string>> inputs;
  for (const std::string& shard : shards) inputs.push_back({"the shard " + shard, shard});
  check_outputs({{"--json", json}, {"--plot", plot}}, inputs);
  std::vector<Shard> read;
  for (const std::string& path : shards) {  // each read and parsed in turn: the first at fault is reported
    read.push_back(parse_shard(path, read_shard_file(path)));
  }
  const auto [header, records] = merge_shards(shards, std::move(read));
  write_results(header, records, json, plot);
  return 0;
}

}  // namespace hofa
