#include "model/design.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "spec/expression_parser.h"
#include "symbolic/canonical_order.h"

namespace hofa {
namespace {

const GiNaC::symbol& laplace_symbol() {
  static const GiNaC::symbol s("s");
  return s;
}

// Coefficients c_0..c_d of a polynomial in s with rational coefficients, or throws.
std::vector<GiNaC::numeric> coefficients(const GiNaC::ex& polynomial, const Text& text, const std::string& what) {
  const GiNaC::symbol& s = laplace_symbol();
  const GiNaC::ex p = polynomial.expand();
  if (!p.is_polynomial(s)) throw Error(text.where, what + " '" + text.text + "' is not a polynomial in s");
  std::vector<GiNaC::numeric> c;
  for (int k = 0; k <= p.degree(s); ++k) {
    const GiNaC::ex ck = p.coeff(s, k);
    if (!GiNaC::is_a<GiNaC::numeric>(ck) || !GiNaC::ex_to<GiNaC::numeric>(ck).is_real()) {
      throw Error(text.where, what + " '" + text.text + "' must have constant real coefficients");
    }
    c.push_back(GiNaC::ex_to<GiNaC::numeric>(ck));
  }
  return c;
}

std::string format_root(std::complex<double> z) {
  char buffer[96];
  if (std::abs(z.imag()) < 1e-12 * std::max(1.0, std::abs(z.real()))) {
    std::snprintf(buffer, sizeof buffer, "%.6g", z.real() == 0 ? 0.0 : z.real());
  } else {
    std::snprintf(buffer, sizeof buffer, "%.6g%+.6gi", z.real(), z.imag());
  }
  return buffer;
}

}  // namespace

const GiNaC::symbol& time_symbol() {
  static const GiNaC::symbol t("t");
  return t;
}

namespace {

// The characteristic polynomial's coefficients c_0..c_d, monic; refused unless every root has a
// negative real part (eigenvalues of the companion matrix).
std::vector<GiNaC::numeric> stable_characteristic(const Spec::Control& control, const GiNaC::ex& characteristic) {
  const std::string& y = control.output.text;
  std::vector<GiNaC::numeric> c = coefficients(characteristic, control.characteristic, "the characteristic polynomial");
  const int d = static_cast<int>(c.size()) - 1;
  if (d < 1) throw Error(control.characteristic.where, "the characteristic polynomial of '" + y + "' has degree 0");
  const GiNaC::numeric lead = c.back();
  for (auto& ck : c) ck /= lead;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(d, d);
  for (int k = 0; k < d; ++k) companion(0, k) = -c[d - 1 - k].to_double();
  for (int k = 1; k < d; ++k) companion(k, k - 1) = 1.0;
  const Eigen::VectorXcd roots = Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
  for (int k = 0; k < d; ++k) {
    if (roots[k].real() >= -1e-12) {
      throw Error(control.characteristic.where, "the characteristic polynomial of '" + y + "' has the root " +
                                                    format_root(roots[k]) +
                                                    " with non-negative real part; the closed loop would not be stable");
    }
  }
  return c;
}

// n(s) = transfer(s) * characteristic(s) / lead, which must be a polynomial of degree <= d.
std::vector<GiNaC::numeric> numerator_of(const Spec::Control& control, const GiNaC::ex& characteristic,
                                         const Vocabulary& in_s, int d) {
  const std::string& y = control.output.text;
  GiNaC::ex transfer = 1;
  Text transfer_text{"1", control.characteristic.where};
  if (control.transfer) {
    transfer_text = *control.transfer;
    transfer = parse_expression(transfer_text.text, transfer_text.where, in_s);
  }
  const GiNaC::ex lead = characteristic.expand().lcoeff(laplace_symbol());
  const GiNaC::ex ratio = GiNaC::normal(transfer * characteristic / lead);
  const GiNaC::ex denominator = ratio.denom().expand();
  if (!denominator.is_polynomial(laplace_symbol()) || denominator.degree(laplace_symbol()) != 0) {
    throw Error(transfer_text.where, "the transfer of '" + y + "' times its characteristic polynomial is not a " +
                                         "polynomial (n(s) = " + to_text(ratio) + ")");
  }
  std::vector<GiNaC::numeric> numerator =
      coefficients(ratio.numer().expand() / denominator, transfer_text, "the transfer numerator");
  if (static_cast<int>(numerator.size()) - 1 > d) {
    throw Error(transfer_text.where, "the transfer of '" + y + "' is improper (numerator degree above " +
                                         std::to_string(d) + ")");
  }
  return numerator;
}

// The reference r(t). The loop starts at t = 0 and reads its jets there (up to the degree d at
// most): a pole or a cusp there (log(t), 1/t, sqrt(t)) would be an Inf in the law.
GiNaC::ex reference_of(const Spec::Control& control, int d) {
  if (!control.reference) return 0;
  Vocabulary in_t;
  in_t.context = "in a reference (only t may appear)";
  in_t.add("t", {time_symbol()});
  const GiNaC::ex reference = parse_expression(control.reference->text, control.reference->where, in_t);
  GiNaC::ex jet = reference;
  for (int k = 0; k <= d; ++k, jet = jet.diff(time_symbol())) {
    bool finite = false;
    try {
      const GiNaC::ex value = GiNaC::evalf(jet.subs(time_symbol() == 0));
      finite = GiNaC::is_a<GiNaC::numeric>(value) && GiNaC::ex_to<GiNaC::numeric>(value).is_real() &&
               std::isfinite(GiNaC::ex_to<GiNaC::numeric>(value).to_double());
    } catch (const std::exception&) {  // a pole GiNaC throws for
    }
    if (!finite) {
      throw Error(control.reference->where, "the reference of '" + control.output.text + "'" +
                                                (k ? " (its derivative of order " + std::to_string(k) + ")" : "") +
                                                " is not finite at t = 0, where the loop starts");
    }
  }
  return reference;
}

}  // namespace

LoopDesign read_loop_design(const Spec::Control& control) {
  Vocabulary in_s;
  in_s.context = "in a polynomial in s";
  in_s.add("s", {laplace_symbol()});
  const GiNaC::ex characteristic = parse_expression(control.characteristic.text, control.characteristic.where, in_s);
  const std::vector<GiNaC::numeric> c = stable_characteristic(control, characteristic);
  LoopDesign design;
  design.output = control.output.text;
  design.characteristic.assign(c.begin(), c.end() - 1);
  design.numerator = numerator_of(control, characteristic, in_s, design.degree());
  design.reference = reference_of(control, design.degree());
  return design;
}

}  // namespace hofa
