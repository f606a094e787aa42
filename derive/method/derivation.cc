#include "method/derivation.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "method/closed_loop_jets.h"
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

GiNaC::ex substitute_intermediates(const GiNaC::ex& e, const std::vector<Derivation::Intermediate>& intermediates) {
  GiNaC::exmap values;
  for (const Derivation::Intermediate& i : intermediates) values[i.symbol] = i.value;
  ex result = e;
  for (std::size_t pass = 0; pass <= intermediates.size(); ++pass) {  // values refer to earlier ones
    const ex next = result.subs(values);
    if (next.is_equal(result)) break;
    result = next;
  }
  return result;
}

GiNaC::ex Derivation::in_state(const GiNaC::ex& e) const { return substitute_intermediates(e, intermediates); }

std::string written_jet(const std::string& text, int k) {
  const bool name = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
  return k == 0 || name ? jet_name(text, k) : jet_name("(" + text + ")", k);
}

GiNaC::ex at_spec_values(const GiNaC::ex& e, const Model& model) {
  GiNaC::exmap values;
  for (const auto& p : model.parameters) values[p.symbol] = p.value;
  return evaluated_precisely(e.subs(values));
}

namespace {

// At most this many nodes in an expression that a message simplifies: normal() and factor() are
// cheap on a gain or a coefficient, and may grow without bound on a large expression.
constexpr int kMaxReadableNodes = 400;

bool has_at_most_nodes(const ex& e, int limit) {
  int nodes = 0;
  for (auto it = e.preorder_begin(); it != e.preorder_end() && nodes <= limit; ++it) ++nodes;
  return nodes <= limit;
}

// e as a message shows it: the shortest text among e, its normal form (one fraction, common
// factors cancelled), that with the common factors of numerator and denominator taken out, and
// that factored, so the ball on a beam's zeta reads -5*cos(theta)*g/7 and not as two fractions
// over one denominator. Ties keep the earlier form; the texts are to_text's, the same in every
// run.
std::string readable(const ex& e) {
  std::string best = to_text(e);
  if (!has_at_most_nodes(e, kMaxReadableNodes)) return best;
  try {
    const ex normal = e.normal();
    const ex parts = GiNaC::numer_denom(normal);
    const ex common = GiNaC::collect_common_factors(parts.op(0)) / GiNaC::collect_common_factors(parts.op(1));
    for (const ex& form : {normal, common, GiNaC::factor(normal, GiNaC::factor_options::all)}) {
      if (std::string text = to_text(form); text.size() < best.size()) best = std::move(text);
    }
  } catch (const std::exception&) {  // a form GiNaC cannot take (a pole it meets): e as it is
  }
  return best;
}

std::string readable(const ExMatrix& M) {
  std::vector<std::string> rows;
  for (const ExVector& row : M) {
    std::vector<std::string> entries;
    for (const ex& e : row) entries.push_back(readable(e));
    rows.push_back("[" + join(entries, ", ") + "]");
  }
  return "[" + join(rows, ", ") + "]";
}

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

// Row i of T in the spec's words: the name of the unit vector it is (and for a coordinate, its
// dynamics' place), else the entry the spec gives for it.
Text written_row(const GiNaC::matrix& T, unsigned i, const std::vector<std::string>& names,
                 const std::vector<SourceLocation>& places, const std::vector<Text>& entries) {
  const int unit = unit_index(T, i);
  if (unit >= 0) return {names[unit], places.empty() ? SourceLocation{} : places[unit]};
  return entries.at(i);
}

// `given`: the spec's hofa: section, where the partition is the spec's (for the rows' words).
Partition make_partition(const Model& model, const GiNaC::matrix& Q, const GiNaC::matrix& P_inverse,
                         int z1_count, int uz1_count, const Spec::Partition* given = nullptr) {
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
  std::vector<Text> z_entries, uz_entries;
  if (given) {
    z_entries = given->z1;
    z_entries.insert(z_entries.end(), given->z2.begin(), given->z2.end());
    uz_entries = given->uz1;
    uz_entries.insert(uz_entries.end(), given->uz2.begin(), given->uz2.end());
  }
  for (unsigned i = 0; i < Q.rows(); ++i)
    p.z_written.push_back(written_row(Q, i, model.coordinate_names, model.dynamics_where, z_entries));
  for (unsigned j = 0; j < P_inverse.rows(); ++j)
    p.uz_written.push_back(written_row(P_inverse, j, model.input_names, {}, uz_entries));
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
  return make_partition(model, Q, P_inverse, n - r, 2 * r - n, &given);
}

// The constant vectors w (numbers and parameters) with A w = 0 identically, A's entries being
// functions of the state: a basis, one vector per free column of the reduced row echelon form
// of the equations that every monomial of the state's coefficient be zero. Each row of A is first
// brought over one denominator, so that 1/m and cos(theta)/m compare term by term.
std::vector<ExVector> constant_null_space(const ExMatrix& A, std::size_t columns, const Model& model) {
  GiNaC::exset parameters;
  for (const auto& p : model.parameters) parameters.insert(p.symbol);
  const auto constant = [&](const ex& factor) {
    for (const ex& s : symbols_of(factor))
      if (parameters.count(s) == 0) return false;
    return true;
  };
  std::vector<ExVector> equations;
  for (const ExVector& row : A) {
    ExVector numerators, denominators;
    for (const ex& e : row) {
      const ex parts = GiNaC::numer_denom(e.normal());
      numerators.push_back(parts.op(0));
      denominators.push_back(parts.op(1));
    }
    std::map<ex, ExVector, GiNaC::ex_is_less> coefficients;  // a monomial of the state -> its equation
    for (std::size_t j = 0; j < columns; ++j) {
      ex scaled = numerators[j];
      for (std::size_t k = 0; k < columns; ++k) scaled *= k == j ? ex(1) : denominators[k];
      const ex terms = Budget::check(scaled.expand());
      for (std::size_t t = 0; t < (GiNaC::is_a<GiNaC::add>(terms) ? terms.nops() : 1); ++t) {
        const ex term = GiNaC::is_a<GiNaC::add>(terms) ? terms.op(t) : terms;
        ex coefficient = 1, monomial = 1;
        for (std::size_t f = 0; f < (GiNaC::is_a<GiNaC::mul>(term) ? term.nops() : 1); ++f) {
          const ex factor = GiNaC::is_a<GiNaC::mul>(term) ? term.op(f) : term;
          (constant(factor) ? coefficient : monomial) *= factor;
        }
        ExVector& equation = coefficients.try_emplace(monomial, ExVector(columns, 0)).first->second;
        equation[j] += coefficient;
      }
    }
    for (auto& [monomial, equation] : coefficients) equations.push_back(std::move(equation));
  }
  // Reduced row echelon form, pivots in column order.
  std::vector<std::size_t> pivots;
  std::size_t rank = 0;
  for (std::size_t c = 0; c < columns && rank < equations.size(); ++c) {
    std::size_t pivot = rank;
    while (pivot < equations.size() && equations[pivot][c].normal().is_zero()) ++pivot;
    if (pivot == equations.size()) continue;
    std::swap(equations[rank], equations[pivot]);
    const ex lead = equations[rank][c];
    for (ex& e : equations[rank]) e = (e / lead).normal();
    for (std::size_t i = 0; i < equations.size(); ++i) {
      if (i == rank || equations[i][c].normal().is_zero()) continue;
      const ex factor = equations[i][c];
      for (std::size_t k = 0; k < columns; ++k) equations[i][k] = (equations[i][k] - factor * equations[rank][k]).normal();
    }
    pivots.push_back(c);
    ++rank;
  }
  std::vector<ExVector> basis;
  for (std::size_t free = 0; free < columns; ++free) {
    if (std::find(pivots.begin(), pivots.end(), free) != pivots.end()) continue;
    ExVector w(columns, 0);
    w[free] = 1;
    for (std::size_t p = 0; p < pivots.size(); ++p) w[pivots[p]] = (-equations[p][free]).normal();
    basis.push_back(std::move(w));
  }
  return basis;
}

// Input combinations for z1 rows whose inputs are `rows` (of Q B) that meet (23): u_z2 along
// n - r constant directions those rows do not see, u_z1 the combinations that do not see u_z2's
// directions (so that P^-1 P is the identity on them). Empty where there are too few directions.
struct InputCombinations {
  std::vector<ExVector> uz1, uz2;  // rows of P^-1, as coefficients of the inputs
};

std::optional<InputCombinations> input_combinations(const ExMatrix& rows, const Model& model) {
  const std::size_t r = static_cast<std::size_t>(model.r()), unseen = static_cast<std::size_t>(model.n() - model.r());
  InputCombinations found;
  found.uz2 = constant_null_space(rows, r, model);
  if (found.uz2.size() < unseen) return std::nullopt;
  found.uz2.resize(unseen);
  found.uz1 = constant_null_space(found.uz2, r, model);
  return found;
}

// Each vector as a combination of the inputs, in spec syntax: -f1 + f2.
std::vector<std::string> input_texts(const std::vector<ExVector>& vectors, const Model& model) {
  std::vector<std::string> texts;
  for (const ExVector& w : vectors) {
    ex combination = 0;
    for (std::size_t j = 0; j < w.size(); ++j) combination += w[j] * model.u[j][0];
    texts.push_back(readable(combination));
  }
  return texts;
}

// A YAML flow list of the texts: [f1 + f2, -f1 + f2].
std::string flow_list(const std::vector<std::string>& texts) { return "[" + join(texts, ", ") + "]"; }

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

// Permutation rows: `first` indices on top, the others below, in order.
GiNaC::matrix selection(int size, const std::vector<int>& first) {
  GiNaC::matrix M(size, size);
  std::vector<int> order = first;
  for (int i = 0; i < size; ++i)
    if (std::find(first.begin(), first.end(), i) == first.end()) order.push_back(i);
  for (int i = 0; i < size; ++i) M(i, order[i]) = 1;
  return M;
}

// The values the steps of the derivation return, each handed to the steps after it.

// (24): z^(m) = Fz + Gz u_z.
struct TransformedModel {
  ExVector Fz;
  ExMatrix Gz;
  GiNaC::exmap q_of_z;  // q^(k) -> Q^-1 z^(k), where they differ
};

// The controlled outputs: z1 rows, then the leftover rows y2 (indices into z), with their
// closed-loop designs, gains and reference jets (Derivation's fields of those names).
struct Outputs {
  std::vector<int> rows;
  std::vector<LoopDesign> loops;
  SymbolJets a, b, reference;
  int reference_jets = 0;
  ExVector v;
};

// (26)-(33), in state and u_z1 jets (Derivation's leibniz, psi, zeta, paper_*).
struct PaperForm {
  ExVector leibniz, psi;
  ExMatrix zeta;
  ExMatrix output_jets;  // z1^(k), k = 0..2m-1
  ExVector uz2_rhs;
  ExMatrix gain;
};

// The rows of the leftover law: L u_z1 = rhs.
struct LeftoverSystem {
  ExMatrix L;
  ExVector rhs;
};

// u_z1 along the closed loop, up to the orders psi and the z1 jets read.
struct ClosedLoopInputs {
  ExMatrix alpha_jets;     // Derivation::alpha_jets
  GiNaC::exmap top_jets;   // u_z1j^(m) -> phi_u_j + gamma_u_j u_z2
  GiNaC::exmap top_parts;  // phi_u_j, gamma_u_j -> their values
};

// z1^(2m) = Phi + Gamma u_z2 and the u_z2 law Gamma u_z2 = uz2_rhs.
struct Decoupling {
  ExMatrix Gamma;
  ExVector Phi, uz2_rhs;
  std::optional<Singularity> det_Gamma;
};

struct ExactLaw {
  std::vector<Derivation::Intermediate> intermediates;
  ExMatrix alpha_jets, output_jets;
  Decoupling decoupling;  // z1 models only
};

// u = map u_z.
struct InputMap {
  ExMatrix map;
  std::optional<Singularity> det_P_inverse;
};

// A determinant the law divides by: a guarded inverse symbol (Remark 3), none where constant.
std::optional<Singularity> guarded(const ex& det, const std::string& name, const std::string& meaning,
                                   const std::string& latex) {
  if (GiNaC::is_a<GiNaC::numeric>(det)) return std::nullopt;
  return Singularity{name, meaning, det, GiNaC::symbol("inv_" + name), latex};
}

// The derivation of one partition, step by step: each step a function of the model, the spec,
// the partition and the values of the steps before it. The only member a step writes is the
// list of checks, which no step reads.
class Deriver {
 public:
  Deriver(const Model& model, const Spec& spec, const std::map<std::string, LoopDesign>& designs, Partition partition)
      : model_(model), spec_(spec), designs_(designs), partition_(std::move(partition)) {}

