#include "method/closed_loop_jets.h"

#include <utility>

#include "model/model.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"

namespace hofa {

using GiNaC::ex;

int operations_of(const ex& e) {
  CodeBlock block;
  for (const ex& s : symbols_of(e)) block.bind(s, "x");
  (void)block.compute({factor_common(e)});
  return block.operations();
}

ex fewer_operations(const ex& a, const ex& b) { return operations_of(b) < operations_of(a) ? b : a; }

ClosedLoopJets::ClosedLoopJets(const Partition& partition, int order, const LeftoverLaw& leftover, TotalDerivative D,
                               const SourceLocation& where, RelativeDegreeRefusal relative_degree)
    : partition_(partition),
      leftover_(leftover),
      m_(order),
      nu1_(partition.uz1_count),
      r_(static_cast<int>(partition.uz.size())),
      D_(std::move(D)),
      where_(where),
      relative_degree_(std::move(relative_degree)),
      inverse_L_(numerators() ? ex(leftover.det_L->inverse) : ex(1)),
      numerator_(nu1_) {
  for (int j = 0; j < nu1_ && numerators(); ++j) {
    for (int k = 0; k <= m_; ++k) numerator_[j].push_back(GiNaC::symbol(jet_name("N_" + partition_.uz_names[j], k)));
    for (int k = 0; k < m_; ++k) D_.set(numerator_[j][k], numerator_[j][k + 1]);
    numerator_of_[leftover.det_L->measure * uz(j, 0)] = numerator_[j][0];
  }
}

std::string ClosedLoopJets::jet(int j, int k) const { return jet_name(partition_.uz_names[j], k); }

GiNaC::symbol ClosedLoopJets::lower_jet(int j, int k) {
  define(j, k);
  if (!sees_uz2(uz(j, k))) return uz(j, k);
  for (int l = nu1_; l < r_; ++l) {
    if (!in_state(values_.at(uz(j, k))).expand().has(uz(l, 0))) continue;
    ex before = in_state(values_.at(uz(j, k - 1)));  // k > 0: alpha itself never holds u_z2
    if (leftover_.det_L) before = before.subs(GiNaC::exmap{{leftover_.det_L->inverse, 1 / leftover_.det_L->measure}});
    throw relative_degree_(j, k, l, before);
  }
  return uz(j, k);
}

ClosedLoopJets::TopJet ClosedLoopJets::top_jet(int j) {
  define(j, m_ - 1);
  ex top = fold(cancel_inverses(D_(values_.at(uz(j, m_ - 1)))));
  define_references(top);
  top = bring_out_uz2(top);
  TopJet result;
  result.value = fewer_operations(top, Budget::check(top.expand()));
  GiNaC::exmap no_uz2;
  for (int l = nu1_; l < r_; ++l) no_uz2[uz(l, 0)] = 0;
  const std::string top_name = "alpha_" + partition_.uz_names[j] + "_d" + std::to_string(m_);
  const GiNaC::symbol phi_u(jet(j, m_) + "|u_z2=0");
  const std::string top_latex = to_latex(GiNaC::symbol(jet(j, m_)));
  intermediates_.push_back(
      {phi_u, result.value.subs(no_uz2), top_name + "_free", "\\left." + top_latex + "\\right|_{u_{z2}=0}"});
  result.parts[phi_u] = result.value.subs(no_uz2);
  result.split = phi_u;
  for (int l = nu1_; l < r_; ++l) {
    const GiNaC::symbol gamma_u("d" + jet(j, m_) + "/d" + partition_.uz_names[l]);
    const ex c = result.value.diff(uz(l, 0));
    if (!c.diff(uz(l, 0)).expand().is_zero()) {
      throw MethodRefusal(where_, "the closed-loop derivative " + written_jet(partition_.uz_written[j].text, m_) +
                                      " of u_z1 = alpha is not affine in u_z2 input '" + partition_.uz_written[l].text +
                                      "'");
    }
    intermediates_.push_back({gamma_u, c, top_name + "_per_" + partition_.uz_names[l],
                              "\\frac{\\partial " + top_latex + "}{\\partial " +
                                  to_latex(GiNaC::symbol(partition_.uz_names[l])) + "}"});
    result.parts[gamma_u] = c;
    result.split += gamma_u * uz(l, 0);
  }
  return result;
}

ex ClosedLoopJets::cancel_inverses(const ex& e) const {
  ex result = e;
  if (leftover_.det_L) {
    const Singularity& L = *leftover_.det_L;
    result = result.subs(L.measure * L.inverse == 1, GiNaC::subs_options::algebraic);
  }
  for (const auto& [product, numerator] : numerator_of_) {
    result = result.subs(product == numerator, GiNaC::subs_options::algebraic);
  }
  return result;
}

// u_z1j^(0) = alpha_j (inv_det_L N_j where det L is guarded); u_z1j^(k) = D(u_z1j^(k-1)), with
// 1/det L collected.
void ClosedLoopJets::define(int j, int k) {
  if (!begin_definition(uz(j, k))) return;
  ex value;
  if (k == 0) {
    value = numerators() ? ex(inverse_L_ * numerator_[j][0]) : leftover_.alpha[j];
  } else {
    define(j, k - 1);
    value = fold(next_jet(uz(j, k - 1)));
    if (numerators()) value = value.collect(inverse_L_);
  }
  finish_definition(uz(j, k), value, "alpha_" + partition_.uz_names[j] + "_d" + std::to_string(k));
}

// N_j^(0) = adj(L)_j rhs; N_j^(k) = D(N_j^(k-1)).
void ClosedLoopJets::define_numerator(int j, int k) {
  if (!begin_definition(numerator_[j][k])) return;
  ex value;
  if (k == 0) {
    value = leftover_.numerators[j];
  } else {
    define_numerator(j, k - 1);
    value = next_jet(numerator_[j][k - 1]);
  }
  finish_definition(numerator_[j][k], value, "det_L_alpha_" + partition_.uz_names[j] + "_d" + std::to_string(k));
}

// The jets `value` refers to.
void ClosedLoopJets::define_references(const ex& value) {
  for (int i = 0; i < nu1_; ++i) {
    for (int l = 0; l < m_; ++l)
      if (value.has(uz(i, l))) define(i, l);
    for (std::size_t l = 0; l < numerator_[i].size(); ++l)
      if (value.has(numerator_[i][l])) define_numerator(i, static_cast<int>(l));
  }
}

// False where `symbol` is defined or being defined; else marks it in progress (its value refers
// to strictly lower jets only).
bool ClosedLoopJets::begin_definition(const ex& symbol) {
  if (values_.count(symbol)) return false;
  values_[symbol] = 0;
  return true;
}

void ClosedLoopJets::finish_definition(const ex& symbol, const ex& value, const std::string& name) {
  define_references(value);
  values_[symbol] = value;
  sees_uz2_[symbol] = depends_on_uz2(value);
  intermediates_.push_back({GiNaC::ex_to<GiNaC::symbol>(symbol), value, name, ""});
}

bool ClosedLoopJets::sees_uz2(const ex& symbol) const {
  const auto found = sees_uz2_.find(symbol);
  return found != sees_uz2_.end() && found->second;
}

bool ClosedLoopJets::depends_on_uz2(const ex& e) const {
  for (int l = nu1_; l < r_; ++l)
    if (e.has(uz(l, 0))) return true;
  for (const auto& [symbol, value] : values_)
    if (e.has(symbol) && sees_uz2(symbol)) return true;
  return false;
}

// A defined alpha jet's value where it is a product (inv_det_L N, inv_det_L (N' + ...)),
// wherever it appears as a factor, back into the jet.
ex ClosedLoopJets::fold(ex e) const {
  for (int i = 0; i < nu1_ && numerators(); ++i) {
    for (int l = 0; l < m_; ++l) {
      const auto found = values_.find(uz(i, l));
      if (found == values_.end() || !GiNaC::is_a<GiNaC::mul>(found->second)) continue;
      ex coefficient = 1, rest = 1;
      for (std::size_t f = 0; f < found->second.nops(); ++f) {
        (GiNaC::is_a<GiNaC::numeric>(found->second.op(f)) ? coefficient : rest) *= found->second.op(f);
      }
      e = e.subs(rest == uz(i, l) / coefficient, GiNaC::subs_options::algebraic);
    }
  }
  return e;
}

// D of a defined jet's value, the guarded inverses cancelled.
ex ClosedLoopJets::next_jet(const ex& symbol) const { return cancel_inverses(D_(values_.at(symbol))); }

// u_z2 brought out of the intermediates the top jet reads.
ex ClosedLoopJets::bring_out_uz2(ex top) const {
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& [symbol, value] : values_) {
      if (sees_uz2(symbol) && top.has(symbol)) {
        top = top.subs(GiNaC::exmap{{symbol, value}});
        changed = true;
      }
    }
  }
  return top;
}

}  // namespace hofa
