// The C target's writer (`--target c`, docs/design.md §4): each function a plain C99 function
// over arrays in double or float (emit_controller.h), defined in `<model>.c` and declared in
// `<model>.h` (c_target.cc); its own functions are c_control_step.cc's.
#include "codegen/emitter.h"

namespace hofa::codegen {
namespace {

class CTargetWriter final : public Target {
 public:
  explicit CTargetWriter(const Emitter& core) : Target(core) {}

  void result(std::ostream& body, const LawFunction& f, const std::vector<std::string>& texts, bool guarded,
              int cols, const std::string& before_delivery) const override;
  void path_data(std::ostream& out, const ReferencePaths& paths) const override;
  [[nodiscard]] std::string path_call() const override;
  void deliver(std::ostream& body, const LawFunction& f, std::size_t size) const override;
  void function(const LawFunction& f, int operations, const std::string& doc, std::string body) const override;
  std::string null_pointer() const override { return "NULL"; }
  void plant_parts_from_plant(CodeBlock& block, int operations) const override;
  void call_leftover_law(CodeBlock& block) const override;
  void undisturbed_is_exact(CodeBlock& block, int disturbances) const override;
  std::string observer_bandwidth() const override { return file_ + "_observer_bandwidth"; }
  void observer_prediction(std::ostream& body, int estimate_size,
                           const std::function<std::string(const std::string&)>& disturbance_rate) const override;
  std::string saturated_law_body() const override;
  std::string allocated_law_body() const override;
  std::string map_times_uz(const std::string& into, const std::string& indent = "  ") const;
  std::vector<GeneratedFile> files() override;

