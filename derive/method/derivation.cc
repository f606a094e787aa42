#include "method/derivation.h"

#include <algorithm>
#include <array>
#include <functional>
#include <iterator>
#include <map>
#include <cassert>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "spec/expression_parser.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"
#include "symbolic/evaluate.h"

namespace hofa {

using GiNaC::ex;

std::string method_name(Method method) {
  switch (method) {
    case Method::kFullyActuated:
      return "fully actuated (Prop. 1)";
    case Method::kOriginalHofa:
      return "original HOFA (Sec. II-B, Assumption 1)";
    case Method::kModifiedHofa:
      return "modified HOFA (Sec. III, Assumption 2)";
  }
  return "";
}

Singularities::const_iterator::const_iterator(const Singularities& all, std::size_t slot) : all_(&all), slot_(slot) {
  while (slot_ < kSlots && !all_->slot(slot_)) ++slot_;
}

Singularities::const_iterator& Singularities::const_iterator::operator++() {
  ++slot_;
  while (slot_ < kSlots && !all_->slot(slot_)) ++slot_;
  return *this;
}

const std::optional<Singularity>& Singularities::slot(std::size_t i) const {
  const std::array<const std::optional<Singularity>*, kSlots> order{&det_L, &det_Gamma, &det_P_inverse};
  return *order.at(i);
}

std::size_t Singularities::size() const { return static_cast<std::size_t>(std::distance(begin(), end())); }

const Singularity& Singularities::operator[](std::size_t i) const {
  const_iterator found = begin();
  for (std::size_t k = 0; k < i && found != end(); ++k) ++found;
  if (found == end()) throw std::out_of_range("Singularities: no " + std::to_string(i) + "-th singularity");
  return *found;
}

GiNaC::ex Derivation::in_state(const GiNaC::ex& e) const {
  GiNaC::exmap values;
  for (const Intermediate& i : intermediates) values[i.symbol] = i.value;
  ex result = e;
  for (std::size_t pass = 0; pass <= intermediates.size(); ++pass) {  // values refer to earlier ones
    const ex next = result.subs(values);
    if (next.is_equal(result)) break;
    result = next;
  }
  return result;
}

GiNaC::ex at_spec_values(const GiNaC::ex& e, const Model& model) {
  GiNaC::exmap values;
  for (const auto& p : model.parameters) values[p.symbol] = p.value;
  return evaluated_precisely(e.subs(values));
}

namespace {

// Rows of constant coefficients: each entry a linear combination of the given symbols whose
// coefficients are numbers or expressions in the parameters (constants, Sec. III).
GiNaC::matrix linear_rows(const std::vector<Text>& entries, const std::vector<GiNaC::symbol>& symbols,
                          const Vocabulary& vocabulary, const Model& model, const std::string& what) {
  GiNaC::exset parameters;
  for (const auto& p : model.parameters) parameters.insert(p.symbol);
  const auto constant = [&](const ex& c) {
    for (const ex& s : symbols_of(c))
      if (parameters.count(s) == 0) return false;
    return true;
  };
  GiNaC::matrix rows(entries.size(), symbols.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ex e = parse_expression(entries[i].text, entries[i].where, vocabulary).expand();
    ex rest = e;
    for (std::size_t j = 0; j < symbols.size(); ++j) {
      const ex c = e.diff(symbols[j]);
      if (!constant(c)) {
        throw Error(entries[i].where, what + " entry '" + entries[i].text + "' is not a constant linear combination");
      }
      rows(i, j) = c;
      rest -= c * symbols[j];
    }
    if (!rest.expand().is_zero()) {
      throw Error(entries[i].where, what + " entry '" + entries[i].text + "' is not a constant linear combination");
    }
  }
  return rows;
}

// The index of the unit vector a row is, or -1.
int unit_index(const GiNaC::matrix& M, unsigned row) {
  int found = -1;
  for (unsigned j = 0; j < M.cols(); ++j) {
    if (M(row, j).is_zero()) continue;
    if (M(row, j) != 1 || found >= 0) return -1;
    found = static_cast<int>(j);
  }
  return found;
}

GiNaC::matrix stack(const GiNaC::matrix& top, const GiNaC::matrix& bottom) {
  GiNaC::matrix M(top.rows() + bottom.rows(), std::max(top.cols(), bottom.cols()));
  for (unsigned i = 0; i < top.rows(); ++i)
    for (unsigned j = 0; j < top.cols(); ++j) M(i, j) = top(i, j);
  for (unsigned i = 0; i < bottom.rows(); ++i)
    for (unsigned j = 0; j < bottom.cols(); ++j) M(top.rows() + i, j) = bottom(i, j);
  return M;
}

// Jets for the transformed variables w = T v: reuse v's symbols where a row of T is a unit
// vector (so names stay the user's), else new symbols `prefix<i>` with a map back to v.
void transformed_jets(const GiNaC::matrix& T, const SymbolJets& v, const std::vector<std::string>& v_names,
                      const std::string& prefix, std::vector<std::string>& names, SymbolJets& jets,
                      GiNaC::exmap& back) {
  for (unsigned i = 0; i < T.rows(); ++i) {
    const int unit = unit_index(T, i);
    if (unit >= 0) {
      names.push_back(v_names[unit]);
      jets.push_back(v[unit]);
      continue;
    }
    names.push_back(prefix + std::to_string(i + 1));
    std::vector<GiNaC::symbol> w;
    for (std::size_t k = 0; k < v[0].size(); ++k) {
      w.emplace_back(jet_name(names.back(), static_cast<int>(k)));
      ex value = 0;
      for (unsigned j = 0; j < T.cols(); ++j) value += T(i, j) * v[j][k];
      back[w.back()] = value;
    }
    jets.push_back(std::move(w));
  }
}

Partition make_partition(const Model& model, const GiNaC::matrix& Q, const GiNaC::matrix& P_inverse,
                         int z1_count, int uz1_count) {
  Partition p;
  p.Q = Q;
  p.P = P_inverse.inverse();
  for (unsigned i = 0; i < p.P.rows(); ++i)
    for (unsigned j = 0; j < p.P.cols(); ++j) p.P(i, j) = p.P(i, j).normal();
  p.P_inverse = P_inverse;
  p.z1_count = z1_count;
  p.uz1_count = uz1_count;
  transformed_jets(Q, model.q, model.coordinate_names, "z", p.z_names, p.z, p.z_to_q);
  transformed_jets(P_inverse, model.u, model.input_names, "uz", p.uz_names, p.uz, p.uz_to_u);
  return p;
}

Partition partition_from_spec(const Model& model, const Spec::Partition& given) {
  const int n = model.n(), r = model.r();
  Vocabulary coordinates, inputs;
  coordinates.context = "in a partition (coordinates and parameters only)";
  inputs.context = "in a partition (inputs and parameters only)";
  for (const auto& parameter : model.parameters) {
    coordinates.add(parameter.name, {parameter.symbol});
    inputs.add(parameter.name, {parameter.symbol});
  }
  std::vector<GiNaC::symbol> q0, u0;
  for (int i = 0; i < n; ++i) {
    coordinates.add(model.coordinate_names[i], {model.q[i][0]});
    q0.push_back(model.q[i][0]);
  }
  for (int j = 0; j < r; ++j) {
    inputs.add(model.input_names[j], {model.u[j][0]});
    u0.push_back(model.u[j][0]);
  }
  const auto expect_count = [&](const std::vector<Text>& entries, int count, const std::string& what,
                                const std::string& why) {
    if (static_cast<int>(entries.size()) != count) {
      throw Error(given.where, "hofa: " + what + " must have " + std::to_string(count) + " entries (" + why +
                                   "), got " + std::to_string(entries.size()));
    }
  };
  expect_count(given.z1, n - r, "z1", "n - r");
  expect_count(given.z2, r, "z2", "r");
  expect_count(given.uz1, 2 * r - n, "uz1", "2r - n");
  expect_count(given.uz2, n - r, "uz2", "n - r");
  const GiNaC::matrix Q = stack(linear_rows(given.z1, q0, coordinates, model, "z1"),
                                linear_rows(given.z2, q0, coordinates, model, "z2"));
  const GiNaC::matrix P_inverse = stack(linear_rows(given.uz1, u0, inputs, model, "uz1"),
                                        linear_rows(given.uz2, u0, inputs, model, "uz2"));
  const auto evaluated = [&](const GiNaC::matrix& M) {
    try {
      return at_spec_values(M.determinant(), model);
    } catch (const std::exception& e) {  // CLN's overflow and underflow
      throw Error(given.where, std::string("hofa: the partition cannot be evaluated at the spec's values (") + e.what() + ")");
    }
  };
  if (evaluated(Q).is_zero()) {
    throw Error(given.where, "hofa: Q (z = Q q) is singular" + std::string(model.parameters.empty() ? "" : " for the spec's parameter values"));
  }
  if (evaluated(P_inverse).is_zero()) {
    throw Error(given.where, "hofa: P (u_z = P^-1 u) is singular" + std::string(model.parameters.empty() ? "" : " for the spec's parameter values"));
  }
  return make_partition(model, Q, P_inverse, n - r, 2 * r - n);
}

// A determinant the law divides by: a guarded inverse symbol (Remark 3), none where constant.
std::optional<Singularity> guarded(const ex& det, const std::string& name, const std::string& meaning) {
  if (GiNaC::is_a<GiNaC::numeric>(det)) return std::nullopt;
  return Singularity{name, meaning, det, GiNaC::symbol("inv_" + name)};
}

// Permutation rows: `first` indices on top, the others below, in order.
GiNaC::matrix selection(int size, const std::vector<int>& first) {
  GiNaC::matrix M(size, size);
  std::vector<int> order = first;
  for (int i = 0; i < size; ++i)
    if (std::find(first.begin(), first.end(), i) == first.end()) order.push_back(i);
  for (int i = 0; i < size; ++i) M(i, order[i]) = 1;
  return M;
}

class Deriver {
 public:
  Deriver(const Model& model, const Spec& spec, const std::map<std::string, LoopDesign>& designs, Partition partition)
      : model_(model), spec_(spec), designs_(designs) {
    d_.model = &model;
    d_.partition = std::move(partition);
  }

