// hofa._hofa's runs: the compiled law and hofa.simulate (`hofa sim`), the sweeps and their shards
// (`hofa sweep`, `hofa sweep merge`) and the tune (`hofa tune`), the CLI's code to the last digit.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "cli/sim_command.h"
#include "cli/sweep_command.h"
#include "cli/sweep_shards.h"
#include "cli/tune_command.h"
#include "module.h"

namespace hofa::python {
namespace {

// The keyword arguments of hofa.simulate as `hofa sim`'s.
SimArguments sim_arguments(const CompiledLawObject& law, const py::dict& k) {
  SimArguments a;
  a.spec_path = law.pipeline().spec.path;
  if (!k["duration"].is_none()) a.duration = real(k, "duration");
  a.rate = real(k, "rate");
  a.continuous = flag(k, "continuous");
  a.guard_margin = real(k, "guard_margin");
  ConditionArguments& c = a.conditions;
  if (py::isinstance<py::str>(k["plant"])) {
    if (k["plant"].cast<std::string>() != "mujoco") throw Error({}, "plant must be a dict of parameter values, or \"mujoco\"");
    a.mujoco = true;
  } else {
    c.plant = assignments(k["plant"], "plant", true);
  }
  const py::handle noise = k["noise"];
  if (py::isinstance<py::dict>(noise)) {
    c.noise = assignments(noise, "noise", true);
  } else if (!noise.is_none()) {
    c.noise.push_back(exact(real(k, "noise")));
  }
  c.seed = seed(k);
  c.delay = real(k, "delay");
  c.disturbance = assignments(k["disturbance"], "disturbance", false);
  c.measure = text(k["measure"], "measure");
  c.observer = flag(k, "observer");
  a.limiting = text(k["limits"], "limits");
  a.gains = gain_overrides(k);
  return a;
}

// One of a sampled reference's arrays: 1-D float64 numbers, or hofa::Error naming it.
std::vector<double> samples(const py::handle& value, const std::string& what) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!array) throw Error({}, what + " must be a 1-D array of numbers");
  if (array.ndim() != 1) {
    throw Error({}, what + " must be a 1-D array, got shape " +
                        shape_text(std::vector<py::ssize_t>(array.shape(), array.shape() + array.ndim())));
  }
  return std::vector<double>(array.data(), array.data() + array.size());
}

// hofa.simulate's reference={output: (t, values)}: the law following, for each output named, the
// spline through its samples (sampled_reference, a CSV reference's spline), and the spec's own
// paths (its mission's, its CSV references') for the others; the law as compiled where None.
// Data the law reads at run time, as load_law attaches the spec's: nothing is compiled.
Law law_following(const CompiledLawObject& compiled, const py::handle& value) {
  const Law& law = compiled.law();
  if (value.is_none()) return law;
  if (!py::isinstance<py::dict>(value)) throw Error({}, "reference must be a dict of output: (t, values)");
  const std::vector<std::string> outputs = law.output_names();
  const ReferencePaths& spec_paths = compiled.pipeline().reference_paths;
  ReferencePaths paths = spec_paths.empty() ? ReferencePaths(outputs.size()) : spec_paths;
  const int jets = compiled.c().reference_jet_count;
  for (const auto& [key, entry] : value.cast<py::dict>()) {
    const std::string name = text(key, "a name in reference");
    const auto o = std::find(outputs.begin(), outputs.end(), name);
    if (o == outputs.end()) {
      std::string names;
      for (const std::string& output : outputs) names += (names.empty() ? "" : ", ") + output;
      throw Error({}, "reference: '" + printable(name) + "' is not a controlled output (" + names + ")");
    }
    const std::string what = "reference['" + printable(name) + "']";
    const bool pair = (py::isinstance<py::tuple>(entry) || py::isinstance<py::list>(entry)) && py::len(entry) == 2;
    if (!pair) throw Error({}, what + " must be a pair (t, values) of 1-D arrays");
    const py::sequence both = entry.cast<py::sequence>();
    const std::vector<double> t = samples(both[0], what + "'s t"), values = samples(both[1], what + "'s values");
    if (jets - 1 > 6) {
      throw Error({}, what + ": the law reads r up to its derivative " + std::to_string(jets - 1) +
                          "; a sampled reference is continuous up to the 6th");
    }
    try {
      paths[static_cast<std::size_t>(o - outputs.begin())] = sampled_reference(t, values);
    } catch (const Error& e) {
      throw Error({}, what + ": " + e.message());
    }
  }
  return law.with_reference_path(std::make_shared<const ReferencePath>(paths, jets));
}