 private:
  std::string in_c_names(std::string doc) const;
  std::string c_length(const std::string& type) const;
  std::string c_lengths(const LawFunction& f) const;
};

// Into a local first, so that the output may be an input too; a law without guarded divisors
// has no measures, and nothing to write.
void CTargetWriter::result(std::ostream& body, const LawFunction& f, const std::vector<std::string>& texts,
                           bool guarded, int cols, const std::string& before_delivery) const {
  if (texts.empty()) return;
  const std::size_t rows = texts.size() / static_cast<std::size_t>(cols);
  body << "  " << real() << " result[" << texts.size() << "];\n";
  for (std::size_t i = 0; i < texts.size(); ++i) {
    body << "  result[" << i / cols + (i % cols) * rows << "] = " << texts[i] << ";\n";
  }
  if (guarded) body << "  " << own("finite_or_zero") << "(result, " << texts.size() << ", guard_activations);\n";
  body << before_delivery;
  deliver(body, f, texts.size());
}

void CTargetWriter::path_data(std::ostream& out, const ReferencePaths& paths) const {
  const PathArrays a = path_arrays(paths, dialect_);
  const std::string outputs = "[" + macro("OUTPUTS") + "]";
  out << "\n// The spec's reference paths (its mission's, its CSV references'; docs/spec.md), which " << law("reference_jets")
      << "\n// follows: per output its pieces (0: none) and their degree, the knots, each piece's coefficients of\n"
      << "// (t - its knot)^j (" << c_path() << ").\n"
      << "static const int " << file_ << "_path_pieces" << outputs << " = {" << a.pieces << "};\n"
      << "static const int " << file_ << "_path_degree" << outputs << " = {" << a.degree << "};\n"
      << "static const " << real() << " " << file_ << "_path_knots[] = {" << a.knots << "};\n"
      << "static const " << real() << " " << file_ << "_path_coefficients[] = {" << a.coefficients << "};\n"
      << "const " << c_path() << " " << file_ << "_reference_path = {" << macro("OUTPUTS") << ", " << macro("REFERENCE_JETS")
      << ", " << file_ << "_path_pieces, " << file_ << "_path_degree, " << file_ << "_path_knots, " << file_
      << "_path_coefficients};\n";
}

std::string CTargetWriter::path_call() const {
  return "  " + c_path() + "_jets(&" + file_ + "_reference_path, t, result);  // the outputs on a path\n";
}

void CTargetWriter::deliver(std::ostream& body, const LawFunction& f, std::size_t size) const {
  body << "  for (int i = 0; i < " << size << "; ++i) " << f.result_name << "[i] = result[i];\n";
}

// A plain function, defined in the source and declared in the header; one that counts guard
// activations counts them in a local and returns the count.
void CTargetWriter::function(const LawFunction& f, int operations, const std::string& doc, std::string body) const {
  const std::string c_doc = in_c_names(doc);
  std::string prologue;
  for (const std::string& unused : f.unused_c_parameters(body)) prologue += "  (void)" + unused + ";\n";
  if (f.counts_activations) {
    prologue += "  int activations = 0;\n";
    if (mentions(body, "guard_activations")) prologue += "  int* const guard_activations = &activations;\n";
    body += "  return activations;\n";
  }
  const std::string declaration = f.c_declaration(file_ + "_", real());
  code_ << "\n" << c_doc << "// operations: " << operations << "\n" << declaration << " {\n" << prologue << body << "}\n";
  c_declarations_ << "\n" << c_doc << c_lengths(f) << declaration << ";\n";
}

void CTargetWriter::plant_parts_from_plant(CodeBlock& block, int operations) const {
  const std::string s = std::to_string(model_.n() * m()), r = std::to_string(model_.r());
  block.line(real() + " u[" + r + "];");
  block.line(real() + " drift[" + s + "];");
  block.line(real() + " column[" + s + "];");
  block.line("for (int j = 0; j < " + r + "; ++j) u[j] = 0;");
  block.line(law("plant") + "(state, u, parameters, drift);", operations);
  block.line("for (int i = 0; i < " + s + "; ++i) parts[i] = drift[i];");
  block.line("for (int j = 0; j < " + r + "; ++j) {");
  block.line("  u[j] = 1;");
  block.line("  " + law("plant") + "(state, u, parameters, column);");
  block.line("  for (int i = 0; i < " + s + "; ++i) parts[i + (1 + j) * " + s + "] = column[i] - drift[i];");
  block.line("  u[j] = 0;");
  block.line("}");
}

void CTargetWriter::call_leftover_law(CodeBlock& block) const {
  block.line(real() + " uz[" + std::to_string(model_.r()) + "];");
  block.line("activations += " + law("leftover_law") + "(state, reference, parameters, gains, margin, uz);",
             operations_of("leftover_law"));
}

void CTargetWriter::undisturbed_is_exact(CodeBlock& block, int disturbances) const {
  block.line("int undisturbed = 1;");
  block.line("for (int i = 0; i < " + std::to_string(disturbances) + "; ++i) undisturbed = undisturbed && disturbances[i] == 0;",
             disturbances);
  block.line("if (undisturbed) return " + law("exact_law") + "(state, reference, parameters, gains, margin, input);");
}

// The rate is a function of its own, the stages arrays.
void CTargetWriter::observer_prediction(std::ostream& body, int estimate_size,
                                        const std::function<std::string(const std::string&)>& disturbance_rate) const {
  const std::string e = std::to_string(estimate_size), rate = file_ + "_observer_rate";
  code_ << "\n// The rate of the observer's model: the plant, with the disturbances' jets (observer_step).\n"
        << "static void " << rate << "(const " << real() << "* at, const " << real() << "* input, const " << real()
        << "* parameters, " << real() << "* derivative) {\n"
        << "  " << law("plant") << "(at, input, parameters, derivative);\n" << disturbance_rate("  ") << "}\n";
  const auto stage = [&](const std::string& k, const std::string& from, const std::string& weight) {
    if (!from.empty()) {
      body << "  for (int i = 0; i < " << e << "; ++i) stage[i] = estimate[i] + " << weight << " * " << from << "[i];\n";
    }
    body << "  " << rate << "(" << (from.empty() ? "estimate" : "stage") << ", input, parameters, " << k << ");\n";
  };
  body << "  const " << real() << " half = " << dialect_.literal(0.5) << " * h;\n"
       << "  " << real() << " k1[" << e << "], k2[" << e << "], k3[" << e << "], k4[" << e << "], stage[" << e
       << "], result[" << e << "];\n";
  stage("k1", "", "");
  stage("k2", "k1", "half");
  stage("k3", "k2", "half");
  stage("k4", "k3", "h");
  const std::string two = dialect_.literal(2.0);
  body << "  for (int i = 0; i < " << e << "; ++i) {\n"
       << "    result[i] = estimate[i] + (h / 6) * (k1[i] + " << two << " * k2[i] + " << two << " * k3[i] + k4[i]);\n"
       << "  }\n";
}


// `into` = map uz, P times u_z (map column-major r x r), in C.
std::string CTargetWriter::map_times_uz(const std::string& into, const std::string& indent) const {
  const std::string r = std::to_string(model_.r());
  return indent + "for (int i = 0; i < " + r + "; ++i) {\n" +
         indent + "  " + into + "[i] = map[i] * uz[0];\n" +
         indent + "  for (int j = 1; j < " + r + "; ++j) " + into + "[i] += map[i + j * " + r + "] * uz[j];\n" +
         indent + "}\n";
}

// saturated_law() in C: arrays for the Eigen types, the laws called for their activations.
std::string CTargetWriter::saturated_law_body() const {
  const std::string uz1 = std::to_string(nu1()), r = std::to_string(model_.r());
  const std::string jets = std::to_string(nu1() * (m() + 1));
  return "  " + real() + " uz1[" + uz1 + "];\n"
         "  const int leftover_activations = " + law("leftover_law") + "(state, reference, parameters, gains, margin, uz1);\n"
         "  " + real() + " held[" + uz1 + "];\n"
         "  int saturated = 0;\n"
         "  for (int j = 0; j < " + uz1 + "; ++j) {\n"
         "    held[j] = " + dialect_.function("fmin") + "(" + dialect_.function("fmax") + "(uz1[j], uz1_lower[j]), uz1_upper[j]);\n"
         "    saturated = saturated || held[j] != uz1[j];\n"
         "  }\n"
         "  if (!saturated) return " + law("exact_law") + "(state, reference, parameters, gains, margin, input);\n"
         "  activations += leftover_activations;\n"
         "  " + real() + " jets[" + jets + "];  // u_z1 held: its derivatives are 0\n"
         "  for (int i = 0; i < " + jets + "; ++i) jets[i] = i < " + uz1 + " ? held[i] : 0;\n"
         "  " + real() + " uz[" + r + "];  // (u_z1, u_z2)\n"
         "  for (int j = 0; j < " + uz1 + "; ++j) uz[j] = held[j];\n"
         "  activations += " + law("paper_law") + "(state, jets, reference, parameters, gains, margin, uz + " + uz1 + ");\n"
         "  " + real() + " map[" + std::to_string(model_.r() * model_.r()) + "];\n"
         "  activations += " + law("input_map_at") + "(parameters, margin, map);\n"
         "  " + real() + " result[" + r + "];\n"
         + map_times_uz("result") +
         "  " + own("finite_or_zero") + "(result, " + r + ", &activations);\n"
         "  for (int i = 0; i < " + r + "; ++i) input[i] = result[i];\n";
}

// allocated_law() in C: the C++ body's steps on arrays (hofa/numerics/allocation.h embedded).
std::string CTargetWriter::allocated_law_body() const {
  const int r = model_.r();
  const std::string uz1 = std::to_string(nu1()), rs = std::to_string(r);
  const std::string jets = std::to_string(nu1() * (m() + 1));
  const std::string allocate = "hofa_allocate(" + rs + ", " + uz1 + ", map, input_lower, input_upper, command, input, uz)";
  const std::string fmin = dialect_.function("fmin"), fmax = dialect_.function("fmax");
  return "  " + real() + " command[" + rs + "];\n"
         "  activations += " + law("saturated_law") +
         "(state, reference, parameters, gains, uz1_lower, uz1_upper, margin, command);\n"
         "  int worst = HOFA_ALLOCATION_FEASIBLE;  /* the loops that lost authority in this call */\n"
         "  if (authority != NULL) {  /* u_z1 held by the saturated law */\n"
         "    " + real() + " alpha[" + uz1 + "];\n"
         "    (void)" + law("leftover_law") + "(state, reference, parameters, gains, margin, alpha);\n"
         "    for (int j = 0; j < " + uz1 + "; ++j) {\n"
         "      if (" + fmin + "(" + fmax + "(alpha[j], uz1_lower[j]), uz1_upper[j]) != alpha[j]) worst = HOFA_ALLOCATION_UZ1_MOVED;\n"
         "    }\n"
         "  }\n"
         "  " + real() + " map[" + std::to_string(r * r) + "];\n"
         "  activations += " + law("input_map_at") + "(parameters, margin, map);\n"
         "  " + real() + " uz[" + rs + "];  // (u_z1, u_z2) of what is applied\n"
         "  const int allocation = " + allocate + ";\n"
         "  if (allocation > worst) worst = allocation;\n"
         "  if (allocation != HOFA_ALLOCATION_FEASIBLE && allocation != HOFA_ALLOCATION_CLIPPED) {\n"
         "    " + real() + " jets[" + jets + "];  // u_z1 as allocated, held: its derivatives are 0\n"
         "    for (int i = 0; i < " + jets + "; ++i) jets[i] = i < " + uz1 + " ? uz[i] : 0;\n"
         "    activations += " + law("paper_law") + "(state, jets, reference, parameters, gains, margin, uz + " + uz1 + ");\n"
         + map_times_uz("command", "    ") +
         "    " + own("finite_or_zero") + "(command, " + rs + ", &activations);\n"
         "    const int again = " + allocate + ";\n"
         "    if (again > worst) worst = again;\n"
         "  }\n"
         "  if (authority != NULL) *authority = worst;\n";
}

// A comment of the C++ header in the C target's names.
std::string CTargetWriter::in_c_names(std::string doc) const {
  const std::pair<std::string, std::string> names[] = {
      {"result.col(0) + result.rightCols(kInputs) u", "parts(:, 0) + parts(:, 1:) u"},
      {"kDisturbanceNames", file_ + "_disturbance_names"},
      {"kDisturbanceJets", macro("DISTURBANCE_JETS")},
      {"kObserverBandwidth", file_ + "_observer_bandwidth"}};
  for (const auto& [cpp, c] : names)
    for (std::size_t at = doc.find(cpp); at != std::string::npos; at = doc.find(cpp, at + c.size())) doc.replace(at, cpp.size(), c);
  return doc;
}

// The length of an argument or result of an emitted type, as the header's macro.
std::string CTargetWriter::c_length(const std::string& type) const {
  static const std::map<std::string, std::string> lengths = {
      {"State", "STATE_SIZE"},     {"Input", "INPUTS"},         {"PlantParts", "PLANT_PARTS_SIZE"},
      {"Parameters", "PARAMETERS"}, {"Gains", "GAINS"},          {"ReferenceJets", "REFERENCE_SIZE"},
      {"OutputJets", "OUTPUT_JETS"}, {"Singularities", "SINGULARITIES"}, {"Uz1", "UZ1"},
      {"Uz1Jets", "UZ1_JETS_SIZE"}, {"InputMap", "INPUT_MAP_SIZE"}, {"Coordinates", "COORDINATES"},
      {"Disturbances", "DISTURBANCES"}, {"Estimate", "ESTIMATE_SIZE"}, {"Uz2", "UZ2"},
      {"Z1", "Z1_SIZE"},           {"Zeta", "ZETA_SIZE"}};
  return macro(lengths.at(type));
}

std::string CTargetWriter::c_lengths(const LawFunction& f) const {
  std::vector<std::string> lengths;
  for (const LawArgument& a : f.arguments)
    if (a.eigen) lengths.push_back(a.name + "[" + c_length(a.type) + "]");
  lengths.push_back(f.result_name + "[" + c_length(f.result) + "]");
  return "// " + join(lengths, ", ") + (f.counts_activations ? "; returns the guard activations" : "") + ".\n";
}


// The header and the source, after the C target's own functions.
std::vector<GeneratedFile> CTargetWriter::files() {
  if (!options_.values_at_run_time) CControlStep(*this).functions();
  return CTargetFiles(*this).files();
}

}  // namespace

std::unique_ptr<Target> c_target_writer(const Emitter& core) { return std::make_unique<CTargetWriter>(core); }

}  // namespace hofa::codegen
