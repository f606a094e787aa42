// The names a spec gives against the names the generated code forms from them (docs/spec.md
// "Names"): a jet's <name>_d<k>, the partition's z1, uz1, ..., the C header's index macros in
// capitals, the files and C functions named after the model.
#pragma once

#include <string>
#include <vector>

#include "spec/spec.h"

namespace hofa {

[[nodiscard]] std::string in_upper_case(std::string text);
[[nodiscard]] std::string in_lower_case(std::string text);

// Why a coordinate or input name could be a name the derivation or the emitter forms, or empty.
[[nodiscard]] std::string generated_name_clash(const std::string& name);

// Why a coordinate's (what: "coordinate") or an input's ("input") index macro in the C header
// would be one of the header's sizes, or empty.
[[nodiscard]] std::string c_macro_clash(const std::string& name, const std::string& what);

// Refuses a name of `names` that only the case tells from an earlier one (hofa::Error at it).
void refuse_names_alike_but_for_case(const std::vector<Text>& names, const std::string& what);

}  // namespace hofa
