// The spec's `mujoco` section resolved against its MJCF model (mujoco_command.h): the model
// loaded within its limits, its joints and actuators mapped, the mixer compiled.
#include <hofa/error.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/mujoco_command.h"
#include "codegen/emit_controller.h"
#include "model/observer.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"
#include "symbolic/compiled_expression.h"

namespace hofa {
namespace {

// A free joint's parts, in MujocoPlant's order (its position, then the ZYX Euler angles).
const std::array<std::string, MujocoPlant::kFreeParts> kPartNames{"x", "y", "z", "roll", "pitch", "yaw"};

// The model's names, for a message: "(slide_x, slide_z, pitch)", each printable.
std::string listed(const std::vector<std::string>& names) {
  std::vector<std::string> shown;
  for (const std::string& name : names) shown.push_back(printable(name));
  return "(" + join(shown, ", ") + ")";
}

// A name of the MJCF model (a joint's, an actuator's, its file's) for a message.
std::string quoted(const std::string& name) { return "'" + printable(name) + "'"; }

// A name of the model, or hofa::Error at `name` listing the model's.
int find_named(const std::vector<std::string>& names, const Text& name, const std::string& kind, const std::string& file) {
  const auto found = std::find(names.begin(), names.end(), name.text);
  if (found == names.end()) {
    throw Error(name.where, "'" + name.text + "' is not " + kind + " of " + file + " " + listed(names));
  }
  return static_cast<int>(found - names.begin());
}

// The mixer: each actuator's control as an expression of the state (q, q') and the inputs, at
// the parameters' and the constants' values, through the quantities, compiled for run time.
// Each quantity is a variable of those below it, evaluated once a call (so that a chain of
// quantities is as long as it is written, not its expansion). `affine`: whether every control is
// affine in the inputs through the quantities (c = M(q, q') u + m), as far as its expressions show.
MujocoPlant::Mixer mixer(const Pipeline& pipeline, const Spec::Mujoco& m, const std::vector<std::string>& actuators,
                         const std::string& file, bool& affine) {
  const Model& model = pipeline.model;
  Vocabulary vocabulary;
  std::vector<GiNaC::symbol> variables;  // the state, coordinates fastest, the inputs, then the quantities
  for (int k = 0; k < 2; ++k) {
    for (const std::vector<GiNaC::symbol>& q : model.q) variables.push_back(q[static_cast<std::size_t>(k)]);
  }
  for (std::size_t i = 0; i < model.coordinate_names.size(); ++i) {
    vocabulary.add(model.coordinate_names[i], {model.q[i][0], model.q[i][1]});
  }
  for (std::size_t j = 0; j < model.input_names.size(); ++j) {
    variables.push_back(model.u[j][0]);
    vocabulary.add(model.input_names[j], {model.u[j][0]});
  }
  for (const Parameter& p : model.parameters) vocabulary.add(p.name, {p.value});
  for (const Spec::Parameter& c : m.constants) {
    const double value = constant_at_spec_values(model, c.value, "a constant", "in a constant (constants may use the parameters)");
    if (!std::isfinite(value)) throw Error(c.value.where, "a constant must be a finite number");
    vocabulary.add(c.name.text, {GiNaC::numeric(value)});
  }
  vocabulary.context = "in a quantity (an expression of the state, inputs, parameters, constants and the quantities above it)";
  // Affine in the inputs, read off the expressions as written (a chain of quantities is not put
  // in, which could grow without bound): the symbols that depend on an input (the inputs, and the
  // quantities that read one), each affine or not; an expression is affine where each such symbol
  // it reads is, and its derivative in each is free of them all.
  std::vector<std::pair<GiNaC::symbol, bool>> live;
  for (const std::vector<GiNaC::symbol>& u : model.u) live.push_back({u[0], true});
  const auto reads_inputs = [&live](const GiNaC::ex& e, bool& linear) {
    bool reads = false;
    for (const auto& [v, affine_v] : live) {
      if (!e.has(v)) continue;
      reads = true;
      const GiNaC::ex slope = e.diff(v);
      linear = linear && affine_v && std::none_of(live.begin(), live.end(), [&](const auto& w) { return slope.has(w.first); });
    }
    return reads;
  };
  std::vector<std::shared_ptr<const CompiledExpression>> quantities;
  for (const Spec::Parameter& q : m.quantities) {
    const GiNaC::ex e = parse_expression(q.value.text, q.value.where, vocabulary);
    quantities.push_back(compiled_at(e, variables, q.value.where, "a quantity"));
    variables.push_back(GiNaC::symbol(q.name.text));
    bool linear = true;
    if (reads_inputs(e, linear)) live.push_back({variables.back(), linear});
    vocabulary.add(q.name.text, {variables.back()});
  }
  vocabulary.context = "in an actuator's control (an expression of the state, inputs, parameters, constants and quantities)";
  std::vector<std::shared_ptr<const CompiledExpression>> controls(actuators.size());
  for (const Spec::Mujoco::Actuator& a : m.actuators) {
    const int i = find_named(actuators, a.name, "an actuator", file);
    const GiNaC::ex e = parse_expression(a.control.text, a.control.where, vocabulary);
    controls[static_cast<std::size_t>(i)] = compiled_at(e, variables, a.control.where, "a control");
    (void)reads_inputs(e, affine);
  }
  for (std::size_t i = 0; i < actuators.size(); ++i) {
    if (!controls[i]) throw Error(m.actuators_where, "the actuator " + quoted(actuators[i]) + " of " + file + " has no control");
  }
  const std::size_t size = 2 * model.coordinate_names.size(), inputs = model.input_names.size();
  return [quantities, controls, size, inputs](const double* state, const double* u, double* ctrl) {
    thread_local std::vector<double> values;  // the call's scratch, allocated once
    values.resize(size + inputs + quantities.size());
    std::copy(state, state + size, values.begin());
    std::copy(u, u + inputs, values.begin() + static_cast<std::ptrdiff_t>(size));
    for (std::size_t i = 0; i < quantities.size(); ++i) values[size + inputs + i] = (*quantities[i])(values.data());
    for (std::size_t i = 0; i < controls.size(); ++i) ctrl[i] = (*controls[i])(values.data());
  };
}

// The spec's coordinate of a mapping, as the plant takes it: the joint, its part, sign and
// offset. Throws hofa::Error at the mapping where the joint's kind and the part disagree.
MujocoPlant::Coordinate coordinate(const Pipeline& pipeline, const MujocoPlant& plant, const Spec::Mujoco::Coordinate& c,
                                   int joint) {
  MujocoPlant::Coordinate result{joint, c.sign && c.sign->text == "-1" ? -1.0 : 1.0, 0.0, -1};
  switch (plant.kind(joint)) {
    case MujocoPlant::JointKind::kSlideOrHinge:
      if (c.part) throw Error(c.part->where, "'" + c.joint.text + "' is a slide or a hinge joint: it has no parts");
      break;
    case MujocoPlant::JointKind::kFree:
      if (!c.part) {
        throw Error(c.joint.where, "'" + c.joint.text + "' is a free joint: give the coordinate's part (x, y, z, roll, "
                                   "pitch or yaw)");
      }
      result.part = static_cast<int>(std::find(kPartNames.begin(), kPartNames.end(), c.part->text) - kPartNames.begin());
      if (result.part == MujocoPlant::kFreeParts) throw Error(c.part->where, "a free joint's part is x, y, z, roll, pitch or yaw");
      break;
    case MujocoPlant::JointKind::kBall:
      throw Error(c.joint.where, "'" + c.joint.text + "' is a ball joint (a coordinate is a slide's or a hinge's "
                                 "position, or a part of a free joint)");
  }
  if (c.offset) {
    result.offset = constant_at_spec_values(pipeline.model, *c.offset, "an offset", "in an offset (offsets may use the parameters)");
    if (!std::isfinite(result.offset)) throw Error(c.offset->where, "an offset must be a finite number");
  }
  return result;
}

}  // namespace

std::shared_ptr<MujocoPlant> mujoco_plant(const Pipeline& pipeline, const BudgetLimits& limits) {
  const Spec& spec = pipeline.spec;
  if (!spec.mujoco) throw Error({spec.path, 0, 0}, "--plant mujoco needs the spec's mujoco section (docs/spec.md)");
  const Spec::Mujoco& m = *spec.mujoco;
  if (pipeline.model.order != 2) {
    throw Error(m.where, "a MuJoCo plant is of order 2 (q'' from forces); this spec's order is " +
                             std::to_string(pipeline.model.order));
  }
  const std::filesystem::path file(m.model.text);
  if (file.is_absolute()) throw Error(m.model.where, "the model's file must be relative to the spec's directory");
  const std::filesystem::path path = std::filesystem::path(spec.path).parent_path() / file;
  std::error_code ignored;
  const std::string file_name = printable(m.model.text);
  if (!std::filesystem::is_regular_file(path, ignored)) {
    throw Error(m.model.where, "cannot open the MJCF model " + printable(path.string()));
  }
  std::shared_ptr<MujocoPlant> plant;
  try {
    MjcfLimits bounds;
    bounds.seconds = bounds.flight_seconds = limits.seconds;
    plant = std::make_shared<MujocoPlant>(path.string(), bounds);
  } catch (const Error& e) {
    throw Error(m.model.where, e.message());
  }
  if (!plant->warnings().empty()) std::cerr << "hofa: MuJoCo on " << file_name << ": " << printable(plant->warnings()) << "\n";
  if (const std::string what = plant->unsupported(); !what.empty()) {
    throw Error(m.model.where, file_name + " has " + printable(what) + ", which a spec's dynamics cannot have");
  }
  const std::vector<std::string> joints = plant->joints();
  std::vector<MujocoPlant::Coordinate> coordinates(pipeline.model.coordinate_names.size());
  std::vector<int> used(joints.size(), 0);  // the parts mapped of each joint, a bit each
  std::vector<SourceLocation> first(joints.size());  // each joint's first mapping
  for (const Spec::Mujoco::Coordinate& c : m.coordinates) {
    const int joint = find_named(joints, c.joint, "a joint", file_name);
    const MujocoPlant::Coordinate mapped = coordinate(pipeline, *plant, c, joint);
    int& bits = used[static_cast<std::size_t>(joint)];
    if (bits == 0) first[static_cast<std::size_t>(joint)] = c.joint.where;
    const int bit = 1 << std::max(mapped.part, 0);
    if ((bits & bit) != 0) {
      if (mapped.part < 0) throw Error(c.joint.where, "the joint '" + c.joint.text + "' is mapped twice");
      throw Error(c.part->where, "the part " + c.part->text + " of '" + c.joint.text + "' is mapped twice");
    }
    bits |= bit;
    const auto i = std::find(pipeline.model.coordinate_names.begin(), pipeline.model.coordinate_names.end(),
                             c.coordinate.text) - pipeline.model.coordinate_names.begin();
    coordinates[static_cast<std::size_t>(i)] = mapped;
  }
  constexpr int kAllParts = (1 << MujocoPlant::kFreeParts) - 1;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const MujocoPlant::JointKind kind = plant->kind(static_cast<int>(j));
    if (kind == MujocoPlant::JointKind::kFree && used[j] != 0 && used[j] != kAllParts) {
      std::vector<std::string> missing;
      for (int p = 0; p < MujocoPlant::kFreeParts; ++p) {
        if ((used[j] & (1 << p)) == 0) missing.push_back(kPartNames[static_cast<std::size_t>(p)]);
      }
      throw Error(first[j], "the free joint " + quoted(joints[j]) + " of " + file_name + " needs all six parts mapped (missing: " +
                                join(missing, ", ") + ")");
    }
    if (kind == MujocoPlant::JointKind::kBall) {
      throw Error(m.where, quoted(joints[j]) + " of " + file_name + " is a ball joint, which hofa does not map (a spec "
                           "names its angles: give the body hinges or a free joint)");
    }
  }
  if (plant->degrees_of_freedom() != static_cast<int>(coordinates.size())) {
    std::vector<std::string> unmapped;
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (used[j] == 0) unmapped.push_back(printable(joints[j]));
    throw Error(m.where, file_name + " has " + std::to_string(plant->degrees_of_freedom()) +
                             " degrees of freedom, the spec " + std::to_string(coordinates.size()) +
                             " coordinates (unmapped joints: " + join(unmapped, ", ") + ")");
  }
  bool affine = true;
  MujocoPlant::Mixer mix = mixer(pipeline, m, plant->actuators(), file_name, affine);
  plant->map(std::move(coordinates), std::move(mix), affine);
  return plant;
}

