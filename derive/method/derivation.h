// The HOFA derivation of one model (Sec. II-III of the seed paper, docs/design.md §2).
//
// Everything lives on the jet space of z = Q q and u_z = P^-1 u. In order:
//   partition      z = (z1, z2), u_z = (u_z1, u_z2), with Q and P checked invertible;
//   (23)           the z1 rows of Q B P have zeros in every u_z2 column;
//   Assumption 2   z1^(m) = f1 + G1 u_z1 sees z1^(0~m-1) and z2, never z2', z2'', ...;
//   (26)-(30)      z1^(2m) = psi + zeta z2^(m) by the Leibniz expansion (the paper form);
//   (15)-(22),(41) the leftover rows y2 of z2 (not actuated by u_z2) and their law
//                  u_z1 = alpha = L^-1 (v2 - A y2^(0~m-1) - f2y);
//   exact law      alpha substituted, differentiated along the closed loop, the coefficient
//                  Gamma of u_z2 in z1^(2m) collected, u_z2 = Gamma^-1 (v1 - A z1^(0~2m-1) - Phi).
// Fully actuated models (r = n, Prop. 1) are the case with no z1: only the leftover law.
#pragma once

#include <ginac/ginac.h>

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "method/method_refusal.h"
#include "model/design.h"
#include "model/model.h"

namespace hofa {

enum class Method { kFullyActuated, kOriginalHofa, kModifiedHofa };
[[nodiscard]] std::string method_name(Method method);

using SymbolJets = std::vector<std::vector<GiNaC::symbol>>;  // [index][derivative order]

struct Partition {
  GiNaC::matrix Q;      // z = Q q
  GiNaC::matrix P;      // u = P u_z
  GiNaC::matrix P_inverse;
  int z1_count = 0;     // n - r
  int uz1_count = 0;    // 2r - n (r for a fully actuated model)
  std::vector<std::string> z_names, uz_names;
  // The rows in the spec's words, for messages: a coordinate's or an input's name, or the hofa:
  // entry's text where a row is a combination ("(f1 + f2)/m"); for a z row, with the place a
  // refusal of it names: the coordinate's dynamics, or the entry.
  std::vector<Text> z_written, uz_written;
  SymbolJets z, uz;     // jets of z (z1 first) and of u_z (u_z1 first)
  GiNaC::exmap z_to_q;  // z^(k) -> Q q^(k) where z is not simply a coordinate
  GiNaC::exmap uz_to_u;  // u_z -> P^-1 u, likewise
};

// A determinant that the law divides by (Remark 3): guarded at run time, its inverse
// stands in the expressions as `inverse`, whose total derivative D knows.
struct Singularity {
  std::string name;     // "det_L", "det_Gamma", "det_P_inverse": the emitted C++ name
  std::string meaning;  // for documentation
  GiNaC::ex measure;    // in state, reference and parameter symbols
  GiNaC::symbol inverse;
  std::string latex;    // of `measure`'s name, for the report: "\\det L"
};

// The guarded determinants by name: det_L and det_P_inverse where they are not constant,
// det_Gamma for every model with z1. Iterating (and size, operator[]) visits those present in
// the documented order det_L, det_Gamma, det_P_inverse, the order the generated code and the
// report list them in.
struct Singularities {
  std::optional<Singularity> det_L;          // the leftover gain L, (21)/(41)
  std::optional<Singularity> det_Gamma;      // the u_z2 gain Gamma of the exact law (z1 models)
  std::optional<Singularity> det_P_inverse;  // P^-1, the input map, where it holds parameters

  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = Singularity;
    using difference_type = std::ptrdiff_t;
    using pointer = const Singularity*;
    using reference = const Singularity&;

    const_iterator(const Singularities& all, std::size_t slot);
    reference operator*() const { return *all_->slot(slot_); }
    pointer operator->() const { return &*all_->slot(slot_); }
    const_iterator& operator++();
    bool operator==(const const_iterator& other) const { return slot_ == other.slot_; }
    bool operator!=(const const_iterator& other) const { return slot_ != other.slot_; }

   private:
    const Singularities* all_;
    std::size_t slot_;
  };
  static constexpr std::size_t kSlots = 3;

