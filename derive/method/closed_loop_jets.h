// The closed-loop jets of u_z1 = alpha for the exact law (docs/design.md §2).
//
// Each jet is a named intermediate, defined from the one before by D along the closed loop with
// the lower jets as symbols (as one derives by hand): u_z1j^(k+1) = D(u_z1j^(k)). Where det L is
// guarded, alpha_j = inv_det_L N_j and the jets of the numerator N_j are intermediates too
// (N^(k+1) = D(N^(k))); the closed loop's det L alpha_j reads N_j, and inv_det_L N_j^(k) folds
// back into alpha_j^(k). A jet is defined when it is asked for, together with the jets its value
// refers to. The top jet u_z1j^(m) is affine in u_z2: phi_u + gamma_u u_z2, with u_z2 brought out
// of any intermediate that holds it.
#pragma once

#include <ginac/ginac.h>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "method/derivation.h"
#include "symbolic/total_derivative.h"

namespace hofa {

// The leftover law (41): u_z1 = alpha.
struct LeftoverLaw {
  ExVector alpha;
  std::optional<Singularity> det_L;  // where det L is not constant
  ExVector numerators;               // N_j = adj(L)_j rhs of (41), alpha_j = inv_det_L N_j, where det_L
};

// The operations the emitted code of e takes.
[[nodiscard]] int operations_of(const GiNaC::ex& e);
// Of two forms of one expression, the one that emits fewer operations (ties: the first).
[[nodiscard]] GiNaC::ex fewer_operations(const GiNaC::ex& a, const GiNaC::ex& b);

class ClosedLoopJets {
 public:
  // The refusal of a relative degree below 2m: u_z1j^(k) depends on u_z2 input l, where
  // `before`, u_z1j^(k-1) in the state, is what D took it from.
  using RelativeDegreeRefusal = std::function<MethodRefusal(int j, int k, int l, const GiNaC::ex& before)>;

  // D: the total derivative along the closed loop (u_z1 jets to the next, u_z2 forbidden,
  // inv_det_L's rule set); `order`: m; `where`: the place the other refusals name. The partition
  // and the leftover law must outlive the jets.
  ClosedLoopJets(const Partition& partition, int order, const LeftoverLaw& leftover, TotalDerivative D,
                 const SourceLocation& where, RelativeDegreeRefusal relative_degree);

  // u_z1j^(k), k < m, defined; refused where its value depends on u_z2 (z1 would meet u_z2
  // before z1^(2m)).
  [[nodiscard]] GiNaC::symbol lower_jet(int j, int k);

  // u_z1j^(m) = phi_u + gamma_u u_z2, its parts defined as intermediates.
  struct TopJet {
    GiNaC::ex value;     // with u_z2 brought out, in the form that emits fewer operations
    GiNaC::ex split;     // phi_u + gamma_u u_z2, in the parts' symbols
    GiNaC::exmap parts;  // phi_u, gamma_u -> their values
  };
  [[nodiscard]] TopJet top_jet(int j);

  // measure * (1/measure) -> 1 for det L: exact where the guard does not clip, and it keeps
  // cos(theta) / cos(theta) out of the emitted code. Likewise det L * u_z1j -> N_j: the closed
  // loop's f + G21 alpha then reads as one derives by hand.
  [[nodiscard]] GiNaC::ex cancel_inverses(const GiNaC::ex& e) const;

  // e with the intermediates defined so far replaced by their values.
  [[nodiscard]] GiNaC::ex in_state(const GiNaC::ex& e) const { return substitute_intermediates(e, intermediates_); }

  // The intermediates in definition order (Derivation::intermediates).
  [[nodiscard]] const std::vector<Derivation::Intermediate>& intermediates() const { return intermediates_; }

 private:
  using ExMap = std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>;

  [[nodiscard]] const GiNaC::symbol& uz(int j, int k) const { return partition_.uz[j][k]; }
  [[nodiscard]] bool numerators() const { return !leftover_.numerators.empty(); }
  [[nodiscard]] std::string jet(int j, int k) const;

  void define(int j, int k);            // u_z1j^(k)
  void define_numerator(int j, int k);  // N_j^(k)
  void define_references(const GiNaC::ex& value);
  [[nodiscard]] bool begin_definition(const GiNaC::ex& symbol);
  void finish_definition(const GiNaC::ex& symbol, const GiNaC::ex& value, const std::string& name);

  [[nodiscard]] bool sees_uz2(const GiNaC::ex& symbol) const;
  [[nodiscard]] bool depends_on_uz2(const GiNaC::ex& e) const;
  [[nodiscard]] GiNaC::ex fold(GiNaC::ex e) const;
  [[nodiscard]] GiNaC::ex next_jet(const GiNaC::ex& symbol) const;
  [[nodiscard]] GiNaC::ex bring_out_uz2(GiNaC::ex top) const;

  const Partition& partition_;
  const LeftoverLaw& leftover_;
  int m_, nu1_, r_;
  TotalDerivative D_;
  SourceLocation where_;
  RelativeDegreeRefusal relative_degree_;
  GiNaC::ex inverse_L_;        // inv_det_L where det L is guarded, else 1
  SymbolJets numerator_;       // N_j^(k), k = 0..m, where det L is guarded
  GiNaC::exmap numerator_of_;  // det L * u_z1j -> N_j
  ExMap values_;               // jet symbol -> value (0 while its definition is in progress)
  std::map<GiNaC::ex, bool, GiNaC::ex_is_less> sees_uz2_;  // jet symbol -> whether its value holds u_z2
  std::vector<Derivation::Intermediate> intermediates_;
};

}  // namespace hofa
