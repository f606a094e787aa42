#include "model/design.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <optional>
#include <sstream>

#include "model/shapes.h"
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

// A root as the message shows it: a part below 1e-12 of the root's magnitude is rounding (the
// exact test decided; this only names the root), shown as 0.
std::string format_root(std::complex<double> z) {
  const double negligible = 1e-12 * std::abs(z);
  const double re = std::abs(z.real()) <= negligible ? 0.0 : z.real(), im = std::abs(z.imag()) <= negligible ? 0.0 : z.imag();
  char buffer[96];
  if (im == 0) {
    std::snprintf(buffer, sizeof buffer, "%.6g", re);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.6g%+.6gi", re, im);
  }
  return buffer;
}

// Whether every root of c_0 + c_1 s + ... + s^d (monic) has a negative real part: Routh-Hurwitz,
// the first column of the Routh array all positive, in exact arithmetic. No tolerance and no scale
// enters: (s+1e8)^4 and (s+1e-30)^4 are stable, (s-1e-30)(s+1)^3 and s (s+1)^3 are not.
bool is_hurwitz(const std::vector<GiNaC::numeric>& c) {
  const int d = static_cast<int>(c.size()) - 1;
  std::vector<GiNaC::numeric> upper, lower;  // two rows of the array: c_d, c_{d-2}, ... and c_{d-1}, c_{d-3}, ...
  for (int k = d; k >= 0; k -= 2) upper.push_back(c[static_cast<std::size_t>(k)]);
  for (int k = d - 1; k >= 0; k -= 2) lower.push_back(c[static_cast<std::size_t>(k)]);
  for (int row = 1; row <= d; ++row) {
    if (lower.empty() || !lower[0].is_positive()) return false;
    std::vector<GiNaC::numeric> next;
    for (std::size_t j = 0; j + 1 < upper.size(); ++j) {
      const GiNaC::numeric below = j + 1 < lower.size() ? lower[j + 1] : GiNaC::numeric(0);
      next.push_back((lower[0] * upper[j + 1] - upper[0] * below) / lower[0]);
    }
    upper = std::move(lower);
    lower = std::move(next);
  }
  return true;
}

// The roots of the monic c_0..c_d, simple ones (a caller's squarefree polynomial) at any scale:
// the companion matrix's eigenvalues of the polynomial in sigma = s / rho, rho the power of 2
// nearest |c_0|^(1/d) (the roots' geometric mean; exact, and exact in floating point too), each
// polished by Newton's method there. Empty where the scaled coefficients do not fit a double.
std::vector<std::complex<double>> roots_of(const std::vector<GiNaC::numeric>& c) {
  const int d = static_cast<int>(c.size()) - 1;
  if (c[0].is_zero()) {  // s times the rest (once: the polynomial is squarefree)
    std::vector<std::complex<double>> roots = d > 1 ? roots_of({c.begin() + 1, c.end()}) : std::vector<std::complex<double>>{};
    if (d > 1 && roots.empty()) return {};
    roots.push_back(0.0);
    return roots;
  }
  const int exponent = static_cast<int>(std::lround(
      GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(GiNaC::log(GiNaC::abs(c[0])))).to_double() / std::log(2.0) / d));
  std::vector<double> scaled;  // sigma^k's coefficient: c_k rho^(k - d)
  for (int k = 0; k <= d; ++k) {
    scaled.push_back((c[static_cast<std::size_t>(k)] * GiNaC::numeric(2).power(exponent * (k - d))).to_double());
    if (!std::isfinite(scaled.back())) return {};
  }
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(d, d);
  for (int k = 0; k < d; ++k) companion(0, k) = -scaled[static_cast<std::size_t>(d - 1 - k)];
  for (int k = 1; k < d; ++k) companion(k, k - 1) = 1.0;
  const Eigen::VectorXcd eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
  std::vector<std::complex<double>> roots;
  for (int i = 0; i < d; ++i) {
    std::complex<long double> z = eigenvalues[i];
    for (int step = 0; step < 8; ++step) {
      std::complex<long double> p = 0, dp = 0;  // Horner, with the derivative
      for (int k = d; k >= 0; --k) dp = dp * z + p, p = p * z + static_cast<long double>(scaled[static_cast<std::size_t>(k)]);
      if (dp == std::complex<long double>(0)) break;
      z -= p / dp;
    }
    roots.push_back(std::complex<double>(z) * std::ldexp(1.0, exponent));
  }
  return roots;
}

