// Hand-written exact law of models/quadrotor_6dof.yaml, written from the model's equations
// (not from the generated code), to check the generated one against. Same conventions as the
// generated header:
//   state s = (x, y, z, phi, theta, psi, x', y', z', phi', theta', psi'),
//   input u = (F, tau_phi, tau_theta, tau_psi),
//   parameters p = (m, g, kx, ky, kz, Ix, Iy, Iz), the spec's order,
//   gains k = per output x, y, z, psi: characteristic a_0..a_{d-1}, then numerator b_0..b_d
//             (d = 4 for x and y, 2 for z and psi),
//   reference(o, j) = r_o^(j), o = 0 x, 1 y, 2 z, 3 psi, j = 0..4.
//
// The model (second order, ZYX Euler angles, linear drag, gyroscopic coupling):
//   x''     = -(kx/m) x' + (c_phi s_th c_psi + s_phi s_psi) F/m
//   y''     = -(ky/m) y' + (c_phi s_th s_psi - s_phi c_psi) F/m
//   z''     = -(kz/m) z' + c_phi c_th F/m - g
//   phi''   = ((Iy - Iz)/Ix) th' psi' + tau_phi/Ix
//   th''    = ((Iz - Ix)/Iy) phi' psi' + tau_theta/Iy
//   psi''   = ((Ix - Iy)/Iz) phi' th' + tau_psi/Iz
//
// z1 = (x, y), degree 2m = 4; the leftover outputs z, psi (degree 2) are controlled by
// u_z1 = (F, tau_psi) through eq. (41), u_z1 = alpha(state, reference):
//   F       = m (g + v_z - a_z0 z - a_z1 z' + (kz/m) z') / (c_phi c_th)
//   tau_psi = Iz (v_psi - a_psi0 psi - a_psi1 psi' - ((Ix - Iy)/Iz) phi' th')
// with v_o = sum_j b_oj r_o^(j) (so z'' + a_z1 z' + a_z0 z = v_z, and likewise psi).
// u_z2 = (tau_phi, tau_theta) then solves eq. (33)-(34) for both z1 outputs,
//   y^(4) = v_y - a_0 y - a_1 y' - a_2 y'' - a_3 y''',
// with y'' .. y^(4) taken along the CLOSED loop: F and tau_psi are alpha above, so F', F''
// (which holds phi'', th'', hence tau_phi, tau_theta) follow by differentiating alpha along the
// closed-loop dynamics (docs/design.md §2, "the loop through u_z1's derivatives").
//
// Method: the chain rule is done by a small forward-mode truncated-Taylor arithmetic ("jets",
// each value carrying its time derivatives 0..4). The state's jets are built by Picard-style
// passes: starting from (q, q') known, each pass evaluates the closed-loop accelerations on jets
// and gains one more correct order: q^(j+2) = (q'')^(j). Unknown orders are NaN, so any use of a
// derivative that is not available (e.g. tau_phi', phi''', r^(5)) would show up as NaN in the
// result instead of silently being wrong. x'''' and y'''' are affine in (tau_phi, tau_theta)
// (everything is affine in phi'', th''), so with X(tau) the closed-loop z1'''' at the point,
//   Phi = X(0, 0),  Gamma = [X(T, 0) - Phi, X(0, T) - Phi] / T  (any T != 0; see exact_law),
// and Gamma u_z2 = v1 - A z1^(0~3) - Phi is solved by Cramer's rule.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace handwritten {
namespace quadrotor_6dof {

constexpr int kJetOrder = 4;

// A value and its time derivatives 0..kJetOrder (d[j] = f^(j), not Taylor coefficients).
struct Jet {
  double d[kJetOrder + 1];
};

inline double binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

inline Jet unknown_jet() {
  Jet j;
  for (double& v : j.d) v = std::numeric_limits<double>::quiet_NaN();
  return j;
}

// A jet known only to order 0 (higher derivatives NaN).
inline Jet value_jet(double v) {
  Jet j = unknown_jet();
  j.d[0] = v;
  return j;
}

// A constant: all derivatives zero.
inline Jet constant(double v) {
  Jet j{};
  j.d[0] = v;
  return j;
}

// The time derivative: shifts the orders down, the top one becomes unknown.
inline Jet derivative(const Jet& a) {
  Jet r = unknown_jet();
  for (int k = 0; k < kJetOrder; ++k) r.d[k] = a.d[k + 1];
  return r;
}

inline Jet operator+(const Jet& a, const Jet& b) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
inline Jet operator-(const Jet& a, const Jet& b) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
inline Jet operator-(const Jet& a) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) r.d[k] = -a.d[k];
  return r;
}
inline Jet operator*(double c, const Jet& a) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) r.d[k] = c * a.d[k];
  return r;
}
inline Jet operator+(const Jet& a, double c) {
  Jet r = a;
  r.d[0] += c;
  return r;
}
inline Jet operator-(const Jet& a, double c) { return a + (-c); }

