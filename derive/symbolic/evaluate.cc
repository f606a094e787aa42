#include "symbolic/evaluate.h"

namespace hofa {

GiNaC::ex evaluated_precisely(const GiNaC::ex& e) {
  struct Precision {  // GiNaC's precision is global: set for this call, restored however it ends
    long saved = GiNaC::Digits;
    Precision() { GiNaC::Digits = 60; }
    ~Precision() { GiNaC::Digits = saved; }
  } precision;
  return GiNaC::evalf(e);
}

}  // namespace hofa
