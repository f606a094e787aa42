// Small symbolic matrices as rows of expressions, inverted the safe way (docs/design.md §2):
// by the adjugate over the determinant, never by a symbolic LU whose pivots may vanish at a point.
#pragma once

#include <ginac/ginac.h>

#include <vector>

namespace hofa {

using ExVector = std::vector<GiNaC::ex>;
using ExMatrix = std::vector<ExVector>;  // row-major, rows x cols

// The determinant, expanded (1 for an empty matrix).
[[nodiscard]] GiNaC::ex determinant(const ExMatrix& M);
// The transposed cofactors, so that M^-1 = adj(M) / det(M).
[[nodiscard]] ExMatrix adjugate(const ExMatrix& M);

}  // namespace hofa
