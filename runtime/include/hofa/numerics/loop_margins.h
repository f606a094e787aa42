// Margins of the sampled loop (docs/design.md §2 "Margins of the sampled loop"). With the exact
// law each output's closed loop is y^(d) = v, v = -a_0 y - ... - a_{d-1} y^(d-1) + feedforward.
// Broken at v, the plant is the chain of d integrators x' = A x + B v (A the shift, B = e_d,
// x = (y, ..., y^(d-1))) and the feedback v = -g K x, K = [a_0 .. a_{d-1}], g a scalar gain
// (1 as designed). Sampled at period h under zero-order hold, with an input delay
// tau = D h + theta (D whole, 0 <= theta < h), the modified z-transform gives
//   x_{k+1} = Phi x_k + Gamma_1 v_{k-D} + Gamma_2 v_{k-D-1},
//   Phi = e^{A h},  Gamma_1 = int_0^{h-theta} e^{A s} ds B,  Gamma_2 = e^{A (h-theta)} int_0^theta e^{A s} ds B,
// in closed form for the chain: (e^{A t})_{ij} = t^{j-i}/(j-i)!, (int_0^t e^{A s} ds B)_i = t^{d-i}/(d-i)!
// (0-based i). The loop is stable where the spectral radius of its augmented matrix (x_k and
// v_{k-1} .. v_{k-D-1}) is below 1. The delay margin is the smallest tau >= 0 at which it is not
// (g = 1): a scan on a grid of step tau_c / 32, tau_c the continuous loop's margin, then the first
// unstable step bracketed down to 1e-9 relative (regula falsi, Illinois); delay_samples, the
// largest whole D with tau = D h stable. The gain margins are the ends of the interval of g
// around 1 over which the undelayed sampled loop is stable, each bracketed on steps of 2^(1/8)
// and bisected to 1e-9 relative (the lower end 0 where the loop is still stable at 2^-20: a loop
// of degree 1, or 2 where a_1 > a_0 h / 2). The continuous loop's L(s) = K(s) / s^d: its crossovers |L(j w)| = 1, its phase margin
// 180 deg + arg L(j w) and its delay margin (phase margin in rad) / w, the least over crossovers.
// With integral action (docs/design.md §2 "Integral action") the characteristic a_0 .. a_d has one
// degree more than the plant's chain of d integrators: v = -g (a_0 xi + a_1 y + ... + a_d y^(d-1)),
// xi the controller's trapezoidal integral of y over the samples (its state beside x), and the
// continuous L(s) is the same K(s) / s^(d+1).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace hofa {

struct ContinuousMargins {
  double delay_s = 0;           // the least (phase margin) / w over the crossovers
  double phase_margin_deg = 0;  // the least over the crossovers
  double crossover = 0;         // w in rad/s of the crossover that sets delay_s
};

struct SampledMargins {
  bool stable = false;  // at zero delay and g = 1; else the other fields are 0
  double delay_s = 0;
  long delay_samples = 0;  // the largest whole D with D h stable
  double gain_lower = 0, gain_upper = 0;
};

// The continuous loop of the characteristic a_0 .. a_{d-1} (a Hurwitz monic polynomial).
[[nodiscard]] ContinuousMargins continuous_margins(const std::vector<double>& a);

// The augmented matrix of the sampled loop at period h, input delay tau >= 0 and gain g: the state
// x_k (with integral action xi_(k-1), y_(k-1)), then v_{k-1} .. v_{k-D-1}.
[[nodiscard]] Eigen::MatrixXd sampled_loop_matrix(const std::vector<double>& a, double h, double tau, double g,
                                                  bool integral = false);
[[nodiscard]] double sampled_spectral_radius(const std::vector<double>& a, double h, double tau, double g,
                                             bool integral = false);

// Each point of the delay's scan is an eigenvalue problem of the augmented size d + D + 1, whose
// cost grows as its cube: the seed's two loops take 0.05 s at 1 kHz (48 and 80 samples), 20 s at
// 10 kHz (494 and 808). Throws hofa::Error where the delay margin passes kMostDelaySamples samples.
constexpr long kMostDelaySamples = 1000;
[[nodiscard]] SampledMargins sampled_margins(const std::vector<double>& a, double h, bool integral = false);

}  // namespace hofa
