// The hofa command line: derive, check (and, with the runtime, sim).
#include <CLI/CLI.hpp>

#include <iostream>

#include "pipeline.h"
#include "sim_command.h"
#include "version.h"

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
  sim->add_option("--duration", sim_arguments.duration, "seconds (default: the spec's, else 10)");
  CLI::Option* rate = sim->add_option("--rate", sim_arguments.rate, "sample rate in Hz of the zero-order hold (default 1000)");
  sim->add_flag("--continuous", sim_arguments.continuous, "evaluate the law inside the integrator (adaptive)")
      ->excludes(rate);
  sim->add_option("--baseline", sim_arguments.baseline, "also run a baseline controller")
      ->check(CLI::IsMember({"pid"}));
  sim->add_flag("--paper-form", sim_arguments.paper_form,
                "also run the paper form (eq. 33/39, u_z1 derivatives by backward differences)");
  sim->add_option("--guard-margin", sim_arguments.guard_margin, "smallest |divisor| the laws accept (default 1e-2, Remark 3)");
  sim->add_option("--csv", sim_arguments.csv, "write the trajectory as CSV");
  sim->add_option("--json", sim_arguments.json, "write the metrics as JSON (- for stdout)");
  sim->add_option("--plot", sim_arguments.plot, "write tracking and error plots (PNG, gnuplot)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*sim) return hofa::run_sim(sim_arguments);
    hofa::EmitOptions options;
    if (no_cse) options = {false, "_no_cse"};
    const hofa::Pipeline pipeline(spec_path, options);
    if (*derive) {
      const std::string name = pipeline.model.name + options.suffix;
      hofa::write_generated(output_directory, name, pipeline.emission);
      std::cout << "wrote " << output_directory << "/" << name << "/ ("
                << hofa::method_name(pipeline.derivation.method) << ")\n";
    } else {
      std::cout << hofa::derivation_summary(pipeline);
    }
  } catch (const hofa::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
