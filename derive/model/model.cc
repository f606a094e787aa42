#include "model/model.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <map>

#include "spec/expression_parser.h"
#include "symbolic/budget.h"
#include "symbolic/evaluate.h"

namespace hofa {

std::string jet_name(const std::string& name, int k) { return name + std::string(k, '\''); }

ExVector Model::state() const {
  ExVector s;
  for (int k = 0; k < order; ++k)
    for (const auto& jets : q) s.push_back(jets[k]);
  return s;
}

std::vector<std::string> Model::state_names() const {
  std::vector<std::string> names;
  for (int k = 0; k < order; ++k)
    for (const auto& c : coordinate_names) names.push_back(jet_name(c, k));
  return names;
}

TotalDerivative Model::free_derivative() const { return hofa::free_derivative({&q, &u}); }

namespace {

std::vector<GiNaC::symbol> make_jets(const std::string& name, int depth) {
  std::vector<GiNaC::symbol> jets;
  for (int k = 0; k <= depth; ++k) jets.emplace_back(jet_name(name, k));
  return jets;
}

GiNaC::numeric constant_value(const Text& value, const std::string& name) {
  Vocabulary none;
  none.context = "in a parameter value";
  const GiNaC::ex exact = parse_expression(value.text, value.where, none);
  // Keep rationals exact (9.8 is 49/5); evalf only for irrational constants such as Pi.
  if (GiNaC::is_a<GiNaC::numeric>(exact) && GiNaC::ex_to<GiNaC::numeric>(exact).is_rational()) {
    if (!std::isfinite(GiNaC::ex_to<GiNaC::numeric>(exact).to_double())) {
      throw Error(value.where, "the value of parameter '" + name + "' does not fit a double");
    }
    return GiNaC::ex_to<GiNaC::numeric>(exact);
  }
  GiNaC::ex approximate;
  try {
    approximate = evaluated_precisely(exact);
  } catch (const std::exception& e) {  // CLN's overflow and underflow
    throw Error(value.where, "the value of parameter '" + name + "' cannot be evaluated (" + e.what() + ")");
  }
  if (!GiNaC::is_a<GiNaC::numeric>(approximate) || !GiNaC::ex_to<GiNaC::numeric>(approximate).is_real()) {
    throw Error(value.where, "the value of parameter '" + name + "' is not a real number");
  }
  if (!std::isfinite(GiNaC::ex_to<GiNaC::numeric>(approximate).to_double())) {
    throw Error(value.where, "the value of parameter '" + name + "' does not fit a double");
  }
  return GiNaC::ex_to<GiNaC::numeric>(approximate);
}

// q'' = M^-1 (S u - h) = adj(M) (S u - h) / det(M).
std::vector<GiNaC::ex> manipulator_rhs(Model& model, const Spec::Manipulator& given, const Vocabulary& vocabulary) {
  const int n = model.n(), r = model.r();
  GiNaC::matrix M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Text& t = given.mass_matrix[i][j];
      M(i, j) = parse_expression(t.text, t.where, vocabulary);
      for (int k = 0; k < r; ++k)
        if (M(i, j).has(model.u[k][0])) throw Error(t.where, "the mass matrix may not depend on an input");
    }
  const GiNaC::ex det = M.determinant();
  if (det.expand().is_zero()) throw Error(given.where, "the mass matrix is identically singular");
  std::vector<GiNaC::ex> force(n);
  for (int i = 0; i < n; ++i) {
    const Text& h = given.bias[i];
    force[i] = -parse_expression(h.text, h.where, vocabulary);
    for (int j = 0; j < r; ++j) {
      force[i] += (given.input_matrix.empty()
                       ? GiNaC::ex(i == j ? 1 : 0)
                       : parse_expression(given.input_matrix[i][j].text, given.input_matrix[i][j].where, vocabulary)) *
                  model.u[j][0];
    }
  }
  Model::ImplicitForm implicit;
  implicit.force = force;
  for (int i = 0; i < n; ++i) {
    ExVector row, s_row;
    for (int j = 0; j < n; ++j) row.push_back(M(i, j));
    for (int j = 0; j < r; ++j) {
      s_row.push_back(force[i].diff(model.u[j][0]));
      implicit.force[i] = implicit.force[i].subs(model.u[j][0] == 0);
    }
    implicit.mass_matrix.push_back(row);
    implicit.input_matrix.push_back(s_row);
  }
  model.implicit = implicit;
  const ExMatrix adj = adjugate(implicit.mass_matrix);
  std::vector<GiNaC::ex> rhs(n, 0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) rhs[i] += adj[i][j] * force[j];
    rhs[i] = rhs[i] / det;  // unexpanded: expanding the cofactors over det(M) only swells
  }
  return rhs;
}

// The parameters in the spec's order (the layout of every target's parameter array), their
// symbols created by name: a symbol's creation sets its place in GiNaC's order of terms, so the
// emitted arithmetic does not depend on the order the spec lists them in.
void declare_parameters(Model& model, const Spec& spec) {
  std::vector<const Spec::Parameter*> by_name;
  for (const auto& p : spec.parameters) by_name.push_back(&p);
  std::sort(by_name.begin(), by_name.end(), [](auto* a, auto* b) { return a->name.text < b->name.text; });
  std::map<const Spec::Parameter*, GiNaC::symbol> symbols;
  for (const auto* p : by_name) symbols.emplace(p, GiNaC::symbol(p->name.text));
  for (const auto& p : spec.parameters) {
    model.parameters.push_back({p.name.text, symbols.at(&p), constant_value(p.value, p.name.text), p.value.where});
  }
}

