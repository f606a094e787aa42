// The extended-state observer of a spec's `observer:` (docs/design.md §2 "The observer"): per
// coordinate q_i a chain of states q_i, ..., q_i^(m-1) and, where the spec lists q_i under
// disturbances, the jets d_i, ..., d_i^(p) of a lumped disturbance with d_i^(p+1) = 0 (m + p + 1
// states), driven by the model's own f + B u, and the injection gains that place the chain's
// discrete error poles.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "model/model.h"
#include "spec/spec.h"

namespace hofa {

struct ObserverDesign {
  std::vector<double> bandwidth;  // per coordinate, rad/s: error poles at s = -bandwidth
  std::vector<int> disturbed;     // the coordinates with a lumped disturbance, in coordinate order
  int derivatives = 0;            // p: each disturbance's d, d', ..., d^(p) estimated, d^(p+1) = 0
};

// The spec's observer, or none. Throws hofa::Error at a bandwidth that is not a positive number.
[[nodiscard]] std::optional<ObserverDesign> read_observer(const Spec& spec, const Model& model);

// The model with a disturbance d_i added to q_i^(m) of each disturbed coordinate (in the
// manipulator form, M d_i to the force): its jets d_i, ..., d_i^(p) are parameters after the
// model's own, named `d_<q_i>`, `d_<q_i>_d1`, ... and of value 0, and Model::disturbance_jets,
// which the derivation's D takes each to the next (d_i^(p) to 0, a constant for p = 0).
[[nodiscard]] Model with_disturbances(const Model& model, const ObserverDesign& observer);

// The parameter name of the k-th jet of the disturbance on `coordinate`: d_x, d_x_d1, ...
[[nodiscard]] std::string disturbance_jet_name(const std::string& coordinate, int k);

// The injection gains l_0..l_(N-1) of a chain of N integrators sampled every h and observed at
// its first state: with the chain's exact step Phi = e^(J h) and the correction by l (y - x_0),
// the error goes as e <- (I - l c) Phi e, whose characteristic polynomial is (z - z0)^N; in h
// and z0 (z0 = e^(-bandwidth h) places the poles of (s + bandwidth)^N). Rational in h, z0.
[[nodiscard]] ExVector injection_gains(int N, const GiNaC::symbol& h, const GiNaC::symbol& z0);

// A constant expression of the parameters at their spec values (a limit, a bandwidth); `what`
// names it in messages ("a limit"), `context` says what it may use.
[[nodiscard]] double constant_at_spec_values(const Model& model, const Text& text, const std::string& what,
                                             const std::string& context);

}  // namespace hofa
