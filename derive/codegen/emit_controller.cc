#include "codegen/emit_controller.h"

#include <cassert>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "codegen/wrap_lines.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"
#include "symbolic/multiple_angles.h"
#include "version.h"

namespace hofa {
namespace {

using GiNaC::ex;

// A C++ identifier for a jet: theta'' -> theta_d2.
std::string local_name(const std::string& prefix, const std::string& name, int k) {
  return prefix + name + (k > 0 ? "_d" + std::to_string(k) : "");
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::vector<std::string> q;
  for (const auto& n : names) q.push_back("\"" + n + "\"");
  return join(q, ", ");
}

class Emitter {
 public:
  Emitter(const Derivation& d, std::string spec_name, std::string spec_digest, const EmitOptions& options)
      : d_(d),
        model_(*d.model),
        spec_name_(std::move(spec_name)),
        spec_digest_(std::move(spec_digest)),
        ns_(cpp_identifier(d.model->name) + options.suffix),
        file_(d.model->name + options.suffix),
        cse_(options.common_subexpressions) {}

  Emission run() {
    plant();
    if (nu1() > 0) leftover_law();
    exact_law();
    if (n1() > 0) {
      psi();
      zeta();
      paper_law();
      if (nu1() > 0) closed_loop_uz1_jets();
    }
    output_jets();
    singularity_measures();
    reference_jets();
    sampled_run();
    Emission emission;
    emission.files.push_back({file_ + ".h", wrap_lines(header(), 100)});
    emission.functions = functions_;
    return emission;
  }

 private:
  // A constant of the model at the spec's parameter values (Q and P may hold parameters).
  double spec_value(const ex& e) const { return GiNaC::ex_to<GiNaC::numeric>(at_spec_values(e, model_)).to_double(); }

  int n1() const { return d_.partition.z1_count; }
  int nu1() const { return d_.partition.uz1_count; }
  int nu2() const { return model_.r() - nu1(); }
  int m() const { return model_.order; }
  int outputs() const { return static_cast<int>(d_.output_rows.size()); }
  int output_jet_count() const {
    int count = 0;
    for (const auto& loop : d_.loops) count += loop.degree();
    return count;
  }
  int gain_count() const {
    int count = 0;
    for (std::size_t o = 0; o < d_.a.size(); ++o) count += static_cast<int>(d_.a[o].size() + d_.b[o].size());
    return count;
  }

  // Expressions in z are emitted in the state's q, in a run-independent shape.
  ex in_q(const ex& e) const {
    const ex in_state = d_.partition.z_to_q.empty() ? e : e.subs(d_.partition.z_to_q).expand();
    return cse_ ? factor_common(in_state) : in_state;
  }

  void declare_state(CodeBlock& block) const {
    for (int k = 0; k < m(); ++k)
      for (int i = 0; i < model_.n(); ++i) {
        block.declare(model_.q[i][k], local_name("s_", model_.coordinate_names[i], k),
                      "state[" + std::to_string(k * model_.n() + i) + "]");
      }
  }
  void declare_parameters(CodeBlock& block) const {
    for (std::size_t i = 0; i < model_.parameters.size(); ++i) {
      block.declare(model_.parameters[i].symbol, "p_" + model_.parameters[i].name,
                    "parameters[" + std::to_string(i) + "]");
    }
  }
  void declare_reference(CodeBlock& block) const {
    for (int o = 0; o < outputs(); ++o)
      for (int k = 0; k < d_.reference_jets; ++k) {
        block.declare(d_.reference[o][k], local_name("r_", d_.loops[o].output, k),
                      "reference(" + std::to_string(o) + ", " + std::to_string(k) + ")");
      }
  }
  void declare_gains(CodeBlock& block) const {
    int index = 0;
    for (std::size_t o = 0; o < d_.a.size(); ++o) {
      for (const auto* family : {&d_.a[o], &d_.b[o]})
        for (const auto& g : *family) {
          block.declare(g, "k_" + g.get_name(), "gains[" + std::to_string(index++) + "]");
        }
    }
  }
  void declare_uz1_jets(CodeBlock& block) const {
    for (int j = 0; j < nu1(); ++j)
      for (int k = 0; k <= m(); ++k) {
        block.declare(d_.partition.uz[j][k], local_name("w_", d_.partition.uz_names[j], k),
                      "uz1_jets(" + std::to_string(j) + ", " + std::to_string(k) + ")");
      }
  }
  void declare_all(CodeBlock& block) const {
    declare_state(block);
    declare_parameters(block);
    declare_reference(block);
    declare_gains(block);
  }

  // The guarded inverses of the singular measures that `expressions` use (det_L ...).
  void guard_singularities(CodeBlock& block, const ExVector& expressions, bool gamma_too) const {
    for (const Singularity& s : d_.singularities) {
      if (s.name == "det_Gamma" && !gamma_too) continue;
      bool used = false;
      for (const ex& e : expressions) used = used || e.has(s.inverse);
      if (!used) continue;
      block.define(s.name, in_q(s.measure));
      block.declare(s.inverse, "inv_" + s.name, "1.0 / detail::guard(" + s.name + ", margin, guard_activations)", 1);
    }
  }

