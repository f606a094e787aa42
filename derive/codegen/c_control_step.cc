// The C target's input limits, u_z1 range and control step (docs/design.md §4).
#include "codegen/emitter.h"

namespace hofa::codegen {

// A flight controller's sample, taken the way hofa sim takes it.
void CControlStep::functions() {
  if (!limits_.empty()) {
    input_limits();
    if (saturable()) uz1_range();
  }
  control_step();
}

// A function of the C target alone (not in law_abi.h), `result <model>_name(parameters)`: its
// definition and declaration.
void CControlStep::c_function(const std::string& name, const std::string& result, const std::string& parameters,
                              const std::string& doc, int operations, const std::string& body) {
  c_operations_[name] = operations;
  const std::string declaration = result + " " + law(name) + "(" + parameters + ")";
  code_ << "\n" << doc << "// operations: " << operations << "\n" << declaration << " {\n" << body << "}\n";
  c_declarations_ << "\n" << doc << declaration << ";\n";
}

// The spec's limits at the given parameters; an input without limits is within -+HUGE_VAL.
void CControlStep::input_limits() {
  CodeBlock block(cse_, dialect_);
  declare_parameters(block);
  ExVector bounds;
  for (const auto& limit : limits_) {
    if (!limit) continue;
    bounds.push_back(limit->lower);
    bounds.push_back(limit->upper);
  }
  const std::vector<std::string> texts = block.compute(bounds);
  std::ostringstream body;
  if (!mentions(block.text(), "parameters")) body << "  (void)parameters;\n";
  body << block.text();
  std::size_t next = 0;
  for (std::size_t i = 0; i < limits_.size(); ++i) {
    body << "  lower[" << i << "] = " << (limits_[i] ? texts[next++] : "-" + huge()) << ";\n";
    body << "  upper[" << i << "] = " << (limits_[i] ? texts[next++] : huge()) << ";\n";
  }
  const std::string real = this->real();
  c_function("input_limits", "void", "const " + real + "* parameters, " + real + "* lower, " + real + "* upper",
             "// The spec's limits (limits:) at the given parameters: each input within [lower, upper],\n"
             "// -+" + huge() + " where the spec gives none (at the spec's values: " + file_ + "_default_input_lower,\n"
             "// " + file_ + "_default_input_upper). parameters[" + macro("PARAMETERS") + "], lower[" + macro("INPUTS") +
                 "],\n// upper[" + macro("INPUTS") + "].\n",
             block.operations(), body.str());
}

// The range of u_z1 the input limits allow, from P at the given parameters (uz1_range.h, the
// runtime's computation, so that the saturated law holds u_z1 at hofa sim's bounds).
void CControlStep::uz1_range() {
  const int r = model_.r();
  const std::string map = std::to_string(r * r), work = std::to_string(2 * r * r);
  const std::string body = "  " + real() + " map[" + map + "], work[" + work + "];\n"
                           "  const int activations = " + law("input_map_at") + "(parameters, margin, map);\n"
                           "  return activations + hofa_uz1_range(" + std::to_string(r) + ", " + std::to_string(nu1()) +
                           ", map, input_lower, input_upper, work, uz1_lower, uz1_upper);\n";
  // Per column: 2 r divisions and 2 r (r - 1) updates of two operations; then the box's ends.
  const int elimination = r * (2 * r + 4 * r * (r - 1)) + 4 * nu1() * r;
  const std::string real = this->real();
  c_function("uz1_range", "int",
             "const " + real + "* parameters, const " + real + "* input_lower, const " + real + "* input_upper, " + real +
                 " margin, " + real + "* uz1_lower, " + real + "* uz1_upper",
             "// The range [uz1_lower, uz1_upper] of u_z1 = (P^-1 u)_j over the box of u within [input_lower,\n"
             "// input_upper] (docs/design.md §2, \"Real conditions\"), P at the given parameters, inverted by\n"
             "// Gauss-Jordan elimination: hofa sim's bounds for the saturated law. parameters[" + macro("PARAMETERS") +
                 "],\n// input_lower[" + macro("INPUTS") + "], input_upper[" + macro("INPUTS") + "], uz1_lower[" +
                 macro("UZ1") + "], uz1_upper[" + macro("UZ1") + "];\n// returns the guard activations (a singular P: u_z1 unbounded).\n",
             operations_of("input_map_at") + elimination, body);
}

// One sample of the control loop, as hofa sim takes it (the runtime's sampled loop under
// ExactController): the references at t, the exact law (saturated, with u_z1 held within
// the range the limits allow, where the spec has limits and the law a saturated form), and
// the input clipped to the limits, each input's saturation flagged.
void CControlStep::control_step() {
  const int r = model_.r();
  const std::string rs = std::to_string(r), reference = std::to_string(outputs() * reference_columns());
  std::ostringstream body;
  body << "  " << real() << " reference[" << reference << "];\n"
       << "  " << law("reference_jets") << "(t, reference);\n";
  int operations = operations_of("reference_jets") + (integral_action() ? integrate(body) : 0);
  if (limits_.empty()) {
    body << "  if (saturated != NULL) {\n"
         << "    for (int i = 0; i < " << rs << "; ++i) saturated[i] = 0;  // no limits\n"
         << "  }\n"
         << "  return " << law("exact_law") << "(state, reference, parameters, gains, margin, input);\n";
    operations += operations_of("exact_law");
  } else {
    body << "  " << real() << " lower[" << rs << "], upper[" << rs << "];\n"
         << "  " << law("input_limits") << "(parameters, lower, upper);\n";
    operations += c_operations("input_limits");
    if (saturable()) {
      const std::string uz1 = std::to_string(nu1());
      body << "  " << real() << " uz1_lower[" << uz1 << "], uz1_upper[" << uz1 << "];\n"
           << "  int activations = " << law("uz1_range") << "(parameters, lower, upper, margin, uz1_lower, uz1_upper);\n"
           << "  activations += " << law("allocated_law")
           << "(state, reference, parameters, gains, uz1_lower, uz1_upper, lower, upper, margin, NULL, input);\n";
      operations += c_operations("uz1_range") + operations_of("allocated_law");
    } else {
      body << "  const int activations = " << law("exact_law") << "(state, reference, parameters, gains, margin, input);\n";
      operations += operations_of("exact_law");
    }
    if (integral_action()) body << "  int limited = 0;\n";
    body << "  for (int i = 0; i < " << rs << "; ++i) {  // at the plant's input: hofa/sampled_loop.h's limit_input\n"
         << "    int bound = 0;\n"
         << "    if (input[i] == input[i]) {\n"
         << "      input[i] = input[i] < lower[i] ? lower[i] : input[i] > upper[i] ? upper[i] : input[i];\n"
         << "      bound = input[i] == lower[i] || input[i] == upper[i];\n"
         << "    }\n"
         << "    if (saturated != NULL) saturated[i] = bound;\n"
         << (integral_action() ? "    limited = limited || bound;\n" : "")
         << "  }\n"
         << (integral_action() ? "  integrals->held = limited;  // the next step holds the integrals (anti-windup)\n" : "")
         << "  return activations;\n";
    operations += 4 * r;
  }
  const std::string what =
      limits_.empty() ? "The spec has no limits: the exact law, unclipped.\n"
      : saturable()   ? "With the spec's limits at the given parameters (" + file_ + "_input_limits): u_z1 held\n"
                        "// within the range they allow (" + file_ + "_uz1_range) and u allocated within them, u_z2 first, by the\n"
                        "// allocated law, then u clipped to them (round-off).\n"
                      : "The exact law, clipped to the spec's limits at the given parameters (" + file_ + "_input_limits).\n";
  const std::string real = this->real(), memory = file_ + "_integrals";
  if (integral_action()) {
    c_declarations_ << "\n// The memory of integral action across control steps (docs/design.md §2): per output xi_o =\n"
                    << "// int (y_o - r_o) dt by the trapezoidal rule over the steps, the error at the last step and\n"
                    << "// its time; held over a step whose input was at a limit. Zero it (= {0}) before the first step.\n"
                    << "typedef struct " << memory << " {\n  " << real << " xi[" << macro("OUTPUTS") << "];\n  " << real
                    << " error[" << macro("OUTPUTS") << "];\n  " << real << " last;\n  int started;\n"
                    << "  int held;  // the last step's input was at a limit: the next holds the integrals\n} " << memory
                    << ";\n";
  }
  c_function("control_step", "int",
             "const " + real + "* state, " + (integral_action() ? memory + "* integrals, " : "") + real + " t, const " +
                 real + "* parameters, const " + real + "* gains, " + real + " margin, " + real + "* input, int* saturated",
             "// One control step, as hofa sim takes each sample (docs/design.md §4): the references at t\n"
             "// (" + file_ + "_reference_jets), " +
                 (integral_action() ? "the integrals advanced to t (from the state's outputs), " : "") +
                 "then the input for the state. " + what +
                 "// saturated[i] (NULL: not wanted) is 1 where input i is at a limit. state[" + macro("STATE_SIZE") +
                 "],\n// parameters[" + macro("PARAMETERS") + "], gains[" + macro("GAINS") + "], input[" + macro("INPUTS") +
                 "], saturated[" + macro("INPUTS") + "]; returns the\n// guard activations.\n",
             operations, body.str());
}

// Integral action: each integral advanced to t by the trapezoidal rule (hofa/law/error_integrals.h,
// as hofa sim's loop does) and written after the reference jets; its operations.
int CControlStep::integrate(std::ostream& body) const {
  int operations = 0;
  for (int o = 0; o < outputs(); ++o) {
    if (d_.integral[o].is_zero()) continue;
    std::string y;
    for (int j = 0; j < model_.n(); ++j) {
      const double c = spec_value(d_.partition.Q(d_.output_rows[o], j));  // y = C q
      if (c == 0) continue;
      y += (y.empty() ? "" : " + ") + (c == 1 ? "" : dialect_.literal(c) + " * ") + "state[" + std::to_string(j) + "]";
      operations += 2;
    }
    const std::string at = std::to_string(o), xi = "integrals->xi[" + at + "]", error = "integrals->error[" + at + "]";
    body << "  {  // xi_" << d_.loops[o].output << "\n"
         << "    const " << real() << " e = " << y << " - reference[" << o << "];\n"
         << "    if (integrals->started && !integrals->held) " << xi << " += (" << error << " + e) * ("
         << dialect_.literal(0.5) << " * (t - integrals->last));\n"
         << "    " << error << " = e;\n"
         << "    reference[" << o + d_.reference_jets * outputs() << "] = " << xi << ";\n"
         << "  }\n";
    operations += 6;
  }
  body << "  integrals->last = t;\n  integrals->started = 1;\n";
  return operations;
}

}  // namespace hofa::codegen