  Derivation run() {
    TransformedModel transformed = transform();
    check_block_form(transformed);
    const Method method = check_assumption_2(transformed);
    Outputs outputs = design(select_outputs(transformed));
    PaperForm paper = n1() > 0 ? paper_form(transformed, outputs) : PaperForm{};
    LeftoverLaw leftover = leftover_law(transformed, outputs);
    ExactLaw exact = exact_law(transformed, outputs, paper, leftover);
    InputMap input = input_map();
    return assemble(method, std::move(transformed), std::move(outputs), std::move(paper), std::move(leftover),
                    std::move(exact), std::move(input));
  }

 private:
  const Partition& p() const { return partition_; }
  int m() const { return model_.order; }
  int n1() const { return p().z1_count; }
  int nu1() const { return p().uz1_count; }
  int n() const { return model_.n(); }
  int r() const { return model_.r(); }
  const GiNaC::symbol& z(int i, int k) const { return p().z[i][k]; }
  const GiNaC::symbol& uz(int j, int k) const { return p().uz[j][k]; }

  // Where a refusal of z row i stands: the coordinate's dynamics, or the hofa: entry of a combination.
  const SourceLocation& where_row(int i) const { return p().z_written[i].where; }
  // z row i and u_z row j (jet k) in the spec's words: x', or ((f1 + f2)/m)' for a combination.
  std::string z_words(int i, int k = 0) const { return written_jet(p().z_written[i].text, k); }
  std::string uz_words(int j, int k = 0) const { return written_jet(p().uz_written[j].text, k); }

