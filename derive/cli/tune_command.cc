#include "cli/tune_command.h"

#include <hofa/error.h>
#include <hofa/output_file.h>
#include <hofa/tune_report.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "cli/sim_command.h"
#include "model/shapes.h"
#include "symbolic/code_block.h"

namespace hofa {
namespace {

constexpr int kMostDesigns = 1000;  // bandwidths of one loop (--bandwidths' COUNT)

// A positive decimal number of --bandwidths.
double positive(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || text.find_first_not_of("0123456789.eE+-") != std::string::npos || *end != '\0' ||
      !(value > 0) || !std::isfinite(value)) {
    throw Error({}, "--bandwidths: " + what + " must be a positive number, got '" + text + "'");
  }
  return value;
}

// value to `digits` significant digits, as text.
std::string setting_digits(double value, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

// The geometric grid of each loop's bandwidths: --bandwidths OUT=LOW:HIGH:COUNT, else 0.25x to
// 4x the spec's design's (the geometric mean of its roots' magnitudes, a_0^(1/d)), 9 points.
std::map<std::string, std::vector<double>> bandwidth_grids(const Pipeline& pipeline, const std::vector<std::string>& given) {
  std::map<std::string, std::vector<double>> grids;
  std::vector<std::string> outputs;
  for (const LoopDesign& loop : pipeline.derivation.loops) {
    outputs.push_back(loop.output);
    // rounded to 12 digits: (s+4)^3 gives 4, not 64^(1/3) = 3.9999999999999996
    const double w = std::stod(setting_digits(std::pow(loop.characteristic.at(0).to_double(), 1.0 / loop.degree()), 12));
    for (int k = -4; k <= 4; ++k) {
      grids[loop.output].push_back(std::stod(setting_digits(w * std::pow(2.0, k / 2.0), 12)));
    }
  }
  std::vector<std::string> named;
  for (const std::string& text : given) {
    const std::size_t equals = text.find('='), first = text.find(':', equals), second = text.find(':', first + 1);
    if (equals == std::string::npos || first == std::string::npos || second == std::string::npos) {
      throw Error({}, "--bandwidths needs OUTPUT=LOW:HIGH:COUNT, got '" + text + "'");
    }
    const std::string name = text.substr(0, equals);
    if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) {
      throw Error({}, "--bandwidths: '" + name + "' is not a controlled output (" + join(outputs, ", ") + ")");
    }
    if (std::find(named.begin(), named.end(), name) != named.end()) {
      throw Error({}, "--bandwidths: '" + name + "' is given twice; give each output once");
    }
    named.push_back(name);
    const double low = positive(text.substr(equals + 1, first - equals - 1), "LOW");
    const double high = positive(text.substr(first + 1, second - first - 1), "HIGH");
    const std::string count_text = text.substr(second + 1);
    const long count = std::strtol(count_text.c_str(), nullptr, 10);
    if (count_text.empty() || count_text.find_first_not_of("0123456789") != std::string::npos || count < 1 ||
        count > kMostDesigns || high < low || (count == 1) != (high == low)) {
      throw Error({}, "--bandwidths needs LOW <= HIGH and a COUNT of 1 (LOW = HIGH) to " + std::to_string(kMostDesigns) +
                          ", got '" + text + "'");
    }
    std::vector<double>& grid = grids[name];
    grid.clear();
    for (long k = 0; k < count; ++k) {
      grid.push_back(count == 1 ? low : low * std::pow(high / low, static_cast<double>(k) / static_cast<double>(count - 1)));
    }
  }
  return grids;
}

// Whether design a beats b for the loop of output o: more successes, or as many and a smaller
// p95 steady RMS of o (a NaN p95, no trial finished, beaten by any).
bool better(const SweepSummary::Controller& a, const SweepSummary::Controller& b, std::size_t o) {
  if (a.success_rate != b.success_rate) return a.success_rate > b.success_rate;
  const double pa = a.steady_rms[o].p95, pb = b.steady_rms[o].p95;
  return !std::isnan(pa) && (std::isnan(pb) || pa < pb);
}

// A bandwidth as the table and the notes show it (the JSON and the YAML keep every digit).
std::string figure(double bandwidth) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", bandwidth);
  return text;
}

std::string percent(double rate) {
  char text[16];
  std::snprintf(text, sizeof text, "%.1f%%", 100 * rate);
  return text;
}

