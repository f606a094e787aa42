#include "cli/sweep_command.h"

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/output_file.h>
#include <hofa/sweep_report.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <cstring>
#include <iostream>
#include <fstream>
#include <map>
#include <sstream>

#include "cli/conditions.h"
#include "cli/law_cache.h"
#include "cli/sim_command.h"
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
  if (a.trials < 1 || a.trials > 1'000'000'000) throw Error({}, "--trials must be 1 to 1e9");
  if (!(std::isfinite(a.mismatch) && a.mismatch >= 0 && a.mismatch < 1)) {
    throw Error({}, "--mismatch must be a fraction in [0, 1)");
  }
  if (!(std::isfinite(a.noise) && a.noise >= 0)) throw Error({}, "--noise must be a non-negative finite sigma");
  if (a.start && !(std::isfinite(*a.start) && *a.start >= 0)) {
    throw Error({}, "--start must be a non-negative finite sigma");
  }
  if (a.jobs < 1 || a.jobs > 1024) throw Error({}, "--jobs must be 1 to 1024");
  if (a.tolerance) require_positive(*a.tolerance, "--tolerance");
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

// The shortest text that reads back as `value` (0.1, not 0.10000000000000001).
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

// The table: success, divergences and the steady RMS distribution per controller and output.
std::string sweep_table(const SweepHeader& header, const SweepSummary& summary) {
  std::ostringstream out;
  out << header.model << ": " << header.trials << " trials (" << header.settings << ")\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %9s", "controller", "success", "diverged");
  out << line;
  for (const std::string& o : header.outputs) {
    std::snprintf(line, sizeof line, " %12s %12s %12s", (o + " median").c_str(), (o + " p95").c_str(),
                  (o + " max").c_str());
    out << line;
  }
  out << "\n";
  for (const SweepSummary::Controller& c : summary.controllers) {
    std::snprintf(line, sizeof line, "%-10s %7.1f%% %9ld", c.name.c_str(), 100 * c.success_rate, c.diverged);
    out << line;
    for (const SweepSummary::Distribution& d : c.steady_rms) {
      std::snprintf(line, sizeof line, " %12.3e %12.3e %12.3e", d.median, d.p95, d.max);
      out << line;
    }
    out << "\n";
  }
  return out.str();
}

// A shard's file: a YAML (JSON) map, its fields checked, or an error naming the file.
struct Shard {
  SweepHeader header;
  std::vector<TrialRecord> records;
};

std::vector<double> numbers(const YAML::Node& node) {
  std::vector<double> values;
  for (const YAML::Node& v : node) values.push_back(v.IsNull() ? std::nan("") : v.as<double>());
  return values;
}

Shard read_shard(const std::string& path, const std::string& text) {
  Shard shard;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["hofa_sweep_shard"] || root["hofa_sweep_shard"].as<int>() != 1) {
      throw Error({path, 0, 0}, "not the records of a hofa sweep shard (hofa sweep --shard K/N --json F)");
    }
    SweepHeader& h = shard.header;
    h.model = root["model"].as<std::string>();
    h.trials = root["trials"].as<long>();
    h.settings = root["settings"].as<std::string>();
    h.controllers = root["controllers"].as<std::vector<std::string>>();
    h.outputs = root["outputs"].as<std::vector<std::string>>();
    h.inputs = root["inputs"].as<std::vector<std::string>>();
    for (const YAML::Node& row : root["tolerance"]) h.tolerance.push_back(numbers(row));
    const bool tolerances_fit = std::all_of(h.tolerance.begin(), h.tolerance.end(),
                                            [&](const std::vector<double>& row) { return row.size() == h.outputs.size(); });
    if (h.tolerance.size() != h.controllers.size() || !tolerances_fit) {
      throw Error({path, 0, 0}, "the tolerance needs a row per controller and an entry per output");
    }
    for (const YAML::Node& r : root["records"]) {
      TrialRecord record;
      record.trial = r["trial"].as<long>();
      for (const YAML::Node& o : r["outcomes"]) {
        RunOutcome outcome;
        outcome.diverged = o["diverged"].as<bool>();
        outcome.finite = o["finite"].as<bool>();
        outcome.steady_rms = numbers(o["steady_rms"]);
        outcome.saturated_fraction = numbers(o["saturated_fraction"]);
        if (outcome.steady_rms.size() != h.outputs.size() || outcome.saturated_fraction.size() != h.inputs.size()) {
          throw Error({path, 0, 0}, "trial " + std::to_string(record.trial) + " has the wrong number of entries");
        }
        record.controllers.push_back(std::move(outcome));
      }
      if (record.controllers.size() != h.controllers.size()) {
        throw Error({path, 0, 0}, "trial " + std::to_string(record.trial) + " lacks a controller's outcome");
      }
      shard.records.push_back(std::move(record));
    }
  } catch (const YAML::Exception& e) {
    throw Error({path, e.mark.line + 1, e.mark.column + 1}, "not the records of a hofa sweep shard (" + e.msg + ")");
  }
  return shard;
}

