// The exact law (docs/design.md §2 "Where the paper is implicit"): u_z1 = alpha substituted and
// differentiated along the closed loop (ClosedLoopJets), the relative degree checked (z1^(k),
// k < 2m, free of u_z2), and the closed-loop jets of u_z1 and of the outputs that the
// decoupling (34) reads.
#include <algorithm>
#include <optional>
#include <string>

#include "method/steps.h"
#include "symbolic/budget.h"

namespace hofa::steps {

// D along the closed loop with u_z1 and its derivatives as symbols (the jets are
// intermediates, defined in order), u_z2 a symbol that D must not meet; D(1/det L) by the
// chain rule where det L is guarded.
TotalDerivative Deriver::closed_loop_derivative(const TransformedModel& t, const Outputs& o,
                                                const std::optional<Singularity>& det_L) const {
  TotalDerivative D;
  for (int i = 0; i < n(); ++i) {
    for (int k = 0; k + 1 < m(); ++k) D.set(z(i, k), z(i, k + 1));
    ex rhs = t.Fz[i];
    for (int j = 0; j < r(); ++j) rhs += t.Gz[i][j] * uz(j, 0);
    D.set(z(i, m() - 1), rhs.expand());
  }
  for (int j = 0; j < nu1(); ++j)
    for (std::size_t k = 0; k + 1 < p().uz[j].size(); ++k) D.set(uz(j, k), uz(j, k + 1));
  for (const auto& ref : o.reference)
    for (std::size_t k = 0; k + 1 < ref.size(); ++k) D.set(ref[k], ref[k + 1]);
  for (std::size_t i = 0; i < o.rows.size(); ++i)  // xi_o' = y_o - r_o
    if (!o.integral[i].is_zero()) D.set(GiNaC::ex_to<GiNaC::symbol>(o.integral[i]), z(o.rows[i], 0) - o.reference[i][0]);
  disturbance_rules(D);
  for (int j = nu1(); j < r(); ++j) {
    D.forbid(uz(j, 0), [this, j] {
      throw MethodRefusal(where_row(0), "relative degree below 2m: a closed-loop derivative of z1 below z1^(2m) meets "
                                        "u_z2 input '" + uz_words(j) + "'");
    });
  }
  if (det_L) D.set(det_L->inverse, (-GiNaC::pow(det_L->inverse, 2) * D(det_L->measure)).expand());
  return D;
}

// u_z1j^(k) = D(`before`) depends on u_z2 input l: `before` reads the rate z_i^(m-1) of a row
// that l drives. Where a leftover row's dynamics read it (alpha, their law, then does), the
// refusal stands there and names the rate, the leftover row and the first z1 jet that meets l.
MethodRefusal Deriver::relative_degree_refusal(const TransformedModel& t, const Outputs& o, int j, int k, int l,
                                               const ex& before) const {
  const std::string meets = "'" + uz_words(l) + "'";
  std::string z1_meets = "the derivatives of z1 below z1^(2m) meet it";
  for (int i = 0; i < n1(); ++i)
    if (!t.Gz[i][j].is_zero()) {
      z1_meets = z_words(i, m() + k) + " meets it before " + z_words(i, 2 * m()) + " (z1^(2m))";
      break;
    }
  const std::string alpha_jet = jet_name("alpha", k) + " = " + uz_words(j, k);
  for (int i = 0; i < n(); ++i) {
    const GiNaC::symbol& rate = z(i, m() - 1);
    if (t.Gz[i][l].is_zero() || !before.has(rate)) continue;
    for (std::size_t y = n1(); y < o.rows.size(); ++y) {
      const int row = o.rows[y];
      bool reads = t.Fz[row].has(rate);
      for (int c = 0; c < nu1(); ++c) reads = reads || t.Gz[row][c].has(rate);
      if (!reads) continue;
      return MethodRefusal(where_row(row), "relative degree below 2m: the dynamics of '" + z_words(row) +
                                               "', a leftover row that u_z1 = alpha controls, read " +
                                               z_words(i, m() - 1) + ", and u_z2 input " + meets + " drives " +
                                               z_words(i, m()) + "; so " + alpha_jet + " depends on " + meets +
                                               ", and " + z1_meets + "; choose a partition whose leftover rows do "
                                               "not read the rates of the rows u_z2 drives");
    }
  }
  return MethodRefusal(where_row(0), "relative degree below 2m: " + alpha_jet +
                                         ", a closed-loop derivative of u_z1 = alpha, depends on u_z2 input " + meets +
                                         ", and " + z1_meets);
}

// alpha substituted, differentiated along the closed loop (ClosedLoopJets), and for a z1
// model the coefficient Gamma of u_z2 in z1^(2m) collected.
ExactLaw Deriver::exact_law(const TransformedModel& t, const Outputs& o, const PaperForm& paper,
                            const LeftoverLaw& leftover) {
  Budget::stage("exact law");
  ClosedLoopJets jets(p(), m(), leftover, closed_loop_derivative(t, o, leftover.det_L), where_row(0),
                      [&](int j, int k, int l, const ex& before) { return relative_degree_refusal(t, o, j, k, l, before); });
  ClosedLoopInputs inputs = closed_loop_inputs(jets, paper);
  ExactLaw law;
  law.output_jets = closed_loop_output_jets(o, paper);
  if (n1() > 0) {
    checks_.push_back("relative degree: z1^(k), k < 2m, does not depend on u_z2 in the closed loop");
    law.decoupling = decoupling(t, o, paper, inputs, jets, leftover.det_L, law.output_jets);
    checks_.push_back("exact law: det Gamma not identically zero");
  }
  law.alpha_jets = std::move(inputs.alpha_jets);
  law.intermediates = jets.intermediates();
  return law;
}

// The highest jet of u_z1j that psi and the z1 jets read (0 where none).
int Deriver::highest_jet_read(int j, const PaperForm& paper) const {
  int needed = 0;
  for (int k = 1; k <= m(); ++k) {
    for (const ex& e : paper.psi) needed = e.has(uz(j, k)) ? k : needed;
    for (const auto& row : paper.output_jets)
      for (const ex& e : row) needed = e.has(uz(j, k)) ? std::max(needed, k) : needed;
  }
  return needed;
}

// The closed-loop jets of each u_z1j up to the order read: symbols below m, the top jet's
// value at m.
ClosedLoopInputs Deriver::closed_loop_inputs(ClosedLoopJets& jets, const PaperForm& paper) const {
  ClosedLoopInputs inputs;
  inputs.alpha_jets.assign(nu1(), ExVector());
  for (int j = 0; j < nu1(); ++j) {
    const int needed = highest_jet_read(j, paper);
    for (int k = 0; k <= std::min(needed, m() - 1); ++k) inputs.alpha_jets[j].push_back(jets.lower_jet(j, k));
    if (needed < m()) continue;
    ClosedLoopJets::TopJet top = jets.top_jet(j);
    inputs.alpha_jets[j].push_back(top.value);
    inputs.top_jets[uz(j, m())] = top.split;
    inputs.top_parts.insert(top.parts.begin(), top.parts.end());
  }
  return inputs;
}

// Closed-loop output jets: the paper-form jets, with the u_z1 jets as intermediates; with integral
// action one more, y^(d) = v - sum_k feedback_k y^(k), which the loop assigns.
ExMatrix Deriver::closed_loop_output_jets(const Outputs& o, const PaperForm& paper) const {
  ExMatrix jets;
  for (std::size_t i = 0; i < o.rows.size(); ++i) {
    const int row = o.rows[i];
    jets.push_back(row < n1() ? paper.output_jets[row] : ExVector());
    for (int k = 0; k < o.loops[i].order() && row >= n1(); ++k) jets[i].push_back(z(row, k));
    if (!o.loops[i].integral) continue;
    ex top = o.v[i];
    for (int k = 0; k < o.loops[i].order(); ++k) top -= o.feedback[i][k] * jets[i][k];
    jets[i].push_back(top);
  }
  return jets;
}

}  // namespace hofa::steps
