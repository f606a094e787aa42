// The partition search (docs/spec.md "The partition search"): where the spec gives no hofa:
// section, z1 among the coordinates and u_z2 among the inputs in a fixed order, the first
// candidate that derives; where none does, the first partition of input combinations that
// derives; where none does either, the failures in a message, and why the model is outside the
// method where that is known.
#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "method/steps.h"
#include "symbolic/budget.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"

namespace hofa::steps {

namespace {

// The k-subsets of {0, ..., n-1}, each ascending, in lexicographic order.
std::vector<std::vector<int>> combinations(int n, int k) {
  std::vector<std::vector<int>> all;
  if (k < 0 || k > n) return all;
  std::vector<int> pick(k);
  for (int i = 0; i < k; ++i) pick[i] = i;
  for (;;) {
    all.push_back(pick);
    int i = k - 1;  // the last entry that can still advance
    while (i >= 0 && pick[i] == n - k + i) --i;
    if (i < 0) return all;
    ++pick[i];
    for (int l = i + 1; l < k; ++l) pick[l] = pick[l - 1] + 1;
  }
}

std::string joined_names(const std::vector<int>& picked, const std::vector<std::string>& all) {
  std::vector<std::string> names;
  for (int i : picked) names.push_back(all[i]);
  return join(names, ",");
}

// The first z1 row of B that meets a u_z2 column, as (row, column), or (-1, -1).
std::pair<int, int> block_form_violation(const Model& model, const std::vector<int>& z1, const std::vector<int>& uz2) {
  for (int i : z1)
    for (int j : uz2)
      if (!model.B[i][j].is_zero()) return {i, j};
  return {-1, -1};
}

// The inputs in partition order: u_z1 (those not in uz2, ascending), then uz2.
std::vector<int> input_order(int r, const std::vector<int>& uz2) {
  std::vector<int> order;
  for (int j = 0; j < r; ++j)
    if (std::find(uz2.begin(), uz2.end(), j) == uz2.end()) order.push_back(j);
  order.insert(order.end(), uz2.begin(), uz2.end());
  return order;
}

// Why no partition exists where every input is in u_z2 (2r = n): (23) asks for a constant Q1
// with Q1 B = 0, and where B has fewer than n - r such rows z = Q q being linear is why (an
// overhead crane's output x + l sin(phi) is not a linear combination of the coordinates); "" where
// it has them.
std::string partition_hint(const Model& model) {
  const int n = model.n(), r = model.r();
  if (2 * r != n) return "";
  ExMatrix transposed(r, ExVector(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < r; ++j) transposed[j][i] = model.B[i][j];
  if (static_cast<int>(constant_null_space(transposed, n, model).size()) >= n - r) return "";
  return "(23) needs a constant combination c q of the coordinates free of the inputs (c B = 0) when every input "
         "is in u_z2 (2r = n), and this model has none: hofa's z = Q q is linear with constant Q (Sec. III), so an "
         "output nonlinear in q, such as an overhead crane's x + l sin(phi), cannot be its z1; the model is "
         "outside the method";
}

// The search's second stage, where no partition of single inputs derives (2r > n): for the
// first choices of z1 among the coordinates, u_z2 as the combinations of the inputs that the z1
// rows of B annihilate and u_z1 the rest (input_combinations: a rotor-force model's
// u_z1 = f1 + f2, u_z2 = f2 - f1); the first that derives, or nullopt.
std::optional<Derivation> combination_partition(const Model& model, const Spec& spec, const LoopDesigns& designs) {
  const int n = model.n(), r = model.r();
  if (2 * r == n) return std::nullopt;
  constexpr std::size_t kChoicesTried = 16;
  const auto choices = combinations(n, n - r);
  for (std::size_t c = 0; c < std::min(choices.size(), kChoicesTried); ++c) {
    Budget::check();
    const std::vector<int>& z1 = choices[c];
    ExMatrix rows;
    for (int i : z1) rows.push_back(model.B[i]);
    const std::optional<InputCombinations> inputs = input_combinations(rows, model);
    if (!inputs) continue;
    GiNaC::matrix P_inverse(r, r);
    for (int j = 0; j < r; ++j)
      for (int k = 0; k < r; ++k) P_inverse(j, k) = j < 2 * r - n ? inputs->uz1[j][k] : inputs->uz2[j - (2 * r - n)][k];
    if (at_spec_values(P_inverse.determinant(), model).is_zero()) continue;  // singular at the spec's values
    std::vector<std::string> z1_names, z2_names;
    for (int i = 0; i < n; ++i)
      (std::find(z1.begin(), z1.end(), i) != z1.end() ? z1_names : z2_names).push_back(model.coordinate_names[i]);
    const std::vector<std::string> uz1 = input_texts(inputs->uz1, model), uz2 = input_texts(inputs->uz2, model);
    Spec::Partition given;  // in the words of the hofa: line below
    const auto entries = [&](const std::vector<std::string>& texts) {
      std::vector<Text> result;
      for (const std::string& text : texts) result.push_back({text, spec.control_where});
      return result;
    };
    given.z1 = entries(z1_names);
    given.z2 = entries(z2_names);
    given.uz1 = entries(uz1);
    given.uz2 = entries(uz2);
    try {
      return Deriver(model, spec, designs, make_partition(model, selection(n, z1), P_inverse, n - r, 2 * r - n, &given))
          .run();
    } catch (const MethodRefusal&) {
      continue;
    }
  }
  return std::nullopt;
}

}  // namespace

// Partition search: z1 among the coordinates, u_z2 among the inputs, in a fixed order. A
// candidate whose z1 rows of B meet a u_z2 column fails (23) at once, without a derivation;
// the message shows the first few failures and counts the rest.
Derivation search_partition(const Model& model, const Spec& spec, const LoopDesigns& designs) {
  const int n = model.n(), r = model.r();
  Budget::stage("partition search");
  constexpr long kShown = 4;
  std::string shown;
  long tried = 0, block_form_failures = 0;
  for (const auto& z1 : combinations(n, n - r)) {
    for (const auto& uz2 : combinations(r, n - r)) {
      ++tried;
      Budget::check();
      std::string why;
      const auto [row, column] = block_form_violation(model, z1, uz2);
      if (row >= 0) {
        ++block_form_failures;
        if (tried <= kShown) {
          why = "(23) block form violated: z1 row '" + model.coordinate_names[row] + "' is actuated by u_z2 input '" +
                model.input_names[column] + "' through " + to_text(model.B[row][column]);
        }
      } else {
        try {
          return Deriver(model, spec, designs,
                         make_partition(model, selection(n, z1), selection(r, input_order(r, uz2)), n - r, 2 * r - n))
              .run();
        } catch (const MethodRefusal& e) {  // this partition's; a problem of the spec is not caught
          why = e.message();
        }
      }
      if (tried <= kShown) {
        shown += "\n  z1 = [" + joined_names(z1, model.coordinate_names) + "], uz2 = [" +
                 joined_names(uz2, model.input_names) + "]: " + why;
      }
    }
  }
  if (std::optional<Derivation> combined = combination_partition(model, spec, designs)) return std::move(*combined);
  std::string summary = "no HOFA partition found; tried " + std::to_string(tried) + ":" + shown;
  if (tried > kShown) {
    summary += "\n  and " + std::to_string(tried - kShown) + " more (" + std::to_string(block_form_failures) + " of all " +
               std::to_string(tried) + " fail the (23) block form)";
  }
  if (const std::string hint = partition_hint(model); !hint.empty()) summary += "\n" + hint;
  throw Error(spec.control_where, summary);
}

}  // namespace hofa::steps