// Symbols in a fixed order: parameters by name, then coordinates, then inputs.
void declare_symbols(Model& model, const Spec& spec) {
  declare_parameters(model, spec);
  for (const auto& c : spec.coordinates) {
    model.coordinate_names.push_back(c.text);
    model.q.push_back(make_jets(c.text, coordinate_jet_depth(model.order)));
  }
  for (const auto& in : spec.inputs) {
    model.input_names.push_back(in.text);
    model.u.push_back(make_jets(in.text, input_jet_depth(model.order)));
  }
}

// The names the dynamics may use: parameters, q^(0~m-1) and u.
Vocabulary dynamics_vocabulary(const Model& model) {
  Vocabulary vocabulary;
  vocabulary.context = "in the dynamics";
  for (const auto& p : model.parameters) vocabulary.add(p.name, {p.symbol});
  for (int i = 0; i < model.n(); ++i) {
    vocabulary.add(model.coordinate_names[i], ExVector(model.q[i].begin(), model.q[i].begin() + model.order));
  }
  for (int j = 0; j < model.r(); ++j) vocabulary.add(model.input_names[j], {model.u[j][0]});
  return vocabulary;
}

// q_i^(m) from `dynamics`, one entry per coordinate, in the coordinates' order.
std::vector<GiNaC::ex> explicit_rhs(Model& model, const Spec& spec, const Vocabulary& vocabulary) {
  std::map<std::string, const Spec::Dynamics*> by_coordinate;
  for (const auto& d : spec.dynamics) {
    if (std::find(model.coordinate_names.begin(), model.coordinate_names.end(), d.coordinate.text) ==
        model.coordinate_names.end()) {
      throw Error(d.coordinate.where, "dynamics for unknown coordinate '" + d.coordinate.text + "'");
    }
    by_coordinate[d.coordinate.text] = &d;
  }
  std::vector<GiNaC::ex> rhs;
  for (int i = 0; i < model.n(); ++i) {
    const auto found = by_coordinate.find(model.coordinate_names[i]);
    if (found == by_coordinate.end()) {
      throw Error(spec.coordinates[i].where, "coordinate '" + model.coordinate_names[i] + "' has no dynamics");
    }
    const Text& text = found->second->expression;
    const GiNaC::ex parsed = parse_expression(text.text, text.where, vocabulary);
    Budget::check_expansion(parsed);
    rhs.push_back(Budget::check(parsed.expand()));
    model.dynamics_where.push_back(text.where);
  }
  return rhs;
}

// q^(m) = f + B u (eq. 2), refused where a right-hand side is not affine in the inputs.
void split_affine(Model& model, const std::vector<GiNaC::ex>& rhs) {
  GiNaC::exmap zero;
  for (int j = 0; j < model.r(); ++j) zero[model.u[j][0]] = 0;
  for (int i = 0; i < model.n(); ++i) {
    const GiNaC::ex& e = rhs[i];
    ExVector row;
    for (int j = 0; j < model.r(); ++j) {
      const GiNaC::ex b = e.diff(model.u[j][0]);
      for (int k = 0; k < model.r(); ++k) {
        if (!b.diff(model.u[k][0]).expand().is_zero()) {
          throw Error(model.dynamics_where[i], "the dynamics of '" + model.coordinate_names[i] +
                                                   "' are not affine in input '" + model.input_names[j] + "'");
        }
      }
      row.push_back(model.implicit ? b : b.expand());
    }
    model.f.push_back(model.implicit ? e.subs(zero) : e.subs(zero).expand());
    model.B.push_back(std::move(row));
  }
}

}  // namespace

Model build_model(const Spec& spec) {
  Model model;
  model.name = spec.name.text;
  model.order = spec.order;
  declare_symbols(model, spec);
  const Vocabulary vocabulary = dynamics_vocabulary(model);
  std::vector<GiNaC::ex> rhs;
  if (spec.manipulator) {
    rhs = manipulator_rhs(model, *spec.manipulator, vocabulary);
    model.dynamics_where.assign(model.n(), spec.manipulator->where);
  } else {
    rhs = explicit_rhs(model, spec, vocabulary);
  }
  split_affine(model, rhs);
  return model;
}

void refuse_values_no_float_holds(const Model& model) {
  for (const Parameter& p : model.parameters) {
    const double magnitude = std::abs(p.value.to_double());
    if (magnitude == 0 || (magnitude >= FLT_MIN && magnitude <= FLT_MAX)) continue;
    char range[96];
    std::snprintf(range, sizeof range, "a float holds %.6g to %.6g", static_cast<double>(FLT_MIN),
                  static_cast<double>(FLT_MAX));
    throw Error(p.where, "the value of parameter '" + p.name + "' does not fit a float (" + range + ")");
  }
}

}  // namespace hofa
