// The laws: leftover (eq. 21, 41), exact (Prop. 1, eq. 34), saturated and the paper form
// (eq. 30, 33) with its psi, zeta and P (docs/design.md §2).
#include "codegen/emitter.h"

#include <algorithm>
#include <cassert>

namespace hofa::codegen {

using GiNaC::ex;

void LawFamily::leftover_law() {
  CodeBlock block(cse_, dialect_);
  declare_all(block);
  ExVector alpha;
  for (const ex& e : d_.alpha) alpha.push_back(in_q(e));
  guard_singularities(block, alpha, false);
  finish("// The leftover law (eq. 21, 41): u_z1 = L^-1 (v2 - A y2^(0~m-1) - f2y), which makes each leftover\n"
         "// output y2 follow y2^(m) + A y2^(0~m-1) = v2 (eq. 22, 42).\n",
         "leftover_law", block, block.compute(alpha), true);
}

// The exact law, or (named rejecting_law, over the derivation of the disturbed model) the
// law that cancels the disturbances it is given.
void LawFamily::exact_law(const std::string& name, const std::string& note) {
  if (n1() == 0) return fully_actuated_exact_law(name, note);
  CodeBlock block(cse_, dialect_);
  if (name != "exact_law") zero_disturbances_are_the_exact_law(block);
  declare_all(block);
  ExMatrix gamma;
  ExVector rhs, targets;
  for (const auto& row : d_.Gamma) {
    ExVector r;
    for (const ex& e : row) r.push_back(in_q(e));
    gamma.push_back(r);
    targets.insert(targets.end(), r.begin(), r.end());
  }
  for (const ex& e : d_.exact_uz2_rhs) rhs.push_back(in_q(e));
  targets.insert(targets.end(), rhs.begin(), rhs.end());
  ExVector uz;  // u_z = (alpha, u_z2)
  for (int j = 0; j < nu1(); ++j) uz.push_back(d_.partition.uz[j][0]);
  targets.insert(targets.end(), uz.begin(), uz.end());
  for (const auto& row : d_.input_map) targets.insert(targets.end(), row.begin(), row.end());
  emit_intermediates(block, targets);
  for (const std::string& name : solve(block, gamma, rhs, "Gamma", "uz2_", "det_Gamma")) {
    const GiNaC::symbol local(name);
    block.bind(local, name);
    uz.push_back(local);
  }
  ExVector u;  // u = P u_z
  for (int i = 0; i < model_.r(); ++i) {
    ex e = 0;
    for (int j = 0; j < model_.r(); ++j) e += d_.input_map[i][j] * uz[j];
    u.push_back(e);
  }
  const std::string what =
      "u_z1 = alpha (eq. 41); u_z2 solves z1^(2m) = v1 - A z1^(0~2m-1) (eq. 34) with\n"
      "// the loop through u_z1's derivatives closed: Gamma u_z2 = v1 - A z1^(0~2m-1) - Phi, where\n"
      "// Gamma and Phi come from differentiating alpha along the closed loop (docs/design.md §2).";
  finish("// The exact control law: " + what + "\n" + note +
             "// Returns u = P u_z. Divisors are guarded (Remark 3), NaN never leaves.\n",
         name, block, block.compute(u), true);
}

// Prop. 1: with no z1 the exact law is the leftover law mapped through P; it calls it (the
// rejecting law, whose leftover law is not emitted, computes it).
void LawFamily::fully_actuated_exact_law(const std::string& name, const std::string& note) {
  CodeBlock block(cse_, dialect_);
  std::vector<GiNaC::ex> uz;
  if (name == "exact_law") {
    assert(operations_of("leftover_law") > 0);  // emitted before
    target()->call_leftover_law(block);
    for (int j = 0; j < model_.r(); ++j) {
      const GiNaC::symbol s("uz" + std::to_string(j));
      block.bind(s, "uz[" + std::to_string(j) + "]");
      uz.push_back(s);
    }
  } else {
    zero_disturbances_are_the_exact_law(block);
    declare_all(block);
    for (const ex& e : d_.alpha) uz.push_back(in_q(e));
    guard_singularities(block, uz, false);
  }
  ExVector u;  // u = P u_z
  for (int i = 0; i < model_.r(); ++i) {
    ex e = 0;
    for (int j = 0; j < model_.r(); ++j) e += d_.input_map[i][j] * uz[static_cast<std::size_t>(j)];
    u.push_back(e);
  }
  guard_singularities(block, u, false);
  finish("// The exact control law: u = B^-1 (v - A q^(0~m-1) - f) (Prop. 1, eq. 3-4), the leftover law\n"
         "// mapped through P." + (note.empty() ? " " : "\n" + note + "// ") + "Divisors are guarded (Remark 3), NaN never leaves.\n",
         name, block, block.compute(u), true);
}

// The rejecting law's first line: with d = 0 it is the exact law to the bit (its own formula,
// with the d terms zero, would round differently in the last bits).
void LawFamily::zero_disturbances_are_the_exact_law(CodeBlock& block) const {
  const int disturbances = static_cast<int>(model_.parameters.size() - own_parameters_);
  target()->undisturbed_is_exact(block, disturbances);
}

void LawFamily::paper_inputs(CodeBlock& block) const {
  declare_state(block);
  declare_parameters(block);
  declare_uz1_jets(block);
}

void LawFamily::psi() {
  CodeBlock block(cse_, dialect_);
  paper_inputs(block);
  ExVector e;
  for (const ex& p : d_.psi) e.push_back(in_q(p));
  finish("// psi of eq. (30): z1^(2m) = psi + zeta z2^(m), with the u_z1 derivatives as inputs (paper form).\n",
         "psi", block, block.compute(e), false);
}

void LawFamily::zeta() {
  CodeBlock block(cse_, dialect_);
  paper_inputs(block);
  ExVector e;
  for (const auto& row : d_.zeta)
    for (const ex& z : row) e.push_back(in_q(z));
  finish("// zeta of eq. (30): the coefficient of z2^(m) in z1^(2m), (n-r) x r.\n",
         "zeta", block, block.compute(e), false, model_.r());
}

void LawFamily::paper_law() {
  CodeBlock block(cse_, dialect_);
  paper_inputs(block);
  declare_reference(block);
  declare_gains(block);
  ExMatrix gain;
  for (const auto& row : d_.paper_gain) {
    ExVector r;
    for (const ex& e : row) r.push_back(in_q(e));
    gain.push_back(r);
  }
  ExVector rhs;
  for (const ex& e : d_.paper_uz2_rhs) rhs.push_back(in_q(e));
  const std::vector<std::string> names = solve(block, gain, rhs, "zeta_G22", "uz2_", "det_zeta_G22");
  finish("// The paper form of the u_z2 law (eq. 33): u_z2 = -(zeta G22)^-1 (A z1^(0~2m-1) + psi + zeta (f2 + G21 u_z1)\n"
         "// - v1), with u_z1 and its derivatives taken as available signals (uz1_jets(j, k) = u_z1j^(k)).\n",
         "paper_law", block, names, true);
}

// P at the given parameters (u = P u_z), for the saturated law.
void LawFamily::input_map_at() {
  CodeBlock block(cse_, dialect_);
  declare_parameters(block);
  ExVector entries;
  for (const auto& row : d_.input_map) entries.insert(entries.end(), row.begin(), row.end());
  guard_singularities(block, entries, false);
  finish("// P of u = P u_z at the given parameters, result(i, j).\n", "input_map_at", block, block.compute(entries), true,
         model_.r());
}

// The exact law while u_z1 is out of its range (input limits, docs/design.md §2 "Real
// conditions"): u_z1 held at the bound is a known signal with zero derivatives, so the z1
// loop is closed exactly by the paper form (eq. 33) with it; only the leftover loop is lost.
void LawFamily::saturated_law() {
  const int operations = operations_of("leftover_law") + 2 * nu1() +
                         std::max(operations_of("exact_law"), operations_of("paper_law") +
                                                                  operations_of("input_map_at") +
                                                                  model_.r() * (2 * model_.r() - 1) + model_.r() + 1);
  emitted("saturated_law", operations,
          "// The exact law with u_z1 held within [uz1_lower, uz1_upper]: where alpha (eq. 41) lies outside,\n"
          "// u_z1 is the bound, a signal with zero derivatives, and u_z2 is the paper form's (eq. 33) for\n"
          "// it, which closes the z1 loop exactly; only the leftover loop is lost (docs/design.md §2).\n"
          "// Elsewhere the exact law. Operations: the leftover law's, the test and the larger branch.\n",
          target()->saturated_law_body());
}

// The saturated law's input allocated within the box of the limits (docs/design.md §2 "Real
// conditions", hofa/numerics/allocation.h): u_z2 kept where the box can, u_z1 moved the least;
// where u_z1 moved, the z1 loop is closed again by the paper form (eq. 33) with it held, and that
// input allocated once more. Operations: the saturated law's, P, the paper form's branch and the
// leftover law's (which tells where the saturated law held u_z1, for authority); the allocation's
// own are counted by BM_Allocation.
void LawFamily::allocated_law() {
  const int r = model_.r();
  const int operations = operations_of("saturated_law") + operations_of("input_map_at") +
                         operations_of("paper_law") + operations_of("leftover_law") + r * (2 * r - 1) + r + 1;
  emitted("allocated_law", operations,
          "// The saturated law's u allocated within [input_lower, input_upper] (hofa/numerics/allocation.h):\n"
          "// inside, u itself; else u_z2 kept where some point of the box has it and u_z1 the nearest the\n"
          "// box leaves with it (u_z2 scaled by the largest factor the box allows where none has it), the\n"
          "// z1 loop closed again by the paper form (eq. 33) with that u_z1 held, and allocated once more;\n"
          "// into authority (unless NULL), which loops lost authority: the worst HOFA_ALLOCATION_* of the\n"
          "// call, HOFA_ALLOCATION_UZ1_MOVED also where the saturated law held u_z1.\n",
          target()->allocated_law_body());
}

}  // namespace hofa::codegen
