#include "codegen/law_interface.h"

#include <cctype>
#include <sstream>
#include <stdexcept>

#include "symbolic/code_block.h"

namespace hofa {
namespace {

LawArgument eigen(const std::string& type, const std::string& name) { return {type, name, true, ""}; }
LawArgument scalar(const std::string& type, const std::string& name, const std::string& default_value = "") {
  return {type, name, false, default_value};
}

const LawArgument kState = eigen("State", "state");
const LawArgument kReference = eigen("ReferenceJets", "reference");
const LawArgument kParameters = eigen("Parameters", "parameters");
const LawArgument kGains = eigen("Gains", "gains");
const LawArgument kUz1Jets = eigen("Uz1Jets", "uz1_jets");
const LawArgument kMargin = scalar("double", "margin", "kDefaultGuardMargin");

bool identifier_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

std::string c_type(const LawArgument& a) { return a.eigen ? "const double*" : a.type; }

std::vector<LawFunction> describe() {
  return {
      {"plant", "State", true, "state_derivative", {kState, eigen("Input", "input"), kParameters}, false,
       "ds/dt of the plant, eq. (2)"},
      {"exact_law", "Input", true, "input", {kState, kReference, kParameters, kGains, kMargin}, true,
       "u of the exact law (docs/design.md §2); reference: outputs x reference_jets"},
      {"leftover_law", "Uz1", true, "uz1", {kState, kReference, kParameters, kGains, kMargin}, true,
       "u_z1 = alpha, eq. (41); NULL without u_z1"},
      {"paper_law", "Uz2", true, "uz2", {kState, kUz1Jets, kReference, kParameters, kGains, kMargin}, true,
       "u_z2 of eq. (33) from given u_z1 jets (uz1 x (order + 1)); NULL without z1"},
      {"reference_jets", "ReferenceJets", true, "reference", {scalar("double", "t")}, false,
       "r(o, k) = r_o^(k)(t), outputs x reference_jets"},
      {"output_jets", "OutputJets", true, "jets", {kState, kReference, kParameters, kGains, kMargin}, true,
       "y_o^(0~d_o-1) per output along the exact closed loop"},
      {"singularity_measures", "Singularities", true, "measures", {kState, kReference, kParameters, kGains, kMargin},
       false, "the divisors the laws guard (Remark 3)"},
      {"sampled_run", "long", false, "",
       {eigen("State", "initial_state"), kParameters, kGains, scalar("double", "margin"), scalar("long", "samples"),
        scalar("double", "h"), scalar("double", "limit"), scalar("const double*", "linear_step"),
        scalar("double*", "linear_state"), scalar("double*", "states"), scalar("double*", "inputs"),
        scalar("double*", "references"), scalar("double*", "linear_outputs")},
       true,
       "The sampled closed loop under the exact law, fused (detail::sampled_loop at the law's sizes):\n"
       "samples + 1 instants t_k = k h; rows k of the column-major (samples + 1)-row arrays states,\n"
       "inputs, references (r_o) and linear_outputs (y_o of the linear loops, advanced from\n"
       "linear_state by linear_step: per output, the d_o x (d_o + 4) row-major [e^(A h), input gain]\n"
       "of LinearClosedLoop). Returns the first k whose state exceeds limit, else samples + 1."},
      // The paper form and the loop it leaves implicit: C++ only.
      {"psi", "Z1", true, "", {kState, kUz1Jets, kParameters}, false, "", false},
      {"zeta", "Zeta", true, "", {kState, kUz1Jets, kParameters}, false, "", false},
      {"closed_loop_uz1_jets", "Uz1Jets", true, "",
       {kState, kReference, eigen("Uz2", "uz2"), kParameters, kGains, kMargin}, true, "", false},
  };
}

}  // namespace

bool mentions(const std::string& code, const std::string& identifier) {
  for (std::size_t at = code.find(identifier); at != std::string::npos; at = code.find(identifier, at + 1)) {
    const std::size_t end = at + identifier.size();
    if ((at == 0 || !identifier_char(code[at - 1])) && (end == code.size() || !identifier_char(code[end]))) return true;
  }
  return false;
}

std::string LawFunction::cpp_signature(const std::string& body) const {
  std::vector<std::string> parts;
  for (const LawArgument& a : arguments) {
    std::string text = mentions(body, a.name) ? "" : "[[maybe_unused]] ";
    text += a.eigen ? "const " + a.type + "& " + a.name : a.type + " " + a.name;
    if (!a.default_value.empty()) text += " = " + a.default_value;
    parts.push_back(text);
  }
  if (counts_activations) {
    parts.push_back(std::string(mentions(body, "guard_activations") ? "" : "[[maybe_unused]] ") +
                    "int* guard_activations = nullptr");
  }
  return result + " " + name + "(" + join(parts, ", ") + ")";
}

std::string LawFunction::c_field(int columns, int indent) const {
  std::vector<std::string> parts;
  for (const LawArgument& a : arguments) parts.push_back(c_type(a) + " " + a.name);
  if (counts_activations && !eigen_result) parts.push_back("int* guard_activations");
  if (eigen_result) parts.push_back("double* " + result_name);
  const std::string returns = eigen_result ? (counts_activations ? "int" : "void") : result;
  // One line, or the parameters aligned under the first where that is wider than `columns`.
  std::string text = returns + " (*" + name + ")(";
  const std::size_t align = text.size();
  std::size_t line = indent + text.size();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string part = parts[i] + (i + 1 < parts.size() ? "," : ")");
    if (i > 0 && line + 1 + part.size() > static_cast<std::size_t>(columns)) {
      text += "\n" + std::string(indent + align, ' ');
      line = indent + align;
    } else if (i > 0) {
      text += " ";
      ++line;
    }
    text += part;
    line += part.size();
  }
  return text;
}

