// YAML -> Spec, with a position on every message (yaml-cpp marks are 0-based).
#include "spec/spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "spec/expression_parser.h"
#include "spec/names.h"
#include "spec/reader.h"
#include "spec/yaml_rules.h"

namespace hofa {

Spec SpecReader::read(const std::string& source) const {
  if (!is_text(source)) throw Error({path_, 0, 0}, "not a text file");
  YAML::Node root;
  try {
    refuse_what_yaml_readers_read_apart(source, path_);
    root = YAML::Load(source);
  } catch (const YAML::ParserException& e) {
    throw Error(at(e.mark), "invalid YAML: " + e.msg);
  }
  if (root.IsNull() || !root.IsDefined()) throw Error({path_, 0, 0}, "empty spec");
  refuse_expressions_cut_at_commas(root, source, path_);
  refuse_repeated_keys(root);
  if (!root.IsMap()) fail(root, "a spec must be a map of keys (name, order, coordinates, ...)");
  only_keys(root, {"name", "order", "coordinates", "inputs", "parameters", "dynamics", "manipulator", "hofa", "control",
             "simulation", "units", "limits", "observer", "mujoco", "mission",
             "envelope", "plant"},
            "at the top level");

  Spec spec;
  spec.path = path_;
  spec.source = source;
  spec.name = identifier(required(root, "name", root), "the model name");
  if (const std::string problem = model_name_problem(spec.name.text); !problem.empty()) {
    throw Error(spec.name.where, "the model name " + problem);
  }
  const YAML::Node& order = required(root, "order", root);
  spec.order = integer(order, "order");
  spec.order_where = at(order);
  if (spec.order < 1 || spec.order > 4) fail(order, "order must be between 1 and 4, got " + std::to_string(spec.order));

  std::set<std::string> taken;
  spec.coordinates = names(required(root, "coordinates", root), "coordinate", taken);
  spec.inputs = names(required(root, "inputs", root), "input", taken);
  if (spec.coordinates.size() > 16) fail(root["coordinates"], "at most 16 coordinates are supported");
  read_parameters(root, taken, spec);
  if (const YAML::Node manipulator = root["manipulator"]; manipulator && !manipulator.IsNull()) {
    if (root["dynamics"]) fail(root["dynamics"], "give either dynamics or manipulator, not both");
    spec.manipulator = read_manipulator(manipulator, spec);
  } else {
    read_dynamics(required(root, "dynamics", root), spec);
  }
  if (const YAML::Node hofa = root["hofa"]; hofa && !hofa.IsNull()) spec.partition = read_partition(hofa);
  read_control(required(root, "control", root), spec);
  if (const YAML::Node mission = root["mission"]; mission && !mission.IsNull()) spec.mission = read_mission(mission);
  read_simulation(root, spec);
  read_units(root, spec);
  read_limits(root, spec);
  read_envelope(root, spec);
  if (const YAML::Node observer = root["observer"]; observer && !observer.IsNull()) {
    spec.observer = read_observer(observer, spec);
  }
  if (const YAML::Node mujoco = root["mujoco"]; mujoco && !mujoco.IsNull()) spec.mujoco = read_mujoco(mujoco, spec, taken);
  if (const YAML::Node plant = root["plant"]; plant && !plant.IsNull()) spec.plant = read_plant(plant, spec, taken);
  return spec;
}

std::vector<Spec::Parameter> SpecReader::named_expressions(const YAML::Node& parent, const char* key, const std::string& what,
                                                      const Names& names, std::set<std::string>& taken) const {
  std::vector<Spec::Parameter> result;
  if (const YAML::Node map = parent[key]; map && !map.IsNull()) {
    if (!map.IsMap()) fail(map, what);
    for (const auto& entry : map) {
      Text name = identifier(entry.first, names.name);
      if (!taken.insert(name.text).second) throw Error(name.where, "duplicate name '" + name.text + "'");
      result.push_back({std::move(name), scalar(entry.second, names.value)});
    }
  }
  return result;
}

void SpecReader::read_parameters(const YAML::Node& root, std::set<std::string>& taken, Spec& spec) const {
  spec.parameters = named_expressions(root, "parameters", "parameters must be a map of name: value",
                                      {"parameter", "a parameter value"}, taken);
  std::vector<Text> names;
  for (const Spec::Parameter& p : spec.parameters) names.push_back(p.name);
  refuse_names_alike_but_for_case(names, "parameter");
}

Spec::Manipulator SpecReader::read_manipulator(const YAML::Node& manipulator, const Spec& spec) const {
  if (spec.order != 2) fail(manipulator, "the manipulator form needs order 2");
  if (!manipulator.IsMap()) fail(manipulator, "manipulator must be a map with mass_matrix, bias, input_matrix");
  only_keys(manipulator, {"mass_matrix", "bias", "input_matrix"}, "in manipulator");
  Spec::Manipulator m;
  m.where = at(manipulator);
  const std::size_t n = spec.coordinates.size(), r = spec.inputs.size();
  m.mass_matrix = matrix(required(manipulator, "mass_matrix", manipulator), n, n, "mass_matrix");
  const YAML::Node& bias = required(manipulator, "bias", manipulator);
  if (!bias.IsSequence() || bias.size() != n) fail(bias, "bias must be a list of " + std::to_string(n) + " entries");
  m.bias = expressions(bias, "bias");
  if (manipulator["input_matrix"]) {
    m.input_matrix = matrix(manipulator["input_matrix"], n, r, "input_matrix");
  } else if (r != n) {
    fail(manipulator, "input_matrix is required when there are fewer inputs than coordinates");
  }
  return m;
}

std::vector<std::vector<Text>> SpecReader::matrix(const YAML::Node& node, std::size_t rows, std::size_t cols,
                                              const std::string& what) const {
  if (!node.IsSequence() || node.size() != rows) fail(node, what + " must be a list of " + std::to_string(rows) + " rows");
  std::vector<std::vector<Text>> result;
  for (const YAML::Node& row : node) {
    if (!row.IsSequence() || row.size() != cols) {
      fail(row, "each row of " + what + " must have " + std::to_string(cols) + " entries");
    }
    result.push_back(expressions(row, what));
  }
  return result;
}

void SpecReader::read_dynamics(const YAML::Node& dynamics, Spec& spec) const {
  if (!dynamics.IsMap()) fail(dynamics, "dynamics must be a map of coordinate: expression");
  for (const auto& entry : dynamics) {
    Text coordinate = scalar(entry.first, "a dynamics key");
    spec.dynamics.push_back({std::move(coordinate), scalar(entry.second, "a dynamics expression")});
  }
}

Spec::Partition SpecReader::read_partition(const YAML::Node& hofa) const {
  if (!hofa.IsMap()) fail(hofa, "hofa must be a map with z1, z2, uz1, uz2");
  only_keys(hofa, {"z1", "z2", "uz1", "uz2"}, "in hofa");
  Spec::Partition partition;
  partition.where = at(hofa);
  partition.z1 = expressions(required(hofa, "z1", hofa), "z1");
  partition.z2 = expressions(required(hofa, "z2", hofa), "z2");
  partition.uz1 = hofa["uz1"] ? expressions(hofa["uz1"], "uz1") : std::vector<Text>{};
  partition.uz2 = expressions(required(hofa, "uz2", hofa), "uz2");
  return partition;
}

void SpecReader::read_control(const YAML::Node& control, Spec& spec) const {
  if (!control.IsMap()) fail(control, "control must be a map of output: {characteristic or bandwidth, transfer, reference, integral}");
  spec.control_where = at(control);
  for (const auto& entry : control) {
    Spec::Control c;
    c.output = scalar(entry.first, "a controlled output");
    const YAML::Node& design = entry.second;
    if (!design.IsMap()) fail(design, "the design of '" + c.output.text + "' must be a map");
    only_keys(design, {"characteristic", "bandwidth", "shape", "transfer", "reference", "integral"},
              "in the design of '" + c.output.text + "'");
    if (design["characteristic"] && design["bandwidth"]) {
      fail(design["bandwidth"], "the design of '" + c.output.text + "' gives a characteristic and a bandwidth; give one");
    }
    if (design["shape"] && !design["bandwidth"]) fail(design["shape"], "a shape needs a bandwidth beside it");
    if (design["bandwidth"]) {
      c.bandwidth = scalar(design["bandwidth"], "bandwidth");
      c.characteristic = {"", c.bandwidth->where};
      if (const double w = real(design["bandwidth"], "bandwidth"); !(w > 0) || !std::isfinite(w)) {
        fail(design["bandwidth"], "bandwidth must be a positive number (rad/s), got '" + c.bandwidth->text + "'");
      }
      if (design["shape"]) c.shape = scalar(design["shape"], "shape");  // its name checked by model/shapes.h
    } else {
      if (!design["characteristic"] || design["characteristic"].IsNull()) {
        fail(entry.first, "missing key 'characteristic' (or 'bandwidth')");
      }
      c.characteristic = scalar(design["characteristic"], "characteristic");
    }
    if (design["transfer"]) c.transfer = scalar(design["transfer"], "transfer");
    if (design["integral"] && flag(design["integral"], "integral")) c.integral = at(design["integral"]);
    if (const YAML::Node reference = design["reference"]; reference && reference.IsMap()) {
      only_keys(reference, {"csv", "column"}, "in the reference of '" + c.output.text + "'");
      c.csv = {at(reference), scalar(required(reference, "csv", reference), "csv"),
               scalar(required(reference, "column", reference), "column")};
    } else if (reference) {
      c.reference = scalar(reference, "reference");
    }
    spec.control.push_back(std::move(c));
  }

}

void SpecReader::read_simulation(const YAML::Node& root, Spec& spec) const {
  if (const YAML::Node simulation = root["simulation"]; simulation && !simulation.IsNull()) {
    if (!simulation.IsMap()) fail(simulation, "simulation must be a map");
    only_keys(simulation, {"duration", "initial"}, "in simulation");
    if (simulation["duration"]) {
      spec.simulation.duration = real(simulation["duration"], "duration");
      if (!(*spec.simulation.duration > 0)) fail(simulation["duration"], "duration must be positive");
    }
    if (const YAML::Node initial = simulation["initial"]; initial && !initial.IsNull()) {
      if (!initial.IsMap()) fail(initial, "initial must be a map of coordinate jet: value");
      for (const auto& entry : initial) {
        spec.simulation.initial.push_back({scalar(entry.first, "an initial key"), scalar(entry.second, "an initial value")});
      }
    }
  }
}

void SpecReader::read_units(const YAML::Node& root, Spec& spec) const {
  if (const YAML::Node units = root["units"]; units && !units.IsNull()) {
    if (!units.IsMap()) fail(units, "units must be a map of name: unit");
    for (const auto& entry : units) {
      const Text unit = scalar(entry.second, "a unit");
      // A unit is a plot label (gnuplot, SECURITY.md): short printable text, one line.
      // No apostrophe: gnuplot 5.4 does not read '' inside a single-quoted string reliably.
      const bool printable = std::all_of(unit.text.begin(), unit.text.end(), [](char c) {
        return static_cast<unsigned char>(c) >= 0x20 && c != 0x7f && c != '\'';
      });
      if (!printable || unit.text.size() > 32) {
        throw Error(unit.where, "a unit must be printable text of at most 32 characters on one line, without '");
      }
      spec.units.emplace_back(scalar(entry.first, "a units key").text, unit.text);
    }
  }
}

void SpecReader::read_limits(const YAML::Node& root, Spec& spec) const {
  if (const YAML::Node limits = root["limits"]; limits && !limits.IsNull()) {
    if (!limits.IsMap()) fail(limits, "limits must be a map of input: [lower, upper]");
    for (const auto& entry : limits) {
      Text input = scalar(entry.first, "a limits key");
      if (std::none_of(spec.inputs.begin(), spec.inputs.end(), [&](const Text& u) { return u.text == input.text; })) {
        std::string inputs;
        for (const Text& u : spec.inputs) inputs += (inputs.empty() ? "" : ", ") + u.text;
        throw Error(input.where, "'" + input.text + "' is not an input (" + inputs + ")");
      }
      if (!entry.second.IsSequence() || entry.second.size() != 2) {
        fail(entry.second, "the limits of '" + input.text + "' must be [lower, upper]");
      }
      spec.limits.push_back({std::move(input), scalar(entry.second[0], "a lower limit"),
                             scalar(entry.second[1], "an upper limit")});
    }
  }
}

// The observer's shape: a bandwidth for every coordinate or a map of them, each coordinate once;
// disturbances a list of distinct coordinates. Values are checked where the model is built.
Spec::Observer SpecReader::read_observer(const YAML::Node& observer, const Spec& spec) const {
  if (!observer.IsMap()) fail(observer, "observer must be a map with bandwidth and disturbances");
  only_keys(observer, {"bandwidth", "disturbances", "derivatives"}, "in observer");
  Spec::Observer result;
  result.where = at(observer);
  const auto coordinate = [&](const YAML::Node& node, const std::string& what) { return this->coordinate(node, what, spec); };
  const YAML::Node& bandwidth = required(observer, "bandwidth", observer);
  if (bandwidth.IsMap()) {
    std::set<std::string> seen;
    for (const auto& entry : bandwidth) {
      Text name = coordinate(entry.first, "a bandwidth key");
      seen.insert(name.text);
      result.bandwidths.push_back({std::move(name), scalar(entry.second, "a bandwidth")});
    }
    for (const Text& q : spec.coordinates) {
      if (seen.count(q.text) == 0) fail(bandwidth, "the observer's bandwidth of '" + q.text + "' is missing");
    }
  } else {
    result.bandwidth = scalar(bandwidth, "the observer's bandwidth");
  }
  if (const YAML::Node disturbances = observer["disturbances"]; disturbances && !disturbances.IsNull()) {
    if (!disturbances.IsSequence()) fail(disturbances, "disturbances must be a list of coordinates");
    std::set<std::string> seen;
    for (const YAML::Node& item : disturbances) {
      Text name = coordinate(item, "a disturbance");
      if (!seen.insert(name.text).second) throw Error(name.where, "duplicate disturbance '" + name.text + "'");
      result.disturbances.push_back(std::move(name));
    }
  }
  if (const YAML::Node derivatives = observer["derivatives"]; derivatives && !derivatives.IsNull()) {
    (void)integer(derivatives, "derivatives");
    result.derivatives = scalar(derivatives, "derivatives");
  }
  return result;
}


Text SpecReader::coordinate(const YAML::Node& node, const std::string& what, const Spec& spec) const {
  Text name = scalar(node, what);
  if (std::none_of(spec.coordinates.begin(), spec.coordinates.end(), [&](const Text& q) { return q.text == name.text; })) {
    std::string coordinates;
    for (const Text& q : spec.coordinates) coordinates += (coordinates.empty() ? "" : ", ") + q.text;
    throw Error(name.where, "'" + name.text + "' is not a coordinate (" + coordinates + ")");
  }
  return name;
}

// The MJCF mapping's shape: the model's file, every coordinate once (a joint's name, or a map
// with joint, sign and offset), the actuators' controls, and constants that take no other name.
// Joint and actuator names are checked against the model where it is loaded.
Spec::Mujoco SpecReader::read_mujoco(const YAML::Node& mujoco, const Spec& spec, std::set<std::string>& taken) const {
  if (!mujoco.IsMap()) fail(mujoco, "mujoco must be a map with model, coordinates and actuators");
  only_keys(mujoco, {"model", "coordinates", "actuators", "constants", "quantities"}, "in mujoco");
  Spec::Mujoco result;
  result.where = at(mujoco);
  result.model = scalar(required(mujoco, "model", mujoco), "the MJCF model's file");
  const YAML::Node& coordinates = required(mujoco, "coordinates", mujoco);
  if (!coordinates.IsMap()) fail(coordinates, "mujoco coordinates must be a map of coordinate: joint");
  std::set<std::string> seen;
  for (const auto& entry : coordinates) {
    Spec::Mujoco::Coordinate c;
    c.coordinate = coordinate(entry.first, "a mujoco coordinate", spec);
    seen.insert(c.coordinate.text);
    if (entry.second.IsMap()) {
      only_keys(entry.second, {"joint", "part", "sign", "offset"}, "in the mujoco coordinate '" + c.coordinate.text + "'");
      c.joint = scalar(required(entry.second, "joint", entry.first), "a joint name");
      if (entry.second["part"]) c.part = scalar(entry.second["part"], "a free joint's part");
      if (entry.second["sign"]) {
        c.sign = scalar(entry.second["sign"], "a sign");
        if (c.sign->text != "1" && c.sign->text != "-1" && c.sign->text != "+1") fail(entry.second["sign"], "a sign is 1 or -1");
      }
      if (entry.second["offset"]) c.offset = scalar(entry.second["offset"], "an offset");
    } else {
      c.joint = scalar(entry.second, "a joint name");
    }
    result.coordinates.push_back(std::move(c));
  }
  for (const Text& q : spec.coordinates) {
    if (seen.count(q.text) == 0) fail(coordinates, "the mujoco joint of '" + q.text + "' is missing");
  }
  const YAML::Node& actuators = required(mujoco, "actuators", mujoco);
  if (!actuators.IsMap()) fail(actuators, "mujoco actuators must be a map of actuator: control expression");
  result.actuators_where = at(actuators);
  for (const auto& entry : actuators) {
    Text name = scalar(entry.first, "an actuator name");
    result.actuators.push_back({std::move(name), scalar(entry.second, "an actuator's control")});
  }
  result.constants = named_expressions(mujoco, "constants", "mujoco constants must be a map of name: value",
                                       {"a constant", "a constant's value"}, taken);
  result.quantities = named_expressions(mujoco, "quantities", "mujoco quantities must be a map of name: expression",
                                        {"a quantity", "a quantity's expression"}, taken);
  return result;
}

Spec parse_spec(const std::string& source, const std::string& path) {
  try {
    return SpecReader(path).read(source);
  } catch (const YAML::Exception& e) {  // a shape yaml-cpp could not convert: still the spec's fault
    throw Error(e.mark.is_null() ? SourceLocation{path, 0, 0} : SourceLocation{path, e.mark.line + 1, e.mark.column + 1},
                "invalid YAML: " + e.msg);
  }
}

Spec read_spec(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error({path, 0, 0}, "cannot open spec file");
  // A spec is a page of text; a larger file (a sparse file, /dev/zero) is refused unread.
  constexpr std::size_t kMaxBytes = 1 << 20;
  std::string bytes;
  char chunk[4096];
  while (file.read(chunk, sizeof chunk) || file.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(file.gcount()));
    if (bytes.size() > kMaxBytes) throw Error({path, 0, 0}, "the spec is larger than 1 MiB");
  }
  return parse_spec(bytes, path);
}

}  // namespace hofa