  Derivation run() {
    transform();
    check_block_form();
    check_assumption_2();
    select_outputs();
    design();
    if (p().z1_count > 0) paper_form();
    leftover_law();
    exact_law();
    input_map();
    return std::move(d_);
  }

 private:
  const Partition& p() const { return d_.partition; }
  int m() const { return model_.order; }
  int n1() const { return p().z1_count; }
  int nu1() const { return p().uz1_count; }
  int n() const { return model_.n(); }
  int r() const { return model_.r(); }
  const GiNaC::symbol& z(int i, int k) const { return p().z[i][k]; }
  const GiNaC::symbol& uz(int j, int k) const { return p().uz[j][k]; }
  std::string z_name(int i, int k = 0) const { return jet_name(p().z_names[i], k); }

  const SourceLocation& where_row(int i) const {
    static const SourceLocation none;
    const int unit = unit_index(p().Q, i);
    return unit >= 0 ? model_.dynamics_where[unit] : (spec_.partition ? spec_.partition->where : none);
  }

  // u = P u_z. Where P^-1 holds parameters, P = adj(P^-1) / det(P^-1) with the determinant
  // guarded at run time like every divisor (Remark 3): a user may set the parameters.
  void input_map() {
    const GiNaC::matrix& P_inverse = p().P_inverse;
    const ex det = P_inverse.determinant().normal();
    if (GiNaC::is_a<GiNaC::numeric>(det)) {
      for (unsigned i = 0; i < p().P.rows(); ++i) {
        d_.input_map.emplace_back();
        for (unsigned j = 0; j < p().P.cols(); ++j) d_.input_map.back().push_back(p().P(i, j));
      }
      return;
    }
    d_.singularities.det_P_inverse = guarded(det, "det_P_inverse", "det of P^-1, the input map of the partition");
    ExMatrix M(r(), ExVector(r()));
    for (int i = 0; i < r(); ++i)
      for (int j = 0; j < r(); ++j) M[i][j] = P_inverse(i, j);
    d_.input_map = adjugate(M);
    for (auto& row : d_.input_map)
      for (auto& e : row) e = (e.expand() * d_.singularities.det_P_inverse->inverse);
    d_.checks.push_back("P depends on parameters: det(P^-1) = " + to_text(det) + " is guarded at run time");
  }