  // The steps' values into one Derivation.
  Derivation assemble(Method method, TransformedModel transformed, Outputs outputs, PaperForm paper,
                      LeftoverLaw leftover, ExactLaw exact, InputMap input) {
    Derivation d;
    d.model = &model_;
    d.method = method;
    d.partition = partition_;
    d.checks = std::move(checks_);
    d.Fz = std::move(transformed.Fz);
    d.Gz = std::move(transformed.Gz);
    d.output_rows = std::move(outputs.rows);
    d.loops = std::move(outputs.loops);
    d.a = std::move(outputs.a);
    d.b = std::move(outputs.b);
    d.reference = std::move(outputs.reference);
    d.reference_jets = outputs.reference_jets;
    d.v = std::move(outputs.v);
    d.leibniz = std::move(paper.leibniz);
    d.psi = std::move(paper.psi);
    d.zeta = std::move(paper.zeta);
    d.paper_output_jets = std::move(paper.output_jets);
    d.paper_uz2_rhs = std::move(paper.uz2_rhs);
    d.paper_gain = std::move(paper.gain);
    d.singularities.det_L = std::move(leftover.det_L);
    d.singularities.det_Gamma = std::move(exact.decoupling.det_Gamma);
    d.singularities.det_P_inverse = std::move(input.det_P_inverse);
    d.alpha = std::move(leftover.alpha);
    d.alpha_jets = std::move(exact.alpha_jets);
    d.intermediates = std::move(exact.intermediates);
    d.output_jets = std::move(exact.output_jets);
    d.Gamma = std::move(exact.decoupling.Gamma);
    d.Phi = std::move(exact.decoupling.Phi);
    d.exact_uz2_rhs = std::move(exact.decoupling.uz2_rhs);
    d.input_map = std::move(input.map);
    return d;
  }

