// hofa._hofa: the commands of the hofa CLI for Python (python/hofa/__init__.py wraps it). It runs
// the same code as the command line: check and derive (derive_command.h), the compiled law of
// `hofa sim` and its cache (law_cache.h), the runs of `hofa sim` (simulate_controllers) and the
// trials of `hofa sweep` (PreparedSweep), so that the numbers are the CLI's to the last digit.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <hofa/error.h>
#include <hofa/law.h>
#include <hofa/process.h>
#include <hofa/report.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/derive_command.h"
#include "cli/mujoco_command.h"
#include "cli/sim_command.h"
#include "cli/sweep_command.h"
#include "cli/sweep_shards.h"
#include "cli/tune_command.h"
#include "pipeline/pipeline.h"
#include "symbolic/canonical_order.h"

namespace py = pybind11;

namespace hofa {
namespace {

// Arrays in the storage order of law_abi.h (column-major), float64, converted from anything numpy takes.
using Array = py::array_t<double, py::array::f_style | py::array::forcecast>;

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

// `value` as an array of exactly `shape`, or ValueError naming the argument and both shapes.
Array argument(const py::handle& value, const std::vector<py::ssize_t>& shape, const char* name) {
  Array array = Array::ensure(value);
  if (!array) throw py::value_error(std::string(name) + " must be an array of numbers");
  const std::vector<py::ssize_t> got(array.shape(), array.shape() + array.ndim());
  if (got != shape) {
    throw py::value_error(std::string(name) + " must have shape " + shape_text(shape) + ", got " + shape_text(got));
  }
  return array;
}

Array output(const std::vector<py::ssize_t>& shape) { return Array(shape); }

std::vector<std::string> names(const char* const* list, int count) {
  std::vector<std::string> result;
  for (int i = 0; list != nullptr && i < count; ++i) result.emplace_back(list[i]);
  return result;
}

// A number for a command-line condition, to the last bit ("%.17g").
std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// The derivation summary of `hofa check` as a dict: the same facts, as data.
py::dict summary(const Pipeline& pipeline) {
  const Derivation& d = pipeline.derivation;
  const Partition& p = d.partition;
  const Model& model = pipeline.model;
  const auto slice = [](const std::vector<std::string>& v, int from, int to) {
    return std::vector<std::string>(v.begin() + from, v.begin() + to);
  };
  const auto texts = [](const auto& expressions) {
    std::vector<std::string> result;
    for (const auto& e : expressions) result.push_back(to_text(e));
    return result;
  };
  py::dict s;
  s["model"] = model.name;
  s["coordinates"] = model.coordinate_names;
  s["inputs"] = model.input_names;
  s["order"] = model.order;
  s["method"] = method_name(d.method);
  py::dict partition;
  partition["z1"] = slice(p.z_names, 0, p.z1_count);
  partition["z2"] = slice(p.z_names, p.z1_count, model.n());
  partition["uz1"] = slice(p.uz_names, 0, p.uz1_count);
  partition["uz2"] = slice(p.uz_names, p.uz1_count, model.r());
  partition["Q"] = to_text(p.Q);
  partition["P"] = to_text(p.P);
  s["partition"] = partition;
  s["checks"] = d.checks;
  s["psi"] = texts(d.psi);  // eq. (30)
  py::list zeta;
  for (const auto& row : d.zeta) zeta.append(texts(row));
  s["zeta"] = zeta;
  py::dict alpha;  // eq. (41)
  for (int j = 0; j < p.uz1_count; ++j) alpha[py::str(p.uz_names[j])] = to_text(d.alpha[j]);
  s["alpha"] = alpha;
  py::dict singularities;
  for (const Singularity& x : d.singularities) {
    py::dict entry;
    entry["measure"] = to_text(x.measure);
    entry["meaning"] = x.meaning;
    singularities[py::str(x.name)] = entry;
  }
  s["singularities"] = singularities;
  py::list loops;
  for (const LoopDesign& loop : d.loops) {
    py::dict entry;
    std::vector<double> a, b;
    for (const auto& c : loop.characteristic) a.push_back(c.to_double());
    for (const auto& c : loop.numerator) b.push_back(c.to_double());
    entry["output"] = loop.output;
    entry["characteristic"] = a;  // a_0 .. a_(d-1) of the monic polynomial
    entry["numerator"] = b;       // b_0 .. b_p
    entry["reference"] = to_text(loop.reference);
    loops.append(entry);
  }
  s["loops"] = loops;
  py::dict operations;
  for (const auto& f : pipeline.emission.functions) operations[py::str(f.name)] = f.operations;
  s["operations"] = operations;
  s["derivation_seconds"] = pipeline.derivation_seconds;
  s["peak_nodes"] = pipeline.peak_nodes;
  s["text"] = derivation_summary(pipeline);
  return s;
}

// A law compiled by `hofa sim`'s cache, with the spec it came from and the spec's values.
class CompiledLawObject {
 public:
  CompiledLawObject(const std::string& path, const BudgetLimits& limits)
      : pipeline_(new Pipeline(watched_pipeline(path, law_options(), limits))),
        settings_(spec_settings(*pipeline_, detail::kDefaultGuardMargin)),
        law_(load_law(*pipeline_, LawForm::c, compiled_)) {}

