// The C target in float (hofa derive --target c --precision float) against the double C++ law,
// on the seed and the 6-DOF quadrotor: its error budget at random points, and a 10 s closed loop
// of the seed at 1 kHz flown by the float law beside the double one; and the rotor model's float
// control step, with its limits, against the double one.
//
// What is measured: per point, the float law's input against the double law's, as
// |u_float - u_double|_inf / |u_double|_inf. The input's own size is the right scale: the law's
// rounding errors are those of its largest terms (gains times states, which cancel down to u),
// so an entry near zero has an absolute error of the size of the others' rounding; relative to
// each entry it would be unbounded, relative to the vector it is a few float epsilons (6e-8)
// times the conditioning of the law at that point. Budget: 1e-4.
#include <hofa_c/planar_quadrotor_rotors/planar_quadrotor_rotors.h>
#include <hofa_c_float/planar_quadrotor_float/planar_quadrotor_float.h>
#include <hofa_c_float/planar_quadrotor_rotors_float/planar_quadrotor_rotors_float.h>
#include <hofa_c_float/quadrotor_6dof_float/quadrotor_6dof_float.h>
#include <planar_quadrotor/planar_quadrotor.h>
#include <quadrotor_6dof/quadrotor_6dof.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "test_util.h"

namespace {

template <class Vector>
std::array<float, 64> to_float(const Vector& v) {
  std::array<float, 64> f{};
  for (int i = 0; i < v.size(); ++i) f[static_cast<std::size_t>(i)] = static_cast<float>(v.data()[i]);
  return f;
}

// The float law's worst relative input error (above) at 1000 random points near hover: angles
// within 0.5 rad, positions and rates within 1, the references of a random instant.
template <class State, class Input, class DoubleLaw, class FloatLaw, class References, class Names>
double worst_relative_error(DoubleLaw double_law, FloatLaw float_law, References reference_jets, Names names) {
  hofa_test::RandomPoints random;
  double worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    State s;
    for (int i = 0; i < s.size(); ++i) {
      const std::string name = names[i];
      const bool angle = name.rfind("theta", 0) == 0 || name.rfind("phi", 0) == 0 || name.rfind("psi", 0) == 0;
      s[i] = angle ? random.uniform(-0.5, 0.5) : random.uniform(-1, 1);
    }
    const double t = random.uniform(0, 10);
    const auto r = reference_jets(t);
    const Input u = double_law(s, r);
    Input u_float;
    std::array<float, 64> out{};
    float_law(to_float(s).data(), to_float(r).data(), out.data());
    for (int i = 0; i < u.size(); ++i) u_float[i] = out[static_cast<std::size_t>(i)];
    worst = hofa_test::larger(worst, (u_float - u).cwiseAbs().maxCoeff() / u.cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST(CTargetFloat, TheFloatLawIsTheDoubleLawToARelative1e4AtRandomPoints) {
  namespace pq = planar_quadrotor;
  namespace q6 = quadrotor_6dof;
  const auto pq_parameters = to_float(pq::default_parameters()), pq_gains = to_float(pq::default_gains());
  const double seed = worst_relative_error<pq::State, pq::Input>(
      [](const pq::State& s, const pq::ReferenceJets& r) {
        return pq::exact_law(s, r, pq::default_parameters(), pq::default_gains());
      },
      [&](const float* s, const float* r, float* u) {
        planar_quadrotor_float_exact_law(s, r, pq_parameters.data(), pq_gains.data(),
                                         PLANAR_QUADROTOR_FLOAT_DEFAULT_GUARD_MARGIN, u);
      },
      [](double t) { return pq::reference_jets(t); }, pq::kStateNames);
  const auto q6_parameters = to_float(q6::default_parameters()), q6_gains = to_float(q6::default_gains());
  const double six_dof = worst_relative_error<q6::State, q6::Input>(
      [](const q6::State& s, const q6::ReferenceJets& r) {
        return q6::exact_law(s, r, q6::default_parameters(), q6::default_gains());
      },
      [&](const float* s, const float* r, float* u) {
        quadrotor_6dof_float_exact_law(s, r, q6_parameters.data(), q6_gains.data(),
                                       QUADROTOR_6DOF_FLOAT_DEFAULT_GUARD_MARGIN, u);
      },
      [](double t) { return q6::reference_jets(t); }, q6::kStateNames);
  EXPECT_LE(seed, 1e-4);
  EXPECT_LE(six_dof, 1e-4);
  std::printf("float law against double: worst relative input error %.1e (seed), %.1e (6-DOF)\n", seed, six_dof);
}

// The seed for 10 s at 1 kHz from rest, the plant integrated in double (four RK4 steps a
// sample) under the held input: the float law reads the state and its own float references at
// float t, as on a flight controller; the double loop runs the C++ law. The states stay within
// 2e-6 of each other at every sample (measured: 8.3e-7, the float law's rounding carried by a
// stable loop, not grown by it).
TEST(CTargetFloat, TheSeedFlownByTheFloatLawStaysWithin2e6OfTheDoubleLoop) {
  namespace pq = planar_quadrotor;
  const pq::Parameters p = pq::default_parameters();
  const auto p_float = to_float(p), gains_float = to_float(pq::default_gains());
  const double h = 1e-3;
  const auto hold = [&](pq::State s, const pq::Input& u) {
    const double dt = h / 4;
    for (int k = 0; k < 4; ++k) {
      const pq::State k1 = pq::plant(s, u, p), k2 = pq::plant(s + dt / 2 * k1, u, p);
      const pq::State k3 = pq::plant(s + dt / 2 * k2, u, p), k4 = pq::plant(s + dt * k3, u, p);
      s += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return s;
  };
  pq::State s_double = pq::State::Zero(), s_float = pq::State::Zero();
  double worst = 0, travelled = 0;
  for (long k = 0; k < 10000; ++k) {
    const pq::Input u_double = pq::exact_law(s_double, pq::reference_jets(k * h), p, pq::default_gains());
    float r[PLANAR_QUADROTOR_FLOAT_REFERENCE_SIZE], u[PLANAR_QUADROTOR_FLOAT_INPUTS];
    planar_quadrotor_float_reference_jets(static_cast<float>(k) * 1e-3f, r);
    planar_quadrotor_float_exact_law(to_float(s_float).data(), r, p_float.data(), gains_float.data(),
                                     PLANAR_QUADROTOR_FLOAT_DEFAULT_GUARD_MARGIN, u);
    s_double = hold(s_double, u_double);
    s_float = hold(s_float, pq::Input(u[0], u[1]));
    worst = hofa_test::larger(worst, (s_float - s_double).cwiseAbs().maxCoeff());
    travelled = hofa_test::larger(travelled, s_double.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 2e-6);
  EXPECT_GE(travelled, 0.9);  // it flew: x follows sin t
  std::printf("seed 10 s at 1 kHz: the float loop's largest state deviation from the double loop %.1e\n", worst);
}

// The control step in float, with the rotor model's limits (each rotor within [0, 0.8 m g]), is
// the double one within the float law's budget (of the law's input before the clip) at 1000
// random points, half near hover and half far, where the limits act: wherever both flag the same
// inputs at a limit (on a bound the two may hold u_z1 on either side of it) and no guard clipped
// a divisor (u_z1 held at zero thrust leaves the torque's divisor at the margin, Remark 3).
// Measured: 1.6e-5 at 609 points, 391 clipped.
TEST(CTargetFloat, TheFloatControlStepWithLimitsIsTheDoubleOne) {
  hofa_test::RandomPoints random;
  float parameters_float[PLANAR_QUADROTOR_ROTORS_PARAMETERS], gains_float[PLANAR_QUADROTOR_ROTORS_GAINS];
  for (int i = 0; i < PLANAR_QUADROTOR_ROTORS_PARAMETERS; ++i) {
    parameters_float[i] = static_cast<float>(planar_quadrotor_rotors_default_parameters[i]);
  }
  for (int i = 0; i < PLANAR_QUADROTOR_ROTORS_GAINS; ++i) gains_float[i] = static_cast<float>(planar_quadrotor_rotors_default_gains[i]);
  double worst = 0;
  int agreeing = 0, saturated_inputs = 0, guarded = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double spread = trial % 2 == 0 ? 0.1 : 1.0, t = random.uniform(0, 10);
    double state[PLANAR_QUADROTOR_ROTORS_STATE_SIZE], input[2];
    float state_float[PLANAR_QUADROTOR_ROTORS_STATE_SIZE], input_float[2];
    for (int i = 0; i < PLANAR_QUADROTOR_ROTORS_STATE_SIZE; ++i) {
      state[i] = random.uniform(-spread, spread);
      state_float[i] = static_cast<float>(state[i]);
    }
    int saturated[2], saturated_float[2];
    const int clips = planar_quadrotor_rotors_control_step(state, t, planar_quadrotor_rotors_default_parameters,
                                                           planar_quadrotor_rotors_default_gains, 1e-2, input, saturated);
    planar_quadrotor_rotors_float_control_step(state_float, static_cast<float>(t), parameters_float, gains_float, 1e-2f,
                                               input_float, saturated_float);
    if (clips > 0) {  // u_z1 held at a thrust of 0: det(zeta G22) = 0 is clipped to the margin (Remark 3)
      ++guarded;
      continue;
    }
    if (saturated[0] != saturated_float[0] || saturated[1] != saturated_float[1]) continue;
    ++agreeing;
    saturated_inputs += saturated[0] + saturated[1];
    // The scale: the law's input before the clip (the budget's, above), here the saturated law's.
    double lower[2], upper[2], uz1_lower[1], uz1_upper[1], reference[PLANAR_QUADROTOR_ROTORS_REFERENCE_SIZE], law[2];
    planar_quadrotor_rotors_input_limits(planar_quadrotor_rotors_default_parameters, lower, upper);
    planar_quadrotor_rotors_uz1_range(planar_quadrotor_rotors_default_parameters, lower, upper, 1e-2, uz1_lower, uz1_upper);
    planar_quadrotor_rotors_reference_jets(t, reference);
    planar_quadrotor_rotors_saturated_law(state, reference, planar_quadrotor_rotors_default_parameters,
                                          planar_quadrotor_rotors_default_gains, uz1_lower, uz1_upper, 1e-2, law);
    const double size = std::max(std::abs(law[0]), std::abs(law[1]));
    for (int i = 0; i < 2; ++i) worst = hofa_test::larger(worst, std::abs(input_float[i] - input[i]) / size);
  }
  EXPECT_LE(worst, 1e-4);
  EXPECT_GE(agreeing + guarded, 990);
  EXPECT_GE(agreeing, 500);
  EXPECT_GE(saturated_inputs, 500);  // the limits act
  std::printf("float control step with limits: worst relative input error %.1e at %d of 1000 points (%d inputs at "
              "a limit; %d points with a clipped divisor left out)\n", worst, agreeing, saturated_inputs, guarded);
}
