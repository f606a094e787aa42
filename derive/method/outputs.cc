// The controlled outputs: the z1 rows, then the leftover rows y2 of z2 that u_z2 does not
// actuate (15)-(22), 2r - n of them; each with its closed-loop design c(d/dt) y = n(d/dt) r
// (docs/design.md §2 "Closed-loop design"), of order 2m for z1 and m for y2 (the characteristic
// one degree higher with integral action), its gains, reference jets and integral as symbols.
#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/code_block.h"

namespace hofa::steps {

// The outputs: the z1 rows, then the leftover rows y2: z2 rows not actuated by u_z2 (15)-(22).
std::vector<int> Deriver::select_outputs(const TransformedModel& t) const {
  Budget::stage("outputs");
  std::vector<int> rows;
  for (int i = 0; i < n1(); ++i) rows.push_back(i);
  std::vector<int> leftover;
  for (int i = n1(); i < n(); ++i) {
    bool free = true;
    for (int j = nu1(); j < r(); ++j) free = free && t.Gz[i][j].is_zero();
    if (free) leftover.push_back(i);
  }
  if (static_cast<int>(leftover.size()) != nu1()) {
    std::string names;
    for (int i : leftover) names += (names.empty() ? "'" : ", '") + z_words(i) + "'";
    throw MethodRefusal(spec_.partition ? spec_.partition->where : spec_.control_where,
                "the leftover system needs " + std::to_string(nu1()) + " z2 rows not actuated by u_z2 (2r - n), found " +
                    std::to_string(leftover.size()) + (names.empty() ? "" : " (" + names + ")"));
  }
  rows.insert(rows.end(), leftover.begin(), leftover.end());
  return rows;
}

// Closed-loop design per output, gains and reference jets as symbols.
Outputs Deriver::design(std::vector<int> rows) const {
  Budget::stage("closed-loop design");
  Outputs o;
  o.rows = std::move(rows);
  check_controlled(o.rows);
  for (const int row : o.rows) {
    o.loops.push_back(loop_design(row));
    const LoopDesign& loop = o.loops.back();
    const int needed = static_cast<int>(loop.numerator.size()) - 1 + (row < n1() ? 0 : m());
    o.reference_jets = std::max(o.reference_jets, needed + 1);
  }
  for (std::size_t i = 0; i < o.loops.size(); ++i) {  // the integral is of y = C q at the spec's C
    if (!o.loops[i].integral) continue;
    const auto control = std::find_if(spec_.control.begin(), spec_.control.end(),
                                      [&](const Spec::Control& c) { return c.output.text == o.loops[i].output; });
    for (int j = 0; j < n(); ++j) {
      if (GiNaC::is_a<GiNaC::numeric>(p().Q(o.rows[i], j))) continue;
      throw MethodRefusal(*control->integral, "integral action on '" + o.loops[i].output +
                                                           "' needs an output that is a constant combination of "
                                                           "the coordinates; this partition's is " +
                                                           to_text(p().Q(o.rows[i], j)) + " times " +
                                                           model_.coordinate_names[j]);
    }
  }
  for (const LoopDesign& loop : o.loops) {
    const std::string& name = loop.output;
    std::vector<GiNaC::symbol> a, b, ref;
    for (int k = 0; k < loop.degree(); ++k) a.emplace_back("a_" + name + "_" + std::to_string(k));
    for (std::size_t k = 0; k < loop.numerator.size(); ++k) b.emplace_back("b_" + name + "_" + std::to_string(k));
    for (int k = 0; k <= o.reference_jets; ++k) ref.emplace_back(jet_name(name + "_ref", k));
    // v = n(d/dt) r; with integral action (design.h) v = sum_k b_(k+1) r^(k) - a_0 xi, and the
    // feedback on y^(k) is a_(k+1).
    const int shift = loop.integral ? 1 : 0;
    ex v = 0;
    for (std::size_t k = shift; k < b.size(); ++k) v += b[k] * ref[k - shift];
    ExVector feedback(a.begin() + shift, a.end());
    ex integral = 0;
    if (loop.integral) {
      integral = GiNaC::symbol("xi_" + name);
      v -= a[0] * integral;
    }
    o.feedback.push_back(feedback);
    o.integral.push_back(integral);
    o.a.push_back(a);
    o.b.push_back(b);
    o.reference.push_back(ref);
    o.v.push_back(v);
  }
  return o;
}

// Every output the control section names is one of this partition's.
void Deriver::check_controlled(const std::vector<int>& rows) const {
  std::set<std::string> wanted;
  for (int row : rows) wanted.insert(p().z_names[row]);
  for (const auto& c : spec_.control)
    if (!wanted.count(c.output.text)) {
      std::vector<std::string> outputs;
      for (int row : rows) outputs.push_back(p().z_names[row]);
      const std::string list = join(outputs, ", ");
      throw MethodRefusal(c.output.where, "'" + c.output.text + "' is not a controlled output of this partition (outputs: " +
                                      list + ")");
    }
}

// The design of the output of z row `row`, of degree 2m for a z1 output, m for a leftover one.
LoopDesign Deriver::loop_design(int row) const {
  const std::string& name = p().z_names[row];
  const auto found = std::find_if(spec_.control.begin(), spec_.control.end(),
                                  [&](const Spec::Control& c) { return c.output.text == name; });
  if (found == spec_.control.end()) {
    throw MethodRefusal(spec_.control_where, "control: no design for output '" + name + "'");
  }
  const bool is_z1 = row < n1();
  const std::map<int, LoopDesign>& of = designs_.at(name);  // read once, before any partition
  const int degree = is_z1 ? 2 * m() : m();
  const auto design = of.find(degree);
  if (design == of.end() && found->bandwidth) {  // refused at this degree (a transfer, ITAE's table): why
    try {
      return read_loop_design(*found, degree + (found->integral ? 1 : 0));
    } catch (const Error& e) {
      throw MethodRefusal(e.where(), e.message());
    }
  }
  if (design == of.end()) {  // the partition's, not the spec's: another may give this output another order (of
                             // holds the characteristic's one degree: a bandwidth's returned above)
    const bool integral = of.begin()->second.integral;
    throw MethodRefusal(found->characteristic.where, "the characteristic polynomial of '" + name + "' has degree " +
                                                         std::to_string(of.begin()->second.degree()) + "; expected " +
                                                         std::to_string(degree + (integral ? 1 : 0)) +
                                                         (is_z1 ? " (2m for a z1 output" : " (m for a leftover output") +
                                                         (integral ? ", plus one for the integrator)" : ")"));
  }
  return design->second;
}

}  // namespace hofa::steps
