// The hofa command line: derive, check (and, with the runtime, sim).
#include <CLI/CLI.hpp>

#include <iostream>

#include "pipeline.h"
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

  CLI::App* check = app.add_subcommand("check", "run every structural check and print the derivation summary");
  check->add_option("SPEC", spec_path, "model spec (YAML)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    const hofa::Pipeline pipeline(spec_path);
    if (*derive) {
      hofa::write_generated(output_directory, pipeline.model.name, pipeline.emission);
      std::cout << "wrote " << output_directory << "/" << pipeline.model.name << "/ ("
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
