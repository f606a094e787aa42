#include "model/observer.h"

#include <algorithm>
#include <cmath>

#include "spec/expression_parser.h"
#include "symbolic/evaluate.h"

namespace hofa {

double constant_at_spec_values(const Model& model, const Text& text, const std::string& what,
                               const std::string& context) {
  Vocabulary vocabulary;
  vocabulary.context = context;
  for (const Parameter& p : model.parameters) vocabulary.add(p.name, {p.value});
  GiNaC::ex value;
  try {
    value = evaluated_precisely(parse_expression(text.text, text.where, vocabulary));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // CLN's overflow and underflow
    throw Error(text.where, what + " that cannot be evaluated (" + e.what() + ")");
  }
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real() ||
      std::isnan(GiNaC::ex_to<GiNaC::numeric>(value).to_double())) {
    throw Error(text.where, what + " must be a real number");
  }
  return GiNaC::ex_to<GiNaC::numeric>(value).to_double();
}

std::string disturbance_jet_name(const std::string& coordinate, int k) {
  return "d_" + coordinate + (k > 0 ? "_d" + std::to_string(k) : "");
}

std::optional<ObserverDesign> read_observer(const Spec& spec, const Model& model) {
  if (!spec.observer) return std::nullopt;
  const Spec::Observer& o = *spec.observer;
  ObserverDesign design;
  const auto positive = [&](const Text& text) {
    const double value = constant_at_spec_values(model, text, "a bandwidth", "in a bandwidth (bandwidths may use the parameters)");
    if (!(value > 0) || !std::isfinite(value)) throw Error(text.where, "a bandwidth must be a positive number (rad/s)");
    return value;
  };
  if (o.bandwidth) design.bandwidth.assign(model.coordinate_names.size(), positive(*o.bandwidth));
  for (const std::string& q : model.coordinate_names) {
    if (o.bandwidth) break;
    const auto given = std::find_if(o.bandwidths.begin(), o.bandwidths.end(),
                                    [&](const Spec::Observer::Bandwidth& b) { return b.coordinate.text == q; });
    design.bandwidth.push_back(positive(given->value));  // the spec reader saw every coordinate
  }
  if (o.derivatives) {
    if (o.disturbances.empty()) throw Error(o.derivatives->where, "derivatives need disturbances to differentiate");
    design.derivatives = std::stoi(o.derivatives->text);  // the reader checked it is an integer
    if (design.derivatives < 0 || model.order + design.derivatives > 4) {
      throw Error(o.derivatives->where, "derivatives must lie between 0 and " + std::to_string(4 - model.order) +
                                            " (4 - order: one RK4 step is then exact for the chains)");
    }
  }
  for (const Text& q : o.disturbances) {  // the disturbance jets' names must be free
    for (int k = 0; k <= design.derivatives; ++k) {
      const std::string name = disturbance_jet_name(q.text, k);
      for (const Parameter& p : model.parameters) {
        if (p.name == name) throw Error(q.where, "the parameter '" + name + "' has the name of this disturbance's jet; rename it");
      }
    }
  }
  for (int i = 0; i < model.n(); ++i) {
    const bool listed = std::any_of(o.disturbances.begin(), o.disturbances.end(),
                                    [&](const Text& d) { return d.text == model.coordinate_names[static_cast<std::size_t>(i)]; });
    if (listed) design.disturbed.push_back(i);
  }
  return design;
}

Model with_disturbances(const Model& model, const ObserverDesign& observer) {
  Model disturbed = model;
  for (const int i : observer.disturbed) {
    std::vector<GiNaC::symbol> jets;
    for (int k = 0; k <= observer.derivatives; ++k) {
      const std::string name = disturbance_jet_name(model.coordinate_names[static_cast<std::size_t>(i)], k);
      jets.emplace_back(name);
      disturbed.parameters.push_back({name, jets.back(), 0, {}});
    }
    disturbed.disturbance_jets.push_back(jets);
    const GiNaC::symbol d = jets.front();
    disturbed.f[static_cast<std::size_t>(i)] += d;
    if (disturbed.implicit) {  // M (q'' - d e_i) = force + S u: the force gains M e_i d
      for (int row = 0; row < model.n(); ++row) {
        disturbed.implicit->force[static_cast<std::size_t>(row)] +=
            disturbed.implicit->mass_matrix[static_cast<std::size_t>(row)][static_cast<std::size_t>(i)] * d;
      }
    }
  }
  return disturbed;
}

ExVector injection_gains(int N, const GiNaC::symbol& h, const GiNaC::symbol& z0) {
  const GiNaC::symbol z("z");
  std::vector<GiNaC::symbol> l;
  for (int i = 0; i < N; ++i) l.emplace_back("l" + std::to_string(i));
  // (I - l c) Phi, with Phi_ij = h^(j-i) / (j-i)! and c = (1, 0, ..., 0).
  GiNaC::matrix phi(static_cast<unsigned>(N), static_cast<unsigned>(N)), step(static_cast<unsigned>(N), static_cast<unsigned>(N));
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) phi(i, j) = GiNaC::pow(h, j - i) / GiNaC::factorial(j - i);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) step(i, j) = phi(i, j) - l[static_cast<std::size_t>(i)] * phi(0, j);
  GiNaC::matrix characteristic = step.mul_scalar(-1);
  for (int i = 0; i < N; ++i) characteristic(i, i) += z;
  const GiNaC::ex difference = (characteristic.determinant() - GiNaC::pow(z - z0, N)).expand();
  GiNaC::lst equations, unknowns;
  for (int k = 0; k < N; ++k) equations.append(difference.coeff(z, k) == 0);
  for (const auto& s : l) unknowns.append(s);
  const GiNaC::ex solution = GiNaC::lsolve(equations, unknowns);
  ExVector gains;
  for (std::size_t i = 0; i < l.size(); ++i) gains.push_back(GiNaC::normal(solution.op(i).rhs()));
  return gains;
}

}  // namespace hofa