  [[nodiscard]] const_iterator begin() const { return {*this, 0}; }
  [[nodiscard]] const_iterator end() const { return {*this, kSlots}; }
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] bool empty() const { return size() == 0; }
  [[nodiscard]] const Singularity& operator[](std::size_t i) const;  // the i-th present

 private:
  [[nodiscard]] const std::optional<Singularity>& slot(std::size_t i) const;  // in the order above
};

struct Derivation {
  const Model* model = nullptr;
  Method method = Method::kModifiedHofa;
  Partition partition;
  std::vector<std::string> checks;  // each condition verified, in words

  ExVector Fz;  // z^(m) = Fz + Gz u_z        (24)
  ExMatrix Gz;

  // Outputs: z1 rows, then the leftover rows y2 (indices into z).
  std::vector<int> output_rows;
  std::vector<LoopDesign> loops;  // per output
  SymbolJets a, b;                // characteristic and numerator gains per output
  SymbolJets reference;           // r_o^(k)
  int reference_jets = 0;         // how many jets r_o, r_o', ... the laws read
  ExVector v;                     // v_o = n_o(d/dt) r_o; with integral action (LoopDesign) the
                                  // (n_o(s) - a_0) / s of it, minus a_0 xi_o
  ExVector integral;              // xi_o = int (y_o - r_o) dt with integral action, else 0: the
                                  // laws read it after the reference jets (law_abi.h)

  // Paper form, in state and u_z1 jets (the u_z1 derivatives as available signals).
  ExVector leibniz;   // (26): z1^(2m) on the free jet space
  ExVector psi;       // (30)
  ExMatrix zeta;      // (30), n-r x r
  ExMatrix paper_output_jets;  // z1^(k), k = 0..2m-1
  ExVector paper_uz2_rhs;      // (33): zeta G22 u_z2 = paper_uz2_rhs
  ExMatrix paper_gain;         // zeta G22

  // Leftover law (41) and the exact law.
  Singularities singularities;  // det_L, det_Gamma, det_P_inverse, where present
  ExVector alpha;               // u_z1
  ExMatrix alpha_jets;  // alpha^(k) along the closed loop, k up to what psi reads: the jet
                        // symbols u_z1j^(k) for k < m, then the top jet, affine in u_z2
  // The closed-loop u_z1 jets as named intermediates, in definition order: u_z1j^(k) (the jet
  // symbol itself) for k < m, each defined by D of the one before with the lower jets as
  // symbols, and for k = m the parts phi_u, gamma_u of alpha^(m) = phi_u + gamma_u u_z2. The
  // expressions below use these symbols; in_state() substitutes them.
  struct Intermediate {
    GiNaC::symbol symbol;
    GiNaC::ex value;   // in state, reference, parameter, gain, singular-inverse and earlier
                       // intermediate symbols
    std::string name;  // a C++ identifier for it
    std::string latex;  // for the report, where the symbol's name does not say it (phi_u, gamma_u)
  };
  std::vector<Intermediate> intermediates;
  ExMatrix output_jets;     // closed-loop y_o^(k), k < degree of output o
  ExMatrix Gamma;           // coefficient of u_z2 in z1^(2m)
  ExVector Phi;             // the rest
  ExVector exact_uz2_rhs;   // Gamma u_z2 = exact_uz2_rhs
  ExMatrix input_map;       // u = input_map u_z: P, with a guarded 1/det(P^-1) where P^-1 holds parameters

  // e with the intermediates replaced by their values.
  [[nodiscard]] GiNaC::ex in_state(const GiNaC::ex& e) const;
};

// e with the intermediates replaced by their values (which refer to earlier ones).
[[nodiscard]] GiNaC::ex substitute_intermediates(const GiNaC::ex& e,
                                                 const std::vector<Derivation::Intermediate>& intermediates);

// Derives the laws. Throws hofa::Error for a problem of the spec (at its place, before any
// search), MethodRefusal naming the condition, entry and expression that fail.
[[nodiscard]] Derivation derive(const Model& model, const Spec& spec);

// The k-th derivative of a row the spec writes `text`, for messages: x'' for a name,
// ((f1 + f2)/m)' for a combination.
[[nodiscard]] std::string written_jet(const std::string& text, int k);

// A constant of the model (numbers and parameters) at the spec's parameter values, evaluated.
[[nodiscard]] GiNaC::ex at_spec_values(const GiNaC::ex& e, const Model& model);


}  // namespace hofa