std::string LawFunction::c_wrapper() const {
  std::vector<std::string> parameters, calls;
  for (const LawArgument& a : arguments) {
    parameters.push_back(c_type(a) + " " + a.name);
    calls.push_back(a.eigen ? "Eigen::Map<const " + a.type + ">(" + a.name + ")" : a.name);
  }
  if (counts_activations && !eigen_result) parameters.push_back("int* guard_activations");
  if (counts_activations) calls.push_back(eigen_result ? "&activations" : "guard_activations");
  if (eigen_result) parameters.push_back("double* " + result_name);
  const std::string call = name + "(" + join(calls, ", ") + ")";
  std::ostringstream out;
  out << "[](" << join(parameters, ", ") << ") {\n";
  if (!eigen_result) {
    out << "      return " << call << ";\n";
  } else {
    if (counts_activations) out << "      int activations = 0;\n";
    out << "      Eigen::Map<" << result << "> result(" << result_name << ");\n"
        << "      result = " << call << ";\n";
    if (counts_activations) out << "      return activations;\n";
  }
  out << "    }";
  return out.str();
}

const std::vector<LawFunction>& law_functions() {
  static const std::vector<LawFunction> functions = describe();
  return functions;
}

const LawFunction& law_function(const std::string& name) {
  for (const LawFunction& f : law_functions())
    if (f.name == name) return f;
  throw std::logic_error("no law function '" + name + "'");
}

const std::vector<LawDatum>& law_data() {
  static const std::vector<LawDatum> data = {
      {"int", "abi_version", "HOFA_LAW_ABI_VERSION", false, "HOFA_LAW_ABI_VERSION"},
      {"const char*", "model", "kModel", false, ""},
      {"const char*", "tool_version", "kToolVersion", false, ""},
      {"const char*", "spec_digest", "kSpecDigest", false, "FNV-1a 64 of the spec's canonical text, hex"},
      {"const char*", "method", "kMethod", false, ""},
      {"int", "order", "kOrder", false, "m"},
      {"int", "coordinates", "kCoordinates", false, "n"},
      {"int", "inputs", "kInputs", false, "r"},
      {"int", "state_size", "kStateSize", false, "n m"},
      {"int", "parameters", "kParameters", false, ""},
      {"int", "outputs", "kOutputs", false, ""},
      {"int", "reference_jet_count", "kReferenceJets", false, ""},
      {"int", "gains", "kGains", false, ""},
      {"int", "output_jet_count", "kOutputJets", false, ""},
      {"int", "uz1", "kUz1", false, "2r - n"},
      {"int", "uz2", "kUz2", false, "n - r"},
      {"int", "singularities", "kSingularities", false, ""},
      {"const char* const*", "state_names", "kStateNames", false, "state_size"},
      {"const char* const*", "input_names", "kInputNames", false, "inputs"},
      {"const char* const*", "output_names", "kOutputNames", false, "outputs"},
      {"const char* const*", "parameter_names", "kParameterNames", true, "parameters (NULL if none)"},
      {"const char* const*", "gain_names", "kGainNames", false, "gains"},
      {"const int*", "output_degrees", "kOutputDegrees", false, "outputs: d_o, the characteristic's degree"},
      {"const int*", "numerator_terms", "kNumeratorTerms", false,
       "outputs: p_o + 1; gains hold a_0..a_{d-1}, b_0..b_p per output"},
      {"const double*", "default_parameters", "kDefaultParameters", true, "parameters (NULL if none)"},
      {"const double*", "default_gains", "kDefaultGains", false, "gains"},
      {"const double*", "output_map", "kOutputMap", false, "outputs x coordinates: y = C q"},
      {"const double*", "input_map", "kInputMap", false, "inputs x inputs: u = P u_z"},
  };
  return data;
}