  // z^(m) = Q f(Q^-1 z) + Q B(Q^-1 z) P u_z   (24)
  void transform() {
    Budget::stage("z = Q q, u = P u_z (24)");
    GiNaC::exmap q_of_z;
    const GiNaC::matrix Q_inverse = p().Q.inverse();
    for (int i = 0; i < n(); ++i)
      for (int k = 0; k < m(); ++k) {
        ex value = 0;
        for (int j = 0; j < n(); ++j) value += Q_inverse(i, j) * z(j, k);
        if (value != model_.q[i][k]) q_of_z[model_.q[i][k]] = value;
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
      d_.Fz.push_back(expand ? fi.subs(q_of_z).expand() : fi.subs(q_of_z));
      for (auto& g : gi) g = expand ? g.subs(q_of_z).expand() : g.subs(q_of_z);
      d_.Gz.push_back(gi);
    }
    q_of_z_ = q_of_z;
    std::ostringstream words;
    words << "Q = " << to_text(p().Q) << ", P = " << to_text(p().P) << " (both invertible)";
    d_.checks.push_back(words.str());
  }

  // (23): the z1 rows of Q B P have zeros in every u_z2 column.
  void check_block_form() {
    Budget::stage("(23) block form");
    for (int i = 0; i < n1(); ++i)
      for (int j = nu1(); j < r(); ++j)
        if (!d_.Gz[i][j].is_zero()) {
          throw MethodRefusal(where_row(i), "(23) block form violated: z1 row '" + z_name(i) + "' is actuated by u_z2 input '" +
                                        p().uz_names[j] + "' through " + to_text(d_.Gz[i][j]) +
                                        "; no partition with this z1 gives a HOFA subsystem");
        }
    if (n1() > 0) d_.checks.push_back("(23) block form: the z1 rows of Q B P have zeros in every u_z2 column");
  }

  // Assumption 2 (25): f1, G1 depend on z1^(0~m-1) and z2, never on z2', z2'', ...
  void check_assumption_2() {
    Budget::stage("Assumption 2");
    for (int i = 0; i < n1(); ++i) {
      ExVector parts{d_.Fz[i]};
      for (int j = 0; j < nu1(); ++j) parts.push_back(d_.Gz[i][j]);
      for (const ex& part : parts)
        for (int l = n1(); l < n(); ++l)
          for (int k = 1; k < m(); ++k)
            if (part.has(z(l, k))) {
              throw MethodRefusal(where_row(i), "Assumption 2 violated: z1 row '" + z_name(i) + "' depends on " +
                                            z_name(l, k) + " (a derivative of z2) through " + to_text(part));
            }
    }
    if (n1() == 0) {
      d_.method = Method::kFullyActuated;
      d_.checks.push_back("fully actuated: r = n, B invertible is checked as det L below");
      return;
    }
    d_.checks.push_back("Assumption 2: z1^(m) = f1(z1^(0~m-1), z2) + G1(z1^(0~m-1), z2) u_z1");
    // Assumption 1 is the special case z1^(m) = g(z1^(0~m-1)) + B1 z2 with no u_z1 and B1
    // constant (parameters only).
    bool original = nu1() == 0;
    for (int i = 0; i < n1() && original; ++i) {
      ex g = d_.Fz[i];
      for (int l = n1(); l < n(); ++l) {
        const ex c = d_.Fz[i].diff(z(l, 0)).expand();
        for (const auto& jets : p().z)
          for (const auto& s : jets) original = original && !c.has(s);
        g -= c * z(l, 0);
      }
      for (int l = n1(); l < n(); ++l) original = original && !g.expand().has(z(l, 0));
    }
    d_.method = original ? Method::kOriginalHofa : Method::kModifiedHofa;
    if (original) d_.checks.push_back("Assumption 1 (7): z1^(m) = g(z1^(0~m-1)) + B1 z2 with B1 constant, no u_z1");
  }

  // The leftover rows y2: z2 rows not actuated by u_z2 (15)-(22).
  void select_outputs() {
    Budget::stage("outputs");
    for (int i = 0; i < n1(); ++i) d_.output_rows.push_back(i);
    std::vector<int> leftover;
    for (int i = n1(); i < n(); ++i) {
      bool free = true;
      for (int j = nu1(); j < r(); ++j) free = free && d_.Gz[i][j].is_zero();
      if (free) leftover.push_back(i);
    }
    if (static_cast<int>(leftover.size()) != nu1()) {
      std::string rows;
      for (int i : leftover) rows += (rows.empty() ? "'" : ", '") + z_name(i) + "'";
      throw MethodRefusal(spec_.partition ? spec_.partition->where : spec_.control_where,
                  "the leftover system needs " + std::to_string(nu1()) + " z2 rows not actuated by u_z2 (2r - n), found " +
                      std::to_string(leftover.size()) + (rows.empty() ? "" : " (" + rows + ")"));
    }
    d_.output_rows.insert(d_.output_rows.end(), leftover.begin(), leftover.end());
  }

