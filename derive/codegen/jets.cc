// The jets along the exact closed loop, the singular measures (Remark 3) and the references'
// jets.
#include "codegen/emitter.h"

#include "symbolic/multiple_angles.h"

namespace hofa::codegen {

using GiNaC::ex;

void JetFamily::closed_loop_uz1_jets() {
  CodeBlock block(cse_, dialect_);
  declare_all(block);
  for (int j = nu1(); j < model_.r(); ++j) {
    block.declare(d_.partition.uz[j][0], "uz2_" + std::to_string(j - nu1()), "uz2[" + std::to_string(j - nu1()) + "]");
  }
  ExVector e;
  for (const auto& row : d_.alpha_jets)
    for (int k = 0; k <= m(); ++k) e.push_back(k < static_cast<int>(row.size()) ? in_q(row[k]) : ex(0));
  emit_intermediates(block, e);
  finish("// The true derivatives of u_z1 = alpha along the closed loop for a given u_z2: result(j, k) = u_z1j^(k),\n"
         "// k = 0..m; the m-th is affine in u_z2 (the loop the paper leaves implicit, docs/design.md §2). Orders that\n"
         "// no law reads (psi does not contain them) are 0.\n",
         "closed_loop_uz1_jets", block, block.compute(e), true, m() + 1);
}

void JetFamily::output_jets() {
  CodeBlock block(cse_, dialect_);
  declare_all(block);
  ExVector e;
  for (const auto& jets : d_.output_jets)
    for (const ex& x : jets) e.push_back(in_q(x));
  emit_intermediates(block, e);
  finish("// The controlled outputs' jets along the exact closed loop, output by output: z1^(0~2m-1), then\n"
         "// y2^(0~m-1) (the initial conditions of the linear closed loops, eq. 34 and 42).\n",
         "output_jets", block, block.compute(e), true);
}

void JetFamily::singularity_measures() {
  CodeBlock block(cse_, dialect_);
  declare_all(block);
  ExVector measures;
  for (const Singularity& s : d_.singularities) measures.push_back(in_q(s.measure));
  emit_intermediates(block, measures);
  const std::vector<std::string> names = block.compute(measures);
  std::vector<std::string> meanings;
  for (const auto& s : d_.singularities) meanings.push_back(s.name + " (" + s.meaning + ")");
  finish("// The singular measures the laws divide by (Remark 3): " + join(meanings, ", ") +
             ".\n// A law clips each to at least `margin` in magnitude and counts the clip.\n",
         "singularity_measures", block, names, false);
}

void JetFamily::reference_jets() {
  CodeBlock block(cse_, dialect_);
  block.bind(time_symbol(), "t");
  ExVector e;
  for (const auto& loop : d_.loops) {
    ex jet = loop.reference;
    for (int k = 0; k < d_.reference_jets; ++k) {
      e.push_back(jet);
      jet = jet.diff(time_symbol());
    }
  }
  e = multiple_angles(e);  // sin(2t) from sin(t), cos(t)
  const std::size_t before = code_.tellp() < 0 ? 0 : static_cast<std::size_t>(code_.tellp());
  if (paths_ != nullptr) target()->path_data(code_, *paths_);
  std::vector<std::string> texts = block.compute(e);
  const int columns = reference_columns();
  for (int o = 0; o < outputs() && columns > d_.reference_jets; ++o) {  // the integrals' column, 0
    texts.insert(texts.begin() + (o + 1) * columns - 1, dialect_.literal(0.0));
  }
  finish(paths_ != nullptr ? "// The spec's references and their exact derivatives, result(o, k) = r_o^(k)(t); the outputs on a\n"
                             "// path from it (hofa_path_jets).\n"
                           : "// The spec's references and their exact derivatives: result(o, k) = r_o^(k)(t).\n",
         "reference_jets", block, texts, false, columns, paths_ != nullptr ? target()->path_call() : "");
  if (c_ && options_.references_apart) {  // moved into <name>_references.c
    const std::string code = code_.str();
    references_ = code.substr(before);
    code_.str(code.substr(0, before));
    code_.seekp(0, std::ios_base::end);
  }
}

}  // namespace hofa::codegen
