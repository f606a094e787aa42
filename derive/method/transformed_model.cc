// The transformed model (24): z^(m) = Q f(Q^-1 z) + Q B(Q^-1 z) P u_z = Fz + Gz u_z, and the
// total derivatives D on its jet space (docs/design.md §2 "The jet space and D") that the paper
// form (26)-(33) differentiates with; the exact law's D adds the same disturbance rules.
#include <sstream>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"

namespace hofa::steps {

// z^(m) = Q f(Q^-1 z) + Q B(Q^-1 z) P u_z   (24)
TransformedModel Deriver::transform() {
  Budget::stage("z = Q q, u = P u_z (24)");
  TransformedModel t;
  const GiNaC::matrix Q_inverse = p().Q.inverse();
  for (int i = 0; i < n(); ++i)
    for (int k = 0; k < m(); ++k) {
      ex value = 0;
      for (int j = 0; j < n(); ++j) value += Q_inverse(i, j) * z(j, k);
      if (value != model_.q[i][k]) t.q_of_z[model_.q[i][k]] = value;
    }
  for (int i = 0; i < n(); ++i) {
    ex fi = 0;
    ExVector gi(r(), 0);
    for (int l = 0; l < n(); ++l) {
      fi += p().Q(i, l) * model_.f[l];
      for (int j = 0; j < r(); ++j)
        for (int c = 0; c < r(); ++c) gi[j] += p().Q(i, l) * model_.B[l][c] * p().P(c, j);
    }
    // A manipulator-form model keeps M^-1 unexpanded (its laws use M itself, see leftover_law).
    const bool expand = !model_.implicit;
    t.Fz.push_back(expand ? fi.subs(t.q_of_z).expand() : fi.subs(t.q_of_z));
    for (auto& g : gi) g = expand ? g.subs(t.q_of_z).expand() : g.subs(t.q_of_z);
    t.Gz.push_back(gi);
  }
  std::ostringstream words;
  words << "Q = " << to_text(p().Q) << ", P = " << to_text(p().P) << " (both invertible)";
  checks_.push_back(words.str());
  return t;
}

// D on the paper's jet space: state jets to the next, z^(m-1) to the model (24),
// u_z jets to the next. Used for the z1 jets in terms of state and u_z1 jets.
TotalDerivative Deriver::paper_derivative(const TransformedModel& t) const {
  TotalDerivative D;
  for (int i = 0; i < n(); ++i) {
    for (int k = 0; k + 1 < m(); ++k) D.set(z(i, k), z(i, k + 1));
    ex rhs = t.Fz[i];
    for (int j = 0; j < r(); ++j) rhs += t.Gz[i][j] * uz(j, 0);
    D.set(z(i, m() - 1), rhs);
  }
  for (int j = 0; j < r(); ++j)
    for (std::size_t k = 0; k + 1 < p().uz[j].size(); ++k) D.set(uz(j, k), uz(j, k + 1));
  disturbance_rules(D);
  return D;
}

TotalDerivative Deriver::free_derivative() const {
  return hofa::free_derivative({&p().z, &p().uz, &model_.disturbance_jets});
}

// The observer's disturbances, where the model has them: each jet to the next.
void Deriver::disturbance_rules(TotalDerivative& D) const {
  for (const auto& jets : model_.disturbance_jets)
    for (std::size_t k = 0; k + 1 < jets.size(); ++k) D.set(jets[k], jets[k + 1]);
}

}  // namespace hofa::steps