  // Closed-loop design per output, gains and reference jets as symbols.
  void design() {
    Budget::stage("closed-loop design");
    std::set<std::string> wanted;
    for (int row : d_.output_rows) wanted.insert(p().z_names[row]);
    for (const auto& c : spec_.control)
      if (!wanted.count(c.output.text)) {
        std::string list;
        for (int row : d_.output_rows) list += (list.empty() ? "" : ", ") + p().z_names[row];
        throw MethodRefusal(c.output.where, "'" + c.output.text + "' is not a controlled output of this partition (outputs: " +
                                        list + ")");
      }
    for (std::size_t o = 0; o < d_.output_rows.size(); ++o) {
      const int row = d_.output_rows[o];
      const std::string& name = p().z_names[row];
      const auto found = std::find_if(spec_.control.begin(), spec_.control.end(),
                                      [&](const Spec::Control& c) { return c.output.text == name; });
      if (found == spec_.control.end()) {
        throw MethodRefusal(spec_.control_where, "control: no design for output '" + name + "'");
      }
      const bool is_z1 = row < n1();
      LoopDesign design = designs_.at(name);  // read once, before any partition
      const int degree = is_z1 ? 2 * m() : m();
      if (design.degree() != degree) {  // the partition's, not the spec's: another may give this output another order
        throw MethodRefusal(found->characteristic.where, "the characteristic polynomial of '" + name + "' has degree " +
                                                             std::to_string(design.degree()) + "; expected " +
                                                             std::to_string(degree) + (is_z1 ? " (2m for a z1 output)" :
                                                                                               " (m for a leftover output)"));
      }
      d_.loops.push_back(std::move(design));
      const LoopDesign& loop = d_.loops.back();
      const int needed = static_cast<int>(loop.numerator.size()) - 1 + (is_z1 ? 0 : m());
      d_.reference_jets = std::max(d_.reference_jets, needed + 1);
    }
    for (std::size_t o = 0; o < d_.loops.size(); ++o) {
      const std::string& name = d_.loops[o].output;
      std::vector<GiNaC::symbol> a, b, ref;
      for (int k = 0; k < d_.loops[o].degree(); ++k) a.emplace_back("a_" + name + "_" + std::to_string(k));
      for (std::size_t k = 0; k < d_.loops[o].numerator.size(); ++k) b.emplace_back("b_" + name + "_" + std::to_string(k));
      for (int k = 0; k <= d_.reference_jets; ++k) ref.emplace_back(jet_name(name + "_ref", k));
      ex v = 0;
      for (std::size_t k = 0; k < b.size(); ++k) v += b[k] * ref[k];
      d_.a.push_back(a);
      d_.b.push_back(b);
      d_.reference.push_back(ref);
      d_.v.push_back(v);
    }
  }

  // D on the paper's jet space: state jets to the next, z^(m-1) to the model (24),
  // u_z jets to the next. Used for the z1 jets in terms of state and u_z1 jets.
  TotalDerivative paper_derivative() const {
    TotalDerivative D;
    for (int i = 0; i < n(); ++i) {
      for (int k = 0; k + 1 < m(); ++k) D.set(z(i, k), z(i, k + 1));
      ex rhs = d_.Fz[i];
      for (int j = 0; j < r(); ++j) rhs += d_.Gz[i][j] * uz(j, 0);
      D.set(z(i, m() - 1), rhs);
    }
    for (int j = 0; j < r(); ++j)
      for (std::size_t k = 0; k + 1 < p().uz[j].size(); ++k) D.set(uz(j, k), uz(j, k + 1));
    return D;
  }

  TotalDerivative free_derivative() const { return hofa::free_derivative({&p().z, &p().uz}); }

  // (26)-(30): psi and zeta by the Leibniz expansion, in state and u_z1 jets.
  void paper_form() {
    Budget::stage("Leibniz expansion (26)-(30)");
    const TotalDerivative D = free_derivative();
    const TotalDerivative Dp = paper_derivative();
    GiNaC::exmap z1_high;  // z1^(k), k >= m, in state and u_z1 jets
    d_.paper_output_jets.assign(n1(), ExVector());
    for (int i = 0; i < n1(); ++i) {
      ex jet = z(i, 0);
      for (int k = 0; k < 2 * m(); ++k) {
        d_.paper_output_jets[i].push_back(jet);
        if (k >= m()) z1_high[z(i, k)] = jet;
        if (k + 1 < 2 * m()) jet = Dp(jet);
      }
    }
    for (int i = 0; i < n1(); ++i) {
      // z1^(2m) = D^m f1 + sum_k C(m,k) (D^k G1) u_z1^(m-k)     (26)
      ex h = D.power(d_.Fz[i], m());
      for (int j = 0; j < nu1(); ++j) {
        ex Gk = d_.Gz[i][j];
        for (int k = 0; k <= m(); ++k) {
          h += GiNaC::binomial(m(), k) * Gk * uz(j, m() - k);
          Gk = D(Gk);
        }
      }
      d_.leibniz.push_back(Budget::check(h.expand()));
      // Affine in z2^(m): the coefficient is zeta, the rest psi   (28)-(30)
      ExVector zeta_row;
      ex psi = d_.leibniz.back();
      for (int l = n1(); l < n(); ++l) {
        const ex c = d_.leibniz.back().diff(z(l, m()));
        if (!c.diff(z(l, m())).is_zero()) {
          throw MethodRefusal(where_row(i), "z1^(2m) of '" + z_name(i) + "' is not affine in '" + z_name(l, m()) + "'");
        }
        zeta_row.push_back(c.subs(z1_high).expand());
        psi -= c * z(l, m());
      }
      d_.psi.push_back(Budget::check(psi.expand().subs(z1_high).expand()));
      d_.zeta.push_back(zeta_row);
    }
    d_.checks.push_back("Leibniz expansion (26)-(30): z1^(2m) = psi + zeta z2^(m)");

    // (32)-(33): zeta G22 u_z2 = v1 - A z1^(0~2m-1) - psi - zeta (f2 + G21 u_z1)
    d_.paper_gain.assign(n1(), ExVector(r() - nu1(), 0));
    for (int i = 0; i < n1(); ++i) {
      ex rhs = d_.v[i] - d_.psi[i];
      for (int k = 0; k < 2 * m(); ++k) rhs -= d_.a[i][k] * d_.paper_output_jets[i][k];
      for (int l = 0; l < r(); ++l) {
        ex f2 = d_.Fz[n1() + l];
        for (int j = 0; j < nu1(); ++j) f2 += d_.Gz[n1() + l][j] * uz(j, 0);
        rhs -= d_.zeta[i][l] * f2;
        for (int j = nu1(); j < r(); ++j) d_.paper_gain[i][j - nu1()] += d_.zeta[i][l] * d_.Gz[n1() + l][j];
      }
      d_.paper_uz2_rhs.push_back(Budget::check(rhs.expand()));
    }
    for (auto& row : d_.paper_gain)
      for (auto& g : row) g = g.expand();
    if (determinant(d_.paper_gain).is_zero()) {
      throw MethodRefusal(where_row(0), "the decoupling block zeta G22 of (33) is identically singular");
    }
  }

