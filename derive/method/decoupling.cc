// The decoupling and the input map: along the closed loop, z1^(2m) = Phi + Gamma u_z2, and the
// law for u_z2 solves Gamma u_z2 = v1 - A z1^(0~2m-1) - Phi (34) with det Gamma guarded
// (Remark 3); then u = P u_z, with det(P^-1) guarded where P^-1 holds parameters.
#include <optional>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"

namespace hofa::steps {

// z1^(2m) = psi(alpha^(0~m)) + zeta(alpha) (f2 + G21 alpha + G22 u_z2) = Phi + Gamma u_z2, and
// Gamma u_z2 = v1 - A z1^(0~2m-1) - Phi.
Decoupling Deriver::decoupling(const TransformedModel& t, const Outputs& o, const PaperForm& paper,
                               const ClosedLoopInputs& inputs, const ClosedLoopJets& jets,
                               const std::optional<Singularity>& det_L, const ExMatrix& output_jets) const {
  GiNaC::exmap no_uz2;
  for (int j = nu1(); j < r(); ++j) no_uz2[uz(j, 0)] = 0;
  Decoupling law;
  law.Gamma.assign(n1(), ExVector());
  for (int i = 0; i < n1(); ++i) {
    const ex z1_2m = simplest_z1_2m(Budget::check(closed_loop_z1_2m(t, paper, inputs, i).expand()),
                                    inputs.top_parts, jets, det_L);
    for (int j = nu1(); j < r(); ++j) {
      const ex c = z1_2m.diff(uz(j, 0)).expand();
      if (!c.diff(uz(j, 0)).is_zero()) {
        throw MethodRefusal(where_row(i), "z1^(2m) of '" + z_words(i) + "' is not affine in u_z2 input '" + uz_words(j) + "'");
      }
      law.Gamma[i].push_back(c);
    }
    law.Phi.push_back(Budget::check(z1_2m.subs(no_uz2).expand()));
    ex rhs = o.v[i] - law.Phi[i];
    for (int k = 0; k < 2 * m(); ++k) rhs -= o.feedback[i][k] * output_jets[i][k];
    law.uz2_rhs.push_back(Budget::check(rhs.expand()));
  }
  const ex det = determinant(law.Gamma);
  if (jets.in_state(det).expand().is_zero()) throw MethodRefusal(where_row(0), "the decoupling block Gamma of the exact law is identically singular");
  law.det_Gamma = Singularity{"det_Gamma", "det of Gamma, the u_z2 gain of the exact law", det,
                              GiNaC::symbol("inv_det_Gamma"), "\\det \\Gamma"};
  return law;
}

// z1_i^(2m) = psi_i with the top jets split, + zeta_i (f2 + G2 u_z), unexpanded.
ex Deriver::closed_loop_z1_2m(const TransformedModel& t, const PaperForm& paper, const ClosedLoopInputs& inputs,
                              int i) const {
  ex z1_2m = paper.psi[i].subs(inputs.top_jets);
  for (int l = 0; l < r(); ++l) {
    ex z2_m = t.Fz[n1() + l];
    for (int j = 0; j < r(); ++j) z2_m += t.Gz[n1() + l][j] * uz(j, 0);
    z1_2m += paper.zeta[i][l] * z2_m;
  }
  return z1_2m;
}

// z1^(2m) hides sin^2 + cos^2 = 1 behind the guarded 1/det L (the seed's Gamma is
// u1 (sin^2/cos + cos) = u1/cos, its Phi (sin N'' + 2 u1' th')/cos): with the top jets'
// values in, times det L^k (k the power of 1/det L), the identity applied, divided back.
// Kept where it emits fewer operations than z1^(2m) with the top jets as intermediates
// (their operations counted too).
ex Deriver::simplest_z1_2m(const ex& z1_2m, const GiNaC::exmap& top_parts, const ClosedLoopJets& jets,
                           const std::optional<Singularity>& det_L) {
  if (!det_L || top_parts.empty()) return z1_2m;
  const Singularity& L = *det_L;
  ex e = z1_2m.subs(top_parts).expand();
  e = jets.cancel_inverses(e).expand();
  const int k = e.degree(L.inverse);
  if (k <= 0) return z1_2m;
  const ex x = GiNaC::wild();
  ex scaled = jets.cancel_inverses((e * GiNaC::pow(L.measure, k)).expand()).expand();
  scaled = scaled.subs(GiNaC::pow(GiNaC::sin(x), 2) == 1 - GiNaC::pow(GiNaC::cos(x), 2), GiNaC::subs_options::algebraic).expand();
  const ex simplified = jets.cancel_inverses((scaled * GiNaC::pow(L.inverse, k)).expand()).expand();
  int before = operations_of(z1_2m);
  for (const auto& [part, value] : top_parts) before += operations_of(value);
  return operations_of(simplified) < before ? simplified : z1_2m;
}

// u = P u_z. Where P^-1 holds parameters, P = adj(P^-1) / det(P^-1) with the determinant
// guarded at run time like every divisor (Remark 3): a user may set the parameters.
InputMap Deriver::input_map() {
  const GiNaC::matrix& P_inverse = p().P_inverse;
  const ex det = P_inverse.determinant().normal();
  InputMap input;
  input.det_P_inverse = guarded(det, "det_P_inverse", "det of P^-1, the input map of the partition", "\\det P^{-1}");
  if (!input.det_P_inverse) {
    for (unsigned i = 0; i < p().P.rows(); ++i) {
      input.map.emplace_back();
      for (unsigned j = 0; j < p().P.cols(); ++j) input.map.back().push_back(p().P(i, j));
    }
    return input;
  }
  ExMatrix M(r(), ExVector(r()));
  for (int i = 0; i < r(); ++i)
    for (int j = 0; j < r(); ++j) M[i][j] = P_inverse(i, j);
  input.map = adjugate(M);
  for (auto& row : input.map)
    for (auto& e : row) e = (e.expand() * input.det_P_inverse->inverse);
  checks_.push_back("P depends on parameters: det(P^-1) = " + to_text(det) + " is guarded at run time");
  return input;
}

}  // namespace hofa::steps
