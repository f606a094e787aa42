#include "symbolic/matrices.h"

namespace hofa {

GiNaC::ex determinant(const ExMatrix& M) {
  if (M.empty()) return 1;
  GiNaC::matrix g(M.size(), M.size());
  for (std::size_t i = 0; i < M.size(); ++i)
    for (std::size_t j = 0; j < M.size(); ++j) g(i, j) = M[i][j];
  return g.determinant().expand();
}

ExMatrix adjugate(const ExMatrix& M) {
  const std::size_t n = M.size();
  ExMatrix adj(n, ExVector(n, 0));
  if (n == 1) {
    adj[0][0] = 1;
    return adj;
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      ExMatrix minor;
      for (std::size_t r = 0; r < n; ++r) {
        if (r == i) continue;
        ExVector row;
        for (std::size_t c = 0; c < n; ++c)
          if (c != j) row.push_back(M[r][c]);
        minor.push_back(row);
      }
      adj[j][i] = (((i + j) % 2) ? -1 : 1) * determinant(minor);
    }
  }
  return adj;
}

}  // namespace hofa