  // (41): u_z1 = L^-1 (v2 - A y2^(0~m-1) - f2y), L = G21 on the leftover rows.
  // Fully actuated in manipulator form: M Q^-1 z^(m) = force + S P u_z gives the computed
  // torque u_z = (S P)^-1 (M Q^-1 (v - A z^(0~m-1)) - force), without M^-1 (Prop. 1).
  bool computed_torque(ExMatrix& L, ExVector& rhs) const {
    if (!model_.implicit || n1() > 0) return false;
    const auto& form = *model_.implicit;
    const GiNaC::matrix Q_inverse = p().Q.inverse();
    ExVector w;  // z^(m) the loop asks for, per z row
    for (int o = 0; o < static_cast<int>(d_.output_rows.size()); ++o) {
      const int row = d_.output_rows[o];
      ex e = d_.v[o];
      for (int k = 0; k < m(); ++k) e -= d_.a[o][k] * z(row, k);
      w.resize(std::max<std::size_t>(w.size(), row + 1));
      w[row] = e;
    }
    for (int i = 0; i < n(); ++i) {
      ex e = -form.force[i];
      for (int j = 0; j < n(); ++j)
        for (int l = 0; l < n(); ++l) e += form.mass_matrix[i][j] * Q_inverse(j, l) * w[l];
      rhs.push_back(e.subs(q_of_z_));
      ExVector row(r(), 0);
      for (int j = 0; j < r(); ++j)
        for (int c = 0; c < r(); ++c) row[j] += form.input_matrix[i][c].subs(q_of_z_) * p().P(c, j);
      L.push_back(row);
    }
    return true;
  }

  void leftover_law() {
    Budget::stage("leftover law (41)");
    ExMatrix L;
    ExVector rhs;
    if (computed_torque(L, rhs)) {
      solve_leftover(L, rhs, "computed torque (Prop. 1, manipulator form): u = (S P)^-1 (M (v - A q) + h)");
      return;
    }
    for (int o = n1(); o < static_cast<int>(d_.output_rows.size()); ++o) {
      const int row = d_.output_rows[o];
      L.emplace_back(d_.Gz[row].begin(), d_.Gz[row].begin() + nu1());
      ex e = d_.v[o] - d_.Fz[row];
      for (int k = 0; k < m(); ++k) e -= d_.a[o][k] * z(row, k);
      rhs.push_back(e);
    }
    if (nu1() == 0) return;
    solve_leftover(L, rhs, "leftover law (41)");
  }

  // alpha = L^-1 rhs = adj(L) rhs / det L, the determinant guarded unless constant.
  void solve_leftover(const ExMatrix& L, const ExVector& rhs, const std::string& what) {
    const ex det = determinant(L);
    if (det.expand().is_zero()) {
      std::string rows, inputs;
      for (std::size_t o = n1(); o < d_.output_rows.size(); ++o) rows += (rows.empty() ? "" : ", ") + z_name(d_.output_rows[o]);
      for (int j = 0; j < nu1(); ++j) inputs += (inputs.empty() ? "" : ", ") + p().uz_names[j];
      throw MethodRefusal(where_row(d_.output_rows[n1()]), "the decoupling block L of the leftover law (21), the gain of u_z1 [" +
                                                       inputs + "] on the leftover rows [" + rows +
                                                       "], is identically singular");
    }
    d_.singularities.det_L = guarded(det, "det_L", "det of the leftover gain L, eq. (21)/(41)");
    const ex inverse = d_.singularities.det_L ? ex(d_.singularities.det_L->inverse) : 1 / det;
    const ExMatrix adj = adjugate(L);
    for (int j = 0; j < nu1(); ++j) {
      ex value = 0;
      for (int l = 0; l < nu1(); ++l) value += adj[j][l] * rhs[l];
      d_.alpha.push_back(inverse * value);
      if (d_.singularities.det_L) alpha_numerators_.push_back(value);
    }
    d_.checks.push_back(what + ": det L = " + to_text(det) + " not identically zero");
  }

  // D along the closed loop: u_z1 = alpha, u_z2 a symbol that D must not meet.
  // D along the closed loop with u_z1 and its derivatives as symbols (the jets are
  // intermediates, defined in order), u_z2 a symbol that D must not meet.
  TotalDerivative closed_loop_derivative() const {
    TotalDerivative D;
    for (int i = 0; i < n(); ++i) {
      for (int k = 0; k + 1 < m(); ++k) D.set(z(i, k), z(i, k + 1));
      ex rhs = d_.Fz[i];
      for (int j = 0; j < r(); ++j) rhs += d_.Gz[i][j] * uz(j, 0);
      D.set(z(i, m() - 1), rhs.expand());
    }
    for (int j = 0; j < nu1(); ++j)
      for (std::size_t k = 0; k + 1 < p().uz[j].size(); ++k) D.set(uz(j, k), uz(j, k + 1));
    for (const auto& ref : d_.reference)
      for (std::size_t k = 0; k + 1 < ref.size(); ++k) D.set(ref[k], ref[k + 1]);
    for (int j = nu1(); j < r(); ++j) {
      D.forbid(uz(j, 0), [this, j] {
        throw MethodRefusal(where_row(0), "relative degree below 2m: the closed-loop derivatives of z1 meet u_z2 input '" +
                                      p().uz_names[j] + "' before z1^(2m)");
      });
    }
    return D;
  }

