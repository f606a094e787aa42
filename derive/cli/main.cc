// The hofa command line: derive, check (and, with the runtime, sim).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>

#include <hofa/cleanup.h>

#include "cli/check_command.h"
#include "cli/derive_command.h"
#include "cli/law_cache.h"
#include "cli/plan_command.h"
#include "cli/sim_command.h"
#include "cli/sweep_command.h"
#include "cli/tune_command.h"
#include "pipeline/pipeline.h"
#include "symbolic/budget.h"
#include "version.h"

namespace {

// What went to stdout must have arrived (a full disk, /dev/full): else an error, not exit 0.
int flushed(int status) {
  std::cout.flush();
  if (status == 0 && (!std::cout || std::fflush(stdout) != 0)) {
    std::cerr << hofa::Error({}, "cannot write to standard output").what() << "\n";
    return 1;
  }
  return status;
}

// `hofa derive`: write generated/<model>/.
void derive_spec(const std::string& spec_path, const hofa::DeriveArguments& a, const hofa::BudgetLimits& limits) {
  std::string written;
  const auto pipeline = hofa::derive_files(spec_path, a, limits, written);
  std::cout << "wrote " << hofa::printable(written) << " (" << hofa::method_name(pipeline->derivation.method) << ")\n";
}

// A seed: a whole number from 0 to 2^64 - 1 in decimal digits, its leading zeros dropped (CLI11
// would read 0x10 as 16, 010 as 8 and saturate a larger number to 2^64 - 1).
const CLI::Validator kSeed(
    [](std::string& text) {
      const std::string largest = std::to_string(std::numeric_limits<std::uint64_t>::max());
      const std::size_t digits = text.find_first_not_of('0');
      const std::string value = digits == std::string::npos ? "0" : text.substr(digits);
      const bool whole = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
      if (!whole || value.size() > largest.size() || (value.size() == largest.size() && value > largest)) {
        return "'" + hofa::printable(text) + "' is not a whole number from 0 to " + largest;
      }
      text = value;
      return std::string();
    },
    "UINT64");

// --limits: how the exact law meets the spec's input limits (LoopSettings::Limiting).
const char* const kLimitsHelp =
    "allocate (default): u_z2 first, the z1 loop closed with what is applied; saturate: u_z1 held, the input "
    "clipped; clip: the exact law clipped at the plant";

// --bandwidth and --characteristic: a loop's design at run time, nothing compiled.
void add_gain_overrides(CLI::App& command, hofa::GainOverrides& gains) {
  command.add_option("--bandwidth", gains.bandwidth,
                     "OUTPUT=W: the loop designed from bandwidth W rad/s, its spec's shape (else binomial) (repeatable)");
  command.add_option("--characteristic", gains.characteristic, "OUTPUT=POLY: the loop's characteristic polynomial in s (repeatable)");
  command.add_option("--shape", gains.shape, "OUTPUT=SHAPE: the shape of --bandwidth OUTPUT's design (repeatable)");
}

// `hofa sim` and its options (docs/design.md §4).
CLI::App* add_sim(CLI::App& app, hofa::SimArguments& a) {
  CLI::App* sim = app.add_subcommand("sim", "derive, compile (cached) and simulate the closed loop; print metrics");
  sim->add_option("SPEC", a.spec_path, "model spec (YAML)")->required();
  sim->add_option("--duration", a.duration, "seconds (default: the spec's, else 10)");
  CLI::Option* rate = sim->add_option("--rate", a.rate, "sample rate in Hz of the zero-order hold (default 1000)");
  sim->add_flag("--continuous", a.continuous, "evaluate the law inside the integrator (adaptive)")->excludes(rate);
  sim->add_option("--baseline", a.baseline, "also run a baseline controller")->check(CLI::IsMember({"pid", "linear"}));
  sim->add_flag("--paper-form", a.paper_form,
                "also run the paper form (eq. 33/39, u_z1 derivatives by backward differences)");
  sim->add_option("--guard-margin", a.guard_margin, "smallest |divisor| the laws accept (Remark 3)")
      ->capture_default_str();
  hofa::ConditionArguments& c = a.conditions;
  sim->add_option("--plant", c.plant,
                  "NAME=VALUE: a plant parameter the law does not know (repeatable); mujoco: fly the spec's MJCF model");
  sim->add_option("--noise", c.noise, "SIGMA or NAME=SIGMA: Gaussian noise on the state the controller reads (repeatable)");
  sim->add_option("--seed", c.seed, "seed of the noise (default 0)")->transform(kSeed);
  sim->add_option("--delay", c.delay, "seconds from a sample to its input at the plant (multiple of 1/rate)");
  sim->add_option("--disturbance", c.disturbance,
                  "COORD=EXPR: an acceleration in t added to a coordinate in the plant (repeatable)");
  sim->add_option("--measure", c.measure, "what the controller reads: state (default) or coordinates (q only; the rest by backward differences)")
      ->check(CLI::IsMember({"state", "coordinates"}));
  sim->add_flag("--observer", c.observer, "the controller reads q only and the spec's observer estimates the rest and the disturbances");
  sim->add_option("--csv", a.csv, "write the trajectory as CSV (- for stdout, the table then to stderr)");
  sim->add_option("--json", a.json, "write the metrics as JSON (- for stdout, the table then to stderr)");
  sim->add_option("--plot", a.plot, "write tracking and error plots (PNG, gnuplot)");
  sim->add_flag("--fly-infeasible", a.fly_infeasible, "fly a mission that hofa plan finds beyond the spec's limits (saturated)");
  sim->add_option("--limits", a.limiting, kLimitsHelp)->check(CLI::IsMember({"allocate", "saturate", "clip"}));
  add_gain_overrides(*sim, a.gains);
  return sim;
}

// The trials' conditions and figures, hofa sweep's and hofa tune's.
void add_trial_options(CLI::App* sweep, hofa::SweepArguments& a) {
  sweep->add_option("--trials", a.trials, "trials (default 100)");
  sweep->add_option("--mismatch", a.mismatch,
                    "FRACTION: each parameter the dynamics read but g uniform within +-FRACTION; NAME=FRACTION: that one (repeatable)");
  sweep->add_option("--plant", a.plant,
                    "NAME=VALUE: a parameter of the spec's plant: section (repeatable); mujoco: fly the trials in the spec's MJCF model");
  sweep->add_option("--noise", a.noise,
                    "SIGMA or NAME=SIGMA: Gaussian noise on the state the controller reads, as hofa sim's (repeatable)");
  sweep->add_option("--start", a.start, "sigma of each trial's start around the spec's (default: the noise's)");
  sweep->add_option("--delay", a.delay, "seconds from a sample to its input (multiple of 1/rate)");
  sweep->add_option("--measure", a.measure, "what the controller reads: state (default) or coordinates")
      ->check(CLI::IsMember({"state", "coordinates"}));
  sweep->add_flag("--observer", a.observer, "the controller reads q only, through the spec's observer");
  sweep->add_option("--baseline", a.baseline, "also run a baseline controller")->check(CLI::IsMember({"pid", "linear"}));
  sweep->add_option("--seed", a.seed, "seed of every draw (default 0)")->transform(kSeed);
  sweep->add_option("--jobs", a.jobs, "threads (default 1); the results are the same for any");
  sweep->add_option("--tolerance", a.tolerance, "steady RMS bound of a successful trial, in the output's units (default 0.05 beyond the assigned loop's own)");
  sweep->add_option("--relative-tolerance", a.relative_tolerance,
                    "the relative success figure's bound: this many times the controller's ideal run's + 1e-3")
      ->capture_default_str();
  sweep->add_option("--window", a.window, "START:END: the seconds whose error the steady RMS takes (default the second half)");
  sweep->add_option("--rate", a.rate, "sample rate in Hz (default 1000)");
  sweep->add_option("--duration", a.duration, "seconds per trial (default: the spec's, else 10)");
  sweep->add_option("--guard-margin", a.guard_margin, "smallest |divisor| the laws accept (Remark 3)")
      ->capture_default_str();
  sweep->add_option("--limits", a.limiting, kLimitsHelp)->check(CLI::IsMember({"allocate", "saturate", "clip"}));
}

// `hofa sweep` and its options.
CLI::App* add_sweep(CLI::App& app, hofa::SweepArguments& a) {
  CLI::App* sweep = app.add_subcommand("sweep", "Monte Carlo trials of the closed loop under mismatch, noise and delay");
  sweep->add_option("SPEC", a.spec_path, "model spec (YAML)");
  add_trial_options(sweep, a);
  sweep->add_option("--shard", a.shard, "K/N: only the K-th of N slices of the trials, records to --json");
  sweep->add_option("--json", a.json, "write the summary (or a shard's records) as JSON (- for stdout, the table then to stderr)");
  sweep->add_option("--plot", a.plot, "write the steady RMS distributions (PNG, gnuplot)");
  add_gain_overrides(*sweep, a.gains);
  return sweep;
}

// `hofa tune` and its options.
CLI::App* add_tune(CLI::App& app, hofa::TuneArguments& a) {
  CLI::App* tune = app.add_subcommand("tune", "search each loop's bandwidth and shape over a sweep's trials");
  tune->add_option("SPEC", a.sweep.spec_path, "model spec (YAML)")->required();
  add_trial_options(tune, a.sweep);
  tune->add_option("--bandwidths", a.bandwidths,
                   "OUTPUT=LOW:HIGH:COUNT: the loop's bandwidths tried, geometric (default 0.25x to 4x the spec's, 9) (repeatable)");
  tune->add_option("--shapes", a.shapes, "the shapes tried (default binomial butterworth bessel itae)")->delimiter(',');
  tune->add_option("--passes", a.passes, "times over every loop in turn (default 2)");
  tune->add_option("--from", a.from, "shards of hofa sweep --shard K/N --json F, of the spec's or a design's sweep: its records "
                                      "(repeatable)");
  tune->add_option("--next", a.next, "fly nothing; write the hofa sweep options of the designs the search needs next, a line "
                                     "each (- for stdout)");
  tune->add_option("--json", a.json, "write the designs tried as JSON (- for stdout, the table then to stderr)");
  tune->add_option("--yaml", a.yaml, "write the chosen control: section as YAML (- for stdout)");
  tune->add_option("--plot", a.plot, "write the trade-off: bandwidth against p95 error and success (PNG, gnuplot)");
  return tune;
}

// `hofa plan` and its options.
CLI::App* add_plan(CLI::App& app, hofa::PlanArguments& a) {
  CLI::App* plan = app.add_subcommand("plan", "what the mission asks of the vehicle along the assigned closed loop, before any compile");
  plan->add_option("SPEC", a.spec_path, "model spec (YAML)")->required();
  plan->add_option("--duration", a.duration, "seconds (default: the spec's, else 10)");
  plan->add_option("--rate", a.rate, "samples a second (default 1000)");
  plan->add_option("--json", a.json, "write the peaks as JSON (- for stdout, the table then to stderr)");
  return plan;
}

struct MergeArguments {
  std::vector<std::string> shards;
  std::string json, plot;
};

// `hofa sweep merge SHARD...`.
CLI::App* add_merge(CLI::App& sweep, MergeArguments& a) {
  CLI::App* merge = sweep.add_subcommand("merge", "combine shard records into the summary of the whole sweep");
  merge->add_option("SHARD", a.shards, "records written by hofa sweep --shard K/N --json F")->required();
  merge->add_option("--json", a.json, "write the summary as JSON (- for stdout, the table then to stderr)");
  merge->add_option("--plot", a.plot, "write the steady RMS distributions (PNG, gnuplot)");
  return merge;
}

}  // namespace

