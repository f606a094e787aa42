// Closed-loop design (docs/design.md §2): the user gives, per controlled output y, a characteristic
// polynomial and a transfer function; this turns them into the coefficients of the linear
// closed loop  y^(d) + a_{d-1} y^(d-1) + ... + a_0 y = v  and the feedforward
// v = n(d/dt) r with n(s) = transfer(s) * characteristic(s)  (eq. 43: v1 = 36 r'' + 432 r' + 1296 r).
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "spec/spec.h"

namespace hofa {

struct LoopDesign {
  std::string output;
  std::vector<GiNaC::numeric> characteristic;  // a_0 .. a_{d-1}; the polynomial is monic
  std::vector<GiNaC::numeric> numerator;       // b_0 .. b_p of n(s)
  GiNaC::ex reference;                         // r(t), an expression in `time`

  [[nodiscard]] int degree() const { return static_cast<int>(characteristic.size()); }
};

// The symbol t of references, shared by every model.
[[nodiscard]] const GiNaC::symbol& time_symbol();

// Reads one `control` entry, whatever the partition. Throws hofa::Error for a root with
// non-negative real part (naming it), a transfer whose numerator is not a polynomial or is of a
// higher degree, a reference that is not a function of t.
[[nodiscard]] LoopDesign read_loop_design(const Spec::Control& control);

}  // namespace hofa
