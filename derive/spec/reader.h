// The spec's YAML reader (spec.cc and the sections read in files of their own, mission.cc and
// envelope.cc): a position on every message (yaml-cpp marks are 0-based). Internal to derive/spec.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "spec/expression_parser.h"
#include "spec/names.h"
#include "spec/spec.h"

namespace hofa {

class SpecReader {
 public:
  explicit SpecReader(std::string path) : path_(std::move(path)) {}

  SourceLocation at(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) return {path_, 0, 0};
    return {path_, mark.line + 1, mark.column + 1};
  }
  SourceLocation at(const YAML::Mark& mark) const { return {path_, mark.line + 1, mark.column + 1}; }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    throw Error(at(node), message);
  }

  // A scalar; for an expression the location points at its first character. A plain true or
  // false is a boolean to every YAML reader, not text.
  Text scalar(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a scalar");
    SourceLocation where = at(node);
    const std::string& tag = node.Tag();
    if (tag == "!") where = where.shifted(1);  // quoted: the text starts after the quote
    if (tag == "?" && boolean(node.Scalar())) {
      fail(node, "'" + node.Scalar() + "' is a boolean to YAML readers; quote it (\"" + node.Scalar() + "\") to mean the text");
    }
    return {node.Scalar(), where};
  }

  // A flag: a plain true or false (in YAML's three cases).
  bool flag(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar() || node.Tag() != "?" || !boolean(node.Scalar())) fail(node, what + " must be true or false");
    return node.Scalar()[0] == 't' || node.Scalar()[0] == 'T';
  }

  // A C++-safe identifier that is not one of the expression functions.
  Text identifier(const YAML::Node& node, const std::string& what) const {
    Text name = scalar(node, what);
    const std::string& s = name.text;
    bool valid = !s.empty() && (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_');
    for (char c : s) valid = valid && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!valid) throw Error(name.where, what + " '" + s + "' is not an identifier (letters, digits, '_')");
    if (is_reserved_function(s)) {
      throw Error(name.where, what + " '" + s + "' is the name of a function; choose another name");
    }
    return name;
  }

  // A scalar read whole by `convert` (std::stoi, std::stod), or an error naming `kind`.
  template <typename Convert>
  auto number(const YAML::Node& node, const std::string& what, const char* kind, Convert convert) const {
    const Text t = scalar(node, what);
    std::size_t used = 0;
    decltype(convert(t.text, &used)) value{};
    try {
      value = convert(t.text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != t.text.size()) throw Error(t.where, what + " must be " + kind + ", got '" + t.text + "'");
    return value;
  }
  int integer(const YAML::Node& node, const std::string& what) const {
    return number(node, what, "an integer", [](const std::string& s, std::size_t* used) { return std::stoi(s, used); });
  }
  double real(const YAML::Node& node, const std::string& what) const {
    return number(node, what, "a number", [](const std::string& s, std::size_t* used) { return std::stod(s, used); });
  }

  // A sequence of distinct identifiers, each a coordinate's or an input's (generated_name_clash).
  std::vector<Text> names(const YAML::Node& node, const std::string& what, std::set<std::string>& taken) const {
    if (!node.IsSequence()) fail(node, what + "s must be a list");
    if (node.size() == 0) fail(node, what + "s must not be empty");
    std::vector<Text> result;
    for (const YAML::Node& item : node) {
      Text name = identifier(item, what);
      for (const std::string& clash : {generated_name_clash(name.text), c_macro_clash(name.text, what)}) {
        if (!clash.empty()) throw Error(name.where, what + " '" + name.text + "' " + clash + "; choose another name");
      }
      if (!taken.insert(name.text).second) throw Error(name.where, "duplicate name '" + name.text + "'");
      result.push_back(std::move(name));
    }
    refuse_names_alike_but_for_case(result, what);
    return result;
  }

  std::vector<Text> expressions(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence()) fail(node, what + " must be a list");
    std::vector<Text> result;
    for (const YAML::Node& item : node) result.push_back(scalar(item, "an entry of " + what));
    return result;
  }

  // yaml-cpp keeps a map's repeated key and looks up its first value, where other readers (PyYAML)
  // take the last: a spec that says two things is refused, at the second.
  void refuse_repeated_keys(const YAML::Node& node) const {
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) refuse_repeated_keys(item);
    }
    if (!node.IsMap()) return;
    std::map<std::string, SourceLocation> first;  // key -> where it was first given
    for (const auto& entry : node) {
      if (entry.first.IsScalar()) {
        const auto [key, fresh] = first.emplace(entry.first.Scalar(), at(entry.first));
        if (!fresh) {
          fail(entry.first, "key '" + key->first + "' given twice (first at line " + std::to_string(key->second.line) +
                                ", column " + std::to_string(key->second.column) + ")");
        }
      }
      refuse_repeated_keys(entry.second);
    }
  }

  void only_keys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where) const {
    for (const auto& entry : map) {
      if (!entry.first.IsScalar()) fail(entry.first, "a key must be a plain name " + where);
      const std::string key = entry.first.Scalar();
      if (allowed.count(key) > 0) continue;
      const std::string closest = closest_name(key, {allowed.begin(), allowed.end()});
      fail(entry.first, "unknown key '" + key + "' " + where + (closest.empty() ? "" : "; did you mean '" + closest + "'?"));
    }
  }

  const YAML::Node& required(const YAML::Node& map, const char* key, const YAML::Node& owner) const {
    // yaml-cpp returns a fresh node from operator[]; keep it alive in the cache.
    cache_.push_back(map[key]);
    if (!cache_.back().IsDefined() || cache_.back().IsNull()) fail(owner, std::string("missing key '") + key + "'");
    return cache_.back();
  }

  Spec read(const std::string& source) const;

 private:
  static bool boolean(const std::string& s) {
    for (const char* word : {"true", "True", "TRUE", "false", "False", "FALSE"})
      if (s == word) return true;
    return false;
  }

  // The sections of read(), each checking its own shape.
  void read_parameters(const YAML::Node& root, std::set<std::string>& taken, Spec& spec) const;
  Spec::Manipulator read_manipulator(const YAML::Node& manipulator, const Spec& spec) const;
  std::vector<std::vector<Text>> matrix(const YAML::Node& node, std::size_t rows, std::size_t cols,
                                        const std::string& what) const;
  void read_dynamics(const YAML::Node& dynamics, Spec& spec) const;
  Spec::Partition read_partition(const YAML::Node& hofa) const;
  void read_control(const YAML::Node& control, Spec& spec) const;
  void read_simulation(const YAML::Node& root, Spec& spec) const;
  void read_units(const YAML::Node& root, Spec& spec) const;
  void read_limits(const YAML::Node& root, Spec& spec) const;
  Spec::Observer read_observer(const YAML::Node& observer, const Spec& spec) const;
  Spec::Mission read_mission(const YAML::Node& mission) const;  // mission.cc
  void read_envelope(const YAML::Node& root, Spec& spec) const;  // envelope.cc
  Spec::Mujoco read_mujoco(const YAML::Node& mujoco, const Spec& spec, std::set<std::string>& taken) const;
  Spec::Plant read_plant(const YAML::Node& plant, const Spec& spec, std::set<std::string>& taken) const;  // plant.cc
  // The optional map `key` of `parent`, name: expression, each name a new one (into `taken`);
  // `what` is the message for a value that is not a map.
  struct Names {
    const char* name;   // what an entry's name is, for messages ("a constant")
    const char* value;  // and its value ("a constant's value")
  };
  std::vector<Spec::Parameter> named_expressions(const YAML::Node& parent, const char* key, const std::string& what,
                                                 const Names& names, std::set<std::string>& taken) const;
  Text coordinate(const YAML::Node& node, const std::string& what, const Spec& spec) const;

  std::string path_;
  mutable std::vector<YAML::Node> cache_;
};

}  // namespace hofa