std::shared_ptr<const ActuatorRanges> actuator_ranges(const Pipeline& pipeline, std::shared_ptr<const MujocoPlant> plant,
                                                      std::string* why) {
  const Partition& partition = pipeline.derivation.partition;
  const std::vector<std::pair<double, double>> ranges = plant->control_ranges();
  const auto finite = [](const auto& r) { return std::isfinite(r.first) || std::isfinite(r.second); };
  if (std::none_of(ranges.begin(), ranges.end(), finite)) return nullptr;  // nothing to allocate within
  const std::size_t inputs = pipeline.model.input_names.size();
  std::string reason;
  if (!plant->affine()) reason = "the mixer is not linear in the inputs";
  if (reason.empty() && ranges.size() != inputs) {
    reason = std::to_string(ranges.size()) + " actuators for " + std::to_string(inputs) + " inputs";
  }
  if (reason.empty() && (partition.z1_count == 0 || partition.uz1_count == 0)) reason = "the partition has no z1 loop or no u_z1";
  if (!reason.empty()) {
    if (why != nullptr) *why = reason;
    return nullptr;
  }
  auto actuators = std::make_shared<ActuatorRanges>();
  actuators->mix = [plant](const double* state, const double* input, double* controls) { plant->mix(state, input, controls); };
  actuators->lower.resize(static_cast<Eigen::Index>(ranges.size()));
  actuators->upper.resize(static_cast<Eigen::Index>(ranges.size()));
  for (std::size_t a = 0; a < ranges.size(); ++a) {
    actuators->lower[static_cast<Eigen::Index>(a)] = ranges[a].first;
    actuators->upper[static_cast<Eigen::Index>(a)] = ranges[a].second;
  }
  return actuators;
}