// Leibniz: (ab)^(k) = sum_j C(k, j) a^(j) b^(k-j).
inline Jet operator*(const Jet& a, const Jet& b) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) {
    r.d[k] = 0;
    for (int j = 0; j <= k; ++j) r.d[k] += binomial(k, j) * a.d[j] * b.d[k - j];
  }
  return r;
}

// q = a / b from a = q b: q^(k) = (a^(k) - sum_{j<k} C(k, j) q^(j) b^(k-j)) / b.
inline Jet operator/(const Jet& a, const Jet& b) {
  Jet q;
  for (int k = 0; k <= kJetOrder; ++k) {
    double rest = a.d[k];
    for (int j = 0; j < k; ++j) rest -= binomial(k, j) * q.d[j] * b.d[k - j];
    q.d[k] = rest / b.d[0];
  }
  return q;
}

// S = sin u, C = cos u: S' = C u', C' = -S u', so
// S^(k) = sum_{j<k} C(k-1, j) C^(j) u^(k-j) and C^(k) = -sum_{j<k} C(k-1, j) S^(j) u^(k-j).
inline void sin_cos(const Jet& u, Jet& s, Jet& c) {
  s.d[0] = std::sin(u.d[0]);
  c.d[0] = std::cos(u.d[0]);
  for (int k = 1; k <= kJetOrder; ++k) {
    s.d[k] = 0;
    c.d[k] = 0;
    for (int j = 0; j < k; ++j) {
      s.d[k] += binomial(k - 1, j) * c.d[j] * u.d[k - j];
      c.d[k] -= binomial(k - 1, j) * s.d[j] * u.d[k - j];
    }
  }
}

using State = Eigen::Matrix<double, 12, 1>;
using Input = Eigen::Matrix<double, 4, 1>;
using Parameters = Eigen::Matrix<double, 8, 1>;
using Gains = Eigen::Matrix<double, 28, 1>;
using ReferenceJets = Eigen::Matrix<double, 4, 5>;

// Offsets of each output's gains: x (a 4, b 5), y (a 4, b 5), z (a 2, b 3), psi (a 2, b 3).
constexpr int kGainOffset[] = {0, 9, 18, 23};
constexpr int kDegree[] = {4, 4, 2, 2};

// v_o = sum_j b_oj r_o^(j) as a jet: v_o^(k) = sum_j b_oj r_o^(j+k); orders needing r^(5) or
// beyond are unknown (NaN).
inline Jet numerator_jet(const ReferenceJets& r, const Gains& k, int o) {
  const double* b = &k[kGainOffset[o] + kDegree[o]];
  Jet v = unknown_jet();
  for (int order = 0; order <= kJetOrder; ++order) {
    if (kDegree[o] + order > 4) break;
    v.d[order] = 0;
    for (int j = 0; j <= kDegree[o]; ++j) v.d[order] += b[j] * r(o, j + order);
  }
  return v;
}

// The closed-loop accelerations (q'') on jets of q, q', with (tau_phi, tau_theta) held at the
// given values (their derivatives unknown: z1'''' must not need them), F and tau_psi = alpha.
// Also returns the alpha jets.
struct ClosedLoop {
  Jet acceleration[6];
  Jet F, tau_psi;
};

inline ClosedLoop closed_loop(const Jet (&q)[6], const Jet (&dq)[6], const ReferenceJets& r, const Parameters& p,
                              const Gains& k, double tau_phi, double tau_theta) {
  const double m = p[0], g = p[1], kx = p[2], ky = p[3], kz = p[4], Ix = p[5], Iy = p[6], Iz = p[7];
  const Jet &phi = q[3], &th = q[4], &psi = q[5];
  Jet sphi, cphi, sth, cth, spsi, cpsi;
  sin_cos(phi, sphi, cphi);
  sin_cos(th, sth, cth);
  sin_cos(psi, spsi, cpsi);
  ClosedLoop out;
  // eq. (41), leftover output z: L_z = c_phi c_th / m, f2y = -(kz/m) z' - g.
  const double* az = &k[kGainOffset[2]];
  const Jet v_z = numerator_jet(r, k, 2);
  out.F = m * ((v_z + g) - az[0] * q[2] - az[1] * dq[2] + (kz / m) * dq[2]) / (cphi * cth);
  // eq. (41), leftover output psi: L_psi = 1/Iz, f2y = ((Ix - Iy)/Iz) phi' th'.
  const double* apsi = &k[kGainOffset[3]];
  const Jet v_psi = numerator_jet(r, k, 3);
  out.tau_psi = Iz * (v_psi - apsi[0] * psi - apsi[1] * dq[5] - ((Ix - Iy) / Iz) * (dq[3] * dq[4]));
  const Jet thrust = (1 / m) * out.F;
  out.acceleration[0] = -(kx / m) * dq[0] + (cphi * sth * cpsi + sphi * spsi) * thrust;
  out.acceleration[1] = -(ky / m) * dq[1] + (cphi * sth * spsi - sphi * cpsi) * thrust;
  out.acceleration[2] = -(kz / m) * dq[2] + cphi * cth * thrust - g;
  out.acceleration[3] = ((Iy - Iz) / Ix) * (dq[4] * dq[5]) + (1 / Ix) * value_jet(tau_phi);
  out.acceleration[4] = ((Iz - Ix) / Iy) * (dq[3] * dq[5]) + (1 / Iy) * value_jet(tau_theta);
  out.acceleration[5] = ((Ix - Iy) / Iz) * (dq[3] * dq[4]) + (1 / Iz) * out.tau_psi;
  return out;
}

