// The hofa command line: derive, check (and, with the runtime, sim).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>

#include "cli/sim_command.h"
#include "pipeline/pipeline.h"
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

// `hofa derive` (write generated/<model>/) or `hofa check` (print the derivation summary).
void derive_or_check(bool derive, const std::string& spec_path, const std::string& output_directory, bool no_cse,
                     const hofa::BudgetLimits& limits) {
  hofa::EmitOptions options;
  if (no_cse) options = {false, "_no_cse"};
  hofa::Budget::arm_watchdog(spec_path, limits);
  const hofa::Pipeline pipeline(spec_path, options, limits);
  hofa::Budget::disarm_watchdog();
  if (derive) {
    const std::string name = pipeline.model.name + options.suffix;
    hofa::write_generated(output_directory, name, pipeline.emission);
    std::cout << "wrote " << output_directory << "/" << name << "/ (" << hofa::method_name(pipeline.derivation.method)
              << ")\n";
  } else {
    (void)hofa::initial_state(pipeline);  // what `hofa sim` will read, checked too
    std::cout << hofa::derivation_summary(pipeline);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hofa: model spec -> modified HOFA control law -> C++"};
  app.set_version_flag("--version", std::string("hofa ") + hofa::kVersion);
  app.require_subcommand(1);

  std::string spec_path;
  std::string output_directory = "generated";
  CLI::App* derive = app.add_subcommand("derive", "derive the laws and write the model's C++ sources");
  derive->add_option("SPEC", spec_path, "model spec (YAML)")->required();
  derive->add_option("-o,--output", output_directory, "directory for <model>/ (default: generated)");
  bool no_cse = false;
  derive->add_flag("--no-cse", no_cse, "write <model>_no_cse/ without common-subexpression elimination (to measure it)");

  CLI::App* check = app.add_subcommand("check", "run every structural check and print the derivation summary");
  check->add_option("SPEC", spec_path, "model spec (YAML)")->required();

  hofa::SimArguments sim_arguments;
  CLI::App* sim = app.add_subcommand("sim", "derive, compile (cached) and simulate the closed loop; print metrics");
  sim->add_option("SPEC", sim_arguments.spec_path, "model spec (YAML)")->required();
  double duration = 0;
  CLI::Option* duration_option = sim->add_option("--duration", duration, "seconds (default: the spec's, else 10)");
  CLI::Option* rate = sim->add_option("--rate", sim_arguments.rate, "sample rate in Hz of the zero-order hold (default 1000)");
  sim->add_flag("--continuous", sim_arguments.continuous, "evaluate the law inside the integrator (adaptive)")
      ->excludes(rate);
  sim->add_option("--baseline", sim_arguments.baseline, "also run a baseline controller")
      ->check(CLI::IsMember({"pid", "linear"}));
  sim->add_flag("--paper-form", sim_arguments.paper_form,
                "also run the paper form (eq. 33/39, u_z1 derivatives by backward differences)");
  sim->add_option("--guard-margin", sim_arguments.guard_margin, "smallest |divisor| the laws accept (Remark 3)")
      ->capture_default_str();
  sim->add_option("--csv", sim_arguments.csv, "write the trajectory as CSV");
  sim->add_option("--json", sim_arguments.json, "write the metrics as JSON (- for stdout)");
  sim->add_option("--plot", sim_arguments.plot, "write tracking and error plots (PNG, gnuplot)");

  // The derivation budget (budget.h), the same flags on every subcommand that derives.
  hofa::BudgetLimits limits;
  for (CLI::App* command : {derive, check, sim}) {
    command->add_option("--time-limit", limits.seconds, "seconds the derivation may take (default 60)")
        ->check(CLI::PositiveNumber);
    command->add_option("--size-limit", limits.nodes, "nodes an expression of the derivation may have (default 200000)")
        ->check(CLI::PositiveNumber);
  }

  CLI11_PARSE(app, argc, argv);
  // A reader that goes away (a FIFO, `| head`) is a write error to report, not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    if (*sim) {
      if (duration_option->count() > 0) sim_arguments.duration = duration;
      sim_arguments.limits = limits;
      return flushed(hofa::run_sim(sim_arguments));
    }
    derive_or_check(derive->parsed(), spec_path, output_directory, no_cse, limits);
  } catch (const hofa::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << hofa::Error({spec_path.empty() ? sim_arguments.spec_path : spec_path, 0, 0}, "out of memory").what() << "\n";
    return 1;
  } catch (const std::exception& e) {  // a fault of hofa's own, reported, never an abort
    std::cerr << hofa::Error({spec_path.empty() ? sim_arguments.spec_path : spec_path, 0, 0},
                             std::string("internal error: ") + e.what())
                     .what()
              << "\n";
    return 1;
  }
  return flushed(0);
}