void write_results(const SweepHeader& header, const std::vector<TrialRecord>& records, const std::string& json,
                   const std::string& plot) {
  const SweepSummary summary = summarize(records, header.controllers, header.tolerance);
  std::cout << sweep_table(header, summary) << std::flush;
  if (!json.empty()) write_output(json, sweep_json(header, summary));
  if (!plot.empty()) write_sweep_plot(plot, header, records);
}

// The samples in all from which a sweep compiles the fused loop (LawForm::fused): 2000 trials
// of 10 s at 1 kHz.
constexpr double kFusedSamples = 2e7;

}  // namespace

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
  options_.mismatch = arguments.mismatch;
  options_.noise = arguments.noise;
  options_.start = arguments.start.value_or(arguments.noise);
  options_.seed = arguments.seed;
  options_.simulation.duration = arguments.duration.value_or(pipeline.spec.simulation.duration.value_or(10.0));
  options_.simulation.rate = arguments.rate;
  const double samples = options_.simulation.duration * options_.simulation.rate;
  if (samples < 2 || samples > 1e7 || std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    throw Error({}, "--duration times --rate must be a whole number of samples, 2 to 1e7, got " + setting(samples));
  }
  ConditionArguments conditions;
  conditions.delay = arguments.delay;
  conditions.measure = arguments.measure;
  conditions.observer = arguments.observer;
  options_.simulation.effects = read_effects(pipeline, conditions, options_.simulation.rate, false);
  start_ = initial_state(pipeline);
  settings_ = spec_settings(pipeline, arguments.guard_margin);  // refused before the compile
  law_.emplace(load_law(pipeline, form));
  const Law& law = *law_;
  if (arguments.tolerance) options_.tolerance.assign(static_cast<std::size_t>(law.outputs()), *arguments.tolerance);

  std::vector<std::string> controllers{"hofa"};
  if (!arguments.baseline.empty()) controllers.push_back(arguments.baseline);
  make_ = [this](const std::string& name) { return make_controller(name, *law_, settings_, options_.simulation.rate); };
  for (const std::string& name : controllers) (void)make_(name);  // refused before any run

  header_.model = law.model();
  header_.trials = options_.trials;
  header_.controllers = controllers;
  header_.outputs = law.output_names();
  header_.inputs = law.input_names();
  header_.settings = "spec " + spec_digest(canonical_text(pipeline.spec)) + ", " + setting(options_.simulation.duration) +
                     " s at " + setting(options_.simulation.rate) + " Hz, mismatch " + setting(options_.mismatch) +
                     ", noise " + setting(options_.noise) + ", start " + setting(options_.start) + ", delay " +
                     setting(arguments.delay) + " s, " +
                     (arguments.observer ? "q measured, observer"
                                         : "measuring " + (arguments.measure.empty() ? std::string("state") : arguments.measure)) +
                     ", seed " + std::to_string(options_.seed) + ", guard margin " + setting(arguments.guard_margin) +
                     ", tolerance " + (arguments.tolerance ? setting(*arguments.tolerance) : "10x ideal + 1e-3");
  header_.tolerance = tolerances(ideal_runs(law, settings_, controllers, make_, start_, options_), options_);
}

PreparedSweep::~PreparedSweep() = default;

std::pair<long, long> PreparedSweep::trials(const std::string& shard) const {
  return shard.empty() ? std::pair<long, long>{0, options_.trials} : shard_range(shard, options_.trials);
}

