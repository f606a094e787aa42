// The plant q^(m) = f(q^(0~m-1)) + B(q^(0~m-1)) u (eq. 2), built from a spec: one GiNaC
// symbol per jet q_i^(k) and u_j^(k), created in a fixed order so that output is
// reproducible, and the dynamics split into f and B with an affinity check.
#pragma once

#include <ginac/ginac.h>

#include <optional>
#include <string>
#include <vector>

#include "spec/spec.h"
#include "symbolic/matrices.h"
#include "symbolic/total_derivative.h"

namespace hofa {


struct Parameter {
  std::string name;
  GiNaC::symbol symbol;
  GiNaC::numeric value;  // the spec's default
  SourceLocation where;  // of the value in the spec (none for a disturbance's jet)
};

struct Model {
  std::string name;
  int order = 0;  // m
  std::vector<std::string> coordinate_names;
  std::vector<std::string> input_names;
  std::vector<std::vector<GiNaC::symbol>> q;  // q[i][k] = k-th derivative of coordinate i
  std::vector<std::vector<GiNaC::symbol>> u;  // u[j][k] = k-th derivative of input j
  std::vector<Parameter> parameters;          // in the spec's order
  ExVector f;                                 // n
  ExMatrix B;                                 // n x r
  std::vector<SourceLocation> dynamics_where;  // per coordinate

  // The manipulator form M(q) q^(m) = force + S u when the spec gives it; f and B above are
  // then M^-1 force and M^-1 S, left unexpanded.
  struct ImplicitForm {
    ExMatrix mass_matrix;  // n x n
    ExVector force;        // n: -h
    ExMatrix input_matrix;  // n x r
  };
  std::optional<ImplicitForm> implicit;

  // with_disturbances() (observer.h): per disturbed coordinate the jets d, d', ..., d^(p) of its
  // lumped disturbance, which D takes each to the next (d^(p) to 0); also the parameters after
  // the model's own, so that the emitted code reads them. Empty for a spec's model.
  std::vector<std::vector<GiNaC::symbol>> disturbance_jets;

  [[nodiscard]] int n() const { return static_cast<int>(q.size()); }
  [[nodiscard]] int r() const { return static_cast<int>(u.size()); }
  // The state s = (q, q', ..., q^(m-1)), coordinates fastest.
  [[nodiscard]] ExVector state() const;
  [[nodiscard]] std::vector<std::string> state_names() const;
  // D on the free jet space: every jet to the next one, nothing substituted.
  [[nodiscard]] TotalDerivative free_derivative() const;
};

// How many derivatives of each coordinate and input the jet space holds.
inline int coordinate_jet_depth(int order) { return 3 * order + 2; }
inline int input_jet_depth(int order) { return 2 * order + 2; }

// The name of a jet with primes: jet_name("x", 2) == "x''".
[[nodiscard]] std::string jet_name(const std::string& name, int k);

// Builds the model from the spec. Throws hofa::Error at the offending entry.
[[nodiscard]] Model build_model(const Spec& spec);

// For a float build (`--precision float`): throws hofa::Error at the value of a parameter that
// no normal float holds, one past FLT_MAX (it would be inf) or non-zero below FLT_MIN (it would be
// 0 or a subnormal); every parameter is a float there (docs/spec.md "parameters").
void refuse_values_no_float_holds(const Model& model);

}  // namespace hofa