// The designs tried, one a line: the spec's first, each loop's chosen marked.
std::string tune_table(const TuneReport& report) {
  std::ostringstream out;
  out << printable(report.model) << ": designs over " << report.trials << " trials (" << printable(report.settings) << ")\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-6s %12s %-12s %8s %9s %9s", "loop", "bandwidth", "shape", "success", "relative",
                "diverged");
  out << line;
  for (const std::string& name : report.outputs) {
    std::snprintf(line, sizeof line, " %12s", (name + " p95").c_str());
    out << line;
  }
  out << "\n";
  for (const TunedDesign& d : report.designs) {
    const std::string bandwidth = d.loop.empty() ? "-" : figure(d.bandwidth);
    std::snprintf(line, sizeof line, "%-6s %12s %-12s %8s %9s %9ld", d.loop.empty() ? "spec" : d.loop.c_str(), bandwidth.c_str(),
                  d.loop.empty() ? "-" : d.shape.c_str(), percent(d.figures.success_rate).c_str(),
                  percent(d.figures.relative_success_rate).c_str(), d.figures.diverged);
    out << line;
    for (const auto& rms : d.figures.steady_rms) {
      if (std::isnan(rms.p95)) {
        std::snprintf(line, sizeof line, " %12s", "-");
      } else {
        std::snprintf(line, sizeof line, " %12.3e", rms.p95);
      }
      out << line;
    }
    out << (d.chosen ? "  *" : "") << "\n";
  }
  return out.str();
}