// The root of largest real part of the characteristic (of a conjugate pair, the one above the
// axis), found on its squarefree part (exact: p / gcd(p, p')), whose roots are simple, so that a
// repeated root is named as accurately as a single one; none where it cannot be computed.
std::optional<std::complex<double>> most_unstable_root(const GiNaC::ex& characteristic) {
  const GiNaC::symbol& s = laplace_symbol();
  const GiNaC::ex p = characteristic.expand();
  const GiNaC::ex squarefree = GiNaC::quo(p, GiNaC::gcd(p, p.diff(s)), s).expand();
  std::vector<GiNaC::numeric> c;
  for (int k = 0; k <= squarefree.degree(s); ++k) c.push_back(GiNaC::ex_to<GiNaC::numeric>(squarefree.coeff(s, k)));
  const GiNaC::numeric lead = c.back();
  for (auto& ck : c) ck /= lead;
  std::optional<std::complex<double>> worst;
  for (const std::complex<double>& z : roots_of(c)) {
    if (!worst || z.real() > worst->real() || (z.real() == worst->real() && z.imag() > worst->imag())) worst = z;
  }
  return worst;
}

}  // namespace

const GiNaC::symbol& time_symbol() {
  static const GiNaC::symbol t("t");
  return t;
}

namespace {

// The characteristic polynomial's coefficients c_0..c_d, monic; refused unless every root has a
// negative real part (decided exactly, is_hurwitz), the message naming the root of largest real
// part.
std::vector<GiNaC::numeric> stable_characteristic(const Spec::Control& control, const GiNaC::ex& characteristic) {
  const std::string& y = control.output.text;
  std::vector<GiNaC::numeric> c = coefficients(characteristic, control.characteristic, "the characteristic polynomial");
  const int d = static_cast<int>(c.size()) - 1;
  if (d < 1) throw Error(control.characteristic.where, "the characteristic polynomial of '" + y + "' has degree 0");
  const GiNaC::numeric lead = c.back();
  for (auto& ck : c) ck /= lead;
  if (!is_hurwitz(c)) {
    const std::optional<std::complex<double>> root = most_unstable_root(characteristic);
    std::complex<double> shown = root ? *root : std::complex<double>{};
    shown.real(std::max(shown.real(), 0.0));  // rounding below the axis: the exact test found one on or above it
    throw Error(control.characteristic.where, "the characteristic polynomial of '" + y + "' has " +
                                                  (root ? "the root " + format_root(shown) : std::string("a root")) +
                                                  " with non-negative real part; the closed loop would not be stable");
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

// Integral action forces the steady gain from r to y to 1 (docs/design.md §2 "Integral action"):
// n(0) = a_0, or throws naming the transfer's gain at s = 0.
void steady_gain_is_one(const Spec::Control& control, const LoopDesign& design) {
  const GiNaC::numeric gain = design.numerator[0] / design.characteristic[0];
  if (gain == 1) return;
  const SourceLocation& where = control.transfer ? control.transfer->where : *control.integral;
  throw Error(where, "with integral action the steady gain of '" + control.output.text +
                         "' is 1, but its transfer is " + to_text(gain) + " at s = 0; give a transfer that is 1 there");
}

// The reference r(t). The loop starts at t = 0 and reads its jets there (up to the degree d at
// most): a pole or a cusp there (log(t), 1/t, sqrt(t)) would be an Inf in the law.
GiNaC::ex reference_of(const Spec::Control& control, int d) {
  if (!control.reference) return 0;
  Vocabulary in_t;
  in_t.context = "in a reference (only t may appear)";
  in_t.steps = true;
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

namespace {

// The characteristic a bandwidth asks for at `degree`: w^d p(s / w) of its shape (model/shapes.h).
GiNaC::ex formed_characteristic(const Spec::Control& control, int degree) {
  const Text shape = control.shape ? *control.shape : Text{"binomial", control.bandwidth->where};
  if (!is_shape(shape.text)) throw Error(shape.where, "unknown shape '" + shape.text + "' (" + shape_names() + ")");
  const std::optional<std::vector<GiNaC::numeric>> p = normalized_shape(shape.text, degree);
  if (!p) {
    throw Error(shape.where, "the ITAE table goes to degree " + std::to_string(kItaeDegrees) + "; the loop of '" +
                                 control.output.text + "' has degree " + std::to_string(degree) + ": choose another shape");
  }
  Vocabulary constants;
  constants.context = "in a bandwidth";
  const GiNaC::ex w = parse_expression(control.bandwidth->text, control.bandwidth->where, constants);
  GiNaC::ex characteristic = 0;
  for (int j = 0; j <= degree; ++j) characteristic += (*p)[static_cast<std::size_t>(j)] * GiNaC::pow(w, degree - j) * GiNaC::pow(laplace_symbol(), j);
  return characteristic;
}

}  // namespace

LoopDesign read_loop_design(const Spec::Control& control, int degree) {
  Vocabulary in_s;
  in_s.context = "in a polynomial in s";
  in_s.add("s", {laplace_symbol()});
  const GiNaC::ex characteristic = control.bandwidth ? formed_characteristic(control, degree)
                                                     : parse_expression(control.characteristic.text, control.characteristic.where, in_s);
  const std::vector<GiNaC::numeric> c = stable_characteristic(control, characteristic);
  LoopDesign design;
  design.output = control.output.text;
  design.characteristic.assign(c.begin(), c.end() - 1);
  design.numerator = numerator_of(control, characteristic, in_s, design.degree());
  design.integral = control.integral.has_value();
  if (design.integral) steady_gain_is_one(control, design);
  design.reference = reference_of(control, design.degree());
  if (control.bandwidth) {
    design.formed = (control.shape ? control.shape->text : std::string("binomial")) + ", bandwidth " +
                    control.bandwidth->text + " rad/s";
  }
  return design;
}

LoopDesigns read_loop_designs(const Spec& spec, const std::vector<int>& orders) {
  LoopDesigns designs;
  for (const Spec::Control& control : spec.control) {
    std::map<int, LoopDesign>& of = designs[control.output.text];
    if (!control.bandwidth) {
      LoopDesign design = read_loop_design(control, 0);
      if (design.integral && design.degree() < 2) {
        throw Error(control.characteristic.where, "with integral action the characteristic polynomial of '" +
                                                      control.output.text + "' needs degree 2 or more (the order of the "
                                                      "output's loop, plus one for the integrator)");
      }
      of.emplace(design.order(), std::move(design));
    }
    if (!control.bandwidth) continue;
    // At each order a partition may ask; one that fails there (a transfer that needs a degree,
    // ITAE's table) is refused only where a partition asks for it, unless every order fails.
    std::optional<Error> failed;
    for (int order : orders) {
      try {
        of.emplace(order, read_loop_design(control, order + (control.integral ? 1 : 0)));
      } catch (const Error& e) {
        if (!failed) failed = e;
      }
    }
    if (of.empty() && failed) throw *failed;
  }
  return designs;
}

std::vector<Root> characteristic_roots(const LoopDesign& design) {
  const GiNaC::symbol& s = laplace_symbol();
  GiNaC::ex p = GiNaC::pow(s, design.degree());
  for (int k = 0; k < design.degree(); ++k) p += design.characteristic[static_cast<std::size_t>(k)] * GiNaC::pow(s, k);
  // p / gcd(p, p') holds each root once; dividing it out again and again counts the multiplicities
  std::vector<Root> roots;
  GiNaC::ex rest = p.expand();
  for (int multiplicity = 1; rest.degree(s) > 0; ++multiplicity) {
    const GiNaC::ex squarefree = GiNaC::quo(rest, GiNaC::gcd(rest, rest.diff(s)), s).expand();
    const GiNaC::ex repeated = GiNaC::quo(rest, squarefree, s).expand();  // the roots of rest that repeat
    const GiNaC::ex once = GiNaC::quo(squarefree, GiNaC::gcd(squarefree, repeated), s).expand();  // those that do not
    std::vector<GiNaC::numeric> c;
    for (int k = 0; k <= once.degree(s); ++k) c.push_back(GiNaC::ex_to<GiNaC::numeric>(once.coeff(s, k)));
    const GiNaC::numeric lead = c.back();
    for (auto& ck : c) ck /= lead;
    if (c.size() > 1)
      for (const std::complex<double>& z : roots_of(c)) roots.push_back({z, multiplicity});
    rest = repeated;
  }
  std::sort(roots.begin(), roots.end(), [](const Root& a, const Root& b) {  // the slowest first
    return a.value.real() != b.value.real() ? a.value.real() > b.value.real() : a.value.imag() > b.value.imag();
  });
  return roots;
}

GiNaC::ex printable_coefficient(const GiNaC::numeric& c) {
  if (c.is_rational() && c.denom() <= GiNaC::numeric(1 << 20)) return c;
  char digits[32];  // the double's 17 significant digits, which read back to it
  std::snprintf(digits, sizeof digits, "%.17g", c.to_double());
  return GiNaC::numeric(digits);
}

std::string roots_text(const std::vector<Root>& roots) {
  std::string text;
  for (const Root& root : roots) {
    if (root.value.imag() < 0) continue;  // its conjugate's pair, shown there
    const std::complex<double> shown = root.value.imag() > 0 ? std::complex<double>(root.value.real(), 0) : root.value;
    std::string entry = format_root(shown);
    if (root.value.imag() > 0) entry += "+-" + format_root(root.value.imag()) + "i";
    text += (text.empty() ? "" : ", ") + entry + (root.multiplicity > 1 ? " (" + std::to_string(root.multiplicity) + " times)" : "");
  }
  return text;
}

}  // namespace hofa