void allocate_in_actuators(const Pipeline& pipeline, const std::shared_ptr<ExternalPlant>& plant, LoopSettings& settings,
                           bool say) {
  const std::shared_ptr<const MujocoPlant> mujoco = std::dynamic_pointer_cast<const MujocoPlant>(plant);
  if (mujoco != nullptr && settings.limiting == LoopSettings::Limiting::allocated && !settings.limited()) {
    std::string why;
    settings.actuators = actuator_ranges(pipeline, mujoco, &why);
    if (say && !why.empty()) std::cerr << "hofa: MuJoCo clamps the actuators' ranges behind the law (" << why << ")\n";
  }
}

std::string mjcf_digest(const MujocoPlant& plant) {
  std::string bytes;
  for (const std::string& file : plant.files()) {  // each a regular file of bounded size (check_mjcf_bundle)
    std::ifstream in(file, std::ios::binary);
    const std::string content{std::istreambuf_iterator<char>(in), {}};
    bytes += std::to_string(content.size()) + ':' + content;  // the contents alone: shards run from anywhere
  }
  return spec_digest(bytes);
}

void check_flight_steps(const Pipeline& pipeline, const MujocoPlant& plant, double rate, double duration) {
  const Spec::Mujoco& m = *pipeline.spec.mujoco;
  int steps = 0;
  try {
    steps = plant.steps_per_sample(1 / rate);
  } catch (const Error& e) {
    throw Error(m.model.where, e.message());
  }
  const double total = std::ceil(duration * rate - 1e-9) * steps;
  if (total > kMaxStepsPerFlight) {
    std::ostringstream text;
    text << "the MJCF model's timestep (" << plant.timestep() << " s) asks for " << total << " MuJoCo steps a run of "
         << duration << " s at " << rate << " Hz (" << steps << " a sample), more than " << kMaxStepsPerFlight
         << " (a larger timestep, or a lower --rate)";
    throw Error(m.model.where, text.str());
  }
}

}  // namespace hofa
