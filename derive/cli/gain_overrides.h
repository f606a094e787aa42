// Designs given at run time (docs/design.md §2 "Designs from a bandwidth"): --bandwidth OUT=W
// and --characteristic OUT=POLY for hofa sim and hofa sweep, bandwidth= and characteristic= for
// hofa.simulate. A compiled law takes its gains as data, so a new design of a loop compiles
// nothing: the design keeps the loop's degree (the partition's), its spec's transfer and
// reference (so that its numerator has the law's terms).
#pragma once

#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace hofa {

struct GainOverrides {
  std::vector<std::string> bandwidth;       // OUT=W: the spec's shape for OUT where it gives one, else binomial
  std::vector<std::string> characteristic;  // OUT=POLY, a polynomial in s
  std::vector<std::string> shape;           // OUT=SHAPE: the shape of --bandwidth OUT's design
  [[nodiscard]] bool empty() const { return bandwidth.empty() && characteristic.empty() && shape.empty(); }
};

// The loops' gains in the law's layout (per output its characteristic a_0..a_{d-1}, then its
// numerator b_0..b_p), each named output's from its new design; `described`, where given, gets
// the new designs as polynomials ("x: s^4 + 12*s^3 + ..."), the same however they were written.
// Throws hofa::Error, at the option's text, for a name that is not a controlled output or is
// given twice, a shape without its bandwidth or not a shape, a bandwidth that is not a positive decimal number, a characteristic of another
// degree or with a root of non-negative real part, or a design the spec's transfer does not fit.
[[nodiscard]] std::vector<double> overridden_gains(const Pipeline& pipeline, const GainOverrides& overrides,
                                                   std::string* described = nullptr);

}  // namespace hofa
