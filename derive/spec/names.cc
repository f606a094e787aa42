#include "spec/names.h"

#include <hofa/error.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace hofa {

std::string in_upper_case(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}
std::string in_lower_case(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// Why a coordinate or input name could be a name the derivation or the emitter forms (docs/spec.md
// "Names"), or empty. The emitter names a jet <name>_d<k> (s_x_d1 is x', r_x_d1 the reference's
// rate, uz1_u1_d2 u1'', alpha_u1_d2_per_u2 ...), so `_d` and a digit within a user's name would
// let two names meet (coordinates x and x_d1 both gave s_x_d1); the partition names its
// combinations z1, z2, ... and uz1, uz2, ... (a coordinate z1 beside one took its outputs' labels);
// and uz1_jets is the argument that holds u_z1's jets, which an input `jets` would shadow. The C
// header's index macros spell the names in capitals (X_D1 is x'), so the first two hold in either
// case.
std::string generated_name_clash(const std::string& name) {
  const std::string lower = in_lower_case(name);
  for (std::size_t at = lower.find("_d"); at != std::string::npos; at = lower.find("_d", at + 1)) {
    if (at + 2 < name.size() && std::isdigit(static_cast<unsigned char>(name[at + 2]))) {
      return "holds '" + name.substr(at, 3) + "', which the generated code writes for a derivative (x_d1 is x')";
    }
  }
  const std::size_t digits = lower.rfind("uz", 0) == 0 ? 2 : lower.rfind('z', 0) == 0 ? 1 : 0;
  if (digits > 0 && name.size() > digits &&
      std::all_of(name.begin() + static_cast<std::ptrdiff_t>(digits), name.end(),
                  [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return "is the name of a combination the partition forms (z1, z2, ... of coordinates, uz1, uz2, ... of inputs)";
  }
  if (name == "jets") return "would name its local uz1_jets, the generated code's argument of u_z1's jets";
  return "";
}

// Why a coordinate's or an input's index macro in the C header (<MODEL>_STATE_<NAME>, ...,
// docs/spec.md "Names") would be one of the header's sizes, or empty.
std::string c_macro_clash(const std::string& name, const std::string& what) {
  const std::string upper = in_upper_case(name);
  if (what == "coordinate" && (upper == "SIZE" || upper == "JETS")) {
    return "would make the C header's index macros <MODEL>_STATE_" + upper + " or <MODEL>_REFERENCE_" + upper +
           " one of its sizes";
  }
  if (what == "input" && upper == "MAP_SIZE") return "would make the C header's index macro <MODEL>_INPUT_MAP_SIZE one of its sizes";
  return "";
}

// Refuses a name of `names` that only the case tells from an earlier one: the C header's index
// macros spell them in capitals.
void refuse_names_alike_but_for_case(const std::vector<Text>& names, const std::string& what) {
  std::map<std::string, const Text*> seen;
  for (const Text& name : names) {
    const auto [earlier, fresh] = seen.emplace(in_upper_case(name.text), &name);
    if (fresh) continue;
    throw Error(name.where, what + " '" + name.text + "' differs from '" + earlier->second->text +
                                "' only in case, and the C header's index macros spell both " + earlier->first +
                                "; choose another name");
  }
}

std::string model_name_problem(const std::string& name) {
  if (name == "law_abi" || name == "plugin") {
    return "'" + name + "' is reserved (hofa's own law_abi.h, plugin.c and plugin.cc lie beside the model's files where its "
           "law is compiled); choose another name";
  }
  // In C the model's functions and arrays are <model>_<what>, and the generated locals
  // <stem>_<user name>: model s and coordinate guard made a local s_guard beside the call s_guard().
  static const std::set<std::string> stems = {"s", "p", "d", "r", "k", "u", "w", "l", "uz1", "uz2", "innovation", "alpha"};
  if (stems.count(name)) {
    return "'" + name + "' is reserved (generated C names its functions " + name + "_<function> and its locals " + name +
           "_<name>); choose another name";
  }
  if (name.size() > kMaxModelName) {
    return "has " + std::to_string(name.size()) + " characters, more than " + std::to_string(kMaxModelName) +
           " (the files named after it must fit a file name's 255)";
  }
  return "";
}

}  // namespace hofa