  void exact_law() {
    Budget::stage("exact law");
    TotalDerivative D = closed_loop_derivative();
    for (const Singularity& s : d_.singularities) D.set(s.inverse, (-GiNaC::pow(s.inverse, 2) * D(s.measure)).expand());

    // Closed-loop jets of u_z1 as intermediates, each defined from the previous one by D with
    // the lower jets as symbols (as one derives by hand): u_z1j^(k+1) = D(u_z1j^(k)). Where
    // det L is guarded, alpha_j = inv_det_L N_j and the jets of the numerator N_j are
    // intermediates too (N^(k+1) = D(N^(k))); the closed loop's det L alpha_j reads N_j, and
    // inv_det_L N_j^(k) folds back into alpha_j^(k). Only the orders psi and the z1 jets read are
    // defined, with what they refer to. The top jet u_z1j^(m) is affine in u_z2:
    // = phi_u + gamma_u u_z2, with u_z2 brought out of any intermediate that holds it.
    const bool numerators = !alpha_numerators_.empty();
    const ex inverse_L = numerators ? ex(d_.singularities.det_L->inverse) : ex(1);
    std::vector<std::vector<GiNaC::symbol>> numerator(nu1());
    for (int j = 0; j < nu1() && numerators; ++j) {
      for (int k = 0; k <= m(); ++k) numerator[j].push_back(GiNaC::symbol(jet_name("N_" + p().uz_names[j], k)));
      for (int k = 0; k < m(); ++k) D.set(numerator[j][k], numerator[j][k + 1]);
      numerator_of_[d_.singularities.det_L->measure * uz(j, 0)] = numerator[j][0];
    }
    std::map<ex, ex, GiNaC::ex_is_less> values;  // jet symbol -> value
    std::map<ex, bool, GiNaC::ex_is_less> sees_uz2;
    const std::function<bool(const ex&)> depends_on_uz2 = [&](const ex& e) {
      for (int l = nu1(); l < r(); ++l)
        if (e.has(uz(l, 0))) return true;
      for (const auto& [sym, v] : values)
        if (e.has(sym) && sees_uz2[sym]) return true;
      return false;
    };
    // A defined alpha jet's value where it is a product (inv_det_L N, inv_det_L (N' + ...)),
    // wherever it appears as a factor, back into the jet.
    const auto fold = [&](ex e) {
      for (int i = 0; i < nu1() && numerators; ++i) {
        for (int l = 0; l < m(); ++l) {
          const auto it = values.find(uz(i, l));
          if (it == values.end() || !GiNaC::is_a<GiNaC::mul>(it->second)) continue;
          ex coefficient = 1, rest = 1;
          for (std::size_t f = 0; f < it->second.nops(); ++f) {
            (GiNaC::is_a<GiNaC::numeric>(it->second.op(f)) ? coefficient : rest) *= it->second.op(f);
          }
          e = e.subs(rest == uz(i, l) / coefficient, GiNaC::subs_options::algebraic);
        }
      }
      return e;
    };
    std::function<void(const ex&)> define_references;
    const auto define_jet = [&](const ex& sym, const std::function<ex()>& value, const std::string& name) {
      if (values.count(sym)) return;
      values[sym] = 0;  // in progress: the value refers to strictly lower jets only
      const ex v = value();
      define_references(v);
      values[sym] = v;
      sees_uz2[sym] = depends_on_uz2(v);
      d_.intermediates.push_back({GiNaC::ex_to<GiNaC::symbol>(sym), v, name});
    };
    const std::function<void(int, int)> define_numerator = [&](int j, int k) {
      define_jet(numerator[j][k], [&] {
        if (k == 0) return alpha_numerators_[j];
        define_numerator(j, k - 1);
        return cancel_inverses(D(values.at(numerator[j][k - 1])));
      }, "det_L_alpha_" + p().uz_names[j] + "_d" + std::to_string(k));
    };
    const std::function<void(int, int)> define = [&](int j, int k) {
      define_jet(uz(j, k), [&] {
        if (k == 0) return numerators ? ex(inverse_L * numerator[j][0]) : d_.alpha[j];
        define(j, k - 1);
        const ex v = fold(cancel_inverses(D(values.at(uz(j, k - 1)))));
        return numerators ? v.collect(inverse_L) : v;
      }, "alpha_" + p().uz_names[j] + "_d" + std::to_string(k));
    };
    define_references = [&](const ex& v) {
      for (int i = 0; i < nu1(); ++i) {
        for (int l = 0; l < m(); ++l)
          if (v.has(uz(i, l))) define(i, l);
        for (std::size_t l = 0; l < numerator[i].size(); ++l)
          if (v.has(numerator[i][l])) define_numerator(i, static_cast<int>(l));
      }
    };
    GiNaC::exmap top_jets;  // u_z1j^(m) -> phi_u_j + gamma_u_j u_z2
    GiNaC::exmap top_parts;  // phi_u_j, gamma_u_j -> their values
    d_.alpha_jets.assign(nu1(), ExVector());
    for (int j = 0; j < nu1(); ++j) {
      int needed = 0;
      for (int k = 1; k <= m(); ++k) {
        for (const ex& e : d_.psi) needed = e.has(uz(j, k)) ? k : needed;
        for (const auto& row : d_.paper_output_jets)
          for (const ex& e : row) needed = e.has(uz(j, k)) ? std::max(needed, k) : needed;
      }
      for (int k = 0; k <= std::min(needed, m() - 1); ++k) {
        define(j, k);
        if (sees_uz2[uz(j, k)]) {
          for (int l = nu1(); l < r(); ++l) {
            if (!in_state(values.at(uz(j, k))).expand().has(uz(l, 0))) continue;
            throw MethodRefusal(where_row(0), "relative degree below 2m: the closed-loop derivative " +
                                          jet_name(p().uz_names[j], k) + " of u_z1 = alpha depends on u_z2 input '" +
                                          p().uz_names[l] + "', so z1 does before z1^(2m)");
          }
        }
        d_.alpha_jets[j].push_back(uz(j, k));
      }
      if (needed < m()) continue;
      define(j, m() - 1);
      ex top = fold(cancel_inverses(D(values.at(uz(j, m() - 1)))));
      define_references(top);
      // Bring u_z2 out of the intermediates the top jet reads.
      for (bool changed = true; changed;) {
        changed = false;
        for (const auto& [sym, v] : values) {
          if (sees_uz2[sym] && top.has(sym)) {
            top = top.subs(GiNaC::exmap{{sym, v}});
            changed = true;
          }
        }
      }

      top = fewer_operations(top, Budget::check(top.expand()));
      d_.alpha_jets[j].push_back(top);
      GiNaC::exmap no_uz2;
      for (int l = nu1(); l < r(); ++l) no_uz2[uz(l, 0)] = 0;
      const std::string top_name = "alpha_" + p().uz_names[j] + "_d" + std::to_string(m());
      const GiNaC::symbol phi_u(jet_name(p().uz_names[j], m()) + "|u_z2=0");
      d_.intermediates.push_back({phi_u, top.subs(no_uz2), top_name + "_free"});
      top_parts[phi_u] = top.subs(no_uz2);
      ex split = phi_u;
      for (int l = nu1(); l < r(); ++l) {
        const GiNaC::symbol gamma_u("d" + jet_name(p().uz_names[j], m()) + "/d" + p().uz_names[l]);
        const ex c = top.diff(uz(l, 0));
        if (!c.diff(uz(l, 0)).expand().is_zero()) {
          throw MethodRefusal(where_row(0), "the closed-loop derivative " + jet_name(p().uz_names[j], m()) +
                                        " is not affine in u_z2 '" + p().uz_names[l] + "'");
        }
        d_.intermediates.push_back({gamma_u, c, top_name + "_per_" + p().uz_names[l]});
        top_parts[gamma_u] = c;
        split += gamma_u * uz(l, 0);
      }
      top_jets[uz(j, m())] = split;
    }

    // Closed-loop output jets: the paper-form jets, with the u_z1 jets as intermediates.
    for (std::size_t o = 0; o < d_.output_rows.size(); ++o) {
      const int row = d_.output_rows[o];
      d_.output_jets.push_back(row < n1() ? d_.paper_output_jets[row] : ExVector());
      for (int k = 0; k < d_.loops[o].degree() && row >= n1(); ++k) d_.output_jets[o].push_back(z(row, k));
    }
    if (n1() == 0) return;
    d_.checks.push_back("relative degree: z1^(k), k < 2m, does not depend on u_z2 in the closed loop");

    // z1^(2m) = psi(alpha^(0~m)) + zeta(alpha) (f2 + G21 alpha + G22 u_z2) = Phi + Gamma u_z2
    GiNaC::exmap no_uz2;
    for (int j = nu1(); j < r(); ++j) no_uz2[uz(j, 0)] = 0;
    d_.Gamma.assign(n1(), ExVector());
    for (int i = 0; i < n1(); ++i) {
      ex z1_2m = d_.psi[i].subs(top_jets);
      for (int l = 0; l < r(); ++l) {
        ex z2_m = d_.Fz[n1() + l];
        for (int j = 0; j < r(); ++j) z2_m += d_.Gz[n1() + l][j] * uz(j, 0);
        z1_2m += d_.zeta[i][l] * z2_m;
      }
      z1_2m = simplest_z1_2m(Budget::check(z1_2m.expand()), top_parts);
      for (int j = nu1(); j < r(); ++j) {
        const ex c = z1_2m.diff(uz(j, 0)).expand();
        if (!c.diff(uz(j, 0)).is_zero()) throw MethodRefusal(where_row(i), "z1^(2m) is not affine in u_z2 '" + p().uz_names[j] + "'");
        d_.Gamma[i].push_back(c);
      }
      d_.Phi.push_back(Budget::check(z1_2m.subs(no_uz2).expand()));
      ex rhs = d_.v[i] - d_.Phi[i];
      for (int k = 0; k < 2 * m(); ++k) rhs -= d_.a[i][k] * d_.output_jets[i][k];
      d_.exact_uz2_rhs.push_back(Budget::check(rhs.expand()));
    }
    const ex det = determinant(d_.Gamma);
    if (in_state(det).expand().is_zero()) throw MethodRefusal(where_row(0), "the decoupling block Gamma of the exact law is identically singular");
    d_.singularities.det_Gamma = Singularity{"det_Gamma", "det of Gamma, the u_z2 gain of the exact law", det, GiNaC::symbol("inv_det_Gamma")};
    d_.checks.push_back("exact law: det Gamma not identically zero");
  }