  // The closed-loop u_z1 jets that `expressions` use, computed first (with the guarded
  // inverses they need) and bound to their names.
  void emit_intermediates(CodeBlock& block, const ExVector& expressions) const {
    // Needed: those the expressions use, and (backwards, values refer to earlier ones) theirs.
    const auto& all = d_.intermediates;
    std::vector<bool> needed(all.size(), false);
    for (std::size_t i = all.size(); i-- > 0;) {
      for (const ex& e : expressions) needed[i] = needed[i] || e.has(all[i].symbol);
      for (std::size_t later = i + 1; later < all.size() && !needed[i]; ++later) {
        needed[i] = needed[later] && all[later].value.has(all[i].symbol);
      }
    }
    std::vector<std::string> names;
    ExVector symbols, values;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (!needed[i]) continue;
      names.push_back(all[i].name);
      symbols.push_back(all[i].symbol);
      values.push_back(in_q(all[i].value));
    }
    ExVector everything = values;
    everything.insert(everything.end(), expressions.begin(), expressions.end());
    guard_singularities(block, everything, false);
    ExVector later;
    for (const ex& e : expressions) later.push_back(in_q(e));
    block.define_in_order(names, symbols, values, later);
  }

  // Solves gain * x = rhs (square, symbolic adjugate over a guarded determinant); binds
  // and returns the names of x.
  std::vector<std::string> solve(CodeBlock& block, const ExMatrix& gain, const ExVector& rhs,
                                 const std::string& prefix, const std::string& det_name, bool guarded = true) const {
    const std::size_t n = rhs.size();
    ExVector flat;
    for (const auto& row : gain) flat.insert(flat.end(), row.begin(), row.end());
    flat.insert(flat.end(), rhs.begin(), rhs.end());
    const std::vector<std::string> texts = block.compute(flat);
    ExMatrix g(n, ExVector(n));
    ExVector b(n);
    std::vector<GiNaC::symbol> scratch;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const std::string name = "gain_" + std::to_string(i) + "_" + std::to_string(j);
        block.line("const double " + name + " = " + texts[i * n + j] + ";");
        scratch.emplace_back(name);
        block.bind(scratch.back(), name);
        g[i][j] = scratch.back();
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::string name = "rhs_" + std::to_string(i);
      block.line("const double " + name + " = " + texts[n * n + i] + ";");
      scratch.emplace_back(name);
      block.bind(scratch.back(), name);
      b[i] = scratch.back();
    }
    block.define(det_name, determinant(g));
    block.line("const double inv_" + det_name + " = 1.0 / " +
                   (guarded ? "detail::guard(" + det_name + ", margin, guard_activations)" : det_name) + ";",
               1);
    const GiNaC::symbol inverse("inv_" + det_name);
    block.bind(inverse, "inv_" + det_name);
    const ExMatrix adj = adjugate(g);
    ExVector x;
    for (std::size_t i = 0; i < n; ++i) {
      ex value = 0;
      for (std::size_t j = 0; j < n; ++j) value += adj[i][j] * b[j];
      x.push_back((inverse * value).expand());
    }
    std::vector<std::string> names;
    const std::vector<std::string> solved = block.compute(x);
    for (std::size_t i = 0; i < n; ++i) {
      names.push_back(prefix + std::to_string(i));
      block.line("const double " + names.back() + " = " + solved[i] + ";");
    }
    return names;
  }

  // Writes `result[i] = texts[i];` and the function around the block.
  void finish(const std::string& doc, const std::string& signature, const std::string& result_type,
              CodeBlock& block, const std::vector<std::string>& texts, bool guarded, int cols = 1) {
    std::ostringstream body;
    body << block.text();
    body << "  " << result_type << " result;\n";
    for (std::size_t i = 0; i < texts.size(); ++i) {
      if (cols == 1) {
        body << "  result[" << i << "] = " << texts[i] << ";\n";
      } else {
        body << "  result(" << i / cols << ", " << i % cols << ") = " << texts[i] << ";\n";
      }
    }
    if (guarded) body << "  detail::finite_or_zero(result, guard_activations);\n";
    body << "  return result;\n";
    functions_.push_back({signature.substr(0, signature.find('(')), block.operations()});
    code_ << "\n" << doc << "// operations: " << block.operations() << "\n"
          << "inline " << result_type << " " << signature << " noexcept {\n"
          << body.str() << "}\n";
  }

  static std::string law_arguments() {
    return "const State& state, const ReferenceJets& reference, const Parameters& parameters, const Gains& gains, "
           "[[maybe_unused]] double margin = kDefaultGuardMargin, int* guard_activations = nullptr";
  }