// hofa.simulate: one controller's run, its trajectory as arrays and `hofa sim --json`'s text.
py::dict simulate_law(CompiledLawObject& law, const std::string& controller, const py::dict& keywords) {
  const SimArguments arguments = sim_arguments(law, keywords);
  const Law followed = law_following(law, keywords["reference"]);
  // With the interpreter's lock held: the spec's values are read through GiNaC, which is not
  // thread-safe.
  check_sim_options(arguments);
  const RunReport report =
      simulate_controllers(law.pipeline(), followed, arguments, simulation_setup(law.pipeline(), arguments), {controller});
  const Trajectory& t = report.runs.at(0).trajectory;
  const auto matrix = [](const Eigen::MatrixXd& m) { return Array({m.rows(), m.cols()}, m.data()); };
  py::dict result;
  result["t"] = py::array_t<double>(static_cast<py::ssize_t>(t.time.size()), t.time.data());
  result["state"] = matrix(t.state);
  result["input"] = matrix(t.input);
  result["output"] = matrix(t.output);
  result["linear_output"] = matrix(t.linear_output);
  result["reference"] = matrix(t.reference);
  result["json"] = metrics_json(report);
  const Eigen::MatrixXd& controls = report.runs.at(0).controls;
  if (controls.size() > 0) result["controls"] = matrix(controls);
  return result;
}

