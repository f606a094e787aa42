// The shape of the spec's `plant:` section (docs/spec.md "The flown plant"); its expressions are given
// their meaning where the plant is flown (cli/flown_plant.h).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <set>

#include "spec/reader.h"

namespace hofa {

Spec::Plant SpecReader::read_plant(const YAML::Node& plant, const Spec& spec, std::set<std::string>& taken) const {
  if (!plant.IsMap()) fail(plant, "plant must be a map with dynamics, states, initial, parameters and lag");
  only_keys(plant, {"dynamics", "states", "initial", "parameters", "lag"}, "in plant");
  Spec::Plant result;
  result.where = at(plant);
  result.parameters = named_expressions(plant, "parameters", "plant parameters must be a map of name: value",
                                        {"a plant parameter", "a plant parameter's value"}, taken);
  result.states = named_expressions(plant, "states", "plant states must be a map of name: derivative",
                                    {"a plant state", "a plant state's derivative"}, taken);
  for (const std::vector<Spec::Parameter>* named : {&result.parameters, &result.states}) {
    for (const Spec::Parameter& p : *named) {
      if (p.name.text == "t")
        throw Error(p.name.where, "'t' is the time in a plant's expressions; choose another name");
    }
  }
  // A map of NAME: expression whose names are among `known` ("a state of plant states"), each once.
  const auto entries = [&](const char* key, const std::string& what, const std::vector<Text>& known,
                           const std::string& kind) {
    std::vector<Spec::Parameter> read;
    const YAML::Node map = plant[key];
    if (!map || map.IsNull()) return read;
    if (!map.IsMap()) fail(map, "plant " + std::string(key) + " must be a map of " + what + ": expression");
    for (const auto& entry : map) {
      Text name = scalar(entry.first, "a plant " + std::string(key) + " key");
      if (std::none_of(known.begin(), known.end(), [&](const Text& k) { return k.text == name.text; })) {
        std::string names;
        for (const Text& k : known) names += (names.empty() ? "" : ", ") + k.text;
        throw Error(name.where, "'" + name.text + "' is not " + kind + " (" + (names.empty() ? "none" : names) + ")");
      }
      if (std::any_of(read.begin(), read.end(), [&](const Spec::Parameter& p) { return p.name.text == name.text; })) {
        throw Error(name.where, "'" + name.text + "' is given twice in plant " + key);
      }
      read.push_back({std::move(name), scalar(entry.second, "a plant " + std::string(key) + " expression")});
    }
    return read;
  };
  std::vector<Text> states;
  for (const Spec::Parameter& state : result.states) states.push_back(state.name);
  result.initial = entries("initial", "state", states, "a state of plant states");
  for (Spec::Parameter& d : entries("dynamics", "coordinate", spec.coordinates, "a coordinate")) {
    result.dynamics.push_back({std::move(d.name), std::move(d.value)});
  }
  result.lag = entries("lag", "input", spec.inputs, "an input");
  return result;
}

}  // namespace hofa
