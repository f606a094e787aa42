// Closed-loop design (docs/design.md §2): the user gives, per controlled output y, a characteristic
// polynomial and a transfer function; this turns them into the coefficients of the linear
// closed loop  y^(d) + a_{d-1} y^(d-1) + ... + a_0 y = v  and the feedforward
// v = n(d/dt) r with n(s) = transfer(s) * characteristic(s)  (eq. 43: v1 = 36 r'' + 432 r' + 1296 r).
// With integral action (docs/design.md §2 "Integral action") the characteristic has degree d + 1:
// with xi = int (y - r) dt the law assigns y^(d) = sum_k b_(k+1) r^(k) - a_0 xi - sum_k a_(k+1) y^(k),
// and the loop from r to y is n(s) / characteristic(s) with n(0) = a_0 (steady gain 1).
#pragma once

#include <ginac/ginac.h>

#include <complex>
#include <map>
#include <string>
#include <vector>

#include "spec/spec.h"

namespace hofa {

struct LoopDesign {
  std::string output;
  std::vector<GiNaC::numeric> characteristic;  // a_0 .. a_{d-1}; the polynomial is monic
  std::vector<GiNaC::numeric> numerator;       // b_0 .. b_p of n(s)
  GiNaC::ex reference;                         // r(t), an expression in `time`
  std::string formed;                          // from a bandwidth: "butterworth, bandwidth 8 rad/s"; else empty
  bool integral = false;                       // integral action: the characteristic's degree is order() + 1

  [[nodiscard]] int degree() const { return static_cast<int>(characteristic.size()); }
  // d: the derivative of y the law assigns (2m for a z1 output, m for a leftover one).
  [[nodiscard]] int order() const { return degree() - (integral ? 1 : 0); }
};

// The symbol t of references, shared by every model.
[[nodiscard]] const GiNaC::symbol& time_symbol();

// Reads one `control` entry, whatever the partition; a design from a bandwidth at `degree`
// (model/shapes.h), one from a characteristic at its own. Throws hofa::Error for a root with
// non-negative real part (naming it), a transfer whose numerator is not a polynomial or is of a
// higher degree (or, with integral action, whose steady gain is not 1), a reference that is not a
// function of t, an unknown shape. `degree` is the characteristic's (order() + 1 with integral action).
[[nodiscard]] LoopDesign read_loop_design(const Spec::Control& control, int degree);

// Every output's designs, per order(): a characteristic's at its own, a bandwidth's at each of
// `orders` (those a partition may ask of the output: m and 2m) where it is one (a transfer may
// hold at one degree only; throws where it holds at none).
using LoopDesigns = std::map<std::string, std::map<int, LoopDesign>>;
[[nodiscard]] LoopDesigns read_loop_designs(const Spec& spec, const std::vector<int>& orders);

// The roots of the design's characteristic with their multiplicities (of its squarefree factors,
// so that a repeated root is as accurate as a simple one), the slowest first.
struct Root {
  std::complex<double> value;
  int multiplicity;
};
[[nodiscard]] std::vector<Root> characteristic_roots(const LoopDesign& design);
// A design's coefficient as printed: itself where it is a short rational (1296, 7/5), else the
// double it is, as a floating-point number (a Butterworth coefficient: 2.6131259297527531).
[[nodiscard]] GiNaC::ex printable_coefficient(const GiNaC::numeric& c);
// "-6 (4 times)", "-2.2961+-5.54328i, -5.54328+-2.2961i": the roots as hofa prints them, a
// conjugate pair once.
[[nodiscard]] std::string roots_text(const std::vector<Root>& roots);

}  // namespace hofa