// The closed-loop jets of z1 = (x, y), orders 0..4, at (tau_phi, tau_theta); F and tau_psi too.
struct Z1Jets {
  Jet x, y;
  double F, tau_psi;
};

inline Z1Jets closed_loop_z1_jets(const State& s, const ReferenceJets& r, const Parameters& p, const Gains& k,
                                  double tau_phi, double tau_theta) {
  Jet q[6];
  for (int i = 0; i < 6; ++i) {
    q[i] = unknown_jet();
    q[i].d[0] = s[i];
    q[i].d[1] = s[6 + i];
  }
  ClosedLoop loop{};
  // Pass j makes q^(j+2) = (q'')^(j) correct; three passes give q'''' for x and y.
  for (int pass = 0; pass < 3; ++pass) {
    Jet dq[6];
    for (int i = 0; i < 6; ++i) dq[i] = derivative(q[i]);
    loop = closed_loop(q, dq, r, p, k, tau_phi, tau_theta);
    for (int i = 0; i < 6; ++i) q[i].d[pass + 2] = loop.acceleration[i].d[pass];
  }
  return {q[0], q[1], loop.F.d[0], loop.tau_psi.d[0]};
}

// The exact law: u = (F, tau_phi, tau_theta, tau_psi).
inline Input exact_law(const State& s, const ReferenceJets& r, const Parameters& p, const Gains& k) {
  // z1'''' = Phi + Gamma u_z2 (affine in u_z2): Phi at u_z2 = 0, each column of Gamma from a step
  // T in one torque, Gamma e_j = (X(T e_j) - Phi) / T. A unit step would do algebraically, but
  // Phi can be much larger than Gamma e_j and the difference then loses digits (~1e-12 relative
  // in u_z2 at some points); with a step large against Phi, X(T e_j) - Phi ~ T Gamma e_j keeps
  // them. T is a power of two, so dividing by it is exact.
  const double T = 1048576.0;  // 2^20
  const Z1Jets base = closed_loop_z1_jets(s, r, p, k, 0, 0);
  const Z1Jets step_phi = closed_loop_z1_jets(s, r, p, k, T, 0);
  const Z1Jets step_theta = closed_loop_z1_jets(s, r, p, k, 0, T);
  const double Phi[2] = {base.x.d[4], base.y.d[4]};
  const double Gamma[2][2] = {{(step_phi.x.d[4] - Phi[0]) / T, (step_theta.x.d[4] - Phi[0]) / T},
                              {(step_phi.y.d[4] - Phi[1]) / T, (step_theta.y.d[4] - Phi[1]) / T}};
  // eq. (33)-(34): z1'''' = v1 - A z1^(0~3), per z1 output; z1'' and z1''' do not depend on u_z2.
  double rhs[2];
  const Jet* z1[2] = {&base.x, &base.y};
  for (int o = 0; o < 2; ++o) {
    const double* a = &k[kGainOffset[o]];
    const double v = numerator_jet(r, k, o).d[0];
    rhs[o] = v - a[0] * z1[o]->d[0] - a[1] * z1[o]->d[1] - a[2] * z1[o]->d[2] - a[3] * z1[o]->d[3] - Phi[o];
  }
  // Cramer's rule.
  const double det = Gamma[0][0] * Gamma[1][1] - Gamma[0][1] * Gamma[1][0];
  const double tau_phi = (rhs[0] * Gamma[1][1] - Gamma[0][1] * rhs[1]) / det;
  const double tau_theta = (Gamma[0][0] * rhs[1] - rhs[0] * Gamma[1][0]) / det;
  Input u;
  u << base.F, tau_phi, tau_theta, base.tau_psi;
  return u;
}

}  // namespace quadrotor_6dof
}  // namespace handwritten