  const Pipeline& pipeline() const { return *pipeline_; }
  const Law& law() const { return law_; }
  const hofa_law_v1& c() const { return law_.c(); }
  const LoopSettings& settings() const { return settings_; }
  const CompiledLaw& compiled() const { return compiled_; }
  int guard_activations = 0;  // of the last call

  // The arrays every law takes, checked: the state, the reference jets, the parameters and gains
  // (None: the spec's).
  Array state(const py::handle& value) const { return argument(value, {c().state_size}, "state"); }
  Array reference(const py::handle& value) const {
    return argument(value, {c().outputs, c().reference_jet_count}, "reference");
  }
  Array parameters(const py::handle& value) const {
    return argument(value.is_none() ? py::cast(settings_.parameters).ptr() : value, {c().parameters}, "parameters");
  }
  Array gains(const py::handle& value) const {
    return argument(value.is_none() ? py::cast(settings_.gains).ptr() : value, {c().gains}, "gains");
  }
  template <class F>
  const F& function(F* f, const char* name) const {
    if (f == nullptr) throw py::value_error(std::string("the law of ") + law_.model() + " has no " + name);
    return *f;
  }

 private:
  std::unique_ptr<const Pipeline> pipeline_;
  LoopSettings settings_;  // before the law: a bad limit is refused before the compile
  CompiledLaw compiled_;   // how the law was had (nothing is printed: the package is quiet)
  Law law_;
};

// hofa::Error as hofa.SpecError (a place in a file is to blame) or else hofa.OptionError (the
// call's arguments; the message names an option as its keyword), classes python/hofa defines.
// (Handles kept for the module's life, never released: the interpreter may be gone at exit.)
py::handle spec_error, option_error;

// "--rate must be" as "rate must be": the option by its keyword.
std::string keywords(const std::string& message) {
  static const std::regex option("--([a-z]+(-[a-z]+)*)");
  std::string result, rest = message;
  std::smatch match;
  while (std::regex_search(rest, match, option)) {
    std::string name = match[1];
    for (char& ch : name) ch = ch == '-' ? '_' : ch;
    result += match.prefix().str() + name;
    rest = match.suffix();
  }
  return result + rest;
}

void raise(const Error& e) {
  const SourceLocation& where = e.where();
  const bool option = where.file.empty() || where.file.rfind("--", 0) == 0;  // an option's value: "--disturbance:1:5"
  const py::handle type = option ? option_error : spec_error;
  if (!type) {  // _hofa imported without the package
    PyErr_SetString(PyExc_RuntimeError, e.what());
    return;
  }
  const std::string text = option ? keywords(e.what()) : e.what();
  std::string message = e.message();
  if (option && !where.file.empty()) {  // "disturbance:1:8: expected ')'": the option's text has the place
    message = where.file + (where.line > 0 ? ":" + std::to_string(where.line) + ":" + std::to_string(where.column) : "") +
              ": " + message;
  }
  const py::object error = type(text, option ? std::string() : where.file, option ? 0 : where.line,
                                option ? 0 : where.column, option ? keywords(message) : message);
  PyErr_SetObject(type.ptr(), error.ptr());
}

BudgetLimits budget(const py::dict& k);

// A keyword's value of the type it needs, or hofa::Error naming it (OptionError): a number (a
// Python or numpy one, not a bool or text), a whole number within a range, a bool, a text.
double real(const py::dict& k, const char* key) {
  const py::handle value = k[key];
  const bool number = !py::isinstance<py::bool_>(value) && !py::isinstance<py::str>(value) &&
                      !PyBool_Check(value.ptr()) && PyNumber_Check(value.ptr()) != 0 &&
                      std::string(Py_TYPE(value.ptr())->tp_name) != "numpy.bool_";
  if (number) {
    const double result = PyFloat_AsDouble(value.ptr());
    if (!(result == -1.0 && PyErr_Occurred() != nullptr)) return result;
    PyErr_Clear();
  }
  throw Error({}, std::string(key) + " must be a number, got " + py::repr(value).cast<std::string>());
}
template <typename Whole>
Whole whole(const py::dict& k, const char* key, Whole lowest, Whole highest) {
  const py::handle value = k[key];
  const bool integer = !PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr()) != 0;
  const py::int_ number = integer ? py::int_(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()))) : py::int_(0);
  if (!integer || number < py::int_(lowest) || number > py::int_(highest)) {
    throw Error({}, std::string(key) + " must be a whole number from " + std::to_string(lowest) + " to " +
                        std::to_string(highest) + ", got " + py::repr(value).cast<std::string>());
  }
  return number.cast<Whole>();
}
// A seed: a whole number from 0 to 2^64 - 1 (the CLI's --seed).
std::uint64_t seed(const py::dict& k) {
  return whole<std::uint64_t>(k, "seed", 0, std::numeric_limits<std::uint64_t>::max());
}
bool flag(const py::dict& k, const char* key) {
  if (!py::isinstance<py::bool_>(k[key])) throw Error({}, std::string(key) + " must be True or False");
  return k[key].cast<bool>();
}
std::string text(const py::handle& value, const std::string& what) {
  if (!py::isinstance<py::str>(value)) throw Error({}, what + " must be text, got " + py::repr(value).cast<std::string>());
  return value.cast<std::string>();
}
// A dict of name: number (or name: text), as the CLI's NAME=VALUE options.
std::vector<std::string> assignments(const py::handle& value, const char* key, bool numbers) {
  if (!py::isinstance<py::dict>(value)) throw Error({}, std::string(key) + " must be a dict");
  std::vector<std::string> result;
  for (const auto& [name, entry] : value.cast<py::dict>()) {
    const std::string lhs = text(name, std::string("a name in ") + key);
    py::dict one;
    one[key] = entry;
    result.push_back(lhs + "=" + (numbers ? exact(real(one, key)) : text(entry, std::string("a value in ") + key)));
  }
  return result;
}

