// The extended-state observer's step and the rejecting law (docs/design.md §2 "The observer").
#include "codegen/emitter.h"

#include <algorithm>

#include "model/observer.h"

namespace hofa::codegen {

using GiNaC::ex;

// The law that cancels constant disturbances d_q added to the listed coordinates' q^(m): the
// exact law of the model with them (with_disturbances, where they are constants like the
// parameters, so that alpha's closed-loop jets carry them too), at the given d.
void ObserverFamily::rejecting_law() {
  EmittedCode apart;
  LawFamily disturbed(Emitter::disturbed(apart));
  disturbed.exact_law("rejecting_law",
                      "// With disturbances d added to the q^(m) of the coordinates kDisturbanceNames, given by their\n"
                      "// kDisturbanceJets jets d, d', ... (the observer's estimate), which it cancels; with d = 0 it\n"
                      "// returns the exact law.\n");
  functions_.push_back(apart.functions.back());
  code_ << apart.code.str();
  c_declarations_ << apart.c_declarations.str();
}

// The extended-state observer's step (docs/design.md §2 "The observer").
void ObserverFamily::observer_step() {
  const ObserverDesign& design = *observer_.design;
  const std::unique_ptr<Target> writer = target();
  const int n = model_.n(), size = n * m(), jets = design.derivatives + 1;
  const int disturbances = static_cast<int>(design.disturbed.size()), estimate_size = size + disturbances * jets;
  CodeBlock block(cse_, dialect_);
  const GiNaC::symbol h("h"), z0("z0");  // z0 = e^(-bandwidth h), the poles
  block.bind(h, "h");
  std::vector<std::vector<std::string>> gains(static_cast<std::size_t>(n));  // per coordinate, its chain's
  for (int i = 0; i < n; ++i) {
    const std::string& name = model_.coordinate_names[static_cast<std::size_t>(i)];
    const bool disturbed = std::count(design.disturbed.begin(), design.disturbed.end(), i) > 0;
    // In w = 1 - z0 = -expm1(-bandwidth h), the gains are polynomials with no cancellation at
    // small h (1 - z0^3 would lose digits at 10 kHz).
    const GiNaC::symbol w("w_" + name);
    block.declare(w, "w_" + name,
                  "-" + dialect_.function("expm1") + "(-" + writer->observer_bandwidth() +
                      "[" + std::to_string(i) + "] * h)",
                  3);
    ExVector l = injection_gains(m() + (disturbed ? jets : 0), h, z0);
    for (ex& e : l) e = GiNaC::normal(e.subs(z0 == 1 - w)).expand();
    const std::vector<std::string> texts = block.compute(l);
    for (std::size_t k = 0; k < texts.size(); ++k) {
      gains[static_cast<std::size_t>(i)].push_back("l_" + name + "_" + std::to_string(k));
      block.line("const " + real() + " " + gains[static_cast<std::size_t>(i)].back() + " = " + texts[k] + ";");
    }
  }
  // The disturbances' part of the rate: d_i added to q_i^(m), each jet the next's derivative.
  const auto disturbance_rate = [&](const std::string& indent) {
    std::ostringstream out;
    for (int j = 0; j < disturbances; ++j) {
      const int first = size + j * jets, coordinate = design.disturbed[static_cast<std::size_t>(j)];
      out << indent << "derivative[" << (m() - 1) * n + coordinate << "] += at[" << first << "];  // d_"
          << model_.coordinate_names[static_cast<std::size_t>(coordinate)] << "\n";
      for (int k = 0; k + 1 < jets; ++k) out << indent << "derivative[" << first + k << "] = at[" << first + k + 1 << "];\n";
      out << indent << "derivative[" << first + jets - 1 << "] = " << dialect_.literal(0.0) << ";\n";
    }
    return out.str();
  };
  std::ostringstream body;
  body << "  // The prediction: one RK4 step of the model with the disturbances' jets, d^(p+1) = 0; for\n"
       << "  // each chain, whose solution is a polynomial of degree m + p <= 4 in t, the exact step e^(J h).\n";
  writer->observer_prediction(body, estimate_size, disturbance_rate);
  body << "  // The correction: per coordinate, the innovation (measured q minus predicted q) through its\n"
       << "  // chain's gains, which put the chain's error poles at e^(-bandwidth h).\n"
       << block.text();
  int operations = 4 * operations_of("plant") + 3 * 2 * estimate_size + 7 * estimate_size + 2 + 4 * disturbances +
                   block.operations();
  for (int i = 0; i < n; ++i) {
    const std::string innovation = "innovation_" + model_.coordinate_names[static_cast<std::size_t>(i)];
    body << "  const " << real() << " " << innovation << " = measured[" << i << "] - result[" << i << "];\n";
    const auto& l = gains[static_cast<std::size_t>(i)];
    std::vector<int> chain;  // the chain's entries of the estimate: q_i, ..., q_i^(m-1), then d_i's jets
    for (int k = 0; k < m(); ++k) chain.push_back(k * n + i);
    const auto at = std::find(design.disturbed.begin(), design.disturbed.end(), i);
    for (int k = 0; at != design.disturbed.end() && k < jets; ++k) {
      chain.push_back(size + static_cast<int>(at - design.disturbed.begin()) * jets + k);
    }
    for (std::size_t k = 0; k < chain.size(); ++k) body << "  result[" << chain[k] << "] += " << l[k] << " * " << innovation << ";\n";
    operations += 1 + 2 * static_cast<int>(l.size());
  }
  writer->deliver(body, law_function("observer_step"), static_cast<std::size_t>(estimate_size));
  emitted("observer_step", operations,
          "// The extended-state observer (docs/design.md §2): the estimate (s, d) of the state and of the\n"
          "// lumped disturbances on the q^(m) of kDisturbanceNames with kDisturbanceJets - 1 derivatives\n"
          "// each (the next is 0), advanced over h by the model under `input` and corrected by the measured\n"
          "// coordinates q, with the error poles of each coordinate's chain at e^(-kObserverBandwidth h)\n"
          "// (those of (s + bandwidth)^N, N = m, or m + kDisturbanceJets with a disturbance), placed for\n"
          "// this h: stable for every sample period.\n",
          body.str());
}

}  // namespace hofa::codegen
