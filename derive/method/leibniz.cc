// The paper form: z1^(2m) = D^m f1 + sum_k C(m,k) (D^k G1) u_z1^(m-k) by the Leibniz expansion
// (26), affine in z2^(m): its coefficient zeta, the rest psi (28)-(30); with z2^(m) = f2 + G2 u_z,
// (32) and the u_z2 law (33) with the u_z1 jets as available signals.
#include "method/steps.h"
#include "symbolic/budget.h"

namespace hofa::steps {

// (26)-(30): psi and zeta by the Leibniz expansion, in state and u_z1 jets.
PaperForm Deriver::paper_form(const TransformedModel& t, const Outputs& o) {
  Budget::stage("Leibniz expansion (26)-(30)");
  const TotalDerivative D = free_derivative();
  PaperForm paper;
  paper.output_jets = paper_output_jets(t);
  GiNaC::exmap z1_high;  // z1^(k), k >= m, in state and u_z1 jets
  for (int i = 0; i < n1(); ++i)
    for (int k = m(); k < 2 * m(); ++k) z1_high[z(i, k)] = paper.output_jets[i][k];
  for (int i = 0; i < n1(); ++i) leibniz_expansion(t, D, z1_high, i, paper);
  checks_.push_back("Leibniz expansion (26)-(30): z1^(2m) = psi + zeta z2^(m)");
  paper_uz2_law(t, o, paper);
  return paper;
}

// z1^(k), k = 0..2m-1, by the paper's D, in state and u_z1 jets.
ExMatrix Deriver::paper_output_jets(const TransformedModel& t) const {
  const TotalDerivative Dp = paper_derivative(t);
  ExMatrix jets(n1(), ExVector());
  for (int i = 0; i < n1(); ++i) {
    ex jet = z(i, 0);
    for (int k = 0; k < 2 * m(); ++k) {
      jets[i].push_back(jet);
      if (k + 1 < 2 * m()) jet = Dp(jet);
    }
  }
  return jets;
}

// Row i of (26)-(30): paper.leibniz, psi and zeta.
void Deriver::leibniz_expansion(const TransformedModel& t, const TotalDerivative& D, const GiNaC::exmap& z1_high,
                                int i, PaperForm& paper) const {
  // z1^(2m) = D^m f1 + sum_k C(m,k) (D^k G1) u_z1^(m-k)     (26)
  ex h = D.power(t.Fz[i], m());
  for (int j = 0; j < nu1(); ++j) {
    ex Gk = t.Gz[i][j];
    for (int k = 0; k <= m(); ++k) {
      h += GiNaC::binomial(m(), k) * Gk * uz(j, m() - k);
      Gk = D(Gk);
    }
  }
  paper.leibniz.push_back(Budget::check(h.expand()));
  // Affine in z2^(m): the coefficient is zeta, the rest psi   (28)-(30)
  ExVector zeta_row;
  ex psi = paper.leibniz.back();
  for (int l = n1(); l < n(); ++l) {
    const ex c = paper.leibniz.back().diff(z(l, m()));
    if (!c.diff(z(l, m())).is_zero()) {
      throw MethodRefusal(where_row(i), "z1^(2m) of '" + z_words(i) + "' is not affine in '" + z_words(l, m()) + "'");
    }
    zeta_row.push_back(c.subs(z1_high).expand());
    psi -= c * z(l, m());
  }
  paper.psi.push_back(Budget::check(psi.expand().subs(z1_high).expand()));
  paper.zeta.push_back(zeta_row);
}

// (32)-(33): zeta G22 u_z2 = v1 - A z1^(0~2m-1) - psi - zeta (f2 + G21 u_z1): paper.gain and
// paper.uz2_rhs.
void Deriver::paper_uz2_law(const TransformedModel& t, const Outputs& o, PaperForm& paper) const {
  paper.gain.assign(n1(), ExVector(r() - nu1(), 0));
  for (int i = 0; i < n1(); ++i) {
    ex rhs = o.v[i] - paper.psi[i];
    for (int k = 0; k < 2 * m(); ++k) rhs -= o.feedback[i][k] * paper.output_jets[i][k];
    for (int l = 0; l < r(); ++l) {
      ex f2 = t.Fz[n1() + l];
      for (int j = 0; j < nu1(); ++j) f2 += t.Gz[n1() + l][j] * uz(j, 0);
      rhs -= paper.zeta[i][l] * f2;
      for (int j = nu1(); j < r(); ++j) paper.gain[i][j - nu1()] += paper.zeta[i][l] * t.Gz[n1() + l][j];
    }
    paper.uz2_rhs.push_back(Budget::check(rhs.expand()));
  }
  for (auto& row : paper.gain)
    for (auto& g : row) g = g.expand();
  if (determinant(paper.gain).is_zero()) {
    ExMatrix G22;
    for (int l = n1(); l < n(); ++l) G22.emplace_back(t.Gz[l].begin() + nu1(), t.Gz[l].end());
    throw MethodRefusal(where_row(0), "the decoupling block zeta G22 of (33) is identically singular: zeta = " +
                                          readable(paper.zeta) + " (the gain of z2^(m) in z1^(2m)), G22 = " +
                                          readable(G22) + " (the gain of u_z2 in z2^(m)); choose u_z2 among the inputs that drive "
                                          "the z2 rows zeta sees");
  }
}

}  // namespace hofa::steps