  // u = P u_z. Where P^-1 holds parameters, P = adj(P^-1) / det(P^-1) with the determinant
  // guarded at run time like every divisor (Remark 3): a user may set the parameters.
  InputMap input_map() {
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

  // z^(m) = Q f(Q^-1 z) + Q B(Q^-1 z) P u_z   (24)
  TransformedModel transform() {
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

  // (23): the z1 rows of Q B P have zeros in every u_z2 column.
  void check_block_form(const TransformedModel& t) {
    Budget::stage("(23) block form");
    for (int i = 0; i < n1(); ++i)
      for (int j = nu1(); j < r(); ++j)
        if (!t.Gz[i][j].is_zero()) {
          throw MethodRefusal(where_row(i), "(23) block form violated: z1 row '" + z_words(i) +
                                                "' is actuated by u_z2 input '" + uz_words(j) + "' through " +
                                                readable(t.Gz[i][j]) + "; " + block_form_remedy());
        }
    if (n1() > 0) checks_.push_back("(23) block form: the z1 rows of Q B P have zeros in every u_z2 column");
  }

  // What a (23) violation leaves: u_z2 among the input combinations that the z1 rows of Q B do
  // not see, where there are n - r of them (constant), else no partition with this z1.
  std::string block_form_remedy() const {
    ExMatrix rows(n1(), ExVector(r(), 0));
    for (int i = 0; i < n1(); ++i)
      for (int l = 0; l < n(); ++l)
        for (int j = 0; j < r(); ++j) rows[i][j] += p().Q(i, l) * model_.B[l][j];
    const std::optional<InputCombinations> combinations = input_combinations(rows, model_);
    if (!combinations) return "no partition with this z1 gives a HOFA subsystem";
    return "u_z2 must act along input directions that the z1 rows do not see, as with uz1: " +
           flow_list(input_texts(combinations->uz1, model_)) + ", uz2: " + flow_list(input_texts(combinations->uz2, model_));
  }

  // Assumption 2 (25): f1, G1 depend on z1^(0~m-1) and z2, never on z2', z2'', ...
  Method check_assumption_2(const TransformedModel& t) {
    Budget::stage("Assumption 2");
    for (int i = 0; i < n1(); ++i) {
      ExVector parts{t.Fz[i]};
      for (int j = 0; j < nu1(); ++j) parts.push_back(t.Gz[i][j]);
      for (const ex& part : parts)
        for (int l = n1(); l < n(); ++l)
          for (int k = 1; k < m(); ++k)
            if (part.has(z(l, k))) {
              throw MethodRefusal(where_row(i), "Assumption 2 violated: z1 row '" + z_words(i) + "' depends on " +
                                                    z_words(l, k) + " (a derivative of z2) through " + readable(part));
            }
    }
    if (n1() == 0) {
      checks_.push_back("fully actuated: r = n, B invertible is checked as det L below");
      return Method::kFullyActuated;
    }
    checks_.push_back("Assumption 2: z1^(m) = f1(z1^(0~m-1), z2) + G1(z1^(0~m-1), z2) u_z1");
    const bool original = satisfies_assumption_1(t);
    if (original) checks_.push_back("Assumption 1 (7): z1^(m) = g(z1^(0~m-1)) + B1 z2 with B1 constant, no u_z1");
    return original ? Method::kOriginalHofa : Method::kModifiedHofa;
  }

  // Assumption 1 is the special case z1^(m) = g(z1^(0~m-1)) + B1 z2 with no u_z1 and B1
  // constant (parameters only).
  bool satisfies_assumption_1(const TransformedModel& t) const {
    bool original = nu1() == 0;
    for (int i = 0; i < n1() && original; ++i) {
      ex g = t.Fz[i];
      for (int l = n1(); l < n(); ++l) {
        const ex c = t.Fz[i].diff(z(l, 0)).expand();
        for (const auto& jets : p().z)
          for (const auto& s : jets) original = original && !c.has(s);
        g -= c * z(l, 0);
      }
      for (int l = n1(); l < n(); ++l) original = original && !g.expand().has(z(l, 0));
    }
    return original;
  }

  // The outputs: the z1 rows, then the leftover rows y2: z2 rows not actuated by u_z2 (15)-(22).
  std::vector<int> select_outputs(const TransformedModel& t) const {
    Budget::stage("outputs");
    std::vector<int> rows;
    for (int i = 0; i < n1(); ++i) rows.push_back(i);
    std::vector<int> leftover;
    for (int i = n1(); i < n(); ++i) {
      bool free = true;
      for (int j = nu1(); j < r(); ++j) free = free && t.Gz[i][j].is_zero();
      if (free) leftover.push_back(i);
    }
    if (static_cast<int>(leftover.size()) != nu1()) {
      std::string names;
      for (int i : leftover) names += (names.empty() ? "'" : ", '") + z_words(i) + "'";
      throw MethodRefusal(spec_.partition ? spec_.partition->where : spec_.control_where,
                  "the leftover system needs " + std::to_string(nu1()) + " z2 rows not actuated by u_z2 (2r - n), found " +
                      std::to_string(leftover.size()) + (names.empty() ? "" : " (" + names + ")"));
    }
    rows.insert(rows.end(), leftover.begin(), leftover.end());
    return rows;
  }

  // Closed-loop design per output, gains and reference jets as symbols.
  Outputs design(std::vector<int> rows) const {
    Budget::stage("closed-loop design");
    Outputs o;
    o.rows = std::move(rows);
    check_controlled(o.rows);
    for (const int row : o.rows) {
      o.loops.push_back(loop_design(row));
      const LoopDesign& loop = o.loops.back();
      const int needed = static_cast<int>(loop.numerator.size()) - 1 + (row < n1() ? 0 : m());
      o.reference_jets = std::max(o.reference_jets, needed + 1);
    }
    for (const LoopDesign& loop : o.loops) {
      const std::string& name = loop.output;
      std::vector<GiNaC::symbol> a, b, ref;
      for (int k = 0; k < loop.degree(); ++k) a.emplace_back("a_" + name + "_" + std::to_string(k));
      for (std::size_t k = 0; k < loop.numerator.size(); ++k) b.emplace_back("b_" + name + "_" + std::to_string(k));
      for (int k = 0; k <= o.reference_jets; ++k) ref.emplace_back(jet_name(name + "_ref", k));
      ex v = 0;
      for (std::size_t k = 0; k < b.size(); ++k) v += b[k] * ref[k];
      o.a.push_back(a);
      o.b.push_back(b);
      o.reference.push_back(ref);
      o.v.push_back(v);
    }
    return o;
  }

  // Every output the control section names is one of this partition's.
  void check_controlled(const std::vector<int>& rows) const {
    std::set<std::string> wanted;
    for (int row : rows) wanted.insert(p().z_names[row]);
    for (const auto& c : spec_.control)
      if (!wanted.count(c.output.text)) {
        std::vector<std::string> outputs;
        for (int row : rows) outputs.push_back(p().z_names[row]);
        const std::string list = join(outputs, ", ");
        throw MethodRefusal(c.output.where, "'" + c.output.text + "' is not a controlled output of this partition (outputs: " +
                                        list + ")");
      }
  }

  // The design of the output of z row `row`, of degree 2m for a z1 output, m for a leftover one.
  LoopDesign loop_design(int row) const {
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
    return design;
  }

  // D on the paper's jet space: state jets to the next, z^(m-1) to the model (24),
  // u_z jets to the next. Used for the z1 jets in terms of state and u_z1 jets.
  TotalDerivative paper_derivative(const TransformedModel& t) const {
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

  TotalDerivative free_derivative() const {
    return hofa::free_derivative({&p().z, &p().uz, &model_.disturbance_jets});
  }

  // The observer's disturbances, where the model has them: each jet to the next.
  void disturbance_rules(TotalDerivative& D) const {
    for (const auto& jets : model_.disturbance_jets)
      for (std::size_t k = 0; k + 1 < jets.size(); ++k) D.set(jets[k], jets[k + 1]);
  }

  // (26)-(30): psi and zeta by the Leibniz expansion, in state and u_z1 jets.
  PaperForm paper_form(const TransformedModel& t, const Outputs& o) {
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
  ExMatrix paper_output_jets(const TransformedModel& t) const {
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
  void leibniz_expansion(const TransformedModel& t, const TotalDerivative& D, const GiNaC::exmap& z1_high, int i,
                         PaperForm& paper) const {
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
  void paper_uz2_law(const TransformedModel& t, const Outputs& o, PaperForm& paper) const {
    paper.gain.assign(n1(), ExVector(r() - nu1(), 0));
    for (int i = 0; i < n1(); ++i) {
      ex rhs = o.v[i] - paper.psi[i];
      for (int k = 0; k < 2 * m(); ++k) rhs -= o.a[i][k] * paper.output_jets[i][k];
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

  // (41): u_z1 = L^-1 (v2 - A y2^(0~m-1) - f2y), L = G21 on the leftover rows.
  LeftoverLaw leftover_law(const TransformedModel& t, const Outputs& o) {
    Budget::stage("leftover law (41)");
    if (const std::optional<LeftoverSystem> torque = computed_torque(t, o)) {
      return solve_leftover(o, *torque, "computed torque (Prop. 1, manipulator form): u = (S P)^-1 (M (v - A q) + h)");
    }
    if (nu1() == 0) return {};
    return solve_leftover(o, leftover_rows(t, o), "leftover law (41)");
  }

  // L = G21 and rhs = v2 - A y2^(0~m-1) - f2y on the leftover rows.
  LeftoverSystem leftover_rows(const TransformedModel& t, const Outputs& o) const {
    LeftoverSystem system;
    for (int i = n1(); i < static_cast<int>(o.rows.size()); ++i) {
      const int row = o.rows[i];
      system.L.emplace_back(t.Gz[row].begin(), t.Gz[row].begin() + nu1());
      ex e = o.v[i] - t.Fz[row];
      for (int k = 0; k < m(); ++k) e -= o.a[i][k] * z(row, k);
      system.rhs.push_back(e);
    }
    return system;
  }

  // Fully actuated in manipulator form: M Q^-1 z^(m) = force + S P u_z gives the computed
  // torque u_z = (S P)^-1 (M Q^-1 (v - A z^(0~m-1)) - force), without M^-1 (Prop. 1).
  std::optional<LeftoverSystem> computed_torque(const TransformedModel& t, const Outputs& o) const {
    if (!model_.implicit || n1() > 0) return std::nullopt;
    const auto& form = *model_.implicit;
    const GiNaC::matrix Q_inverse = p().Q.inverse();
    ExVector w;  // z^(m) the loop asks for, per z row
    for (int i = 0; i < static_cast<int>(o.rows.size()); ++i) {
      const int row = o.rows[i];
      ex e = o.v[i];
      for (int k = 0; k < m(); ++k) e -= o.a[i][k] * z(row, k);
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
  LeftoverLaw solve_leftover(const Outputs& o, const LeftoverSystem& system, const std::string& what) {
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
  MethodRefusal rank_deficient_inputs(const Outputs& o, const LeftoverSystem& system) const {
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

  // D along the closed loop with u_z1 and its derivatives as symbols (the jets are
  // intermediates, defined in order), u_z2 a symbol that D must not meet; D(1/det L) by the
  // chain rule where det L is guarded.
  TotalDerivative closed_loop_derivative(const TransformedModel& t, const Outputs& o,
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
  MethodRefusal relative_degree_refusal(const TransformedModel& t, const Outputs& o, int j, int k, int l,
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
  ExactLaw exact_law(const TransformedModel& t, const Outputs& o, const PaperForm& paper, const LeftoverLaw& leftover) {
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
  int highest_jet_read(int j, const PaperForm& paper) const {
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
  ClosedLoopInputs closed_loop_inputs(ClosedLoopJets& jets, const PaperForm& paper) const {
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

  // Closed-loop output jets: the paper-form jets, with the u_z1 jets as intermediates.
  ExMatrix closed_loop_output_jets(const Outputs& o, const PaperForm& paper) const {
    ExMatrix jets;
    for (std::size_t i = 0; i < o.rows.size(); ++i) {
      const int row = o.rows[i];
      jets.push_back(row < n1() ? paper.output_jets[row] : ExVector());
      for (int k = 0; k < o.loops[i].degree() && row >= n1(); ++k) jets[i].push_back(z(row, k));
    }
    return jets;
  }

  // z1^(2m) = psi(alpha^(0~m)) + zeta(alpha) (f2 + G21 alpha + G22 u_z2) = Phi + Gamma u_z2, and
  // Gamma u_z2 = v1 - A z1^(0~2m-1) - Phi.
  Decoupling decoupling(const TransformedModel& t, const Outputs& o, const PaperForm& paper,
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
      for (int k = 0; k < 2 * m(); ++k) rhs -= o.a[i][k] * output_jets[i][k];
      law.uz2_rhs.push_back(Budget::check(rhs.expand()));
    }
    const ex det = determinant(law.Gamma);
    if (jets.in_state(det).expand().is_zero()) throw MethodRefusal(where_row(0), "the decoupling block Gamma of the exact law is identically singular");
    law.det_Gamma = Singularity{"det_Gamma", "det of Gamma, the u_z2 gain of the exact law", det,
                                GiNaC::symbol("inv_det_Gamma"), "\\det \\Gamma"};
    return law;
  }

  // z1_i^(2m) = psi_i with the top jets split, + zeta_i (f2 + G2 u_z), unexpanded.
  ex closed_loop_z1_2m(const TransformedModel& t, const PaperForm& paper, const ClosedLoopInputs& inputs, int i) const {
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
  static ex simplest_z1_2m(const ex& z1_2m, const GiNaC::exmap& top_parts, const ClosedLoopJets& jets,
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

  const Model& model_;
  const Spec& spec_;
  const std::map<std::string, LoopDesign>& designs_;  // per output name
  const Partition partition_;
  std::vector<std::string> checks_;  // each condition verified, in words: only appended to
};

// The k-subsets of {0, ..., n-1}, each ascending, in lexicographic order.
std::vector<std::vector<int>> combinations(int n, int k) {
  std::vector<std::vector<int>> all;
  if (k < 0 || k > n) return all;
  std::vector<int> pick(k);
  for (int i = 0; i < k; ++i) pick[i] = i;
  for (;;) {
    all.push_back(pick);
    int i = k - 1;  // the last entry that can still advance
    while (i >= 0 && pick[i] == n - k + i) --i;
    if (i < 0) return all;
    ++pick[i];
    for (int l = i + 1; l < k; ++l) pick[l] = pick[l - 1] + 1;
  }
}

std::string joined_names(const std::vector<int>& picked, const std::vector<std::string>& all) {
  std::vector<std::string> names;
  for (int i : picked) names.push_back(all[i]);
  return join(names, ",");
}

// The first z1 row of B that meets a u_z2 column, as (row, column), or (-1, -1).
std::pair<int, int> block_form_violation(const Model& model, const std::vector<int>& z1, const std::vector<int>& uz2) {
  for (int i : z1)
    for (int j : uz2)
      if (!model.B[i][j].is_zero()) return {i, j};
  return {-1, -1};
}

// The inputs in partition order: u_z1 (those not in uz2, ascending), then uz2.
std::vector<int> input_order(int r, const std::vector<int>& uz2) {
  std::vector<int> order;
  for (int j = 0; j < r; ++j)
    if (std::find(uz2.begin(), uz2.end(), j) == uz2.end()) order.push_back(j);
  order.insert(order.end(), uz2.begin(), uz2.end());
  return order;
}

// The search's hint where every candidate failed (docs/spec.md "The partition search"):
//  - with 2r = n, (23) asks for a constant Q1 with Q1 B = 0; where B has fewer than n - r such
//    rows, no partition exists and z = Q q being linear is why (an overhead crane's output
//    x + l sin(phi) is not a linear combination of the coordinates);
//  - else, for the first choices of z1 among the coordinates, u_z2 may be combinations of the
//    inputs that the z1 rows of B annihilate: the first such partition that derives is given as
//    a hofa: section to copy (a rotor-force model's uz1: [f1 + f2]).
std::string partition_hint(const Model& model, const Spec& spec, const std::map<std::string, LoopDesign>& designs) {
  const int n = model.n(), r = model.r();
  if (2 * r == n) {
    ExMatrix transposed(r, ExVector(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < r; ++j) transposed[j][i] = model.B[i][j];
    if (static_cast<int>(constant_null_space(transposed, n, model).size()) >= n - r) return "";
    return "(23) needs a constant combination c q of the coordinates free of the inputs (c B = 0) when every input "
           "is in u_z2 (2r = n), and this model has none: hofa's z = Q q is linear with constant Q (Sec. III), so an "
           "output nonlinear in q, such as an overhead crane's x + l sin(phi), cannot be its z1; the model is "
           "outside the method";
  }
  constexpr std::size_t kChoicesTried = 16;
  const auto choices = combinations(n, n - r);
  for (std::size_t c = 0; c < std::min(choices.size(), kChoicesTried); ++c) {
    Budget::check();
    const std::vector<int>& z1 = choices[c];
    ExMatrix rows;
    for (int i : z1) rows.push_back(model.B[i]);
    const std::optional<InputCombinations> inputs = input_combinations(rows, model);
    if (!inputs) continue;
    GiNaC::matrix P_inverse(r, r);
    for (int j = 0; j < r; ++j)
      for (int k = 0; k < r; ++k) P_inverse(j, k) = j < 2 * r - n ? inputs->uz1[j][k] : inputs->uz2[j - (2 * r - n)][k];
    if (at_spec_values(P_inverse.determinant(), model).is_zero()) continue;  // singular at the spec's values
    std::vector<std::string> z1_names, z2_names;
    for (int i = 0; i < n; ++i)
      (std::find(z1.begin(), z1.end(), i) != z1.end() ? z1_names : z2_names).push_back(model.coordinate_names[i]);
    const std::vector<std::string> uz1 = input_texts(inputs->uz1, model), uz2 = input_texts(inputs->uz2, model);
    Spec::Partition given;  // in the words of the hofa: line below
    const auto entries = [&](const std::vector<std::string>& texts) {
      std::vector<Text> result;
      for (const std::string& text : texts) result.push_back({text, spec.control_where});
      return result;
    };
    given.z1 = entries(z1_names);
    given.z2 = entries(z2_names);
    given.uz1 = entries(uz1);
    given.uz2 = entries(uz2);
    try {
      (void)Deriver(model, spec, designs, make_partition(model, selection(n, z1), P_inverse, n - r, 2 * r - n, &given))
          .run();
    } catch (const MethodRefusal&) {
      continue;
    }
    return "no partition of single inputs works, but one of input combinations does; copy it into the spec:\n"
           "  hofa: {z1: " + flow_list(z1_names) + ", z2: " + flow_list(z2_names) + ", uz1: " + flow_list(uz1) +
           ", uz2: " + flow_list(uz2) + "}";
  }
  return "";
}

// Partition search: z1 among the coordinates, u_z2 among the inputs, in a fixed order. A
// candidate whose z1 rows of B meet a u_z2 column fails (23) at once, without a derivation;
// the message shows the first few failures and counts the rest.
Derivation search_partition(const Model& model, const Spec& spec, const std::map<std::string, LoopDesign>& designs) {
  const int n = model.n(), r = model.r();
  Budget::stage("partition search");
  constexpr long kShown = 4;
  std::string shown;
  long tried = 0, block_form_failures = 0;
  for (const auto& z1 : combinations(n, n - r)) {
    for (const auto& uz2 : combinations(r, n - r)) {
      ++tried;
      Budget::check();
      std::string why;
      const auto [row, column] = block_form_violation(model, z1, uz2);
      if (row >= 0) {
        ++block_form_failures;
        if (tried <= kShown) {
          why = "(23) block form violated: z1 row '" + model.coordinate_names[row] + "' is actuated by u_z2 input '" +
                model.input_names[column] + "' through " + to_text(model.B[row][column]);
        }
      } else {
        try {
          return Deriver(model, spec, designs,
                         make_partition(model, selection(n, z1), selection(r, input_order(r, uz2)), n - r, 2 * r - n))
              .run();
        } catch (const MethodRefusal& e) {  // this partition's; a problem of the spec is not caught
          why = e.message();
        }
      }
      if (tried <= kShown) {
        shown += "\n  z1 = [" + joined_names(z1, model.coordinate_names) + "], uz2 = [" +
                 joined_names(uz2, model.input_names) + "]: " + why;
      }
    }
  }
  std::string summary = "no HOFA partition found; tried " + std::to_string(tried) + ":" + shown;
  if (tried > kShown) {
    summary += "\n  and " + std::to_string(tried - kShown) + " more (" + std::to_string(block_form_failures) + " of all " +
               std::to_string(tried) + " fail the (23) block form)";
  }
  if (const std::string hint = partition_hint(model, spec, designs); !hint.empty()) summary += "\n" + hint;
  throw Error(spec.control_where, summary);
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
  return search_partition(model, spec, designs);
}

}  // namespace hofa
