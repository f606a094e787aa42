// Hand-written laws of the seed model (eq. 35, 38-41), derived on paper, to check the
// generated ones against. Same conventions as the generated header: state
// s = (x, z, theta, x', z', theta'), reference(o, k) = r_o^(k) with o = 0 for x, 1 for z,
// gains = (a_x_0..3, b_x_0..2, a_z_0..1, b_z_0..1), parameters = (g).
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace handwritten {

// psi of eq. (38)-(39): u1'' sin th + 2 u1' th' cos th - th'^2 u1 sin th.
inline double psi(double th, double dth, double u1, double du1, double ddu1) {
  return ddu1 * std::sin(th) + 2 * du1 * dth * std::cos(th) - dth * dth * u1 * std::sin(th);
}

// zeta of eq. (38): the coefficients of (z'', th'') in x''''.
inline Eigen::Vector2d zeta(double th, double u1) { return {0.0, u1 * std::cos(th)}; }

// eq. (41): u1 = (g - A z^(0~1) + v2) / cos th, v2 = b0 r + b1 r'.
inline double leftover_u1(const Eigen::Matrix<double, 6, 1>& s, const Eigen::Matrix<double, 2, 4>& ref,
                          const Eigen::Matrix<double, 11, 1>& k, double g) {
  const double v2 = k[9] * ref(1, 0) + k[10] * ref(1, 1);
  return (g - k[7] * s[1] - k[8] * s[4] + v2) / std::cos(s[2]);
}

// eq. (39) with u1' and u1'' given: u2 = (u2* + A x^(0~3) - v1) / (-u1 cos th), where
// x'' = u1 sin th and x''' = u1' sin th + u1 th' cos th.
inline double paper_u2(const Eigen::Matrix<double, 6, 1>& s, const Eigen::Matrix<double, 2, 4>& ref,
                       const Eigen::Matrix<double, 11, 1>& k, double u1, double du1, double ddu1) {
  const double th = s[2], dth = s[5];
  const double x2 = u1 * std::sin(th);
  const double x3 = du1 * std::sin(th) + u1 * dth * std::cos(th);
  const double v1 = k[4] * ref(0, 0) + k[5] * ref(0, 1) + k[6] * ref(0, 2);
  const double a_x = k[0] * s[0] + k[1] * s[3] + k[2] * x2 + k[3] * x3;
  return (psi(th, dth, u1, du1, ddu1) + a_x - v1) / (-u1 * std::cos(th));
}

// The exact law, derived on paper. With w = g + v2 - a_z0 z - a_z1 z' (so u1 = w / c and,
// in the closed loop, z'' = w - g):
//   w'  = v2' - a_z1 z'' - a_z0 z'        w'' = v2'' - a_z1 w' - a_z0 (w - g)
//   u1' = w'/c + w s th'/c^2
//   u1'' = w''/c + 2 w' s th'/c^2 + w th'^2/c + 2 w s^2 th'^2/c^3 + (w s/c^2) u2
//   x'''' = u1'' s + 2 u1' c th' - u1 s th'^2 + u1 c u2 = Phi + Gamma u2,  Gamma = u1 / c.
// u2 solves x'''' = v1 - A x^(0~3).
struct ExactLaw {
  double u1, u2, du1, ddu1;
};

inline ExactLaw exact_law(const Eigen::Matrix<double, 6, 1>& s_, const Eigen::Matrix<double, 2, 4>& ref,
                          const Eigen::Matrix<double, 11, 1>& k, double g) {
  const double z = s_[1], th = s_[2], dx = s_[3], dz = s_[4], dth = s_[5];
  const double s = std::sin(th), c = std::cos(th);
  const double v2 = k[9] * ref(1, 0) + k[10] * ref(1, 1);
  const double dv2 = k[9] * ref(1, 1) + k[10] * ref(1, 2);
  const double ddv2 = k[9] * ref(1, 2) + k[10] * ref(1, 3);
  const double w = g + v2 - k[7] * z - k[8] * dz;
  const double ddz = w - g;
  const double dw = dv2 - k[8] * ddz - k[7] * dz;
  const double ddw = ddv2 - k[8] * dw - k[7] * ddz;
  const double u1 = w / c;
  const double du1 = dw / c + w * s * dth / (c * c);
  const double phi_u = ddw / c + 2 * dw * s * dth / (c * c) + w * dth * dth / c + 2 * w * s * s * dth * dth / (c * c * c);
  const double gamma_u = w * s / (c * c);
  const double x2 = u1 * s;
  const double x3 = du1 * s + u1 * c * dth;
  const double phi = phi_u * s + 2 * du1 * c * dth - u1 * s * dth * dth;
  const double gamma = gamma_u * s + u1 * c;
  const double v1 = k[4] * ref(0, 0) + k[5] * ref(0, 1) + k[6] * ref(0, 2);
  const double u2 = (v1 - k[0] * s_[0] - k[1] * dx - k[2] * x2 - k[3] * x3 - phi) / gamma;
  return {u1, u2, du1, phi_u + gamma_u * u2};
}

}  // namespace handwritten