int main(int argc, char** argv) {
  hofa::handle_termination_signals();  // before any thread: a signal leaves nothing behind (cleanup.h)
  CLI::App app{"hofa: model spec -> modified HOFA control law -> C++"};
  app.set_version_flag("--version", std::string("hofa ") + hofa::kVersion);
  app.require_subcommand(1);

  std::string spec_path;
  hofa::DeriveArguments derive_arguments;
  CLI::App* derive = app.add_subcommand("derive", "derive the laws and write the model's C++ (or C) sources");
  derive->add_option("SPEC", spec_path, "model spec (YAML)")->required();
  derive->add_option("-o,--output", derive_arguments.output_directory,
                     "directory for <model>/ (default: generated; generated/c for --target c, generated/c_float in float)");
  derive->add_flag("--no-cse", derive_arguments.no_cse,
                   "write <model>_no_cse/ without common-subexpression elimination (to measure it)");
  derive->add_option("--target", derive_arguments.target, "cpp (default): the Eigen header; c: C99 <model>.h and <model>.c")
      ->check(CLI::IsMember({"cpp", "c"}));
  derive->add_option("--precision", derive_arguments.precision, "double (default) or float (--target c)")
      ->check(CLI::IsMember({"double", "float"}));
  derive->add_option("--name", derive_arguments.name,
                     "name the files, namespace and C functions NAME instead of the model (two builds side by side)");

  CLI::App* check = app.add_subcommand("check", "run every structural check and print the derivation summary");
  check->add_option("SPEC", spec_path, "model spec (YAML)")->required();
  hofa::CheckArguments check_arguments;
  check->add_option("--plant", check_arguments.plant, "mujoco: compare the spec's dynamics with its MJCF model's (MuJoCo)")
      ->check(CLI::IsMember({"mujoco"}));
  check->add_option("--rate", check_arguments.rate,
                    "samples a second: also each assigned loop's delay and gain margins, sampled at this rate");
  check->add_option("--json", check_arguments.json, "write the margins as JSON (- for stdout, the rest then to stderr; needs --rate)");

  hofa::SimArguments sim_arguments;
  CLI::App* sim = add_sim(app, sim_arguments);
  hofa::SweepArguments sweep_arguments;
  CLI::App* sweep = add_sweep(app, sweep_arguments);
  MergeArguments merge_arguments;
  CLI::App* merge = add_merge(*sweep, merge_arguments);
  hofa::PlanArguments plan_arguments;
  CLI::App* plan = add_plan(app, plan_arguments);
  hofa::TuneArguments tune_arguments;
  CLI::App* tune = add_tune(app, tune_arguments);

  // The derivation budget (budget.h), the same flags on every subcommand that derives, checked
  // by checked_limits below (CLI11's PositiveNumber let NaN through).
  const hofa::BudgetLimits defaults;
  double time_limit = defaults.seconds, size_limit = static_cast<double>(defaults.nodes);
  for (CLI::App* command : {derive, check, sim, sweep, plan, tune}) {
    command->add_option("--time-limit", time_limit,
                        "seconds the derivation may take; with --plant mujoco also the MJCF model's load, and each "
                        "flight in MuJoCo (default 60, at most 1e6)");
    command->add_option("--size-limit", size_limit, "nodes an expression of the derivation may have (default 200000)");
  }

  // The compile's and the whole run's budgets (law_cache.h, cleanup.h), on every subcommand that
  // compiles a law, checked with the others below.
  hofa::ProcessLimits& compile = hofa::compile_limits();
  double run_seconds = 3600;
  for (CLI::App* command : {check, sim, sweep, tune}) {
    command->add_option("--run-time-limit", run_seconds,
                        "seconds the whole command may take: derivation, compile and simulation (default 3600)");
    command->add_option("--compile-time-limit", compile.seconds, "seconds the law's compile may take (default 300)");
    command->add_option("--compile-memory-limit", compile.memory_mib,
                        "MiB of data each compiler process may take (default 4096)");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {  // CLI11's messages quote the arguments: shown printable
    std::ostringstream out, err;
    const int status = app.exit(e, out, err);
    std::cout << hofa::printable(out.str(), true);
    std::cerr << hofa::printable(err.str(), true);
    return status;
  }
  const std::string& spec = !spec_path.empty() ? spec_path
                            : *sim              ? sim_arguments.spec_path
                            : *plan             ? plan_arguments.spec_path
                            : *tune             ? tune_arguments.sweep.spec_path
                                                : sweep_arguments.spec_path;
  // A reader that goes away (a FIFO, `| head`) is a write error to report, not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    const hofa::BudgetLimits limits = hofa::checked_limits(time_limit, size_limit);
    // Bounded above too: a sleep or an rlimit of 1e19 overflows.
    const auto bounded = [](double value, const char* option, const char* unit, double most) {
      if (std::isfinite(value) && value > 0 && value <= most) return;
      std::ostringstream text;
      text << option << " must be a positive finite number of " << unit << ", at most " << most << ", got " << value;
      throw hofa::Error({}, text.str());
    };
    bounded(run_seconds, "--run-time-limit", "seconds", 1e6);
    bounded(compile.seconds, "--compile-time-limit", "seconds", 1e6);
    bounded(compile.memory_mib, "--compile-memory-limit", "MiB", 1e7);
    if (*check || *sim || *sweep || *tune) hofa::arm_run_budget(run_seconds, "the run", "--run-time-limit");
    if (*sim) {
      sim_arguments.limits = limits;
      auto& plant = sim_arguments.conditions.plant;  // --plant mujoco, apart from --plant NAME=VALUE
      sim_arguments.mujoco = std::find(plant.begin(), plant.end(), "mujoco") != plant.end();
      plant.erase(std::remove(plant.begin(), plant.end(), "mujoco"), plant.end());
      return flushed(hofa::run_sim(sim_arguments));
    }
    if (*plan) {
      plan_arguments.limits = limits;
      return flushed(hofa::run_plan(plan_arguments));
    }
    if (*tune) {
      tune_arguments.sweep.limits = limits;
      return flushed(hofa::run_tune(tune_arguments));
    }
    if (*merge) return flushed(hofa::run_sweep_merge(merge_arguments.shards, merge_arguments.json, merge_arguments.plot));
    if (*sweep) {
      if (sweep_arguments.spec_path.empty()) throw hofa::Error({}, "hofa sweep needs a SPEC (or: hofa sweep merge SHARD...)");
      sweep_arguments.limits = limits;
      return flushed(hofa::run_sweep(sweep_arguments));
    }
    if (*check) {
      check_arguments.spec_path = spec_path;
      check_arguments.limits = limits;
      return flushed(hofa::run_check(check_arguments));
    }
    derive_spec(spec_path, derive_arguments, limits);
  } catch (const hofa::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << hofa::Error({spec, 0, 0}, "out of memory").what() << "\n";
    return 1;
  } catch (const std::exception& e) {  // a fault of hofa's own, reported, never an abort
    std::cerr << hofa::Error({spec, 0, 0}, std::string("internal error: ") + e.what())
                     .what()
              << "\n";
    return 1;
  }
  return flushed(0);
}
