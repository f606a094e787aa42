// hofa._hofa: the commands of the hofa CLI for Python (python/hofa/__init__.py wraps it). It runs
// the same code as the command line: check and derive (derive_command.h), the compiled law of
// `hofa sim` and its cache (law_cache.h), the runs of `hofa sim` (simulate_controllers) and the
// trials of `hofa sweep` (PreparedSweep), so that the numbers are the CLI's to the last digit.
#include <pybind11/stl.h>

#include <hofa/process.h>
#include <hofa/report.h>

#include <regex>
#include <string>
#include <vector>

#include "cli/derive_command.h"
#include "cli/mujoco_command.h"
#include "module.h"
#include "symbolic/canonical_order.h"

namespace hofa::python {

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

namespace {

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

}  // namespace
}  // namespace hofa::python

PYBIND11_MODULE(_hofa, m) {
  using namespace hofa;
  using namespace hofa::python;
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
  define_runs(m);
}