// The keyword arguments of hofa.sweep as `hofa sweep`'s.
SweepArguments sweep_arguments(const std::string& path, const py::dict& k) {
  SweepArguments a;
  a.spec_path = path;
  a.trials = static_cast<long>(whole(k, "trials", 1, 1'000'000'000));
  if (py::isinstance<py::dict>(k["mismatch"])) {
    a.mismatch = assignments(k["mismatch"], "mismatch", true);
  } else {
    a.mismatch.push_back(exact(real(k, "mismatch")));
  }
  if (py::isinstance<py::dict>(k["noise"])) {
    a.noise = assignments(k["noise"], "noise", true);
  } else {
    a.noise.push_back(exact(real(k, "noise")));
  }
  if (!k["start"].is_none()) a.start = real(k, "start");
  if (py::isinstance<py::str>(k["plant"])) {  // hofa sweep --plant mujoco
    if (k["plant"].cast<std::string>() != "mujoco") throw Error({}, "plant must be a dict of parameter values, or \"mujoco\"");
    a.plant = {"mujoco"};
  } else {
    a.plant = assignments(k["plant"], "plant", true);
  }
  a.delay = real(k, "delay");
  a.measure = text(k["measure"], "measure");
  a.observer = flag(k, "observer");
  a.baseline = text(k["baseline"], "baseline");
  a.seed = seed(k);
  a.jobs = static_cast<int>(whole(k, "jobs", 1, 1024));
  if (!k["tolerance"].is_none()) a.tolerance = real(k, "tolerance");
  a.relative_tolerance = real(k, "relative_tolerance");
  a.window = text(k["window"], "window");
  a.rate = real(k, "rate");
  if (!k["duration"].is_none()) a.duration = real(k, "duration");
  a.guard_margin = real(k, "guard_margin");
  a.limiting = text(k["limits"], "limits");
  a.limits = budget(k);
  a.gains = gain_overrides(k);
  return a;
}

// `hofa sweep SPEC ... --json -` (shard ""), or `--shard K/N --json -`: the JSON text.
std::string sweep_text(const std::string& path, const py::dict& keywords, const std::string& shard) {
  const PreparedSweep sweep(sweep_arguments(path, keywords));  // GiNaC: under the interpreter's lock
  const auto [first, last] = sweep.trials(shard);
  std::vector<TrialRecord> records;
  std::exception_ptr failure;
  std::atomic<bool> cancel{false}, done{false};
  bool interrupted = false;
  {
    const py::gil_scoped_release unlocked;  // the trials' numbers only, on their threads
    std::thread trials([&] {
      try {
        records = sweep.run(first, last, &cancel);
      } catch (...) {
        failure = std::current_exception();
      }
      done = true;
    });
    // A Ctrl-C (or any signal Python handles) is honoured within a tenth of a second and a
    // group of trials: the trials stop, and its exception is raised.
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const py::gil_scoped_acquire locked;
      if (!done && PyErr_CheckSignals() != 0) {
        interrupted = true;
        cancel = true;
        break;
      }
    }
    trials.join();
  }
  if (interrupted) throw py::error_already_set();
  if (failure) std::rethrow_exception(failure);
  return shard.empty() ? sweep.summary_json(records) : sweep.shard_json(shard, records);
}

// `hofa tune SPEC ... --json -`: the JSON text. Each design's trials come from `evaluate`
// (bandwidth and shape dicts: the texts of its shards' records, hofa.sweep's), or run here.
std::string tune_text(const std::string& path, const py::dict& k, const py::object& evaluate) {
  TuneArguments a;
  a.sweep = sweep_arguments(path, k);
  if (!k["bandwidths"].is_none()) {
    if (!py::isinstance<py::dict>(k["bandwidths"])) throw Error({}, "bandwidths must be a dict of (low, high, count)");
    for (const auto& [name, grid] : k["bandwidths"].cast<py::dict>()) {
      const py::tuple range = py::reinterpret_borrow<py::object>(grid).cast<py::tuple>();
      if (range.size() != 3) throw Error({}, "bandwidths of " + text(name, "an output") + " must be (low, high, count)");
      py::dict parts;
      parts["low"] = range[0], parts["high"] = range[1], parts["count"] = range[2];
      a.bandwidths.push_back(text(name, "an output") + "=" + exact(real(parts, "low")) + ":" + exact(real(parts, "high")) +
                             ":" + std::to_string(whole(parts, "count", 1, 1000)));
    }
  }
  if (!k["shapes"].is_none()) {
    for (const py::handle& shape : k["shapes"]) a.shapes.push_back(text(shape, "a shape"));
  }
  a.passes = static_cast<int>(whole(k, "passes", 1, 10));
  DesignTrials trials;
  if (!evaluate.is_none()) {
    trials = [&](const GainOverrides& gains) {
      py::dict bandwidth, shape;  // "OUT=W" and "OUT=SHAPE" back into dicts
      for (const std::string& b : gains.bandwidth) bandwidth[py::str(b.substr(0, b.find('=')))] = std::stod(b.substr(b.find('=') + 1));
      for (const std::string& s : gains.shape) shape[py::str(s.substr(0, s.find('=')))] = s.substr(s.find('=') + 1);
      std::vector<std::string> names;
      std::vector<Shard> shards;
      for (const py::handle& record : evaluate(bandwidth, shape)) {
        names.push_back("shard " + std::to_string(names.size() + 1));
        shards.push_back(parse_shard(names.back(), text(record, "a shard's records")));
      }
      return merge_shards(names, std::move(shards)).second;
    };
  }
  return tune_json(tune(a, trials).report);
}

}  // namespace

void define_runs(py::module_& m) {
  m.def("compile", [](const std::string& path, const py::dict& k) { return new CompiledLawObject(path, budget(k)); });
  m.def("simulate", &simulate_law);
  m.def("sweep", &sweep_text);
  m.def("prepare_sweep", [](const std::string& path, const py::dict& k) { (void)PreparedSweep(sweep_arguments(path, k)); });
  m.def("merge", &merged_summary_json);
  m.def("tune", &tune_text);
}

}  // namespace hofa::python