std::vector<TrialRecord> PreparedSweep::run(long first, long last, const std::atomic<bool>* cancel) const {
  const auto began = std::chrono::steady_clock::now();
  std::vector<TrialRecord> records =
      run_trials(*law_, settings_, header_.controllers, make_, start_, options_, first, last, arguments_.jobs, cancel);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  if (cancel && *cancel) return records;
  std::cerr << "hofa: " << (last - first) << " trials x " << header_.controllers.size() << " controllers in " << wall
            << " s on " << arguments_.jobs << " thread(s)\n";
  return records;
}

std::string PreparedSweep::summary_json(const std::vector<TrialRecord>& records) const {
  return sweep_json(header_, summarize(records, header_.controllers, header_.tolerance));
}

std::string PreparedSweep::shard_json(const std::string& shard, const std::vector<TrialRecord>& records) const {
  return hofa::shard_json(header_, shard, records);
}

int run_sweep(const SweepArguments& arguments) {
  const PreparedSweep sweep(arguments);
  const auto [first, last] = sweep.trials(arguments.shard);
  const std::vector<TrialRecord> records = sweep.run(first, last);
  if (!arguments.shard.empty()) {
    write_output(arguments.json, sweep.shard_json(arguments.shard, records));
    std::cerr << "hofa: wrote the records of trials " << first << " to " << last - 1 << " (shard " << arguments.shard
              << ") to " << arguments.json << "\n";
    return 0;
  }
  write_results(sweep.header(), records, arguments.json, arguments.plot);
  return 0;
}

namespace {

// The shards (each named for messages) as one sweep: its header and its records in trial order.
std::pair<SweepHeader, std::vector<TrialRecord>> merged(const std::vector<std::string>& names, std::vector<Shard> read) {
  if (read.empty()) throw Error({}, "no shard to merge");
  const SweepHeader& header = read.front().header;
  std::map<long, TrialRecord> trials;
  for (std::size_t s = 0; s < read.size(); ++s) {
    const SweepHeader& h = read[s].header;
    if (h.model != header.model || h.trials != header.trials || h.settings != header.settings ||
        h.controllers != header.controllers || h.outputs != header.outputs || h.inputs != header.inputs ||
        h.tolerance != header.tolerance) {
      throw Error({names[s], 0, 0}, "a shard of another sweep (its model, trials, settings or tolerance differ from " +
                                               names.front() + "'s)");
    }
    for (TrialRecord& r : read[s].records) {
      if (r.trial < 0 || r.trial >= header.trials) {
        throw Error({names[s], 0, 0}, "trial " + std::to_string(r.trial) + " is not one of the sweep's");
      }
      if (!trials.emplace(r.trial, std::move(r)).second) {
        throw Error({names[s], 0, 0}, "trial " + std::to_string(r.trial) + " is in two shards");
      }
    }
  }
  if (static_cast<long>(trials.size()) != header.trials) {
    long missing = 0;
    while (trials.count(missing) != 0) ++missing;
    throw Error({}, "the shards hold " + std::to_string(trials.size()) + " of the " + std::to_string(header.trials) +
                        " trials (trial " + std::to_string(missing) + " is missing)");
  }
  std::vector<TrialRecord> records;
  for (auto& [trial, record] : trials) records.push_back(std::move(record));
  return {read.front().header, std::move(records)};
}

}  // namespace

int run_sweep_merge(const std::vector<std::string>& shards, const std::string& json, const std::string& plot) {
  std::vector<std::pair<std::string, std::string>> inputs;
  for (const std::string& shard : shards) inputs.push_back({"the shard " + shard, shard});
  check_outputs({{"--json", json}, {"--plot", plot}}, inputs);
  std::vector<Shard> read;
  for (const std::string& path : shards) {  // each read and parsed in turn: the first at fault is reported
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in) throw Error({path, 0, 0}, "cannot open the shard's records");
    read.push_back(read_shard(path, text.str()));
  }
  const auto [header, records] = merged(shards, std::move(read));
  write_results(header, records, json, plot);
  return 0;
}

std::string merged_summary_json(const std::vector<std::pair<std::string, std::string>>& shards) {
  std::vector<std::string> names;
  std::vector<Shard> read;
  for (const auto& [name, text] : shards) names.push_back(name), read.push_back(read_shard(name, text));
  const auto [header, records] = merged(names, std::move(read));
  return sweep_json(header, summarize(records, header.controllers, header.tolerance));
}

}  // namespace hofa
