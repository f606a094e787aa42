// The models beyond the seed, compiled in: each generated law against its hand-written
// counterpart at random points (their closed loops: test_closed_loops.cc).
//   two_link_arm     fully actuated (Prop. 1), manipulator form: computed torque
//   flexible_joint   original HOFA (Assumption 1): feedback linearization of Spong's arm
//   quadrotor_6dof   vector modified HOFA: det(zeta G22) and the exact law by hand (jets)
//   planar_quadrotor_rotors  the seed in rotor forces, P holding parameters: the seed's
//                    hand-written law mapped through P, at other parameters too
//   planar_quadrotor_forces  the seed in thrust and torque (P = I, m and I in the dynamics):
//                    the seed's hand-written law scaled by m and I
#include <flexible_joint/flexible_joint.h>
#include <planar_quadrotor_forces/planar_quadrotor_forces.h>
#include <planar_quadrotor_rotors/planar_quadrotor_rotors.h>
#include <quadrotor_6dof/quadrotor_6dof.h>
#include <two_link_arm/two_link_arm.h>

#include <hofa/controllers.h>
#include <hofa/simulation.h>

#include <Eigen/Dense>

#include "generated_laws.h"
#include "handwritten/planar_quadrotor_laws.h"
#include "handwritten/quadrotor_6dof_laws.h"
#include "test_util.h"

using hofa_test::relative_difference;

namespace {

constexpr int kPoints = 1000;

// Every entry uniform in [low, high).
template <typename Matrix>
void fill(hofa_test::RandomPoints& random, Matrix& m, double low, double high) {
  for (int i = 0; i < m.size(); ++i) m.data()[i] = random.uniform(low, high);
}

// The spec's parameters, each scaled by a factor in [0.5, 1.5).
template <typename Parameters>
Parameters jittered(hofa_test::RandomPoints& random, Parameters p) {
  for (int i = 0; i < p.size(); ++i) p[i] *= random.uniform(0.5, 1.5);
  return p;
}

template <typename State, typename ReferenceJets>
void randomize(hofa_test::RandomPoints& random, State& s, ReferenceJets& r) {
  fill(random, s, -1, 1);
  fill(random, r, -1, 1);
}

}  // namespace

// Computed torque: tau = M(q) (v - a0 q - a1 q') + h(q, q'), per joint v = b0 r + b1 r' + b2 r''.
TEST(TwoLinkArm, GeneratedLawIsTheHandWrittenComputedTorque) {
  namespace arm = two_link_arm;
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    arm::State s;
    arm::ReferenceJets r;
    randomize(random, s, r);
    const arm::Parameters p = jittered(random, arm::default_parameters());
    arm::Gains k;
    fill(random, k, 1, 30);
    namespace at = arm::index;
    const double m1 = p[at::PARAMETER_M1], m2 = p[at::PARAMETER_M2], l1 = p[at::PARAMETER_L1], lc1 = p[at::PARAMETER_LC1];
    const double lc2 = p[at::PARAMETER_LC2], I1 = p[at::PARAMETER_I1], I2 = p[at::PARAMETER_I2], g = p[at::PARAMETER_G];
    const double q1 = s[0], q2 = s[1], dq1 = s[2], dq2 = s[3];
    Eigen::Matrix2d M;
    M << m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * std::cos(q2)) + I1 + I2,
        m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2, m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2,
        m2 * lc2 * lc2 + I2;
    const Eigen::Vector2d h(
        -m2 * l1 * lc2 * std::sin(q2) * (2 * dq1 * dq2 + dq2 * dq2) + (m1 * lc1 + m2 * l1) * g * std::cos(q1) +
            m2 * lc2 * g * std::cos(q1 + q2),
        m2 * l1 * lc2 * std::sin(q2) * dq1 * dq1 + m2 * lc2 * g * std::cos(q1 + q2));
    Eigen::Vector2d acceleration;
    for (int j = 0; j < 2; ++j) {
      const double* a = &k[5 * j];  // a0, a1, b0, b1, b2
      acceleration[j] = a[2] * r(j, 0) + a[3] * r(j, 1) + a[4] * r(j, 2) - a[0] * s[j] - a[1] * s[2 + j];
    }
    const Eigen::Vector2d expected = M * acceleration + h;
    const arm::Input u = arm::exact_law(s, r, p, k);
    compare.relative(u[0], expected[0], i);
    compare.relative(u[1], expected[1], i);
    // and the plant, solved numerically, inverts M: q'' = M^-1 (tau - h)
    const arm::State ds = arm::plant(s, u, p);
    const Eigen::Vector2d qdd = M.lu().solve(u - h);
    compare.relative(ds[2], qdd[0], i);
    compare.relative(ds[3], qdd[1], i);
  }
  compare.expect_at_most(1e-12);
}