// The derivation's budget: time_limit seconds and size_limit nodes (the CLI's --time-limit and
// --size-limit; None: the defaults).
BudgetLimits budget(const py::dict& k) {
  const BudgetLimits defaults;
  const double seconds = k["time_limit"].is_none() ? defaults.seconds : real(k, "time_limit");
  const long long most = static_cast<long long>(BudgetLimits::kMaxNodes);
  const double nodes = static_cast<double>(k["size_limit"].is_none() ? static_cast<long long>(defaults.nodes)
                                                                      : whole<long long>(k, "size_limit", 1, most));
  return checked_limits(seconds, nodes);  // its message names the option as its keyword (raise())
}

// bandwidth=, characteristic= and shape=, dicts by output: --bandwidth, --characteristic, --shape.
GainOverrides gain_overrides(const py::dict& k) {
  GainOverrides gains;
  if (k.contains("bandwidth")) gains.bandwidth = assignments(k["bandwidth"], "bandwidth", true);
  if (k.contains("characteristic")) gains.characteristic = assignments(k["characteristic"], "characteristic", false);
  if (k.contains("shape")) gains.shape = assignments(k["shape"], "shape", false);
  return gains;
}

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

// The law functions, each `name(arrays..., parameters=None, gains=None, margin=...)` returning u or
// the function's result as an array (law_abi.h).
void define_law(py::module_& m) {
  using L = CompiledLawObject;
  const double margin = detail::kDefaultGuardMargin;
  py::class_<L> law(m, "Law", "A control law compiled by hofa's cache (hofa.compile).");
  law.def_property_readonly("model", [](const L& l) { return l.law().model(); })
      .def_property_readonly("spec_path", [](const L& l) { return l.pipeline().spec.path; })
      .def_property_readonly("method", [](const L& l) { return std::string(l.c().method); })
      .def_property_readonly("order", [](const L& l) { return l.c().order; })
      .def_property_readonly("state_names", [](const L& l) { return l.law().state_names(); })
      .def_property_readonly("coordinate_names", [](const L& l) { return l.pipeline().model.coordinate_names; })
      .def_property_readonly("input_names", [](const L& l) { return l.law().input_names(); })
      .def_property_readonly("output_names", [](const L& l) { return l.law().output_names(); })
      .def_property_readonly("parameter_names", [](const L& l) { return l.law().parameter_names(); })
      .def_property_readonly("gain_names", [](const L& l) { return names(l.c().gain_names, l.c().gains); })
      .def_property_readonly("singularity_names",
                             [](const L& l) { return names(l.c().singularity_names, l.c().singularities); })
      .def_property_readonly("disturbance_names",
                             [](const L& l) {
                               const int count = l.c().disturbance_jets > 0 ? l.c().disturbances / l.c().disturbance_jets : 0;
                               return names(l.c().disturbance_names, count);
                             })
      .def_property_readonly("parameters", [](const L& l) { return Eigen::VectorXd(l.settings().parameters); },
                             "the spec's parameter values, in parameter_names' order")
      .def_property_readonly("gains", [](const L& l) { return Eigen::VectorXd(l.settings().gains); },
                             "the closed-loop design's a_0..a_(d-1), b_0..b_p per output")
      .def_property_readonly("input_lower", [](const L& l) { return Eigen::VectorXd(l.settings().input_lower); })
      .def_property_readonly("input_upper", [](const L& l) { return Eigen::VectorXd(l.settings().input_upper); })
      .def_property_readonly("initial_state", [](const L& l) { return initial_state(l.pipeline()); })
      .def_property_readonly("summary", [](const L& l) { return summary(l.pipeline()); })
      .def_property_readonly("from_cache", [](const L& l) { return l.compiled().from_cache; },
                             "whether the compiled law was found in hofa's cache (else it was compiled)")
      .def_property_readonly("shared_object", [](const L& l) { return l.compiled().shared_object; },
                             "the compiled law's file in hofa's cache")
      .def_readonly("guard_activations", &L::guard_activations, "guard activations of the last law call (Remark 3)")
      .def("reference_jets", [](const L& l, double t) {
        Array r = output({l.c().outputs, l.c().reference_jet_count});
        l.c().reference_jets(t, r.mutable_data());
        return r;
      }, py::arg("t"), "r(o, k) = r_o^(k)(t), outputs x reference jets")
      .def("outputs_of", [](const L& l, const py::handle& s) {
        const Array state = l.state(s);
        return l.law().outputs_of(Eigen::Map<const Eigen::VectorXd>(state.data(), l.c().state_size));
      }, py::arg("state"), "y = C q")
      .def("plant", [](const L& l, const py::handle& s, const py::handle& u, const py::handle& p) {
        const Array state = l.state(s), input = argument(u, {l.c().inputs}, "input"), parameters = l.parameters(p);
        Array ds = output({l.c().state_size});
        l.c().plant(state.data(), input.data(), parameters.data(), ds.mutable_data());
        return ds;
      }, py::arg("state"), py::arg("input"), py::arg("parameters") = py::none(), "ds/dt of the plant, eq. (2)")
      .def("plant_parts", [](const L& l, const py::handle& s, const py::handle& p) {
        const Array state = l.state(s), parameters = l.parameters(p);
        Array parts = output({l.c().state_size, 1 + l.c().inputs});
        l.c().plant_parts(state.data(), parameters.data(), parts.mutable_data());
        return parts;
      }, py::arg("state"), py::arg("parameters") = py::none(), "[drift, B]: ds/dt = parts[:, 0] + parts[:, 1:] u")
      .def("input_map_at", [](L& l, const py::handle& p, double margin) {
        const auto& f = l.function(l.c().input_map_at, "input_map_at");
        require_positive(margin, "margin");
        const Array parameters = l.parameters(p);
        Array map = output({l.c().inputs, l.c().inputs});
        l.guard_activations = f(parameters.data(), margin, map.mutable_data());
        return map;
      }, py::arg("parameters") = py::none(), py::arg("margin") = margin, "P of u = P u_z")
      .def("observer_step", [](const L& l, const py::handle& e, const py::handle& q, const py::handle& u, double h,
                                 const py::handle& p) {
        const auto& f = l.function(l.c().observer_step, "observer");
        require_positive(h, "h");
        const int size = l.c().state_size + l.c().disturbances;
        const Array estimate = argument(e, {size}, "estimate"), measured = argument(q, {l.c().coordinates}, "measured"),
                    input = argument(u, {l.c().inputs}, "input"), parameters = l.parameters(p);
        Array next = output({size});
        f(estimate.data(), measured.data(), input.data(), parameters.data(), h, next.mutable_data());
        return next;
      }, py::arg("estimate"), py::arg("measured"), py::arg("input"), py::arg("h"), py::arg("parameters") = py::none(),
         "the observer's estimate (state, disturbances) one sample h later");
  // The laws of (state, reference, ..., parameters, gains, margin).
  using Law3 = int (*)(const double*, const double*, const double*, const double*, double, double*);
  const auto law3 = [&](const char* name, Law3 hofa_law_v1::*member, int hofa_law_v1::*size, const char* doc) {
    law.def(name, [member, size, name](L& l, const py::handle& s, const py::handle& r, const py::handle& p,
                                      const py::handle& g, double margin) {
      const auto& f = l.function(l.c().*member, name);
      require_positive(margin, "margin");
      const Array state = l.state(s), reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
      Array result = output({l.c().*size});
      l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), margin, result.mutable_data());
      return result;
    }, py::arg("state"), py::arg("reference"), py::arg("parameters") = py::none(), py::arg("gains") = py::none(),
       py::arg("margin") = margin, doc);
  };
  law3("exact_law", &hofa_law_v1::exact_law, &hofa_law_v1::inputs, "u of the exact law (docs/design.md §2)");
  law3("leftover_law", &hofa_law_v1::leftover_law, &hofa_law_v1::uz1, "u_z1 = alpha, eq. (41)");
  law3("output_jets", &hofa_law_v1::output_jets, &hofa_law_v1::output_jet_count,
       "y_o^(0~d_o-1) per output along the exact closed loop");
  law.def("singularity_measures", [](const L& l, const py::handle& s, const py::handle& r, const py::handle& p,
                                     const py::handle& g, double margin) {
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
    Array measures = output({l.c().singularities});
    l.c().singularity_measures(state.data(), reference.data(), parameters.data(), gains.data(), margin,
                               measures.mutable_data());
    return measures;
  }, py::arg("state"), py::arg("reference"), py::arg("parameters") = py::none(), py::arg("gains") = py::none(),
     py::arg("margin") = margin, "the divisors the laws guard (Remark 3), in singularity_names' order");
  law.def("paper_law", [](L& l, const py::handle& s, const py::handle& j, const py::handle& r, const py::handle& p,
                          const py::handle& g, double margin) {
    const auto& f = l.function(l.c().paper_law, "paper_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), jets = argument(j, {l.c().uz1, l.c().order + 1}, "uz1_jets"),
                reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
    Array uz2 = output({l.c().uz2});
    l.guard_activations = f(state.data(), jets.data(), reference.data(), parameters.data(), gains.data(), margin,
                            uz2.mutable_data());
    return uz2;
  }, py::arg("state"), py::arg("uz1_jets"), py::arg("reference"), py::arg("parameters") = py::none(),
     py::arg("gains") = py::none(), py::arg("margin") = margin, "u_z2 of eq. (33) from given u_z1 jets");
  law.def("saturated_law", [](L& l, const py::handle& s, const py::handle& r, const py::handle& lo,
                              const py::handle& hi, const py::handle& p, const py::handle& g, double margin) {
    const auto& f = l.function(l.c().saturated_law, "saturated_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r), lower = argument(lo, {l.c().uz1}, "uz1_lower"),
                upper = argument(hi, {l.c().uz1}, "uz1_upper"), parameters = l.parameters(p), gains = l.gains(g);
    Array u = output({l.c().inputs});
    l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), lower.data(), upper.data(),
                            margin, u.mutable_data());
    return u;
  }, py::arg("state"), py::arg("reference"), py::arg("uz1_lower"), py::arg("uz1_upper"),
     py::arg("parameters") = py::none(), py::arg("gains") = py::none(), py::arg("margin") = margin,
     "u of the exact law with u_z1 held within [uz1_lower, uz1_upper]");
  law.def("rejecting_law", [](L& l, const py::handle& s, const py::handle& r, const py::handle& d,
                              const py::handle& p, const py::handle& g, double margin) {
    const auto& f = l.function(l.c().rejecting_law, "rejecting_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r),
                disturbances = argument(d, {l.c().disturbances}, "disturbances"), parameters = l.parameters(p),
                gains = l.gains(g);
    Array u = output({l.c().inputs});
    l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), disturbances.data(), margin,
                            u.mutable_data());
    return u;
  }, py::arg("state"), py::arg("reference"), py::arg("disturbances"), py::arg("parameters") = py::none(),
     py::arg("gains") = py::none(), py::arg("margin") = margin,
     "u of the exact law that cancels the given disturbance jets");
}

}  // namespace
}  // namespace hofa

