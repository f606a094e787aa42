// The law's interface, described once: each emitted function's C++ signature, its plain-C
// wrapper and its field of `hofa_law_v1`, and the struct's data fields. From this one table
// come the generated header's signatures, its `law_v1()` (filled field by field) and the text
// of runtime/include/hofa/law/law_abi.h (a test checks that the committed file is this text).
#pragma once

#include <string>
#include <vector>

namespace hofa {

// An argument of an emitted function. An Eigen-typed one is `const T& name` in C++ and
// `const double* name` in C (mapped back by Eigen::Map); a scalar is the same in both.
struct LawArgument {
  std::string type;           // "State", "double", "const double*"
  std::string name;           // "state"
  bool eigen = false;
  std::string default_value;  // C++ only: "kDefaultGuardMargin"
  // C++ only: after guard_activations (an out-argument added to a function of the ABI, where an
  // older call's last pointer must not land)
  bool after_activations = false;
};

// An emitted function. A function that counts guard activations takes `int* guard_activations`
// last in C++ (but for the arguments after_activations); its C wrapper counts them and returns the count (or, where the function returns a
// scalar itself, passes the pointer on). An Eigen result is returned in C++ and written through
// the trailing `double* <result_name>` in C.
struct LawFunction {
  std::string name;  // of the C++ function and of the law_abi.h field
  std::string result;  // C++: an Eigen type of the header, or a scalar type ("long")
  bool eigen_result = true;
  std::string result_name;  // C: the output array
  std::vector<LawArgument> arguments;
  bool counts_activations = false;
  std::string abi_comment;  // law_abi.h, above the field; empty for none
  bool in_c_view = true;    // a field of hofa_law_v1

  // C++: "Input exact_law(const State& state, ...)"; [[maybe_unused]] on the arguments that
  // `body` does not name.
  [[nodiscard]] std::string cpp_signature(const std::string& body) const;
  // C: "int (*exact_law)(const double* state, ..., double* input)", its parameters wrapped to
  // `columns` where it starts at column `indent`.
  [[nodiscard]] std::string c_field(int columns = 1000, int indent = 0) const;
  // The lambda that fills the field in law_v1(): C arguments mapped onto the C++ function.
  [[nodiscard]] std::string c_wrapper() const;
  // The C target's function (`--target c`): "int planar_quadrotor_exact_law(const float* state,
  // ..., float* input)", the field's signature with `real` for double, named prefix + name.
  [[nodiscard]] std::string c_declaration(const std::string& prefix, const std::string& real) const;
  // Its parameters (and result) that `body` does not name (C has no [[maybe_unused]]: `(void)name;`).
  [[nodiscard]] std::vector<std::string> unused_c_parameters(const std::string& body) const;
};

// Whether `identifier` occurs in `code` as a whole identifier.
[[nodiscard]] bool mentions(const std::string& code, const std::string& identifier);

// The emitted functions that the C view holds, in the order of its fields.
[[nodiscard]] const std::vector<LawFunction>& law_functions();
[[nodiscard]] const LawFunction& law_function(const std::string& name);

// A data field of hofa_law_v1 and the header's constant that fills it.
struct LawDatum {
  std::string type;   // C
  std::string name;
  std::string value;  // C++ in the generated header
  bool needs_parameters = false;  // NULL in a law without parameters
  std::string comment;
  bool needs_observer = false;  // `absent` in a law without an observer
  std::string absent = "nullptr";
  bool spec_value = false;  // NULL in a law whose spec values come at run time (hofa sim's)
};
[[nodiscard]] const std::vector<LawDatum>& law_data();

// The version of the layout: a law built for another is refused by hofa::Law and rebuilt by
// `hofa sim`. 2 since `sampled_run`; 3 since the loop effects (hofa_loop_effects), plant_parts,
// saturated_law, input_map_at and singularity_names; 4 since the observer (observer_step,
// rejecting_law, disturbances, disturbance_names, observer_bandwidth) and the effects' estimator;
// 5 since sampled_lanes; 6 since the reference path (hofa_path); 7 since the envelope; 8 since
// the steady window; 9 since integral action (integral_action); 10 since allocated_law; 11 since
// its authority and the effects' allocation_samples.
constexpr int kLawAbiVersion = 12;

// runtime/include/hofa/law/law_abi.h.
[[nodiscard]] std::string law_abi_header();

// `<namespace>::law_v1()` and the C entry point, for a law whose header defines the functions
// named in `emitted` (the others stay NULL), has parameters, an observer and embedded spec
// values (kDefaultParameters, kDefaultGains) or not.
[[nodiscard]] std::string law_v1_definition(const std::string& ns, const std::vector<std::string>& emitted,
                                            bool has_parameters, bool has_observer, bool has_spec_values = true);

}  // namespace hofa
