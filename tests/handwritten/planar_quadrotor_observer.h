// The seed's observer and its disturbance-rejecting law, derived on paper, to check the
// generated ones against. Conventions of planar_quadrotor_laws.h; the estimate is
// (x, z, theta, x', z', theta', d_x, d_z, d_theta) and the plant with the disturbances is
//   x'' = u1 sin th + d_x,   z'' = u1 cos th - g + d_z,   th'' = u2 + d_th.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace handwritten {

// The exact law of the disturbed plant. With w = g - d_z + v2 - a_z0 z - a_z1 z' (u1 = w / c;
// in the closed loop z'' = w - g + d_z):
//   w' = v2' - a_z1 z'' - a_z0 z'       w'' = v2'' - a_z1 w' - a_z0 z''
//   u1' = w'/c + w s th'/c^2
//   u1'' = w''/c + 2 w' s th'/c^2 + w th'^2/c + 2 w s^2 th'^2/c^3 + (w s/c^2)(u2 + d_th)
//   x'' = u1 s + d_x,  x''' = u1' s + u1 c th'
//   x'''' = u1'' s + 2 u1' c th' - u1 s th'^2 + u1 c (u2 + d_th) = Phi + Gamma u2.
inline Eigen::Vector2d rejecting_law(const Eigen::Matrix<double, 6, 1>& s_, const Eigen::Matrix<double, 2, 4>& ref,
                                     const Eigen::Matrix<double, 11, 1>& k, double g, const Eigen::Vector3d& d) {
  const double z = s_[1], th = s_[2], dx = s_[3], dz = s_[4], dth = s_[5];
  const double s = std::sin(th), c = std::cos(th);
  const double v2 = k[9] * ref(1, 0) + k[10] * ref(1, 1);
  const double dv2 = k[9] * ref(1, 1) + k[10] * ref(1, 2);
  const double ddv2 = k[9] * ref(1, 2) + k[10] * ref(1, 3);
  const double w = g - d[1] + v2 - k[7] * z - k[8] * dz;
  const double ddz = w - g + d[1];
  const double dw = dv2 - k[8] * ddz - k[7] * dz;
  const double ddw = ddv2 - k[8] * dw - k[7] * ddz;
  const double u1 = w / c;
  const double du1 = dw / c + w * s * dth / (c * c);
  const double gamma_u = w * s / (c * c);
  const double phi_u = ddw / c + 2 * dw * s * dth / (c * c) + w * dth * dth / c +
                       2 * w * s * s * dth * dth / (c * c * c) + gamma_u * d[2];
  const double x2 = u1 * s + d[0];
  const double x3 = du1 * s + u1 * c * dth;
  const double phi = phi_u * s + 2 * du1 * c * dth - u1 * s * dth * dth + u1 * c * d[2];
  const double gamma = gamma_u * s + u1 * c;
  const double v1 = k[4] * ref(0, 0) + k[5] * ref(0, 1) + k[6] * ref(0, 2);
  const double u2 = (v1 - k[0] * s_[0] - k[1] * dx - k[2] * x2 - k[3] * x3 - phi) / gamma;
  return {u1, u2};
}

// One observer step: RK4 of the disturbed plant over h with d held, then per coordinate the
// innovation e = y - predicted q through the gains that make the error of the chain
// (q, q', d) go as (I - l c) e^(J h), with characteristic polynomial (z - z0)^3, z0 = e^(-b h):
//   l0 = 1 - z0^3,   l1 = 3 (1 - z0)^2 (1 + z0) / (2 h),   l2 = (1 - z0)^3 / h^2.
inline Eigen::Matrix<double, 9, 1> observer_step(const Eigen::Matrix<double, 9, 1>& estimate,
                                                 const Eigen::Vector3d& measured, const Eigen::Vector2d& u,
                                                 double g, double bandwidth, double h) {
  using State = Eigen::Matrix<double, 6, 1>;
  const auto rate = [&](const State& s) {
    State r;
    r << s[3], s[4], s[5], u[0] * std::sin(s[2]) + estimate[6], u[0] * std::cos(s[2]) - g + estimate[7],
        u[1] + estimate[8];
    return r;
  };
  const State s = estimate.head<6>();
  const State k1 = rate(s), k2 = rate(s + h / 2 * k1), k3 = rate(s + h / 2 * k2), k4 = rate(s + h * k3);
  Eigen::Matrix<double, 9, 1> next = estimate;
  next.head<6>() = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  const double z0 = std::exp(-bandwidth * h), w = 1 - z0;
  const double l0 = 1 - z0 * z0 * z0, l1 = 3 * w * w * (1 + z0) / (2 * h), l2 = w * w * w / (h * h);
  for (int i = 0; i < 3; ++i) {
    const double e = measured[i] - next[i];
    next[i] += l0 * e;
    next[3 + i] += l1 * e;
    next[6 + i] += l2 * e;
  }
  return next;
}

}  // namespace handwritten