PYBIND11_MODULE(_hofa, m) {
  using namespace hofa;
  m.doc() = "hofa's C++ core (use the hofa package)";
  m.attr("default_guard_margin") = detail::kDefaultGuardMargin;
  m.attr("has_mujoco") = static_cast<bool>(HOFA_HAVE_MUJOCO);  // --plant mujoco built in
  m.def("_set_errors", [](py::object spec, py::object option) {
    spec_error = spec.release(), option_error = option.release();
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      raise(e);
    } catch (const Interrupted&) {  // a compile stopped by a Ctrl-C: Python's exception is set
      if (PyErr_Occurred() == nullptr) PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
  // A compile asks Python every tenth of a second whether to stop (a Ctrl-C), on the thread
  // that holds the interpreter's lock only.
  set_interrupt_check([] { return PyGILState_Check() != 0 && PyErr_CheckSignals() != 0; });
  m.def("check", [](const std::string& path, const py::dict& k) { return summary(*checked_pipeline(path, budget(k))); });
  m.def("check_mujoco", [](const std::string& path, const py::dict& k) {
    const MujocoComparison c = check_against_mujoco(path, budget(k));
    py::dict d;
    d["largest_relative_difference"] = c.largest;
    d["acceleration"] = c.acceleration;
    d["state"] = Array({static_cast<py::ssize_t>(c.state.size())}, c.state.data());
    d["input"] = Array({static_cast<py::ssize_t>(c.input.size())}, c.input.data());
    d["text"] = c.text;
    return d;
  });
  m.def("derive", [](const std::string& path, const std::string& out_dir, const std::string& target,
                     const std::string& precision, const std::string& name, const py::dict& k) {
    DeriveArguments arguments;
    arguments.output_directory = out_dir;
    arguments.target = target;
    arguments.precision = precision;
    arguments.name = name;
    std::string written;
    py::dict s = summary(*derive_files(path, arguments, budget(k), written));
    s["written"] = written;
    return s;
  });
  define_law(m);
  m.def("compile", [](const std::string& path, const py::dict& k) { return new CompiledLawObject(path, budget(k)); });
  m.def("simulate", &simulate_law);
  m.def("sweep", &sweep_text);
  m.def("prepare_sweep", [](const std::string& path, const py::dict& k) { (void)PreparedSweep(sweep_arguments(path, k)); });
  m.def("merge", &merged_summary_json);
  m.def("tune", &tune_text);
}
