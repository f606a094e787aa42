// The plant (eq. 2) and its parts (docs/design.md §2).
#include "codegen/emitter.h"

namespace hofa::codegen {

using GiNaC::ex;

void PlantFamily::plant() {
  CodeBlock block(cse_, dialect_);
  declare_state(block);
  declare_parameters(block);
  for (int j = 0; j < model_.r(); ++j) {
    block.declare(model_.u[j][0], "u_" + model_.input_names[j], "input[" + std::to_string(j) + "]");
  }
  ExVector derivative;
  for (int k = 1; k < m(); ++k)
    for (int i = 0; i < model_.n(); ++i) derivative.push_back(model_.q[i][k]);
  if (model_.implicit) {
    // M q'' = force + S u, solved numerically (adjugate over the determinant of M).
    const auto& form = *model_.implicit;
    ExVector rhs;
    for (int i = 0; i < model_.n(); ++i) {
      ex e = form.force[i];
      for (int j = 0; j < model_.r(); ++j) e += form.input_matrix[i][j] * model_.u[j][0];
      rhs.push_back(e.expand());
    }
    ExMatrix M = form.mass_matrix;
    for (auto& row : M)
      for (auto& x : row) x = x.expand();
    const std::vector<std::string> names = solve(block, M, rhs, "M", "acceleration_", "det_M", false);
    for (const auto& name : names) {
      const GiNaC::symbol local(name);
      block.bind(local, name);
      derivative.push_back(local);
    }
  } else {
    for (int i = 0; i < model_.n(); ++i) {
      ex e = model_.f[i];
      for (int j = 0; j < model_.r(); ++j) e += model_.B[i][j] * model_.u[j][0];
      derivative.push_back(e.expand());
    }
  }
  finish(std::string("// The plant (eq. 2): ds/dt = (q', ..., q^(m-1), f(s) + B(s) u)") +
             (model_.implicit ? ", with q^(m) from M(q) q^(m) = -h + S u.\n" : ".\n"),
         "plant", block, block.compute(derivative), false);
}

// The plant's drift and input matrix, result.col(0) and result.col(1 + j): ds/dt = drift + B u
// (the sampled loop evaluates them once per stage and reuses the last for the next hold's u).
void PlantFamily::plant_parts() {
  if (model_.implicit) {  // the solve of M q^(m) = -h + S u is the plant's: its values at u = 0, e_j
    CodeBlock block(cse_, dialect_);
    const int operations = operations_of("plant") + model_.r() * (operations_of("plant") + model_.n() * m());
    target()->plant_parts_from_plant(block, operations);
    emitted("plant_parts", block.operations(),
            "// The plant's drift and input matrix (eq. 2): ds/dt = result.col(0) + result.rightCols(kInputs) u,\n"
            "// from the plant at u = 0 and at each unit input (M(q) is solved there).\n",
            block.text());
    return;
  }
  CodeBlock block(cse_, dialect_);
  declare_state(block);
  declare_parameters(block);
  ExVector parts;  // row-major: per state entry, the drift then each input's coefficient
  for (int k = 1; k < m(); ++k)
    for (int i = 0; i < model_.n(); ++i) {
      parts.push_back(model_.q[i][k]);
      for (int j = 0; j < model_.r(); ++j) parts.push_back(0);
    }
  for (int i = 0; i < model_.n(); ++i) {
    parts.push_back(model_.f[i].expand());
    for (int j = 0; j < model_.r(); ++j) parts.push_back(model_.B[i][j].expand());
  }
  finish("// The plant's drift and input matrix (eq. 2): ds/dt = result.col(0) + result.rightCols(kInputs) u.\n",
         "plant_parts", block, block.compute(parts), false, model_.r() + 1);
}

}  // namespace hofa::codegen
