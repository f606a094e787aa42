#include "hofa/law/reference_path.h"

#include "hofa/base/error.h"

namespace hofa {

ReferencePath::ReferencePath(const std::vector<std::optional<PiecewisePolynomial>>& paths, int jets)
    : paths_(paths) {
  for (const auto& p : paths_) {
    const bool on = p.has_value();
    if (on && (p->pieces() < 1 || p->degree < 0 || p->degree > 31 ||
               p->coefficients.size() != static_cast<std::size_t>(p->pieces() * (p->degree + 1)))) {
      throw Error({}, "a reference path needs pieces of degree 0 to 31 with their coefficients");
    }
    pieces_.push_back(on ? p->pieces() : 0);
    degree_.push_back(on ? p->degree : 0);
    if (!on) continue;
    knots_.insert(knots_.end(), p->knots.begin(), p->knots.end());
    coefficients_.insert(coefficients_.end(), p->coefficients.begin(), p->coefficients.end());
  }
  path_ = {static_cast<int>(paths_.size()), jets, pieces_.data(), degree_.data(), knots_.data(), coefficients_.data()};
}

const PiecewisePolynomial* ReferencePath::output(int o) const {
  if (o < 0 || o >= static_cast<int>(paths_.size()) || !paths_[static_cast<std::size_t>(o)]) return nullptr;
  return &*paths_[static_cast<std::size_t>(o)];
}

}  // namespace hofa