  void plant() {
    CodeBlock block(cse_);
    declare_state(block);
    declare_parameters(block);
    for (int j = 0; j < model_.r(); ++j) {
      block.declare(model_.u[j][0], "u_" + model_.input_names[j], "input[" + std::to_string(j) + "]");
    }
    ExVector derivative;
    for (int k = 1; k < m(); ++k)
      for (int i = 0; i < model_.n(); ++i) derivative.push_back(model_.q[i][k]);
    if (model_.implicit) {
      // M q'' = force + S u, solved numerically (adjugate over the determinant of M).
      const auto& form = *model_.implicit;
      ExVector rhs;
      for (int i = 0; i < model_.n(); ++i) {
        ex e = form.force[i];
        for (int j = 0; j < model_.r(); ++j) e += form.input_matrix[i][j] * model_.u[j][0];
        rhs.push_back(e.expand());
      }
      ExMatrix M = form.mass_matrix;
      for (auto& row : M)
        for (auto& x : row) x = x.expand();
      const std::vector<std::string> names = solve(block, M, rhs, "acceleration_", "det_M", false);
      for (const auto& name : names) {
        const GiNaC::symbol local(name);
        block.bind(local, name);
        derivative.push_back(local);
      }
    } else {
      for (int i = 0; i < model_.n(); ++i) {
        ex e = model_.f[i];
        for (int j = 0; j < model_.r(); ++j) e += model_.B[i][j] * model_.u[j][0];
        derivative.push_back(e.expand());
      }
    }
    finish(std::string("// The plant (eq. 2): ds/dt = (q', ..., q^(m-1), f(s) + B(s) u)") +
               (model_.implicit ? ", with q^(m) from M(q) q^(m) = -h + S u.\n" : ".\n"),
           "plant(const State& state, const Input& input, [[maybe_unused]] const Parameters& parameters)", "State",
           block, block.compute(derivative), false);
  }

  void leftover_law() {
    CodeBlock block(cse_);
    declare_all(block);
    ExVector alpha;
    for (const ex& e : d_.alpha) alpha.push_back(in_q(e));
    guard_singularities(block, alpha, false);
    finish("// The leftover law (eq. 21, 41): u_z1 = L^-1 (v2 - A y2^(0~m-1) - f2y), which makes each leftover\n"
           "// output y2 follow y2^(m) + A y2^(0~m-1) = v2 (eq. 22, 42).\n",
           "leftover_law(" + law_arguments() + ")", "Uz1", block, block.compute(alpha), true);
  }