// Spong's arm, y = q1: y'' = -a sin q1 - b (q1 - q2), a = MgL/I, b = k/I;
// y''' = -a cos q1 q1' - b (q1' - q2'); y'''' = a sin q1 q1'^2 - a cos q1 q1'' - b (q1'' - q2''),
// q2'' = (k/J)(q1 - q2) + u/J, so u = (J/b) (v - A y^(0~3) - [y'''' without u]).
TEST(FlexibleJoint, GeneratedLawIsTheHandWrittenFeedbackLinearization) {
  namespace fj = flexible_joint;
  EXPECT_STREQ(fj::kMethod, "original HOFA (Sec. II-B, Assumption 1)");
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    fj::State s;
    fj::ReferenceJets r;
    randomize(random, s, r);
    const fj::Parameters p = jittered(random, fj::default_parameters());
    fj::Gains k;
    fill(random, k, 1, 30);
    const double I = p[fj::index::PARAMETER_I], J = p[fj::index::PARAMETER_J], MgL = p[fj::index::PARAMETER_MGL],
                 stiffness = p[fj::index::PARAMETER_K];
    const double a = MgL / I, b = stiffness / I;
    const double q1 = s[0], q2 = s[1], dq1 = s[2], dq2 = s[3];
    const double y2 = -a * std::sin(q1) - b * (q1 - q2);
    const double y3 = -a * std::cos(q1) * dq1 - b * (dq1 - dq2);
    const double drift = a * std::sin(q1) * dq1 * dq1 - a * std::cos(q1) * y2 - b * y2 + b * (stiffness / J) * (q1 - q2);
    double v = 0;
    for (int j = 0; j < 5; ++j) v += k[4 + j] * r(0, j);
    const double linear = k[0] * q1 + k[1] * dq1 + k[2] * y2 + k[3] * y3;
    const double expected = (J / b) * (v - linear - drift);
    compare.relative(fj::exact_law(s, r, p, k)[0], expected, i);
  }
  compare.expect_at_most(1e-12);
}

// det(zeta G22) = (F/m)^2 cos(phi)^2 cos(theta) / (Ix Iy): the paper-form decoupling block.
TEST(Quadrotor6Dof, DecouplingDeterminantIsTheHandDerivedOne) {
  namespace q6 = quadrotor_6dof;
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    q6::State s;
    q6::ReferenceJets r;
    randomize(random, s, r);
    const q6::Parameters p = jittered(random, q6::default_parameters());
    q6::Uz1Jets jets;
    fill(random, jets, 1, 20);
    const q6::Zeta zeta = q6::zeta(s, jets, p);  // columns z'', phi'', theta'', psi''
    Eigen::Matrix2d gain;
    const double Ix = p[q6::index::PARAMETER_IX], Iy = p[q6::index::PARAMETER_IY];
    gain << zeta(0, 1) / Ix, zeta(0, 2) / Iy, zeta(1, 1) / Ix, zeta(1, 2) / Iy;
    const double F = jets(0, 0), m = p[q6::index::PARAMETER_M], phi = s[3], theta = s[4];
    const double expected = (F / m) * (F / m) * std::cos(phi) * std::cos(phi) * std::cos(theta) / (Ix * Iy);
    compare.relative(gain.determinant(), expected, i);
  }
  compare.expect_at_most(1e-12);
}

