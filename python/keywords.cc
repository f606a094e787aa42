// The arrays of law_abi.h and the keyword arguments of hofa._hofa (module.h).
#include <cstdio>
#include <limits>

#include "module.h"

namespace hofa::python {

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

Array argument(const py::handle& value, const std::vector<py::ssize_t>& shape, const char* name) {
  Array array = Array::ensure(value);
  if (!array) throw py::value_error(std::string(name) + " must be an array of numbers");
  const std::vector<py::ssize_t> got(array.shape(), array.shape() + array.ndim());
  if (got != shape) {
    throw py::value_error(std::string(name) + " must have shape " + shape_text(shape) + ", got " + shape_text(got));
  }
  return array;
}


std::vector<std::string> names(const char* const* list, int count) {
  std::vector<std::string> result;
  for (int i = 0; list != nullptr && i < count; ++i) result.emplace_back(list[i]);
  return result;
}

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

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

BudgetLimits budget(const py::dict& k) {
  const BudgetLimits defaults;
  const double seconds = k["time_limit"].is_none() ? defaults.seconds : real(k, "time_limit");
  const long long most = static_cast<long long>(BudgetLimits::kMaxNodes);
  const double nodes = static_cast<double>(k["size_limit"].is_none() ? static_cast<long long>(defaults.nodes)
                                                                      : whole<long long>(k, "size_limit", 1, most));
  return checked_limits(seconds, nodes);  // its message names the option as its keyword (raise())
}

GainOverrides gain_overrides(const py::dict& k) {
  GainOverrides gains;
  if (k.contains("bandwidth")) gains.bandwidth = assignments(k["bandwidth"], "bandwidth", true);
  if (k.contains("characteristic")) gains.characteristic = assignments(k["characteristic"], "characteristic", false);
  if (k.contains("shape")) gains.shape = assignments(k["shape"], "shape", false);
  return gains;
}

}  // namespace hofa::python
