// The two kinds of failure of a derivation: a problem of the spec (a hofa::Error at its place,
// reported at once) and the method's refusal of one partition (a condition of Sec. II-III that
// it fails), which the partition search collects while it tries the next candidate.
#pragma once

#include <hofa/error.h>

namespace hofa {

class MethodRefusal : public Error {
 public:
  using Error::Error;
};

}  // namespace hofa
