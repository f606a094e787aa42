// The partition (Sec. III): z = Q q and u_z = P^-1 u with Q and P constant (numbers and
// parameters) and invertible, z = (z1, z2) with n - r rows in z1 and u_z = (u_z1, u_z2) with
// 2r - n in u_z1; from the spec's hofa: section (docs/spec.md) or from a selection of the
// coordinates and inputs (the partition search). The jets of z and u_z reuse the spec's symbols
// where a row is a coordinate or an input, and the rows keep the spec's words for messages.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "method/steps.h"
#include "spec/expression_parser.h"

namespace hofa::steps {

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

// Row i of T in the spec's words: the name of the unit vector it is (and for a coordinate, its
// dynamics' place), else the entry the spec gives for it.
Text written_row(const GiNaC::matrix& T, unsigned i, const std::vector<std::string>& names,
                 const std::vector<SourceLocation>& places, const std::vector<Text>& entries) {
  const int unit = unit_index(T, i);
  if (unit >= 0) return {names[unit], places.empty() ? SourceLocation{} : places[unit]};
  return entries.at(i);
}

}  // namespace

Partition make_partition(const Model& model, const GiNaC::matrix& Q, const GiNaC::matrix& P_inverse,
                         int z1_count, int uz1_count, const Spec::Partition* given) {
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

GiNaC::matrix selection(int size, const std::vector<int>& first) {
  GiNaC::matrix M(size, size);
  std::vector<int> order = first;
  for (int i = 0; i < size; ++i)
    if (std::find(first.begin(), first.end(), i) == first.end()) order.push_back(i);
  for (int i = 0; i < size; ++i) M(i, order[i]) = 1;
  return M;
}

}  // namespace hofa::steps
