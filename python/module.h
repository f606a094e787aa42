// What the files of hofa._hofa share (python/bindings.cc defines the module): the arrays of
// law_abi.h, a law compiled by `hofa sim`'s cache, and the keyword arguments read as the CLI's
// options.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <hofa/error.h>
#include <hofa/law.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cli/gain_overrides.h"
#include "cli/law_cache.h"
#include "cli/sim_command.h"
#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa::python {

namespace py = pybind11;

// Arrays in the storage order of law_abi.h (column-major), float64, converted from anything numpy takes.
using Array = py::array_t<double, py::array::f_style | py::array::forcecast>;

// "(2, 3)", "(4,)": a shape as numpy writes it.
std::string shape_text(const std::vector<py::ssize_t>& shape);
// `value` as an array of exactly `shape`, or ValueError naming the argument and both shapes.
Array argument(const py::handle& value, const std::vector<py::ssize_t>& shape, const char* name);
inline Array output(const std::vector<py::ssize_t>& shape) { return Array(shape); }
std::vector<std::string> names(const char* const* list, int count);
// A number for a command-line condition, to the last bit ("%.17g").
std::string exact(double value);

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
    return argument(value, {c().outputs, law().reference_columns()}, "reference");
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

// A keyword's value of the type it needs, or hofa::Error naming it (OptionError): a number (a
// Python or numpy one, not a bool or text), a whole number within a range, a bool, a text.
double real(const py::dict& k, const char* key);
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
std::uint64_t seed(const py::dict& k);
bool flag(const py::dict& k, const char* key);
std::string text(const py::handle& value, const std::string& what);
// A dict of name: number (or name: text), as the CLI's NAME=VALUE options.
std::vector<std::string> assignments(const py::handle& value, const char* key, bool numbers);
// The derivation's budget: time_limit seconds and size_limit nodes (the CLI's --time-limit and
// --size-limit; None: the defaults).
BudgetLimits budget(const py::dict& k);
// bandwidth=, characteristic= and shape=, dicts by output: --bandwidth, --characteristic, --shape.
GainOverrides gain_overrides(const py::dict& k);

// The derivation summary of `hofa check` as a dict: the same facts, as data (bindings.cc).
py::dict summary(const Pipeline& pipeline);
// The law functions, each `name(arrays..., parameters=None, gains=None, margin=...)` (law_functions.cc).
void define_law(py::module_& m);
// compile, simulate, sweep, prepare_sweep, merge and tune (runs.cc).
void define_runs(py::module_& m);

}  // namespace hofa::python