  ex in_state(const ex& e) const { return d_.in_state(e); }

  static int operations_of(const ex& e) {
    CodeBlock block;
    for (const ex& s : symbols_of(e)) block.bind(s, "x");
    (void)block.compute({factor_common(e)});
    return block.operations();
  }

  // Of two forms of one expression, the one that emits fewer operations (ties: the first).
  static ex fewer_operations(const ex& a, const ex& b) { return operations_of(b) < operations_of(a) ? b : a; }

  // z1^(2m) hides sin^2 + cos^2 = 1 behind the guarded 1/det L (the seed's Gamma is
  // u1 (sin^2/cos + cos) = u1/cos, its Phi (sin N'' + 2 u1' th')/cos): with the top jets'
  // values in, times det L^k (k the power of 1/det L), the identity applied, divided back.
  // Kept where it emits fewer operations than z1^(2m) with the top jets as intermediates
  // (their operations counted too).
  ex simplest_z1_2m(const ex& z1_2m, const GiNaC::exmap& top_parts) const {
    if (!d_.singularities.det_L || top_parts.empty()) return z1_2m;
    const Singularity& L = *d_.singularities.det_L;
    ex e = z1_2m.subs(top_parts).expand();
    e = cancel_inverses(e).expand();
    const int k = e.degree(L.inverse);
    if (k <= 0) return z1_2m;
    const ex x = GiNaC::wild();
    ex scaled = cancel_inverses((e * GiNaC::pow(L.measure, k)).expand()).expand();
    scaled = scaled.subs(GiNaC::pow(GiNaC::sin(x), 2) == 1 - GiNaC::pow(GiNaC::cos(x), 2), GiNaC::subs_options::algebraic).expand();
    const ex simplified = cancel_inverses((scaled * GiNaC::pow(L.inverse, k)).expand()).expand();
    int before = operations_of(z1_2m);
    for (const auto& [part, value] : top_parts) before += operations_of(value);
    return operations_of(simplified) < before ? simplified : z1_2m;
  }

