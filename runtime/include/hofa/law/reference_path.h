// A reference path as the runtime holds it: the arrays of a hofa_path (path.h) for a law's
// outputs, built from one piecewise polynomial per output on the path (path_design.h).
#pragma once

#include <optional>
#include <vector>

#include "hofa/law/path.h"
#include "hofa/numerics/path_design.h"

namespace hofa {

class ReferencePath {
 public:
  // pieces[o]: output o's path, or nullopt where the output keeps the law's reference; `jets`,
  // the law's reference_jets. Throws hofa::Error for a degree past 31 or a piece without knots.
  ReferencePath(const std::vector<std::optional<PiecewisePolynomial>>& paths, int jets);
  ReferencePath(const ReferencePath&) = delete;  // c() points into it
  ReferencePath& operator=(const ReferencePath&) = delete;

  [[nodiscard]] const hofa_path& c() const { return path_; }
  // r(o, k) for the outputs on the path into r (outputs x jets, column-major).
  void jets(double t, double* r) const { hofa_path_jets(&path_, t, r); }
  // The same from where `cursor` last found each piece (a run's: the next sample's t is near).
  void jets(double t, double* r, hofa_path_cursor& cursor) const { hofa_path_jets_at(&path_, &cursor, t, r); }
  // Output o's path, or nullptr.
  [[nodiscard]] const PiecewisePolynomial* output(int o) const;

 private:
  std::vector<std::optional<PiecewisePolynomial>> paths_;
  std::vector<int> pieces_, degree_;
  std::vector<double> knots_, coefficients_;
  hofa_path path_{};
};

}  // namespace hofa