// The exact law (eq. 41 for u_z1 = (F, tau_psi), eq. 33-34 with the loop through u_z1's
// derivatives closed for u_z2 = (tau_phi, tau_theta)) against the one written from the model's
// equations in handwritten/quadrotor_6dof_laws.h (truncated-Taylor jets, Cramer's rule).
// The torques are compared as the angular accelerations they command, tau_phi/Ix,
// tau_theta/Iy, tau_psi/Iz: the inertias are ~0.02, so the torques are mostly below 1 and
// relative_difference (which divides by max(1, |a|, |b|)) would compare them absolutely, hiding
// a relative error up to ~50x; divided by the inertia they are on the scale of F/m and the
// comparison is relative. F (~m g ~ 10) is compared as it is.
TEST(Quadrotor6Dof, GeneratedExactLawIsTheHandWrittenOne) {
  namespace q6 = quadrotor_6dof;
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    q6::State s;
    q6::ReferenceJets r;
    randomize(random, s, r);
    for (int j = 3; j < 6; ++j) s[j] = random.uniform(-0.8, 0.8);  // phi, theta, psi: c_phi c_th >= 0.48
    for (int j = 6; j < 12; ++j) s[j] = random.uniform(-2, 2);  // rates
    const q6::Parameters p = jittered(random, q6::default_parameters());
    q6::Gains k;
    fill(random, k, 0.5, 50);
    int activations = 0;
    const q6::Input u = q6::exact_law(s, r, p, k, q6::kDefaultGuardMargin, &activations);
    const handwritten::quadrotor_6dof::Input expected = handwritten::quadrotor_6dof::exact_law(s, r, p, k);
    ASSERT_EQ(activations, 0) << "point " << i << ": a guard clipped the generated law";
    const double scale[4] = {1, 1 / p[q6::index::PARAMETER_IX], 1 / p[q6::index::PARAMETER_IY],
                             1 / p[q6::index::PARAMETER_IZ]};  // F, tau_phi/Ix, tau_theta/Iy, tau_psi/Iz
    for (int j = 0; j < 4; ++j) compare.relative(scale[j] * u[j], scale[j] * expected[j], i);
  }
  compare.expect_at_most(1e-12);  // figure 1.4e-13
}

// The rotor-force model is the seed with u = (f1 + f2)/m, u2 = L (f2 - f1)/J: its law must be the
// seed's hand-written exact law mapped through f = P u_z, P = [[m/2, -J/(2L)], [m/2, J/(2L)]],
// at every state, reference, gain and parameter value (P is formed from the parameters at run time).
TEST(PlanarQuadrotorRotors, GeneratedLawIsTheSeedsHandWrittenLawThroughTheRotorMap) {
  namespace pr = planar_quadrotor_rotors;
  ASSERT_EQ(std::string(pr::kParameterNames[0]) + pr::kParameterNames[1] + pr::kParameterNames[2] + pr::kParameterNames[3],
            "gmLJ");
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    pr::State s;
    pr::ReferenceJets r;
    randomize(random, s, r);
    s[2] = random.uniform(-1.2, 1.2);  // theta away from cos(theta) = 0
    const pr::Parameters p = jittered(random, pr::default_parameters());
    pr::Gains k;
    fill(random, k, 0.5, 50);
    const double g = p[pr::index::PARAMETER_G], m = p[pr::index::PARAMETER_M], L = p[pr::index::PARAMETER_L],
                 J = p[pr::index::PARAMETER_J];
    const handwritten::ExactLaw seed = handwritten::exact_law(s, r, k, g);
    const double f1 = m / 2 * seed.u1 - J / (2 * L) * seed.u2, f2 = m / 2 * seed.u1 + J / (2 * L) * seed.u2;
    const pr::Input f = pr::exact_law(s, r, p, k);
    compare.relative(f[0], f1, i);
    compare.relative(f[1], f2, i);
  }
  compare.expect_at_most(1e-12);
}