  // measure * (1/measure) -> 1 for each guarded determinant: exact where the guard does not
  // clip, and it keeps cos(theta) / cos(theta) out of the emitted code.
  // Likewise det L * alpha_j -> N_j, the numerator alpha_j is formed from (41), once exact_law()
  // has named it: the closed loop's f + G21 alpha then reads as one derives by hand.
  ex cancel_inverses(const ex& e) const {
    ex result = e;
    for (const Singularity& s : d_.singularities) {
      result = result.subs(s.measure * s.inverse == 1, GiNaC::subs_options::algebraic);
    }
    for (const auto& [product, numerator] : numerator_of_) {
      result = result.subs(product == numerator, GiNaC::subs_options::algebraic);
    }
    return result;
  }

  const Model& model_;
  const Spec& spec_;
  const std::map<std::string, LoopDesign>& designs_;  // per output name
  Derivation d_;
  GiNaC::exmap q_of_z_;  // q^(k) -> Q^-1 z^(k), where they differ
  ExVector alpha_numerators_;  // N_j = adj(L)_j rhs of (41), where det L is guarded
  GiNaC::exmap numerator_of_;  // det L * u_z1j -> the symbol of N_j (exact_law())
};

std::vector<std::vector<int>> combinations(int n, int k) {
  std::vector<std::vector<int>> all;
  std::vector<int> pick(k);
  std::function<void(int, int)> next = [&](int start, int depth) {
    if (depth == k) {
      all.push_back(pick);
      return;
    }
    for (int i = start; i < n; ++i) {
      pick[depth] = i;
      next(i + 1, depth + 1);
    }
  };
  next(0, 0);
  return all;
}

}  // namespace

Derivation derive(const Model& model, const Spec& spec) {
  const int n = model.n(), r = model.r();
  if (r > n) throw Error(spec.inputs.back().where, "more inputs than coordinates (over-actuated models are not supported)");
  // The control section's own problems (an unstable root, an improper transfer, a reference
  // that is not a function of t) are the spec's, whatever the partition: reported once, here.
  std::map<std::string, LoopDesign> designs;
  for (const Spec::Control& control : spec.control) designs.emplace(control.output.text, read_loop_design(control));
  if (spec.partition) return Deriver(model, spec, designs, partition_from_spec(model, *spec.partition)).run();
  if (r == n) {
    return Deriver(model, spec, designs, make_partition(model, selection(n, {}), selection(r, {}), 0, r)).run();
  }
  if (2 * r < n) throw Error(spec.inputs.front().where, "fewer than n/2 inputs: the HOFA partition needs 2r >= n");
  // Partition search: z1 among the coordinates, u_z2 among the inputs, in a fixed order. A
  // candidate whose z1 rows of B meet a u_z2 column fails (23) at once, without a derivation;
  // the message shows the first few failures and counts the rest.
  Budget::stage("partition search");
  constexpr long kShown = 4;
  std::string shown;
  long tried = 0, block_form_failures = 0;
  const auto names = [](const std::vector<int>& picked, const std::vector<std::string>& all) {
    std::string text;
    for (int i : picked) text += (text.empty() ? "" : ",") + all[i];
    return text;
  };
  for (const auto& z1 : combinations(n, n - r)) {
    for (const auto& uz2 : combinations(r, n - r)) {
      ++tried;
      Budget::check();
      std::string why;
      int row = -1, column = -1;
      for (int i : z1)
        for (int j : uz2)
          if (row < 0 && !model.B[i][j].is_zero()) row = i, column = j;
      if (row >= 0) {
        ++block_form_failures;
        if (tried <= kShown) {
          why = "(23) block form violated: z1 row '" + model.coordinate_names[row] + "' is actuated by u_z2 input '" +
                model.input_names[column] + "' through " + to_text(model.B[row][column]);
        }
      } else {
        std::vector<int> uz1;
        for (int j = 0; j < r; ++j)
          if (std::find(uz2.begin(), uz2.end(), j) == uz2.end()) uz1.push_back(j);
        std::vector<int> input_order = uz1;
        input_order.insert(input_order.end(), uz2.begin(), uz2.end());
        try {
          return Deriver(model, spec, designs,
                         make_partition(model, selection(n, z1), selection(r, input_order), n - r, 2 * r - n))
              .run();
        } catch (const MethodRefusal& e) {  // this partition's; a problem of the spec is not caught
          why = e.message();
        }
      }
      if (tried <= kShown) {
        shown += "\n  z1 = [" + names(z1, model.coordinate_names) + "], uz2 = [" + names(uz2, model.input_names) + "]: " + why;
      }
    }
  }
  std::string summary = "no HOFA partition found; tried " + std::to_string(tried) + ":" + shown;
  if (tried > kShown) {
    summary += "\n  and " + std::to_string(tried - kShown) + " more (" + std::to_string(block_form_failures) + " of all " +
               std::to_string(tried) + " fail the (23) block form)";
  }
  throw Error(spec.control_where, summary);
}

}  // namespace hofa
