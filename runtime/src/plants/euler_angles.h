// The ZYX Euler angles of a free joint's attitude and their rates, as the MuJoCo plant maps them
// (mujoco_plant.h): to and from MuJoCo's quaternion and body rates.
#pragma once

#include <algorithm>
#include <cmath>

namespace hofa {
namespace euler_angles {

// A free joint's attitude as the ZYX Euler angles eta = (roll, pitch, yaw) of its quaternion,
// R = Rz(yaw) Ry(pitch) Rx(roll) (body to world), and the body rates omega (MuJoCo's qvel of
// the joint's rotation, in the body frame): omega = W eta', with W the rows (1, 0, -s_pitch),
// (0, c_roll, s_roll c_pitch), (0, -s_roll, c_roll c_pitch).

// MuJoCo's quaternion (w, x, y, z) of eta.
inline void quaternion_of(const double* eta, double* quaternion) {
  const double cr = std::cos(eta[0] / 2), sr = std::sin(eta[0] / 2), cp = std::cos(eta[1] / 2),
               sp = std::sin(eta[1] / 2), cy = std::cos(eta[2] / 2), sy = std::sin(eta[2] / 2);
  quaternion[0] = cr * cp * cy + sr * sp * sy;
  quaternion[1] = sr * cp * cy - cr * sp * sy;
  quaternion[2] = cr * sp * cy + sr * cp * sy;
  quaternion[3] = cr * cp * sy - sr * sp * cy;
}

// eta of a quaternion, pitch within [-pi/2, pi/2], roll and yaw the turn nearest `near`'s (the
// angles of the hold's start, so that a yaw past pi keeps counting).
inline void euler_of(const double* quaternion, const double* near, double* eta) {
  const double norm = std::sqrt(quaternion[0] * quaternion[0] + quaternion[1] * quaternion[1] +
                                quaternion[2] * quaternion[2] + quaternion[3] * quaternion[3]);
  const double w = quaternion[0] / norm, x = quaternion[1] / norm, y = quaternion[2] / norm, z = quaternion[3] / norm;
  eta[0] = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  eta[1] = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  eta[2] = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  for (int k : {0, 2}) eta[k] += 2 * M_PI * std::round((near[k] - eta[k]) / (2 * M_PI));
}

// W(eta)'s sines and cosines of roll and pitch, computed once for the conversions below.
struct Attitude {
  double cr, sr, cp, sp;
  explicit Attitude(const double* eta)
      : cr(std::cos(eta[0])), sr(std::sin(eta[0])), cp(std::cos(eta[1])), sp(std::sin(eta[1])) {}
};

// omega = W(eta) eta'.
inline void body_rates(const Attitude& a, const double* rate, double* omega) {
  omega[0] = rate[0] - a.sp * rate[2];
  omega[1] = a.cr * rate[1] + a.sr * a.cp * rate[2];
  omega[2] = -a.sr * rate[1] + a.cr * a.cp * rate[2];
}

// eta' = W(eta)^-1 omega.
inline void euler_rates(const Attitude& a, const double* omega, double* rate) {
  rate[0] = omega[0] + (a.sr * omega[1] + a.cr * omega[2]) * a.sp / a.cp;
  rate[1] = a.cr * omega[1] - a.sr * omega[2];
  rate[2] = (a.sr * omega[1] + a.cr * omega[2]) / a.cp;
}

// eta'' = W(eta)^-1 (omega' - W' eta'), W' eta' the derivative of W eta' at fixed eta'.
inline void euler_accelerations(const Attitude& a, const double* rate, const double* omega_rate, double* acceleration) {
  const double roll = rate[0], pitch = rate[1], yaw = rate[2];
  const double b[3] = {omega_rate[0] + a.cp * pitch * yaw,
                       omega_rate[1] - (-a.sr * roll * pitch + a.cr * a.cp * roll * yaw - a.sr * a.sp * pitch * yaw),
                       omega_rate[2] - (-a.cr * roll * pitch - a.sr * a.cp * roll * yaw - a.cr * a.sp * pitch * yaw)};
  euler_rates(a, b, acceleration);
}

}  // namespace euler_angles
}  // namespace hofa
