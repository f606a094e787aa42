#include "hofa/numerics/loop_margins.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

#include "hofa/base/error.h"

namespace hofa {
namespace {

constexpr double kPi = 3.14159265358979323846;

// e^{A t} of the chain of d integrators: t^{j-i} / (j-i)! above the diagonal.
Eigen::MatrixXd chain_exponential(int d, double t) {
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(d, d);
  for (int i = 0; i < d; ++i) {
    double term = 1;
    for (int j = i; j < d; ++j) {
      E(i, j) = term;
      term *= t / (j - i + 1);
    }
  }
  return E;
}

// int_0^t e^{A s} ds B: entry i is t^{d-i} / (d-i)!.
Eigen::VectorXd chain_input(int d, double t) {
  Eigen::VectorXd G(d);
  double term = 1;
  for (int k = 1; k <= d; ++k) {
    term *= t / k;
    G[d - k] = term;
  }
  return G;
}

// The boundary between `stable` and `unstable` (either side of the other), bisected to 1e-9
// relative.
template <class Unstable>
double bisected(double stable, double unstable_point, const Unstable& unstable) {
  while (std::abs(unstable_point - stable) > 1e-9 * std::max(std::abs(stable), std::abs(unstable_point))) {
    const double middle = (stable + unstable_point) / 2;
    (unstable(middle) ? unstable_point : stable) = middle;
  }
  return (stable + unstable_point) / 2;
}

// The root of `excess` (the spectral radius less 1) between `lower`, where it is negative, and
// `upper`, where it is not, to 1e-9 relative: regula falsi with the Illinois halving, a bracket
// that shrinks from both sides (a bisection's step where the secant leaves it), each point one
// eigenvalue problem of the augmented size.
template <class Excess>
double crossing(double lower, double upper, const Excess& excess) {
  double f_lower = excess(lower), f_upper = excess(upper);
  int side = 0;
  while (upper - lower > 1e-9 * upper) {
    double x = (lower * f_upper - upper * f_lower) / (f_upper - f_lower);
    if (!(x > lower && x < upper)) x = (lower + upper) / 2;
    const double f = excess(x);
    if (f >= 0) {
      upper = x, f_upper = f;
      if (side == -1) f_lower /= 2;
      side = -1;
    } else {
      lower = x, f_lower = f;
      if (side == 1) f_upper /= 2;
      side = 1;
    }
  }
  return (lower + upper) / 2;
}

// An end of the undelayed loop's interval of stable gains, from g = 1 on steps of `factor` until
// the loop is unstable (at most `steps` of them; else `otherwise`), then bisected.
template <class Unstable>
double gain_end(double factor, int steps, double otherwise, const Unstable& unstable) {
  double stable = 1;
  for (int i = 0; i < steps; ++i) {
    const double g = stable * factor;
    if (unstable(g)) return bisected(stable, g, unstable);
    stable = g;
  }
  return otherwise;
}

}  // namespace

ContinuousMargins continuous_margins(const std::vector<double>& a) {
  const int d = static_cast<int>(a.size());
  const auto loop = [&](double w) {  // L(j w) = K(j w) / (j w)^d
    std::complex<double> K = 0, power = 1;
    for (int i = 0; i < d; ++i, power *= std::complex<double>(0, w)) K += a[static_cast<std::size_t>(i)] * power;
    return K / power;
  };
  const auto excess = [&](double w) { return std::log(std::abs(loop(w))); };  // > 0 below a crossover
  ContinuousMargins margins;
  margins.delay_s = std::numeric_limits<double>::infinity();
  margins.phase_margin_deg = std::numeric_limits<double>::infinity();
  // The crossovers: sign changes of log |L| on a logarithmic grid over 24 decades, bisected.
  const int points = 24 * 200;
  double w0 = 1e-12, f0 = excess(w0);
  for (int i = 1; i <= points; ++i) {
    const double w1 = 1e-12 * std::pow(10.0, 24.0 * i / points), f1 = excess(w1);
    if ((f0 > 0) != (f1 > 0)) {
      double lower = w0, upper = w1;
      for (int k = 0; k < 200 && upper - lower > 1e-15 * upper; ++k) {
        const double middle = std::sqrt(lower * upper);
        ((excess(middle) > 0) == (f0 > 0) ? lower : upper) = middle;
      }
      const double w = std::sqrt(lower * upper);
      double phase = kPi + std::arg(loop(w));  // 180 deg + arg L, within [0, 2 pi)
      phase = std::fmod(phase + 4 * kPi, 2 * kPi);
      const double wrapped = phase > kPi ? phase - 2 * kPi : phase;  // as a phase margin: (-180, 180]
      margins.phase_margin_deg = std::min(margins.phase_margin_deg, wrapped * 180 / kPi);
      if (phase / w < margins.delay_s) margins.delay_s = phase / w, margins.crossover = w;
    }
    w0 = w1, f0 = f1;
  }
  return margins;
}

Eigen::MatrixXd sampled_loop_matrix(const std::vector<double>& a, double h, double tau, double g, bool integral) {
  // The plant's chain has d integrators; with integral action a_0 weighs the controller's xi and
  // the state carries xi_(k-1) and y_(k-1) (columns d, d + 1) before the buffer.
  const int d = static_cast<int>(a.size()) - (integral ? 1 : 0), memory = integral ? 2 : 0;
  long whole = static_cast<long>(std::floor(tau / h));
  double theta = tau - static_cast<double>(whole) * h;
  if (theta >= h) ++whole, theta = 0;  // rounding
  if (theta < 0) theta = 0;
  const int D = static_cast<int>(whole), buffer = d + memory, n = buffer + D + 1;
  const Eigen::MatrixXd Phi = chain_exponential(d, h);
  const Eigen::VectorXd gamma1 = chain_input(d, h - theta);
  const Eigen::VectorXd gamma2 = chain_exponential(d, h - theta) * chain_input(d, theta);
  // v_k = V (the state): -g K x_k, and with integral action -g a_0 xi_k, where
  // xi_k = xi_(k-1) + h/2 (y_(k-1) + y_k) (hofa/law/error_integrals.h's trapezoid).
  Eigen::RowVectorXd V = Eigen::RowVectorXd::Zero(n);
  for (int i = 0; i < d; ++i) V[i] = -g * a[static_cast<std::size_t>(i + (integral ? 1 : 0))];
  if (integral) V[0] -= g * a[0] * h / 2, V[d] = -g * a[0], V[d + 1] = -g * a[0] * h / 2;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  M.topLeftCorner(d, d) = Phi;
  // v_{k-D}: v_k itself without delay, else the buffer's entry D (column buffer + D - 1).
  if (D == 0) {
    M.topRows(d) += gamma1 * V;
  } else {
    M.block(0, buffer + D - 1, d, 1) = gamma1;
  }
  M.block(0, buffer + D, d, 1) = gamma2;  // v_{k-D-1}
  if (integral) {
    M(d, d) = 1, M(d, d + 1) = h / 2, M(d, 0) = h / 2;  // xi_k
    M(d + 1, 0) = 1;                                   // y_k
  }
  M.row(buffer) = V;  // the buffer: v_k, then each entry moved one on
  for (int j = 1; j <= D; ++j) M(buffer + j, buffer + j - 1) = 1;
  return M;
}

double sampled_spectral_radius(const std::vector<double>& a, double h, double tau, double g, bool integral) {
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(sampled_loop_matrix(a, h, tau, g, integral), false);
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

SampledMargins sampled_margins(const std::vector<double>& a, double h, bool integral) {
  SampledMargins margins;
  const auto unstable = [&](double tau, double g) { return !(sampled_spectral_radius(a, h, tau, g, integral) < 1); };
  if (unstable(0, 1)) return margins;
  margins.stable = true;
  // The delay margin: the first unstable point of the grid, then its step bisected.
  const double continuous = continuous_margins(a).delay_s;
  const double step = std::isfinite(continuous) && continuous > 0 ? continuous / 32 : h;
  const auto refuse = [&] {
    std::ostringstream text;
    text << "the sampled loop's delay margin passes " << kMostDelaySamples << " samples of " << h
         << " s, more than hofa computes: a lower rate gives it";
    throw Error({}, text.str());
  };
  if (continuous / h > static_cast<double>(kMostDelaySamples)) refuse();  // the sampled one is half a sample less
  double lower = 0;
  for (long i = 1;; ++i) {
    const double tau = static_cast<double>(i) * step;
    if (tau / h > static_cast<double>(kMostDelaySamples)) refuse();
    if (unstable(tau, 1)) {
      margins.delay_s = crossing(lower, tau, [&](double t) { return sampled_spectral_radius(a, h, t, 1, integral) - 1; });
      break;
    }
    lower = tau;
  }
  margins.delay_samples = static_cast<long>(std::ceil(margins.delay_s / h)) - 1;
  while (margins.delay_samples > 0 && unstable(static_cast<double>(margins.delay_samples) * h, 1)) --margins.delay_samples;
  // The gain margins of the undelayed loop.
  const double factor = std::pow(2.0, 1.0 / 8);
  const auto unstable_at = [&](double g) { return unstable(0, g); };
  margins.gain_upper = gain_end(factor, 8 * 60, std::numeric_limits<double>::infinity(), unstable_at);
  margins.gain_lower = gain_end(1 / factor, 8 * 20, 0.0, unstable_at);
  return margins;
}

}  // namespace hofa