  void exact_law() {
    if (n1() == 0) return fully_actuated_exact_law();
    CodeBlock block(cse_);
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
    for (const std::string& name : solve(block, gamma, rhs, "uz2_", "det_Gamma")) {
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
    finish("// The exact control law: " + what + "\n// Returns u = P u_z. Divisors are guarded (Remark 3), NaN never leaves.\n",
           "exact_law(" + law_arguments() + ")", "Input", block, block.compute(u), true);
  }

  // Prop. 1: with no z1 the exact law is the leftover law mapped through P; it calls it.
  void fully_actuated_exact_law() {
    CodeBlock block(cse_);
    assert(operations_of("leftover_law") > 0);  // emitted before
    block.line("const Uz1 uz = leftover_law(state, reference, parameters, gains, margin, guard_activations);",
               operations_of("leftover_law"));
    ExVector u;  // u = P u_z
    std::vector<GiNaC::symbol> uz;
    for (int j = 0; j < model_.r(); ++j) {
      uz.emplace_back("uz" + std::to_string(j));
      block.bind(uz.back(), "uz[" + std::to_string(j) + "]");
    }
    for (int i = 0; i < model_.r(); ++i) {
      ex e = 0;
      for (int j = 0; j < model_.r(); ++j) e += d_.input_map[i][j] * uz[j];
      u.push_back(e);
    }
    guard_singularities(block, u, false);
    finish("// The exact control law: u = B^-1 (v - A q^(0~m-1) - f) (Prop. 1, eq. 3-4), the leftover law\n"
           "// mapped through P. Divisors are guarded (Remark 3), NaN never leaves.\n",
           "exact_law(" + law_arguments() + ")", "Input", block, block.compute(u), true);
  }

  void paper_inputs(CodeBlock& block) const {
    declare_state(block);
    declare_parameters(block);
    declare_uz1_jets(block);
  }

  void psi() {
    CodeBlock block(cse_);
    paper_inputs(block);
    ExVector e;
    for (const ex& p : d_.psi) e.push_back(in_q(p));
    finish("// psi of eq. (30): z1^(2m) = psi + zeta z2^(m), with the u_z1 derivatives as inputs (paper form).\n",
           "psi([[maybe_unused]] const State& state, [[maybe_unused]] const Uz1Jets& uz1_jets, "
           "[[maybe_unused]] const Parameters& parameters)",
           "Z1", block, block.compute(e), false);
  }

  void zeta() {
    CodeBlock block(cse_);
    paper_inputs(block);
    ExVector e;
    for (const auto& row : d_.zeta)
      for (const ex& z : row) e.push_back(in_q(z));
    finish("// zeta of eq. (30): the coefficient of z2^(m) in z1^(2m), (n-r) x r.\n",
           "zeta([[maybe_unused]] const State& state, [[maybe_unused]] const Uz1Jets& uz1_jets, "
           "[[maybe_unused]] const Parameters& parameters)",
           "Zeta", block, block.compute(e), false, model_.r());
  }

  void paper_law() {
    CodeBlock block(cse_);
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
    const std::vector<std::string> names = solve(block, gain, rhs, "uz2_", "det_zeta_G22");
    finish("// The paper form of the u_z2 law (eq. 33): u_z2 = -(zeta G22)^-1 (A z1^(0~2m-1) + psi + zeta (f2 + G21 u_z1)\n"
           "// - v1), with u_z1 and its derivatives taken as available signals (uz1_jets(j, k) = u_z1j^(k)).\n",
           "paper_law([[maybe_unused]] const State& state, [[maybe_unused]] const Uz1Jets& uz1_jets, "
           "[[maybe_unused]] const ReferenceJets& reference, [[maybe_unused]] const Parameters& parameters, "
           "[[maybe_unused]] const Gains& gains, double margin = kDefaultGuardMargin, int* guard_activations = nullptr)",
           "Uz2", block, names, true);
  }

  void closed_loop_uz1_jets() {
    CodeBlock block(cse_);
    declare_all(block);
    for (int j = nu1(); j < model_.r(); ++j) {
      block.declare(d_.partition.uz[j][0], "uz2_" + std::to_string(j - nu1()), "uz2[" + std::to_string(j - nu1()) + "]");
    }
    ExVector e;
    for (const auto& row : d_.alpha_jets)
      for (int k = 0; k <= m(); ++k) e.push_back(k < static_cast<int>(row.size()) ? in_q(row[k]) : ex(0));
    emit_intermediates(block, e);
    finish("// The true derivatives of u_z1 = alpha along the closed loop for a given u_z2: result(j, k) = u_z1j^(k),\n"
           "// k = 0..m; the m-th is affine in u_z2 (the loop the paper leaves implicit, docs/design.md §2). Orders that\n"
           "// no law reads (psi does not contain them) are 0.\n",
           "closed_loop_uz1_jets(const State& state, const ReferenceJets& reference, [[maybe_unused]] const Uz2& uz2, "
           "const Parameters& parameters, const Gains& gains, double margin = kDefaultGuardMargin, "
           "int* guard_activations = nullptr)",
           "Uz1Jets", block, block.compute(e), true, m() + 1);
  }

  void output_jets() {
    CodeBlock block(cse_);
    declare_all(block);
    ExVector e;
    for (const auto& jets : d_.output_jets)
      for (const ex& x : jets) e.push_back(in_q(x));
    emit_intermediates(block, e);
    finish("// The controlled outputs' jets along the exact closed loop, output by output: z1^(0~2m-1), then\n"
           "// y2^(0~m-1) (the initial conditions of the linear closed loops, eq. 34 and 42).\n",
           "output_jets([[maybe_unused]] const State& state, [[maybe_unused]] const ReferenceJets& reference, "
           "[[maybe_unused]] const Parameters& parameters, [[maybe_unused]] const Gains& gains, "
           "[[maybe_unused]] double margin = kDefaultGuardMargin, [[maybe_unused]] int* guard_activations = nullptr)",
           "OutputJets", block, block.compute(e), true);
  }

  void singularity_measures() {
    CodeBlock block(cse_);
    declare_all(block);
    // det_Gamma reads the closed-loop u_z1 jets, and through them the guarded det_L (uncounted here).
    block.line("[[maybe_unused]] int* const guard_activations = nullptr;");
    ExVector measures;
    for (const Singularity& s : d_.singularities) measures.push_back(in_q(s.measure));
    emit_intermediates(block, measures);
    const std::vector<std::string> names = block.compute(measures);
    std::vector<std::string> meanings;
    for (const auto& s : d_.singularities) meanings.push_back(s.name + " (" + s.meaning + ")");
    finish("// The singular measures the laws divide by (Remark 3): " + join(meanings, ", ") +
               ".\n// A law clips each to at least `margin` in magnitude and counts the clip.\n",
           "singularity_measures([[maybe_unused]] const State& state, [[maybe_unused]] const ReferenceJets& reference, "
           "[[maybe_unused]] const Parameters& parameters, [[maybe_unused]] const Gains& gains, "
           "[[maybe_unused]] double margin = kDefaultGuardMargin)",
           "Singularities", block, names, false);
  }

  void reference_jets() {
    CodeBlock block(cse_);
    block.bind(time_symbol(), "t");
    ExVector e;
    for (const auto& loop : d_.loops) {
      ex jet = loop.reference;
      for (int k = 0; k < d_.reference_jets; ++k) {
        e.push_back(jet);
        jet = jet.diff(time_symbol());
      }
    }
    e = multiple_angles(e);  // sin(2t) from sin(t), cos(t)
    finish("// The spec's references and their exact derivatives: result(o, k) = r_o^(k)(t).\n",
           "reference_jets([[maybe_unused]] double t)", "ReferenceJets", block, block.compute(e), false,
           d_.reference_jets);
  }

  int operations_of(const std::string& function) const {
    for (const auto& f : functions_)
      if (f.name == function) return f.operations;
    return 0;
  }

  // The whole sampled closed loop in one function, so that the law, the plant's RK4 stages, the
  // references and the linear loops compile together at fixed sizes and overlap (the runtime's
  // loop calls them one by one through law_abi.h).
  void sampled_run() {
    const int n = model_.n() * m();
    int v_operations = 0, linear_operations = 0;
    for (const auto& loop : d_.loops) {
      v_operations += 2 * static_cast<int>(loop.numerator.size()) - 1;
      linear_operations += loop.degree() * (2 * (loop.degree() + 4) - 1);
    }
    // Per sample: the bound test (2 n), the law, the references, v, the linear loops, 4 plant
    // evaluations, three RK4 stages (2 n each) and the update (7 n).
    const int operations = 2 * n + operations_of("exact_law") + operations_of("reference_jets") + v_operations +
                           linear_operations + 4 * operations_of("plant") + 13 * n;
    functions_.push_back({"sampled_run", operations});
    // Straight-line code per output: w+ = (e^(A h) w) + (input gain v), summed in the order of
    // LinearClosedLoop::step (the runtime's loop gives the same numbers).
    std::ostringstream linear;
    int step_offset = 0, w_offset = 0;
    for (int o = 0; o < outputs(); ++o) {
      const int d = d_.loops[o].degree();
      linear << "      {  // " << d_.loops[o].output << "\n        const double ";
      for (int j = 0; j < d; ++j) linear << (j ? ", " : "") << "w" << j << " = linear_state[" << w_offset + j << "]";
      linear << ";\n";
      for (int i = 0; i < d; ++i) {
        const int row = step_offset + i * (d + 4);
        linear << "        linear_state[" << w_offset + i << "] = (";
        for (int j = 0; j < d; ++j) linear << (j ? " + " : "") << "linear_step[" << row + j << "] * w" << j;
        linear << ") + (";
        for (int j = 0; j < 4; ++j) {
          linear << (j ? " + " : "") << "linear_step[" << row + d + j << "] * v_window(" << o << ", " << j << ")";
        }
        linear << ");\n";
      }
      linear << "      }\n";
      step_offset += d * (d + 4);
      w_offset += d;
    }
    code_ << "\n// The sampled closed loop under the exact law, for k = 0..samples: at t_k = k h the law at\n"
          << "// reference_jets(t_k), held over [t_k, t_k + h) while the plant takes one RK4 step from\n"
          << "// `state` (t = 0), and the linear loops advanced from `linear_state` by `linear_step` (per output\n"
          << "// the d x (d + 4) row-major [e^(A h), input gain] on (w, v at t - 2h .. t + h), v = b r^(0~p)).\n"
          << "// Row k of the column-major (samples + 1)-row arrays gets `states`, `inputs`, and per output\n"
          << "// the reference r_o(t_k) and the linear loop's y_o(t_k). Returns k at the first state with an\n"
          << "// entry beyond `limit` or NaN (its row written), else samples + 1. Operations are per sample.\n"
          << "// operations: " << operations << "\n"
          << "inline long sampled_run(State state, const Parameters& parameters, const Gains& gains, double margin, "
             "long samples, double h, double limit, const double* linear_step, double* linear_state, double* states, "
             "double* inputs, double* references, double* linear_outputs, int* guard_activations = nullptr) noexcept {\n"
          << "  const long rows = samples + 1;\n"
          << "  const auto linear_inputs = [&gains](const ReferenceJets& r) {  // v_o = b_o r_o^(0~p)\n"
          << "    Eigen::Matrix<double, kOutputs, 1> v;\n"
          << "    for (int o = 0, g = 0; o < kOutputs; g += kNumeratorTerms[o], ++o) {\n"
          << "      g += kOutputDegrees[o];\n"
          << "      v[o] = 0.0;\n"
          << "      for (int j = 0; j < kNumeratorTerms[o]; ++j) v[o] += gains[g + j] * r(o, j);\n"
          << "    }\n"
          << "    return v;\n"
          << "  };\n"
          << "  Eigen::Matrix<double, kOutputs, 4> v_window = Eigen::Matrix<double, kOutputs, 4>::Zero();\n"
          << "  v_window.col(2) = linear_inputs(reference_jets(-2.0 * h));\n"
          << "  v_window.col(3) = linear_inputs(reference_jets(-h));\n"
          << "  for (long k = 0;; ++k) {\n"
          << "    const ReferenceJets reference = reference_jets(static_cast<double>(k) * h);\n"
          << "    const Input u = exact_law(state, reference, parameters, gains, margin, guard_activations);\n"
          << "    bool diverged = false;\n"
          << "    for (int i = 0; i < kStateSize; ++i) {\n"
          << "      states[i * rows + k] = state[i];\n"
          << "      diverged = diverged || !(std::abs(state[i]) <= limit);\n"
          << "    }\n"
          << "    if (diverged) return k;\n"
          << "    for (int i = 0; i < kInputs; ++i) inputs[i * rows + k] = u[i];\n"
          << "    // The linear loops' step from t_(k-1) to t_k, over v at t_(k-3) .. t_k.\n"
          << "    for (int i = 0; i < 3; ++i) v_window.col(i) = v_window.col(i + 1);\n"
          << "    v_window.col(3) = linear_inputs(reference);\n"
          << "    if (k > 0) {\n" << linear.str() << "    }\n"
          << "    for (int o = 0, w = 0; o < kOutputs; w += kOutputDegrees[o], ++o) {\n"
          << "      references[o * rows + k] = reference(o, 0);\n"
          << "      linear_outputs[o * rows + k] = linear_state[w];\n"
          << "    }\n"
          << "    if (k == samples) return rows;\n"
          << "    State stage;\n"
          << "    const State k1 = plant(state, u, parameters);\n"
          << "    for (int i = 0; i < kStateSize; ++i) stage[i] = state[i] + (h / 2) * k1[i];\n"
          << "    const State k2 = plant(stage, u, parameters);\n"
          << "    for (int i = 0; i < kStateSize; ++i) stage[i] = state[i] + (h / 2) * k2[i];\n"
          << "    const State k3 = plant(stage, u, parameters);\n"
          << "    for (int i = 0; i < kStateSize; ++i) stage[i] = state[i] + h * k3[i];\n"
          << "    const State k4 = plant(stage, u, parameters);\n"
          << "    for (int i = 0; i < kStateSize; ++i) state[i] += (h / 6) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);\n"
          << "  }\n}\n";
  }

  // The plain-C view (runtime/include/hofa/law_abi.h), when that header was included first.
  std::string c_entry() const {
    const std::string ns = ns_ + "::";
    const std::string law_args = "const double* s, const double* r, const double* p, const double* k, double margin";
    const std::string law_maps =
        "Eigen::Map<const State>(s), Eigen::Map<const ReferenceJets>(r), Eigen::Map<const Parameters>(p), "
        "Eigen::Map<const Gains>(k), margin";
    std::ostringstream c;
    c << "\n#ifdef HOFA_LAW_V1_DEFINED\nnamespace " << ns_ << " {\n\n"
      << "static_assert(HOFA_LAW_ABI_VERSION == 2, \"this law fills law ABI version 2: derive it again\");\n\n"
      << "// The law as the plain-C struct of law_abi.h (ABI 2): wrappers of the functions above.\n"
      << "// operations: 0\n"
      << "inline const hofa_law_v1& law_v1() noexcept {\n"
      << "  static const hofa_law_v1 law = {\n"
      << "      2, kModel, kToolVersion, kSpecDigest, kMethod,\n"
      << "      kOrder, kCoordinates, kInputs, kStateSize, kParameters, kOutputs, kReferenceJets, kGains, kOutputJets, kUz1,\n"
      << "      kUz2, kSingularities,\n"
      << "      kStateNames, kInputNames, kOutputNames, " << (model_.parameters.empty() ? "nullptr" : "kParameterNames")
      << ", kGainNames, kOutputDegrees, kNumeratorTerms,\n"
      << "      " << (model_.parameters.empty() ? "nullptr" : "kDefaultParameters")
      << ", kDefaultGains, kOutputMap, kInputMap,\n"
      << "      [](const double* s, const double* u, const double* p, double* ds) {\n"
      << "        Eigen::Map<State> result(ds);\n        result = plant(Eigen::Map<const State>(s), Eigen::Map<const Input>(u), "
         "Eigen::Map<const Parameters>(p));\n      },\n"
      << "      [](" << law_args << ", double* u) {\n"
      << "        int activations = 0;\n"
      << "        Eigen::Map<Input> result(u);\n        result = exact_law(" << law_maps << ", &activations);\n"
      << "        return activations;\n      },\n";
    if (nu1() > 0) {
      c << "      [](" << law_args << ", double* uz1) {\n"
        << "        int activations = 0;\n"
        << "        Eigen::Map<Uz1> result(uz1);\n        result = leftover_law(" << law_maps << ", &activations);\n"
        << "        return activations;\n      },\n";
    } else {
      c << "      nullptr,\n";
    }
    if (n1() > 0) {
      c << "      [](const double* s, [[maybe_unused]] const double* jets, const double* r, const double* p, const double* k,\n"
        << "         double margin,"
        << " double* uz2) {\n"
        << "        int activations = 0;\n"
        << "        Eigen::Map<Uz2> result(uz2);\n        result = paper_law(Eigen::Map<const State>(s), "
        << (nu1() > 0 ? "Eigen::Map<const Uz1Jets>(jets)" : "Uz1Jets()")
        << ", Eigen::Map<const ReferenceJets>(r),\n"
        << "                                         Eigen::Map<const Parameters>(p), Eigen::Map<const Gains>(k), margin, "
           "&activations);\n"
        << "        return activations;\n      },\n";
    } else {
      c << "      nullptr,\n";
    }
    c << "      [](double t, double* r) { Eigen::Map<ReferenceJets> result(r);\n        result = reference_jets(t); },\n"
      << "      [](" << law_args << ", double* jets) {\n"
      << "        int activations = 0;\n"
      << "        Eigen::Map<OutputJets> result(jets);\n        result = output_jets(" << law_maps << ", &activations);\n"
      << "        return activations;\n      },\n"
      << "      [](" << law_args << ", double* measures) {\n"
      << "        Eigen::Map<Singularities> result(measures);\n        result = singularity_measures(" << law_maps << ");\n      },\n"
      << "      [](const double* s, const double* p, const double* k, double margin, long samples, double h, double limit,\n"
      << "         const double* linear_step, double* linear_state, double* states, double* inputs, double* references,\n"
      << "         double* linear_outputs, int* activations) {\n"
      << "        return sampled_run(Eigen::Map<const State>(s), Eigen::Map<const Parameters>(p), Eigen::Map<const Gains>(k),\n"
      << "                           margin, samples, h, limit, linear_step, linear_state, states, inputs, references,\n"
      << "                           linear_outputs, activations);\n"
      << "      },\n"
      << "  };\n  return law;\n}\n\n}  // namespace " << ns_ << "\n"
      << "#ifdef HOFA_DEFINE_C_ENTRY\n"
      << "extern \"C\" const hofa_law_v1* hofa_law_v1_entry(void) { return &" << ns << "law_v1(); }\n"
      << "#endif\n#endif  // HOFA_LAW_V1_DEFINED\n";
    return c.str();
  }

  std::string header() const {
    std::ostringstream h;
    const auto& p = d_.partition;
    std::vector<std::string> output_names, param_names, gain_names, uz_names;
    for (const auto& loop : d_.loops) output_names.push_back(loop.output);
    for (const auto& par : model_.parameters) param_names.push_back(par.name);
    for (std::size_t o = 0; o < d_.a.size(); ++o)
      for (const auto* family : {&d_.a[o], &d_.b[o]})
        for (const auto& g : *family) gain_names.push_back(g.get_name());
    h << "// Autogenerated by hofa " << kVersion << " from " << spec_name_ << ". Do NOT modify by hand:\n"
      << "// edit the spec and run `hofa derive` again.\n"
      << "//\n"
      << "// Model " << model_.name << ", method: " << method_name(d_.method) << ".\n"
      << "// z = Q q with z = (" << join(p.z_names, ", ") << "), z1 = the first " << n1() << ";"
      << " u_z = P^-1 u with u_z = (" << join(p.uz_names, ", ") << "), u_z1 = the first " << nu1() << ".\n"
      << "// Depends on the C++ standard library and Eigen only.\n"
      << "#pragma once\n\n#include <Eigen/Core>\n\n#include <cmath>\n\n"
      << "namespace " << ns_ << " {\n\n";
    const auto constant = [&](const std::string& name, int value, const std::string& comment) {
      h << "constexpr int " << name << " = " << value << ";  // " << comment << "\n";
    };
    constant("kOrder", m(), "m");
    constant("kCoordinates", model_.n(), "n");
    constant("kInputs", model_.r(), "r");
    constant("kStateSize", model_.n() * m(), "s = (q, q', ..., q^(m-1))");
    constant("kParameters", static_cast<int>(model_.parameters.size()), "run-time parameters, spec defaults below");
    constant("kOutputs", outputs(), "controlled outputs: z1, then the leftover y2");
    constant("kReferenceJets", d_.reference_jets, "r_o, r_o', ... per output");
    constant("kGains", gain_count(), "per output: characteristic a_0..a_{d-1}, then numerator b_0..b_p");
    constant("kOutputJets", output_jet_count(), "per output: y^(0~d-1)");
    constant("kUz1", nu1(), "2r - n");
    constant("kUz2", nu2(), "n - r");
    constant("kSingularities", static_cast<int>(d_.singularities.size()), "guarded divisors");
    h << "constexpr double kDefaultGuardMargin = 1e-2;  // |divisor| is kept >= this (Remark 3)\n\n";
    h << "inline constexpr const char* kStateNames[] = {" << quoted_list(model_.state_names()) << "};\n"
      << "inline constexpr const char* kInputNames[] = {" << quoted_list(model_.input_names) << "};\n"
      << "inline constexpr const char* kOutputNames[] = {" << quoted_list(output_names) << "};\n";
    if (!param_names.empty()) h << "inline constexpr const char* kParameterNames[] = {" << quoted_list(param_names) << "};\n";
    h << "inline constexpr const char* kGainNames[] = {" << quoted_list(gain_names) << "};\n";
    h << "inline constexpr int kOutputDegrees[] = {";
    for (int o = 0; o < outputs(); ++o) h << (o ? ", " : "") << d_.loops[o].degree();
    h << "};\ninline constexpr int kNumeratorTerms[] = {";
    for (int o = 0; o < outputs(); ++o) h << (o ? ", " : "") << d_.loops[o].numerator.size();
    h << "};\n\n";
    h << "using State = Eigen::Matrix<double, kStateSize, 1>;\n"
      << "using Input = Eigen::Matrix<double, kInputs, 1>;\n"
      << "using Parameters = Eigen::Matrix<double, kParameters, 1>;\n"
      << "using Gains = Eigen::Matrix<double, kGains, 1>;\n"
      << "using ReferenceJets = Eigen::Matrix<double, kOutputs, kReferenceJets>;  // (o, k) = r_o^(k)\n"
      << "using OutputJets = Eigen::Matrix<double, kOutputJets, 1>;\n"
      << "using Singularities = Eigen::Matrix<double, kSingularities, 1>;\n";
    h << "using Uz1 = Eigen::Matrix<double, kUz1, 1>;\n"
      << "using Uz1Jets = Eigen::Matrix<double, kUz1, kOrder + 1>;  // (j, k) = u_z1j^(k)\n";
    if (n1() > 0) {
      h << "using Uz2 = Eigen::Matrix<double, kUz2, 1>;\n"
        << "using Z1 = Eigen::Matrix<double, kCoordinates - kInputs, 1>;\n"
        << "using Zeta = Eigen::Matrix<double, kCoordinates - kInputs, kInputs>;\n";
    }
    std::vector<std::string> parameter_values, gain_values, output_map, input_map;
    for (const auto& par : model_.parameters) parameter_values.push_back(double_literal(par.value.to_double()));
    for (const auto& loop : d_.loops)
      for (const auto* family : {&loop.characteristic, &loop.numerator})
        for (const auto& c : *family) gain_values.push_back(double_literal(c.to_double()));
    for (int i = 0; i < model_.n(); ++i)
      for (int o = 0; o < outputs(); ++o) {
        output_map.push_back(double_literal(spec_value(p.Q(d_.output_rows[o], i))));
      }
    for (int j = 0; j < model_.r(); ++j)
      for (int i = 0; i < model_.r(); ++i) input_map.push_back(double_literal(spec_value(p.P(i, j))));
    h << "\ninline constexpr const char* kModel = \"" << model_.name << "\";\n"
      << "inline constexpr const char* kMethod = \"" << method_name(d_.method) << "\";\n"
      << "inline constexpr const char* kToolVersion = \"" << kVersion << "\";\n"
      << "inline constexpr const char* kSpecDigest = \"" << spec_digest_ << "\";  // FNV-1a 64 of the spec's canonical text\n";
    if (!parameter_values.empty()) {
      h << "inline constexpr double kDefaultParameters[] = {" << join(parameter_values, ", ") << "};  // the spec's values\n";
    }
    h << "inline constexpr double kDefaultGains[] = {" << join(gain_values, ", ") << "};  // the spec's design\n"
      << "inline constexpr double kOutputMap[] = {" << join(output_map, ", ") << "};  // y = C q, column-major\n"
      << "inline constexpr double kInputMap[] = {" << join(input_map, ", ") << "};  // u = P u_z, column-major\n";
    h << "\n// The spec's parameter values.\n// operations: 0\ninline Parameters default_parameters() noexcept {\n"
      << (parameter_values.empty() ? "  return Parameters();\n" : "  return Eigen::Map<const Parameters>(kDefaultParameters);\n")
      << "}\n\n// The spec's closed-loop design.\n// operations: 0\n"
      << "inline Gains default_gains() noexcept { return Eigen::Map<const Gains>(kDefaultGains); }\n\nnamespace detail {\n"
      << "// Remark 3: keeps a divisor at least `margin` away from zero (NaN included) and counts each clip.\n"
      << "// operations: 2\n"
      << "inline double guard(double value, double margin, int* activations) noexcept {\n"
      << "  if (std::abs(value) >= margin) return value;\n"
      << "  if (activations != nullptr) ++*activations;\n"
      << "  return std::signbit(value) ? -margin : margin;\n}\n\n"
      << "// No NaN or Inf leaves a law: a non-finite entry becomes 0 and counts as a guard activation.\n"
      << "// operations: n + 1 for n entries (a sum and a test)\n"
      << "template <typename Vector>\ninline void finite_or_zero(Vector& v, int* activations) noexcept {\n"
      << "  double sum = 0.0;  // scalar adds: Eigen's packet sum() reloads the entries just stored\n"
      << "  for (int i = 0; i < v.size(); ++i) sum += v.data()[i];\n"
      << "  if (std::isfinite(sum)) return;  // the common case: one test\n"
      << "  for (int i = 0; i < v.size(); ++i) {\n"
      << "    if (std::isfinite(v.data()[i])) continue;\n"
      << "    v.data()[i] = 0.0;\n"
      << "    if (activations != nullptr) ++*activations;\n  }\n}\n}  // namespace detail\n";
    h << code_.str();
    h << "\n}  // namespace " << ns_ << "\n" << c_entry();
    return h.str();
  }

  const Derivation& d_;
  const Model& model_;
  std::string spec_name_;
  std::string spec_digest_;
  std::string ns_;    // the namespace
  std::string file_;  // the file names
  bool cse_;
  std::ostringstream code_;
  std::vector<EmittedFunction> functions_;
};

}  // namespace

std::string spec_digest(const std::string& source) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64
  for (unsigned char c : source) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

Emission emit_controller(const Derivation& derivation, const std::string& spec_name,
                         const std::string& spec_identity, const EmitOptions& options) {
  return Emitter(derivation, spec_name, spec_digest(spec_identity), options).run();
}

}  // namespace hofa