std::string law_abi_header() {
  constexpr int kColumns = 100;
  std::ostringstream h;
  h << "/* The plain-C view of a generated control law (ABI version " << kLawAbiVersion << "), CasADi style.\n"
    << " * Produced by hofa from derive/codegen/law_interface.cc (a test checks this file is its text).\n"
    << " *\n"
    << " * A generated header defines `<model>::law_v1()` returning this struct when this header\n"
    << " * is included before it, and, with HOFA_DEFINE_C_ENTRY, the entry point\n"
    << " * `hofa_law_v1_entry()` that `hofa sim` loads from a shared object. Arrays are in the\n"
    << " * storage order (column-major) of the generated Eigen types; sizes are the header's k*\n"
    << " * constants. Each law returns the number of guard activations of that call (Remark 3). */\n"
    << "#ifndef HOFA_LAW_V1_DEFINED\n#define HOFA_LAW_V1_DEFINED\n\n"
    << "/* The layout below. A law of another version is refused by hofa::Law::load (and rebuilt\n"
    << "   by hofa sim, whose cache is keyed by this text). */\n"
    << "#define HOFA_LAW_ABI_VERSION " << kLawAbiVersion << "\n\n"
    << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "typedef struct hofa_law_v1 {\n";
  for (const LawDatum& d : law_data()) {
    h << "  " << d.type << " " << d.name << ";" << (d.comment.empty() ? "" : " /* " + d.comment + " */") << "\n";
  }
  for (const LawFunction& f : law_functions()) {
    if (!f.in_c_view) continue;
    std::istringstream lines(f.abi_comment);
    std::vector<std::string> comment;
    for (std::string line; std::getline(lines, line);) comment.push_back(line);
    if (comment.size() == 1) h << "  /* " << comment[0] << " */\n";
    if (comment.size() > 1) {
      h << "  /* " << comment[0] << "\n";
      for (std::size_t i = 1; i < comment.size(); ++i) h << "     " << comment[i] << (i + 1 == comment.size() ? " */" : "") << "\n";
    }
    h << "  " << f.c_field(kColumns - 1, 2) << ";\n";
  }
  h << "} hofa_law_v1;\n\n"
    << "/* The entry point of a shared object built with HOFA_DEFINE_C_ENTRY. */\n"
    << "typedef const hofa_law_v1* (*hofa_law_v1_entry_fn)(void);\n\n"
    << "#ifdef __cplusplus\n}\n#endif\n\n#endif /* HOFA_LAW_V1_DEFINED */\n";
  return h.str();
}

std::string law_v1_definition(const std::string& ns, const std::vector<std::string>& emitted, bool has_parameters) {
  std::ostringstream c;
  c << "\n#ifdef HOFA_LAW_V1_DEFINED\nnamespace " << ns << " {\n\n"
    << "static_assert(HOFA_LAW_ABI_VERSION == " << kLawAbiVersion << ", \"this law fills law ABI version "
    << kLawAbiVersion << ": derive it again\");\n\n"
    << "// The law as the plain-C struct of law_abi.h, filled field by field: wrappers of the\n"
    << "// functions above (a field this law has no function for stays NULL).\n"
    << "// operations: 0\n"
    << "inline const hofa_law_v1& law_v1() noexcept {\n"
    << "  static const hofa_law_v1 law = [] {\n"
    << "    hofa_law_v1 c{};\n";
  for (const LawDatum& d : law_data()) {
    c << "    c." << d.name << " = " << (d.needs_parameters && !has_parameters ? "nullptr" : d.value) << ";\n";
  }
  for (const LawFunction& f : law_functions()) {
    bool present = false;
    for (const std::string& name : emitted) present = present || name == f.name;
    if (present && f.in_c_view) c << "    c." << f.name << " = " << f.c_wrapper() << ";\n";
  }
  c << "    return c;\n  }();\n  return law;\n}\n\n"
    << "}  // namespace " << ns << "\n"
    << "#ifdef HOFA_DEFINE_C_ENTRY\n"
    << "extern \"C\" const hofa_law_v1* hofa_law_v1_entry(void) {\n  return &" << ns << "::law_v1();\n}\n"
    << "#endif\n#endif  // HOFA_LAW_V1_DEFINED\n";
  return c.str();
}

}  // namespace hofa