// The rotor-force closed loop is the assigned linear one at other parameters than the spec's
// too (an airframe twice as heavy, with a longer arm): P is formed from them at run time.
// Figures 3.1e-15 (x), 1.1e-16 (z); at the spec's parameters see test_closed_loops.cc.
TEST(PlanarQuadrotorRotors, FollowsItsLinearClosedLoopAtOtherParameters) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor_rotors());
  for (const double scale : {2.0}) {
    Eigen::VectorXd parameters = law.default_parameters();
    namespace pr = planar_quadrotor_rotors;
    parameters[pr::index::PARAMETER_M] *= scale, parameters[pr::index::PARAMETER_L] *= scale;
    parameters[pr::index::PARAMETER_J] *= scale;
    const hofa::LoopSettings settings{parameters, law.default_gains(), 1e-2};
    hofa::ExactController controller(law, settings);
    hofa::SimulationOptions options;
    options.continuous = true;
    const auto run = hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(law.state_size()), options);
    for (const auto& m : hofa::output_metrics(run)) {
      RecordProperty("max_deviation_from_linear_scale_" + hofa_test::figure(scale), hofa_test::figure(m.max_deviation_from_linear));
      EXPECT_TRUE(std::isfinite(m.max_deviation_from_linear));
      EXPECT_LE(m.max_deviation_from_linear, 1e-12) << "scale " << scale;
    }
    EXPECT_EQ(run.guard_activations, 0);
  }
}

// det(P^-1) = 2 L / (J m) is a divisor of the law like det L and det Gamma (Remark 3): an arm
// length of zero is clipped and counted, and the law stays finite.
TEST(PlanarQuadrotorRotors, AZeroArmLengthIsGuardedNotDividedBy) {
  namespace pr = planar_quadrotor_rotors;
  pr::Parameters p = pr::default_parameters();
  p[pr::index::PARAMETER_L] = 0;
  pr::State s = pr::State::Zero();
  int activations = 0;
  const pr::Input f = pr::exact_law(s, pr::reference_jets(0.3), p, pr::default_gains(), pr::kDefaultGuardMargin, &activations);
  EXPECT_TRUE(std::isfinite(f[0]) && std::isfinite(f[1])) << f.transpose();
  EXPECT_GE(activations, 1);
  const pr::Singularities measures = pr::singularity_measures(s, pr::reference_jets(0.3), p, pr::default_gains());
  EXPECT_EQ(measures[2], 0.0);  // det_L, det_Gamma, det_P_inverse
}

// The raw-force model is the seed with u1 = F / m, u2 = tau / I: its law must be the seed's
// hand-written exact law scaled, F = m u1 and tau = I u2, at every state, reference, gain and
// parameter value.
TEST(PlanarQuadrotorForces, GeneratedLawIsTheSeedsHandWrittenLawScaledByMassAndInertia) {
  namespace pf = planar_quadrotor_forces;
  ASSERT_EQ(std::string(pf::kParameterNames[0]) + pf::kParameterNames[1] + pf::kParameterNames[2], "gmI");
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < kPoints; ++i) {
    pf::State s;
    pf::ReferenceJets r;
    randomize(random, s, r);
    s[2] = random.uniform(-1.2, 1.2);  // theta away from cos(theta) = 0
    const pf::Parameters p = jittered(random, pf::default_parameters());
    pf::Gains k;
    fill(random, k, 0.5, 50);
    const double g = p[pf::index::PARAMETER_G], m = p[pf::index::PARAMETER_M], I = p[pf::index::PARAMETER_I];
    const handwritten::ExactLaw seed = handwritten::exact_law(s, r, k, g);
    const pf::Input u = pf::exact_law(s, r, p, k);
    compare.relative(u[0], m * seed.u1, i);
    compare.relative(u[1], I * seed.u2, i);
  }
  compare.expect_at_most(1e-12);
}
