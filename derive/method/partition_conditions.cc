// The conditions on a partition's transformed model before any law (Sec. II-III): the (23) block
// form (the z1 rows of Q B P are zero in every u_z2 column), with the input combinations u_z2
// could be where it fails, and Assumption 2 (25) (z1^(m) sees z1^(0~m-1) and z2, never z2',
// z2'', ...), of which Assumption 1 (7) is the special case that the original HOFA of Sec. II-B
// needs.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/code_block.h"

namespace hofa::steps {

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

std::optional<InputCombinations> input_combinations(const ExMatrix& rows, const Model& model) {
  const std::size_t r = static_cast<std::size_t>(model.r()), unseen = static_cast<std::size_t>(model.n() - model.r());
  InputCombinations found;
  found.uz2 = constant_null_space(rows, r, model);
  if (found.uz2.size() < unseen) return std::nullopt;
  found.uz2.resize(unseen);
  found.uz1 = constant_null_space(found.uz2, r, model);
  return found;
}

std::vector<std::string> input_texts(const std::vector<ExVector>& vectors, const Model& model) {
  std::vector<std::string> texts;
  for (const ExVector& w : vectors) {
    ex combination = 0;
    for (std::size_t j = 0; j < w.size(); ++j) combination += w[j] * model.u[j][0];
    texts.push_back(readable(combination));
  }
  return texts;
}

std::string flow_list(const std::vector<std::string>& texts) { return "[" + join(texts, ", ") + "]"; }

// (23): the z1 rows of Q B P have zeros in every u_z2 column.
void Deriver::check_block_form(const TransformedModel& t) {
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
std::string Deriver::block_form_remedy() const {
  ExMatrix rows(n1(), ExVector(r(), 0));
  for (int i = 0; i < n1(); ++i)
    for (int l = 0; l < n(); ++l)
      for (int j = 0; j < r(); ++j) rows[i][j] += p().Q(i, l) * model_.B[l][j];
  const std::optional<InputCombinations> combinations = input_combinations(rows, model_);
  if (!combinations) return "no partition with this z1 gives a HOFA subsystem";
  return "u_z2 must act along input directions that the z1 rows do not see, as with uz1: " +
         flow_list(input_texts(combinations->uz1, model_)) + ", uz2: " + flow_list(input_texts(combinations->uz2, model_));
}

namespace {

// How many terms e has expanded, at most kMostTerms + 1: a sum's add, a product's and a whole
// power's multiply (so that (q1 + ... + q9)^60 is not expanded to learn it).
constexpr double kMostTerms = 1000;
double expanded_terms(const ex& e) {
  double terms = 1;
  if (GiNaC::is_a<GiNaC::add>(e)) {
    terms = 0;
    for (const ex& term : e) terms += expanded_terms(term);
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    for (const ex& factor : e) terms *= expanded_terms(factor);
  } else if (GiNaC::is_a<GiNaC::power>(e) && e.op(1).info(GiNaC::info_flags::posint)) {
    const double base = expanded_terms(e.op(0)), exponent = GiNaC::ex_to<GiNaC::numeric>(e.op(1)).to_double();
    terms = base <= 1 ? 1 : std::pow(base, std::min(exponent, 64.0));
  }
  return std::min(terms, kMostTerms + 1);
}

// The terms of `part` that read `symbol`: over its denominator, those of its expanded numerator
// (a ball on a beam's 5/7 r theta'^2 out of its row -5/7 g sin(theta) + 5/7 r theta'^2); `part`
// where they are all of it or the numerator would expand past kMostTerms terms.
ex terms_reading(const ex& part, const ex& symbol) {
  const ex fraction = GiNaC::numer_denom(part.normal());
  if (expanded_terms(fraction.op(0)) > kMostTerms) return part;
  const ex numerator = fraction.op(0).expand();
  if (!GiNaC::is_a<GiNaC::add>(numerator)) return part;
  ex terms = 0;
  for (const ex& term : numerator)
    if (term.has(symbol)) terms += term;
  return terms == numerator ? part : terms / fraction.op(1);
}

}  // namespace

// Assumption 2 (25): f1, G1 depend on z1^(0~m-1) and z2, never on z2', z2'', ...
Method Deriver::check_assumption_2(const TransformedModel& t) {
  Budget::stage("Assumption 2");
  for (int i = 0; i < n1(); ++i) {
    ExVector parts{t.Fz[i]};
    for (int j = 0; j < nu1(); ++j) parts.push_back(t.Gz[i][j]);
    for (const ex& part : parts)
      for (int l = n1(); l < n(); ++l)
        for (int k = 1; k < m(); ++k)
          if (part.has(z(l, k))) {
            const ex terms = terms_reading(part, z(l, k));
            throw MethodRefusal(where_row(i), "Assumption 2 violated: z1 row '" + z_words(i) + "' depends on " +
                                                  z_words(l, k) + " (a derivative of z2) through " + readable(terms) +
                                                  (terms == part ? "" : " (of " + readable(part) + ")") +
                                                  "; (25) lets the z1 rows read z2 but none of its derivatives: the "
                                                  "model fits without this term, where it may be neglected");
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
bool Deriver::satisfies_assumption_1(const TransformedModel& t) const {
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

}  // namespace hofa::steps