// The chosen `control:` section as YAML to paste over the spec's: each loop as the spec gives it
// (its transfer and reference kept), its design the chosen bandwidth and shape where the tune
// changed it.
std::string control_yaml(const Spec& spec, const std::map<std::string, std::pair<double, std::string>>& chosen) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "control" << YAML::Value << YAML::BeginMap;
  for (const Spec::Control& c : spec.control) {
    out << YAML::Key << c.output.text << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (const auto tuned = chosen.find(c.output.text); tuned != chosen.end()) {
      out << YAML::Key << "bandwidth" << YAML::Value << setting(tuned->second.first) << YAML::Key << "shape"
          << YAML::Value << tuned->second.second;
    } else if (c.bandwidth) {
      out << YAML::Key << "bandwidth" << YAML::Value << c.bandwidth->text;
      if (c.shape) out << YAML::Key << "shape" << YAML::Value << c.shape->text;
    } else {
      out << YAML::Key << "characteristic" << YAML::Value << c.characteristic.text;
    }
    if (c.transfer) out << YAML::Key << "transfer" << YAML::Value << c.transfer->text;
    if (c.integral) out << YAML::Key << "integral" << YAML::Value << true;
    if (c.csv) {
      out << YAML::Key << "reference" << YAML::Value << YAML::BeginMap << YAML::Key << "csv" << YAML::Value
          << c.csv->file.text << YAML::Key << "column" << YAML::Value << c.csv->column.text << YAML::EndMap;
    } else if (c.reference) {
      out << YAML::Key << "reference" << YAML::Value << c.reference->text;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

std::string tune_next(const std::vector<GainOverrides>& designs) {
  std::string lines;
  for (const GainOverrides& gains : designs) {
    std::vector<std::string> words;
    for (std::size_t i = 0; i < gains.bandwidth.size(); ++i) {
      words.push_back("--bandwidth " + gains.bandwidth[i] + " --shape " + gains.shape[i]);
    }
    lines += join(words, " ") + "\n";
  }
  return lines;
}

Tuned tune(const TuneArguments& arguments, const DesignTrials& design_trials) {
  std::vector<std::string> shapes = arguments.shapes;
  if (shapes.empty()) shapes = {"binomial", "butterworth", "bessel", "itae"};
  for (const std::string& shape : shapes) {
    if (!is_shape(shape)) throw Error({}, "--shapes: '" + shape + "' is not a shape (" + shape_names() + ")");
  }
  if (arguments.passes < 1 || arguments.passes > 10) throw Error({}, "--passes must be 1 to 10");
  if (!arguments.sweep.baseline.empty()) throw Error({}, "hofa tune designs the exact law's loops: give no --baseline");
  if (!arguments.next.empty() && !(arguments.json + arguments.yaml + arguments.plot).empty()) {
    throw Error({}, "--next writes the designs to fly next and nothing else: give no --json, --yaml or --plot");
  }
  std::vector<std::pair<std::string, std::string>> inputs{{"the spec", arguments.sweep.spec_path}};
  for (const std::string& shard : arguments.from) inputs.push_back({"the shard " + shard, shard});
  check_outputs({{"--json", arguments.json}, {"--yaml", arguments.yaml}, {"--plot", arguments.plot}, {"--next", arguments.next}},
                inputs);
  std::vector<std::optional<Shard>> given;  // --from's, each taken by the design whose sweep it is of
  for (const std::string& path : arguments.from) given.emplace_back(parse_shard(path, read_shard_file(path)));
  const PreparedSweep sweep(arguments.sweep);
  Tuned tuned;
  tuned.compiled = compile_note(sweep.compiled());
  const Pipeline& pipeline = sweep.pipeline();
  const std::map<std::string, std::vector<double>> grids = bandwidth_grids(pipeline, arguments.bandwidths);
  const long trials = sweep.header().trials;
  const auto from_shards = [&](const GainOverrides& gains) {  // the design's records in the shards given, if any
    if (std::none_of(given.begin(), given.end(), [](const std::optional<Shard>& s) { return s.has_value(); })) {
      return std::vector<TrialRecord>{};
    }
    const SweepHeader head = sweep.header(gains);
    std::vector<std::string> names;
    std::vector<Shard> shards;
    for (std::size_t s = 0; s < given.size(); ++s) {
      if (!given[s] || !same_sweep(given[s]->header, head)) continue;
      names.push_back(arguments.from[s]);
      shards.push_back(*std::move(given[s]));
      given[s].reset();
    }
    return shards.empty() ? std::vector<TrialRecord>{} : merge_shards(names, std::move(shards)).second;
  };
  const auto no_stray_shard = [&] {  // every shard given is of a design flown so far
    for (std::size_t s = 0; s < given.size(); ++s) {
      if (given[s]) {
        throw Error({arguments.from[s], 0, 0}, "a shard of no design this search flies (its sweep's settings differ: "
                                               "another spec, trial option or design)");
      }
    }
  };
  long read = 0, flown = 0;  // designs
  std::map<std::string, SweepSummary::Controller> measured;  // by the design's polynomials: a design flies once
  std::set<std::string> pending;  // --next's designs, by their polynomials
  const auto figures = [&](const GainOverrides& gains) {  // the exact law's, over every trial
    std::string key;  // the design's polynomials (shapes alike at degree 1 are one design)
    (void)overridden_gains(pipeline, gains, &key);
    if (const auto known = measured.find(key); known != measured.end()) return known->second;
    std::vector<TrialRecord> records = from_shards(gains);
    if (!records.empty()) {
      ++read;
    } else if (!arguments.next.empty()) {  // a design of the next round: no figures yet, beaten by any
      if (pending.insert(key).second) tuned.next.push_back(gains);
      SweepSummary::Controller none;
      none.steady_rms.assign(sweep.header().outputs.size(), {NAN, NAN, NAN, 0});
      return none;
    } else {
      records = design_trials ? design_trials(gains) : sweep.run(0, trials, gains);
      ++flown;
    }
    return measured[key] = summarize(records, sweep.header().controllers, sweep.tolerance(gains)).controllers.at(0);
  };

  TuneReport& report = tuned.report;
  report.model = sweep.header().model;
  report.trials = trials;
  report.settings = sweep.header().settings;
  report.outputs = sweep.header().outputs;
  report.tolerance = sweep.header().tolerance.absolute.at(0);
  TunedDesign best;  // the design so far: the spec's
  best.figures = figures({});
  report.designs.push_back(best);
  std::map<std::string, std::pair<double, std::string>> chosen;  // loop: bandwidth, shape
  const auto overrides = [&](const std::map<std::string, std::pair<double, std::string>>& designs) {
    GainOverrides gains;
    for (const auto& [loop, design] : designs) {
      gains.bandwidth.push_back(loop + "=" + setting(design.first));
      gains.shape.push_back(loop + "=" + design.second);
    }
    return gains;
  };
  std::vector<bool> tunable;  // a loop whose transfer fixes a factor of its characteristic is not (design.h)
  for (const LoopDesign& loop : pipeline.derivation.loops) {
    try {
      (void)overridden_gains(pipeline, overrides({{loop.output, {grids.at(loop.output).front(), "binomial"}}}));
      tunable.push_back(true);
    } catch (const Error& e) {
      const auto named = [&](const std::string& text) { return text.rfind(loop.output + "=", 0) == 0; };
      if (std::any_of(arguments.bandwidths.begin(), arguments.bandwidths.end(), named)) throw;
      tuned.notes.push_back(loop.output + " keeps the spec's design: " + e.message());
      tunable.push_back(false);
    }
  }
  std::map<std::string, std::size_t> kept;  // loop: its chosen design's row in report.designs
  for (int pass = 0; pass < arguments.passes; ++pass) {
    for (std::size_t o = 0; o < pipeline.derivation.loops.size(); ++o) {
      const LoopDesign& loop = pipeline.derivation.loops[o];
      for (const std::string& shape : shapes) {
        if (!tunable[o]) break;
        if (!normalized_shape(shape, loop.degree())) continue;  // ITAE's table ends at degree kItaeDegrees
        for (const double w : grids.at(loop.output)) {
          std::map<std::string, std::pair<double, std::string>> designs = chosen;
          designs[loop.output] = {w, shape};
          TunedDesign tried{loop.output, w, shape, figures(overrides(designs)), false};
          if (better(tried.figures, best.figures, o)) best = tried, kept[loop.output] = report.designs.size();
          report.designs.push_back(tried);
        }
      }
      if (!tuned.next.empty() && tunable[o]) {  // the scan's figures decide the next designs
        no_stray_shard();
        return tuned;
      }
      if (const auto row = kept.find(loop.output); row != kept.end()) {
        chosen[loop.output] = {report.designs[row->second].bandwidth, report.designs[row->second].shape};
      }
    }
  }
  no_stray_shard();
  if (!tuned.next.empty()) return tuned;  // the spec's design alone: no loop is tuned
  if (!arguments.from.empty()) {
    tuned.notes.push_back(std::to_string(read) + " designs' records from the shards, " + std::to_string(flown) + " flown here");
  }
  // Marked: per loop the row of its last pass with its chosen design (the figures then measured).
  for (const auto& [loop, design] : chosen) {
    for (std::size_t d = report.designs.size(); d-- > 0;) {
      const TunedDesign& row = report.designs[d];
      if (row.loop == loop && row.bandwidth == design.first && row.shape == design.second) {
        report.designs[d].chosen = true;
        break;
      }
    }
  }
  if (chosen.empty()) report.designs[0].chosen = true;

  std::vector<std::string> said;
  for (const auto& [loop, design] : chosen) said.push_back(loop + " bandwidth " + figure(design.first) + " " + design.second);
  tuned.table = tune_table(report) + "chosen: " + (said.empty() ? "the spec's design" : join(said, ", ")) + ": success " +
                percent(best.figures.success_rate) + "\n";
  for (const auto& [loop, design] : chosen) {  // a design at the grid's end: the best may lie beyond
    const std::vector<double>& grid = grids.at(loop);
    if (grid.size() > 1 && (design.first == grid.front() || design.first == grid.back())) {
      tuned.notes.push_back(loop + "'s chosen bandwidth is the " + (design.first == grid.front() ? "lowest" : "highest") +
                            " tried; --bandwidths " + loop + "=LOW:HIGH:COUNT tries beyond");
    }
  }
  report.control = control_yaml(pipeline.spec, chosen);
  return tuned;
}

int run_tune(const TuneArguments& arguments) {
  const Tuned tuned = tune(arguments);
  std::cerr << tuned.compiled;
  if (!arguments.next.empty()) {
    write_output(arguments.next, tune_next(tuned.next));
    std::cerr << "hofa: " << (tuned.next.empty() ? "the shards hold every design of the search: run without --next for its result"
                                                 : std::to_string(tuned.next.size()) + " designs to fly next, their hofa sweep "
                                                                                        "options a line each")
              << "\n";
    return 0;
  }
  table_stream({arguments.json, arguments.yaml}) << tuned.table << std::flush;
  for (const std::string& note : tuned.notes) std::cerr << "hofa: " << note << "\n";
  if (!arguments.json.empty()) write_output(arguments.json, tune_json(tuned.report));
  if (!arguments.yaml.empty()) write_output(arguments.yaml, tuned.report.control);
  if (!arguments.plot.empty()) write_tune_plot(arguments.plot, tuned.report);
  return 0;
}

}  // namespace hofa
