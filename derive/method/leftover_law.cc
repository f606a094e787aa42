// The leftover law (21), (41): u_z1 = alpha = L^-1 (v2 - A y2^(0~m-1) - f2y), L = G21 on the
// leftover rows, det L guarded unless constant (Remark 3); for a fully actuated model (r = n,
// Prop. 1) the whole law, in the manipulator form the computed torque, and where B is singular
// the refusal that names the combination of the q^(m) no input drives.
#include <algorithm>
#include <cassert>
#include <optional>
#include <string>
#include <vector>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"

namespace hofa::steps {

namespace {

// The first row of a singular square matrix that is a combination of the rows above it: its
// index, the independent rows above it (`basis`) and its coefficients on them.
struct DependentRow {
  int row = 0;
  std::vector<int> basis;
  ExVector coefficients;
};

DependentRow first_dependent_row(const ExMatrix& L) {
  DependentRow found;
  const unsigned columns = L.empty() ? 0 : static_cast<unsigned>(L[0].size());
  for (std::size_t i = 0; i < L.size(); ++i) {
    GiNaC::matrix rows(static_cast<unsigned>(found.basis.size()) + 1, columns);
    for (std::size_t b = 0; b <= found.basis.size(); ++b)
      for (unsigned c = 0; c < columns; ++c) rows(b, c) = L[b < found.basis.size() ? found.basis[b] : i][c];
    if (rows.rank() > found.basis.size()) {
      found.basis.push_back(static_cast<int>(i));
      continue;
    }
    // L_i = sum_b c_b L_basis[b]: the transposed basis times c is L_i's column.
    GiNaC::matrix transposed(columns, static_cast<unsigned>(found.basis.size())), unknowns(transposed.cols(), 1),
        target(columns, 1);
    for (unsigned c = 0; c < columns; ++c) {
      target(c, 0) = L[i][c];
      for (std::size_t b = 0; b < found.basis.size(); ++b) transposed(c, static_cast<unsigned>(b)) = L[found.basis[b]][c];
    }
    for (unsigned b = 0; b < unknowns.rows(); ++b) unknowns(b, 0) = GiNaC::symbol("c" + std::to_string(b));
    const GiNaC::matrix solution = transposed.solve(unknowns, target);
    found.row = static_cast<int>(i);
    for (unsigned b = 0; b < solution.rows(); ++b) found.coefficients.push_back(solution(b, 0).normal());
    return found;
  }
  assert(false && "first_dependent_row: the matrix is not singular");
  return found;
}

}  // namespace

// (41): u_z1 = L^-1 (v2 - A y2^(0~m-1) - f2y), L = G21 on the leftover rows.
LeftoverLaw Deriver::leftover_law(const TransformedModel& t, const Outputs& o) {
  Budget::stage("leftover law (41)");
  if (const std::optional<LeftoverSystem> torque = computed_torque(t, o)) {
    return solve_leftover(o, *torque, "computed torque (Prop. 1, manipulator form): u = (S P)^-1 (M (v - A q) + h)");
  }
  if (nu1() == 0) return {};
  return solve_leftover(o, leftover_rows(t, o), "leftover law (41)");
}

// L = G21 and rhs = v2 - A y2^(0~m-1) - f2y on the leftover rows.
LeftoverSystem Deriver::leftover_rows(const TransformedModel& t, const Outputs& o) const {
  LeftoverSystem system;
  for (int i = n1(); i < static_cast<int>(o.rows.size()); ++i) {
    const int row = o.rows[i];
    system.L.emplace_back(t.Gz[row].begin(), t.Gz[row].begin() + nu1());
    ex e = o.v[i] - t.Fz[row];
    for (int k = 0; k < m(); ++k) e -= o.feedback[i][k] * z(row, k);
    system.rhs.push_back(e);
  }
  return system;
}

// Fully actuated in manipulator form: M Q^-1 z^(m) = force + S P u_z gives the computed
// torque u_z = (S P)^-1 (M Q^-1 (v - A z^(0~m-1)) - force), without M^-1 (Prop. 1).
std::optional<LeftoverSystem> Deriver::computed_torque(const TransformedModel& t, const Outputs& o) const {
  if (!model_.implicit || n1() > 0) return std::nullopt;
  const auto& form = *model_.implicit;
  const GiNaC::matrix Q_inverse = p().Q.inverse();
  ExVector w;  // z^(m) the loop asks for, per z row
  for (int i = 0; i < static_cast<int>(o.rows.size()); ++i) {
    const int row = o.rows[i];
    ex e = o.v[i];
    for (int k = 0; k < m(); ++k) e -= o.feedback[i][k] * z(row, k);
    w.resize(std::max<std::size_t>(w.size(), row + 1));
    w[row] = e;
  }
  LeftoverSystem system;
  for (int i = 0; i < n(); ++i) {
    ex e = -form.force[i];
    for (int j = 0; j < n(); ++j)
      for (int l = 0; l < n(); ++l) e += form.mass_matrix[i][j] * Q_inverse(j, l) * w[l];
    system.rhs.push_back(e.subs(t.q_of_z));
    ExVector row(r(), 0);
    for (int j = 0; j < r(); ++j)
      for (int c = 0; c < r(); ++c) row[j] += form.input_matrix[i][c].subs(t.q_of_z) * p().P(c, j);
    system.L.push_back(row);
  }
  return system;
}

// alpha = L^-1 rhs = adj(L) rhs / det L, the determinant guarded unless constant.
LeftoverLaw Deriver::solve_leftover(const Outputs& o, const LeftoverSystem& system, const std::string& what) {
  const ex det = determinant(system.L);
  if (det.expand().is_zero()) {
    if (n1() == 0) throw rank_deficient_inputs(o, system);
    std::vector<std::string> leftover, inputs;
    for (std::size_t i = n1(); i < o.rows.size(); ++i) leftover.push_back(z_words(o.rows[i]));
    for (int j = 0; j < nu1(); ++j) inputs.push_back(uz_words(j));
    throw MethodRefusal(where_row(o.rows[n1()]), "the decoupling block L of the leftover law (21), the gain of u_z1 [" +
                                                     join(inputs, ", ") + "] on the leftover rows [" +
                                                     join(leftover, ", ") + "], is identically singular");
  }
  LeftoverLaw law;
  law.det_L = guarded(det, "det_L", "det of the leftover gain L, eq. (21)/(41)", "\\det L");
  const ex inverse = law.det_L ? ex(law.det_L->inverse) : 1 / det;
  const ExMatrix adj = adjugate(system.L);
  for (int j = 0; j < nu1(); ++j) {
    ex value = 0;
    for (int l = 0; l < nu1(); ++l) value += adj[j][l] * system.rhs[l];
    law.alpha.push_back(inverse * value);
    if (law.det_L) law.numerators.push_back(value);
  }
  checks_.push_back(what + ": det L = " + to_text(det) + " not identically zero");
  return law;
}

// A fully actuated model (r = n, Prop. 1) whose input gain (B, or S P in the manipulator form)
// is singular: the refusal names the first row that is a combination of the rows above it, and
// so the combination of the q^(m) that no input drives.
MethodRefusal Deriver::rank_deficient_inputs(const Outputs& o, const LeftoverSystem& system) const {
  const bool manipulator = model_.implicit.has_value();
  const auto row_words = [&](int i) {  // the system's row i: a z row, or the manipulator's row of coordinate i
    return manipulator ? model_.coordinate_names[i] : z_words(o.rows[i]);
  };
  const DependentRow dependent = first_dependent_row(system.L);
  const auto jet_symbol = [&](int i) { return GiNaC::symbol(written_jet(row_words(i), manipulator ? 0 : m())); };
  ex combination = 0;
  for (std::size_t k = 0; k < dependent.basis.size(); ++k) combination += dependent.coefficients[k] * jet_symbol(dependent.basis[k]);
  const std::string row = to_text(jet_symbol(dependent.row)), rows = readable(combination);
  const std::string rank = std::to_string(dependent.basis.size());
  const std::string drive = manipulator ? "the row of '" + row + "' of M q'' + h = S u exactly as the combination " +
                                              rows + " of its rows"
                                        : row + " exactly as they drive " + rows + " (" + row + " - (" + rows +
                                              ") is free of them)";
  const SourceLocation& where = manipulator ? model_.dynamics_where[dependent.row] : where_row(o.rows[dependent.row]);
  return MethodRefusal(where, "fully actuated (r = n = " + std::to_string(n()) + ") needs " +
                                  (manipulator ? "the input matrix S" : "B") + " invertible (Prop. 1), but it has rank " +
                                  rank + ": the inputs drive " + drive + "; the model is underactuated, with " + rank +
                                  " independent input combinations: write it with " + rank +
                                  " inputs, and hofa searches a HOFA partition");
}

}  // namespace hofa::steps
