// The HOFA derivation of one model (docs/design.md §2): the partition given or searched, then its
// steps in order (method/steps.h, one file each), their values assembled into one Derivation;
// the words the refusals of every step share; the singularities in their documented order.
#include "method/derivation.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <iterator>
#include <map>
#include <optional>
#include <stdexcept>
#include <utility>

#include "method/steps.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"
#include "symbolic/evaluate.h"

namespace hofa {

using GiNaC::ex;

std::string method_name(Method method) {
  switch (method) {
    case Method::kFullyActuated:
      return "fully actuated (Prop. 1)";
    case Method::kOriginalHofa:
      return "original HOFA (Sec. II-B, Assumption 1)";
    case Method::kModifiedHofa:
      return "modified HOFA (Sec. III, Assumption 2)";
  }
  return "";
}

Singularities::const_iterator::const_iterator(const Singularities& all, std::size_t slot) : all_(&all), slot_(slot) {
  while (slot_ < kSlots && !all_->slot(slot_)) ++slot_;
}

Singularities::const_iterator& Singularities::const_iterator::operator++() {
  ++slot_;
  while (slot_ < kSlots && !all_->slot(slot_)) ++slot_;
  return *this;
}

const std::optional<Singularity>& Singularities::slot(std::size_t i) const {
  const std::array<const std::optional<Singularity>*, kSlots> order{&det_L, &det_Gamma, &det_P_inverse};
  return *order.at(i);
}

std::size_t Singularities::size() const { return static_cast<std::size_t>(std::distance(begin(), end())); }

const Singularity& Singularities::operator[](std::size_t i) const {
  const_iterator found = begin();
  for (std::size_t k = 0; k < i && found != end(); ++k) ++found;
  if (found == end()) throw std::out_of_range("Singularities: no " + std::to_string(i) + "-th singularity");
  return *found;
}

GiNaC::ex substitute_intermediates(const GiNaC::ex& e, const std::vector<Derivation::Intermediate>& intermediates) {
  GiNaC::exmap values;
  for (const Derivation::Intermediate& i : intermediates) values[i.symbol] = i.value;
  ex result = e;
  for (std::size_t pass = 0; pass <= intermediates.size(); ++pass) {  // values refer to earlier ones
    const ex next = result.subs(values);
    if (next.is_equal(result)) break;
    result = next;
  }
  return result;
}

GiNaC::ex Derivation::in_state(const GiNaC::ex& e) const { return substitute_intermediates(e, intermediates); }

std::string written_jet(const std::string& text, int k) {
  const bool name = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
  return k == 0 || name ? jet_name(text, k) : jet_name("(" + text + ")", k);
}

GiNaC::ex at_spec_values(const GiNaC::ex& e, const Model& model) {
  GiNaC::exmap values;
  for (const auto& p : model.parameters) values[p.symbol] = p.value;
  return evaluated_precisely(e.subs(values));
}

namespace steps {

namespace {

// At most this many nodes in an expression that a message simplifies: normal() and factor() are
// cheap on a gain or a coefficient, and may grow without bound on a large expression.
constexpr int kMaxReadableNodes = 400;

bool has_at_most_nodes(const ex& e, int limit) {
  int nodes = 0;
  for (auto it = e.preorder_begin(); it != e.preorder_end() && nodes <= limit; ++it) ++nodes;
  return nodes <= limit;
}

}  // namespace

// e as a message shows it: the shortest text among e, its normal form (one fraction, common
// factors cancelled), that with the common factors of numerator and denominator taken out, and
// that factored, so the ball on a beam's zeta reads -5*cos(theta)*g/7 and not as two fractions
// over one denominator. Ties keep the earlier form; the texts are to_text's, the same in every
// run.
std::string readable(const ex& e) {
  std::string best = to_text(e);
  if (!has_at_most_nodes(e, kMaxReadableNodes)) return best;
  try {
    const ex normal = e.normal();
    const ex parts = GiNaC::numer_denom(normal);
    const ex common = GiNaC::collect_common_factors(parts.op(0)) / GiNaC::collect_common_factors(parts.op(1));
    for (const ex& form : {normal, common, GiNaC::factor(normal, GiNaC::factor_options::all)}) {
      if (std::string text = to_text(form); text.size() < best.size()) best = std::move(text);
    }
  } catch (const std::exception&) {  // a form GiNaC cannot take (a pole it meets): e as it is
  }
  return best;
}

std::string readable(const ExMatrix& M) {
  std::vector<std::string> rows;
  for (const ExVector& row : M) {
    std::vector<std::string> entries;
    for (const ex& e : row) entries.push_back(readable(e));
    rows.push_back("[" + join(entries, ", ") + "]");
  }
  return "[" + join(rows, ", ") + "]";
}

std::optional<Singularity> guarded(const ex& det, const std::string& name, const std::string& meaning,
                                   const std::string& latex) {
  if (GiNaC::is_a<GiNaC::numeric>(det)) return std::nullopt;
  return Singularity{name, meaning, det, GiNaC::symbol("inv_" + name), latex};
}

Derivation Deriver::run() {
  TransformedModel transformed = transform();
  check_block_form(transformed);
  const Method method = check_assumption_2(transformed);
  Outputs outputs = design(select_outputs(transformed));
  PaperForm paper = n1() > 0 ? paper_form(transformed, outputs) : PaperForm{};
  LeftoverLaw leftover = leftover_law(transformed, outputs);
  ExactLaw exact = exact_law(transformed, outputs, paper, leftover);
  InputMap input = input_map();
  return assemble(method, std::move(transformed), std::move(outputs), std::move(paper), std::move(leftover),
                  std::move(exact), std::move(input));
}

// The steps' values into one Derivation.
Derivation Deriver::assemble(Method method, TransformedModel transformed, Outputs outputs, PaperForm paper,
                             LeftoverLaw leftover, ExactLaw exact, InputMap input) {
  Derivation d;
  d.model = &model_;
  d.method = method;
  d.partition = partition_;
  d.checks = std::move(checks_);
  d.Fz = std::move(transformed.Fz);
  d.Gz = std::move(transformed.Gz);
  d.output_rows = std::move(outputs.rows);
  d.loops = std::move(outputs.loops);
  d.a = std::move(outputs.a);
  d.b = std::move(outputs.b);
  d.reference = std::move(outputs.reference);
  d.reference_jets = outputs.reference_jets;
  d.v = std::move(outputs.v);
  d.integral = std::move(outputs.integral);
  d.leibniz = std::move(paper.leibniz);
  d.psi = std::move(paper.psi);
  d.zeta = std::move(paper.zeta);
  d.paper_output_jets = std::move(paper.output_jets);
  d.paper_uz2_rhs = std::move(paper.uz2_rhs);
  d.paper_gain = std::move(paper.gain);
  d.singularities.det_L = std::move(leftover.det_L);
  d.singularities.det_Gamma = std::move(exact.decoupling.det_Gamma);
  d.singularities.det_P_inverse = std::move(input.det_P_inverse);
  d.alpha = std::move(leftover.alpha);
  d.alpha_jets = std::move(exact.alpha_jets);
  d.intermediates = std::move(exact.intermediates);
  d.output_jets = std::move(exact.output_jets);
  d.Gamma = std::move(exact.decoupling.Gamma);
  d.Phi = std::move(exact.decoupling.Phi);
  d.exact_uz2_rhs = std::move(exact.decoupling.uz2_rhs);
  d.input_map = std::move(input.map);
  return d;
}

}  // namespace steps

using steps::Deriver;
using steps::make_partition;
using steps::partition_from_spec;
using steps::search_partition;
using steps::selection;

Derivation derive(const Model& model, const Spec& spec) {
  const int n = model.n(), r = model.r();
  if (r > n) throw Error(spec.inputs.back().where, "more inputs than coordinates (over-actuated models are not supported)");
  // The control section's own problems (an unstable root, an improper transfer, a reference
  // that is not a function of t) are the spec's, whatever the partition: reported once, here.
  const LoopDesigns designs = read_loop_designs(spec, {model.order, 2 * model.order});  // leftover, z1
  if (spec.partition) return Deriver(model, spec, designs, partition_from_spec(model, *spec.partition)).run();
  if (r == n) {
    return Deriver(model, spec, designs, make_partition(model, selection(n, {}), selection(r, {}), 0, r)).run();
  }
  if (2 * r < n) throw Error(spec.inputs.front().where, "fewer than n/2 inputs: the HOFA partition needs 2r >= n");
  return search_partition(model, spec, designs);
}

}  // namespace hofa
