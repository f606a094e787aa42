#include "hofa/linear_closed_loop.h"

namespace hofa {

LinearClosedLoop::LinearClosedLoop(const std::vector<int>& degrees, const std::vector<int>& numerator_terms,
                                   const Eigen::VectorXd& gains) {
  int index = 0;
  for (std::size_t o = 0; o < degrees.size(); ++o) {
    Loop loop;
    loop.offset = size_;
    for (int k = 0; k < degrees[o]; ++k) loop.a.push_back(gains[index++]);
    for (int k = 0; k < numerator_terms[o]; ++k) loop.b.push_back(gains[index++]);
    size_ += degrees[o];
    loops_.push_back(std::move(loop));
  }
}

LinearClosedLoop::LinearClosedLoop(const Law& law, const Eigen::VectorXd& gains)
    : LinearClosedLoop(std::vector<int>(law.c().output_degrees, law.c().output_degrees + law.outputs()),
                       std::vector<int>(law.c().numerator_terms, law.c().numerator_terms + law.outputs()), gains) {}

void LinearClosedLoop::derivative(const Eigen::MatrixXd& reference, const Eigen::Ref<const Eigen::VectorXd>& w,
                                  Eigen::Ref<Eigen::VectorXd> dw) const {
  for (std::size_t o = 0; o < loops_.size(); ++o) {
    const Loop& loop = loops_[o];
    const int d = static_cast<int>(loop.a.size());
    double highest = 0;
    for (std::size_t k = 0; k < loop.b.size(); ++k) highest += loop.b[k] * reference(o, k);
    for (int k = 0; k < d; ++k) highest -= loop.a[k] * w[loop.offset + k];
    for (int k = 0; k + 1 < d; ++k) dw[loop.offset + k] = w[loop.offset + k + 1];
    dw[loop.offset + d - 1] = highest;
  }
}

Eigen::VectorXd LinearClosedLoop::outputs(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd y(loops_.size());
  for (std::size_t o = 0; o < loops_.size(); ++o) y[o] = w[loops_[o].offset];
  return y;
}

}  // namespace hofa
