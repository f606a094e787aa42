// libFuzzer target for the MJCF mapping (SECURITY.md, "An MJCF model"): any bytes as the MJCF
// model that a spec's `mujoco` section names must end in a mapped plant or a hofa::Error,
// never a crash, a sanitizer report or a hang of hofa's. The bytes go through what
// `hofa check --plant mujoco` does to an MJCF file: hofa's reading of the bundle
// (runtime/src/plants/mjcf_bundle.cc), MuJoCo's load in the child process, the compiled model read back
// in this process, and the spec's mapping onto it (derive/cli/mujoco_mapping.cc), for two shipped
// specs (slides and a hinge; a free joint); a mapped plant's accelerations are computed once.
// A crash of MuJoCo's own loader ends the child and is an error here, not a finding.
//
// Findings: an exception other than hofa::Error (it escapes), or a sanitizer report.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cli/mujoco_command.h"
#include "pipeline/pipeline.h"

namespace {

namespace fs = std::filesystem;

// A shipped spec copied into a private directory, derived once; the fuzzed bytes become its
// MJCF model, at the name its `mujoco.model` gives.
struct Target {
  fs::path model;
  std::unique_ptr<hofa::Pipeline> pipeline;
};

std::vector<Target> make_targets() {
  const fs::path dir = fs::temp_directory_path() / ("hofa_mjcf_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Target> targets;
  for (const std::string name : {"planar_quadrotor", "quadrotor_6dof_rigid"}) {
    fs::copy_file("models/" + name + ".yaml", dir / (name + ".yaml"), fs::copy_options::overwrite_existing);
    Target t{dir / (name + ".xml"), nullptr};
    fs::copy_file("models/" + name + ".xml", t.model, fs::copy_options::overwrite_existing);
    t.pipeline = std::make_unique<hofa::Pipeline>((dir / (name + ".yaml")).string());
    targets.push_back(std::move(t));
  }
  return targets;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<Target> targets = make_targets();
  hofa::BudgetLimits limits;
  limits.seconds = 5;  // the load's time in the child (under libFuzzer's -timeout)
  for (const Target& t : targets) {
    std::ofstream(t.model, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                     static_cast<std::streamsize>(size));
    try {
      const std::shared_ptr<hofa::MujocoPlant> plant = hofa::mujoco_plant(*t.pipeline, limits);
      const std::size_t n = t.pipeline->model.coordinate_names.size(), r = t.pipeline->model.input_names.size();
      std::vector<double> state(2 * n, 0.1), input(r, 0.5), accelerations(n);
      (void)plant->accelerations(state.data(), input.data(), accelerations.data());
    } catch (const hofa::Error&) {
    }
  }
  return 0;
}
