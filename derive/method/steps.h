// The steps of the HOFA derivation of one partition (Sec. II-III of the seed paper,
// docs/design.md §2), internal to method/: the values each step returns, the Deriver whose
// members are the steps, one file per step, and the helpers two steps share.
//
//   partition.cc             z = Q q, u_z = P^-1 u: from the spec's hofa: section or a selection
//   partition_conditions.cc  (23) block form, Assumption 2 (25) and Assumption 1 (7)
//   partition_search.cc      the search over selections, and its hints where none derives
//   transformed_model.cc     (24): z^(m) = Fz + Gz u_z, and D on its jet space
//   outputs.cc               (15)-(22): the outputs z1 and y2, their closed-loop designs
//   leibniz.cc               (26)-(30): psi and zeta by the Leibniz expansion; (32)-(33)
//   leftover_law.cc          (21), (41): u_z1 = alpha; the computed torque of Prop. 1
//   exact_law.cc             alpha along the closed loop: its jets, the relative degree
//   decoupling.cc            (34): Gamma u_z2 = v1 - A z1^(0~2m-1) - Phi; u = P u_z
//   derivation.cc            the steps in order (Deriver::run), derive(), the words of refusals
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "method/closed_loop_jets.h"
#include "method/derivation.h"
#include "symbolic/total_derivative.h"

namespace hofa::steps {

using GiNaC::ex;

// e, and a matrix of such, as a message shows it: the shortest of its forms (derivation.cc).
std::string readable(const ex& e);
std::string readable(const ExMatrix& M);

// A determinant the law divides by: a guarded inverse symbol (Remark 3), none where constant
// (derivation.cc).
std::optional<Singularity> guarded(const ex& det, const std::string& name, const std::string& meaning,
                                   const std::string& latex);

// partition.cc. `given`: the spec's hofa: section, where the partition is the spec's (for the
// rows' words).
Partition make_partition(const Model& model, const GiNaC::matrix& Q, const GiNaC::matrix& P_inverse,
                         int z1_count, int uz1_count, const Spec::Partition* given = nullptr);
Partition partition_from_spec(const Model& model, const Spec::Partition& given);
// Permutation rows: `first` indices on top, the others below, in order.
GiNaC::matrix selection(int size, const std::vector<int>& first);

// partition_conditions.cc: the constant vectors w with A w = 0 identically.
std::vector<ExVector> constant_null_space(const ExMatrix& A, std::size_t columns, const Model& model);

// Input combinations for z1 rows whose inputs are `rows` (of Q B) that meet (23): u_z2 along
// n - r constant directions those rows do not see, u_z1 the combinations that do not see u_z2's
// directions (so that P^-1 P is the identity on them). Empty where there are too few directions.
struct InputCombinations {
  std::vector<ExVector> uz1, uz2;  // rows of P^-1, as coefficients of the inputs
};

std::optional<InputCombinations> input_combinations(const ExMatrix& rows, const Model& model);
// Each vector as a combination of the inputs, in spec syntax: -f1 + f2.
std::vector<std::string> input_texts(const std::vector<ExVector>& vectors, const Model& model);
// A YAML flow list of the texts: [f1 + f2, -f1 + f2].
std::string flow_list(const std::vector<std::string>& texts);

// partition_search.cc: z1 among the coordinates, u_z2 among the inputs, the first partition
// that derives; a hofa::Error listing the failures where none does.
Derivation search_partition(const Model& model, const Spec& spec, const LoopDesigns& designs);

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
  ExMatrix feedback;  // the gain on y_o^(k), k < order: a_o_k, or a_o_(k+1) with integral action
  ExVector integral;  // xi_o = int (y_o - r_o) dt with integral action, else 0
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

// The derivation of one partition, step by step: each step a function of the model, the spec,
// the partition and the values of the steps before it. The only member a step writes is the
// list of checks, which no step reads.
class Deriver {
 public:
  Deriver(const Model& model, const Spec& spec, const LoopDesigns& designs, Partition partition)
      : model_(model), spec_(spec), designs_(designs), partition_(std::move(partition)) {}

  Derivation run();  // derivation.cc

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

  // derivation.cc
  Derivation assemble(Method method, TransformedModel transformed, Outputs outputs, PaperForm paper,
                      LeftoverLaw leftover, ExactLaw exact, InputMap input);

  // transformed_model.cc
  TransformedModel transform();
  TotalDerivative paper_derivative(const TransformedModel& t) const;
  TotalDerivative free_derivative() const;
  void disturbance_rules(TotalDerivative& D) const;

  // partition_conditions.cc
  void check_block_form(const TransformedModel& t);
  std::string block_form_remedy() const;
  Method check_assumption_2(const TransformedModel& t);
  bool satisfies_assumption_1(const TransformedModel& t) const;

  // outputs.cc
  std::vector<int> select_outputs(const TransformedModel& t) const;
  Outputs design(std::vector<int> rows) const;
  void check_controlled(const std::vector<int>& rows) const;
  LoopDesign loop_design(int row) const;

  // leibniz.cc
  PaperForm paper_form(const TransformedModel& t, const Outputs& o);
  ExMatrix paper_output_jets(const TransformedModel& t) const;
  void leibniz_expansion(const TransformedModel& t, const TotalDerivative& D, const GiNaC::exmap& z1_high, int i,
                         PaperForm& paper) const;
  void paper_uz2_law(const TransformedModel& t, const Outputs& o, PaperForm& paper) const;

  // leftover_law.cc
  LeftoverLaw leftover_law(const TransformedModel& t, const Outputs& o);
  LeftoverSystem leftover_rows(const TransformedModel& t, const Outputs& o) const;
  std::optional<LeftoverSystem> computed_torque(const TransformedModel& t, const Outputs& o) const;
  LeftoverLaw solve_leftover(const Outputs& o, const LeftoverSystem& system, const std::string& what);
  MethodRefusal rank_deficient_inputs(const Outputs& o, const LeftoverSystem& system) const;

  // exact_law.cc
  TotalDerivative closed_loop_derivative(const TransformedModel& t, const Outputs& o,
                                         const std::optional<Singularity>& det_L) const;
  MethodRefusal relative_degree_refusal(const TransformedModel& t, const Outputs& o, int j, int k, int l,
                                        const ex& before) const;
  ExactLaw exact_law(const TransformedModel& t, const Outputs& o, const PaperForm& paper, const LeftoverLaw& leftover);
  int highest_jet_read(int j, const PaperForm& paper) const;
  ClosedLoopInputs closed_loop_inputs(ClosedLoopJets& jets, const PaperForm& paper) const;
  ExMatrix closed_loop_output_jets(const Outputs& o, const PaperForm& paper) const;

  // decoupling.cc
  Decoupling decoupling(const TransformedModel& t, const Outputs& o, const PaperForm& paper,
                        const ClosedLoopInputs& inputs, const ClosedLoopJets& jets,
                        const std::optional<Singularity>& det_L, const ExMatrix& output_jets) const;
  ex closed_loop_z1_2m(const TransformedModel& t, const PaperForm& paper, const ClosedLoopInputs& inputs, int i) const;
  static ex simplest_z1_2m(const ex& z1_2m, const GiNaC::exmap& top_parts, const ClosedLoopJets& jets,
                           const std::optional<Singularity>& det_L);
  InputMap input_map();

  const Model& model_;
  const Spec& spec_;
  const LoopDesigns& designs_;  // per output name
  const Partition partition_;
  std::vector<std::string> checks_;  // each condition verified, in words: only appended to
};

}  // namespace hofa::steps
