// The generated seed controller (generated/planar_quadrotor) against the hand-written laws
// of eq. (38)-(41) and the exact law derived on paper, at random points. Eigen only: this
// target proves the generated code needs no computer algebra.
#include <planar_quadrotor/planar_quadrotor.h>

#include "handwritten/planar_quadrotor_laws.h"
#include "handwritten/planar_quadrotor_observer.h"
#include "test_util.h"

#include <array>

namespace pq = planar_quadrotor;
using hofa_test::relative_difference;

namespace {

constexpr int kPoints = 1000;
constexpr double kTolerance = 1e-12;

// A random point away from the singular sets cos(theta) = 0 and u1 = 0 (Remark 3).
struct Point {
  pq::State state;
  pq::ReferenceJets reference;
  pq::Parameters parameters;
  pq::Gains gains;
  double u1, du1, ddu1;  // free u_z1 jets for the paper form
};

Point random_point(hofa_test::RandomPoints& random) {
  Point p;
  for (int i = 0; i < pq::kStateSize; ++i) p.state[i] = random.uniform(-2, 2);
  p.state[2] = random.uniform(-1.2, 1.2);  // theta
  for (int o = 0; o < pq::kOutputs; ++o)
    for (int k = 0; k < pq::kReferenceJets; ++k) p.reference(o, k) = random.uniform(-1, 1);
  p.parameters[0] = random.uniform(5, 15);
  for (int i = 0; i < pq::kGains; ++i) p.gains[i] = random.uniform(0.5, 50);
  p.u1 = random.uniform(1, 20) * (random.uniform(0, 1) < 0.5 ? -1 : 1);
  p.du1 = random.uniform(-10, 10);
  p.ddu1 = random.uniform(-10, 10);
  return p;
}

pq::Uz1Jets paper_jets(double u1, double du1, double ddu1) {
  pq::Uz1Jets jets;
  jets << u1, du1, ddu1;
  return jets;
}

class SeedGenerated : public ::testing::Test {
 protected:
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  long point = -1;
  Point next_point() {
    ++point;
    return random_point(random);
  }
  void record(double a, double b) { compare.relative(a, b, point); }
  void TearDown() override { compare.expect_at_most(kTolerance); }
};

}  // namespace

TEST_F(SeedGenerated, PsiEqualsEquation38AtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const double th = p.state[2], dth = p.state[5];
    record(pq::psi(p.state, paper_jets(p.u1, p.du1, p.ddu1), p.parameters)[0],
           handwritten::psi(th, dth, p.u1, p.du1, p.ddu1));
  }
}

TEST_F(SeedGenerated, ZetaEqualsEquation38AtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::Zeta zeta = pq::zeta(p.state, paper_jets(p.u1, p.du1, p.ddu1), p.parameters);
    const Eigen::Vector2d expected = handwritten::zeta(p.state[2], p.u1);
    record(zeta(0, 0), expected[0]);
    record(zeta(0, 1), expected[1]);
  }
}

TEST_F(SeedGenerated, LeftoverLawEqualsEquation41AtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    record(pq::leftover_law(p.state, p.reference, p.parameters, p.gains)[0],
           handwritten::leftover_u1(p.state, p.reference, p.gains, p.parameters[0]));
  }
}

TEST_F(SeedGenerated, PaperLawEqualsEquation39AtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    record(pq::paper_law(p.state, paper_jets(p.u1, p.du1, p.ddu1), p.reference, p.parameters, p.gains)[0],
           handwritten::paper_u2(p.state, p.reference, p.gains, p.u1, p.du1, p.ddu1));
  }
}

TEST_F(SeedGenerated, ExactLawEqualsHandDerivedLawAtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::Input u = pq::exact_law(p.state, p.reference, p.parameters, p.gains);
    const handwritten::ExactLaw expected = handwritten::exact_law(p.state, p.reference, p.gains, p.parameters[0]);
    record(u[0], expected.u1);
    record(u[1], expected.u2);
  }
}

// The law that cancels constant disturbances on x'', z'', theta'' (the spec's observer lists all
// three) is the hand-derived one, at random disturbances too.
TEST_F(SeedGenerated, RejectingLawEqualsHandDerivedLawAtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::Disturbances d(random.uniform(-3, 3), random.uniform(-3, 3), random.uniform(-3, 3));
    const pq::Input u = pq::rejecting_law(p.state, p.reference, p.parameters, p.gains, d);
    const Eigen::Vector2d expected = handwritten::rejecting_law(p.state, p.reference, p.gains, p.parameters[0], d);
    record(u[0], expected[0]);
    record(u[1], expected[1]);
  }
}

// The observer's step is the hand-written one (RK4 of the disturbed plant, then the gains in
// closed form) at random estimates, measurements and inputs, at 20 Hz, 1 kHz and 10 kHz.
TEST_F(SeedGenerated, ObserverStepEqualsHandWrittenStepAtRandomPoints) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    pq::Estimate estimate;
    estimate.head<pq::kStateSize>() = p.state;
    for (int j = 0; j < pq::kDisturbances; ++j) estimate[pq::kStateSize + j] = random.uniform(-3, 3);
    const pq::Coordinates measured = p.state.head<3>() + pq::Coordinates(random.uniform(-0.1, 0.1), random.uniform(-0.1, 0.1),
                                                                         random.uniform(-0.1, 0.1));
    const pq::Input u(random.uniform(0, 20), random.uniform(-5, 5));
    const double h = std::array<double, 3>{0.05, 1e-3, 1e-4}[static_cast<std::size_t>(i % 3)];
    const pq::Estimate next = pq::observer_step(estimate, measured, u, p.parameters, h);
    const Eigen::Matrix<double, 9, 1> expected =
        handwritten::observer_step(estimate, measured, u, p.parameters[0], pq::kObserverBandwidth[0], h);
    for (int j = 0; j < 9; ++j) record(next[j], expected[j]);
  }
}

TEST_F(SeedGenerated, ExactGainIsU1OverCosTheta) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::Singularities measures = pq::singularity_measures(p.state, p.reference, p.parameters, p.gains);
    const double u1 = handwritten::leftover_u1(p.state, p.reference, p.gains, p.parameters[0]);
    record(measures[0], std::cos(p.state[2]));      // det L
    record(measures[1], u1 / std::cos(p.state[2]));  // det Gamma: u1 / cos(theta), not u1 cos(theta)
  }
}

// Feeding the paper form (eq. 39) the true u1', u1'' of the exact law returns the exact u2.
// Eq. (39) forms u2 from terms of the size of u1'' / (u1 cos th), which cancel down to u2:
// its rounding error is relative to that size, so the comparison is scaled by it.
TEST_F(SeedGenerated, PaperLawFedTrueDerivativesReturnsExactU2) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::Input u = pq::exact_law(p.state, p.reference, p.parameters, p.gains);
    pq::Uz2 uz2;
    uz2 << u[1];
    const pq::Uz1Jets jets = pq::closed_loop_uz1_jets(p.state, p.reference, uz2, p.parameters, p.gains);
    const handwritten::ExactLaw expected = handwritten::exact_law(p.state, p.reference, p.gains, p.parameters[0]);
    record(jets(0, 0), u[0]);
    record(jets(0, 1), expected.du1);
    record(jets(0, 2), expected.ddu1);
    const double paper_u2 = pq::paper_law(p.state, jets, p.reference, p.parameters, p.gains)[0];
    const double scale = std::max({1.0, std::abs(u[1]), std::abs(jets(0, 2) / (u[0] * std::cos(p.state[2])))});
    compare.difference(std::abs(paper_u2 - u[1]) / scale, paper_u2, u[1], point);
  }
}

// The closed-loop output jets (x, x', x'', x''', z, z'): x'' = u1 sin th and
// x''' = u1' sin th + u1 th' cos th with u1, u1' of the hand-derived exact law.
TEST_F(SeedGenerated, OutputJetsAreTheClosedLoopDerivatives) {
  for (int i = 0; i < kPoints; ++i) {
    const Point p = next_point();
    const pq::OutputJets jets = pq::output_jets(p.state, p.reference, p.parameters, p.gains);
    const handwritten::ExactLaw law = handwritten::exact_law(p.state, p.reference, p.gains, p.parameters[0]);
    const double th = p.state[2], dth = p.state[5];
    record(jets[0], p.state[0]);
    record(jets[1], p.state[3]);
    record(jets[2], law.u1 * std::sin(th));
    record(jets[3], law.du1 * std::sin(th) + law.u1 * dth * std::cos(th));
    record(jets[4], p.state[1]);
    record(jets[5], p.state[4]);
  }
}

TEST(SeedDefaults, AreTheSpecsDesign) {
  const pq::Gains k = pq::default_gains();
  const double expected[] = {1296, 864, 216, 24, 1296, 432, 36, 64, 16, 64, 8};
  for (int i = 0; i < pq::kGains; ++i) EXPECT_EQ(k[i], expected[i]) << pq::kGainNames[i];
  EXPECT_EQ(pq::default_parameters()[0], 9.8);
}

TEST(SeedGuard, SingularPointsGiveFiniteInputsAndCountActivations) {
  pq::State state = pq::State::Zero();
  pq::ReferenceJets reference = pq::ReferenceJets::Zero();
  const pq::Parameters parameters = pq::default_parameters();
  const pq::Gains gains = pq::default_gains();
  state[2] = M_PI / 2;  // cos(theta) = 0: det L vanishes
  int activations = 0;
  pq::Input u = pq::exact_law(state, reference, parameters, gains, pq::kDefaultGuardMargin, &activations);
  EXPECT_TRUE(u.allFinite());
  EXPECT_GT(activations, 0);

  state[2] = 0;  // u1 = 0: hover thrust cancelled by the reference, det Gamma vanishes
  reference(1, 0) = -9.8 / 64;
  activations = 0;
  u = pq::exact_law(state, reference, parameters, gains, pq::kDefaultGuardMargin, &activations);
  EXPECT_TRUE(u.allFinite());
  EXPECT_EQ(activations, 1);

  state[0] = std::nan("");  // a NaN state never leaves as a NaN input
  activations = 0;
  u = pq::exact_law(state, reference, parameters, gains, pq::kDefaultGuardMargin, &activations);
  EXPECT_TRUE(u.allFinite());
  EXPECT_GT(activations, 0);
}

namespace {

// A guarded law at a point where one divisor is 1e-4, below the margin 1e-2 (Remark 3): the
// input it returns and the clips it counted. Exact zeros cannot tell the guard from
// finite_or_zero (both give a finite input and count one); a small finite divisor can: unguarded,
// it divides by 1e-4 and counts nothing.
struct GuardedValue {
  double value;
  int activations;
};

// det L = cos(theta) = 1e-4 at rest with a zero reference: u1 = g / det L, clipped to g / 1e-2.
pq::State det_L_small() {
  pq::State state = pq::State::Zero();
  state[2] = std::acos(1e-4);
  return state;
}

// det Gamma = u1 / cos(theta) = 1e-4 at theta = 0: the z reference cancels all but 1e-4 of the
// hover thrust, u1 = 64 r_z + g; x_ref' = 1 asks for u2 = b_x_1 x_ref' / det Gamma = 432 / det Gamma.
pq::ReferenceJets det_Gamma_small() {
  pq::ReferenceJets reference = pq::ReferenceJets::Zero();
  reference(1, 0) = (1e-4 - 9.8) / 64;
  reference(0, 1) = 1;
  return reference;
}

void expect_clipped(const GuardedValue& got, double clipped, const char* where) {
  EXPECT_RELATIVELY_CLOSE(got.value, clipped, 1e-9) << ": " << where;
  EXPECT_EQ(got.activations, 1) << "activations: " << where;
}

}  // namespace

TEST(SeedGuard, ADivisorOf1e4IsClippedToTheMarginAndCountedOnce) {
  const pq::Parameters p = pq::default_parameters();
  const pq::Gains k = pq::default_gains();
  const double margin = pq::kDefaultGuardMargin;
  const pq::Disturbances tiny = pq::Disturbances::Constant(1e-300);  // the rejecting law's own formula
  const auto exact = [&](const pq::State& s, const pq::ReferenceJets& r, int i) {
    int activations = 0;
    return GuardedValue{pq::exact_law(s, r, p, k, margin, &activations)[i], activations};
  };
  const auto rejecting = [&](const pq::State& s, const pq::ReferenceJets& r, int i) {
    int activations = 0;
    return GuardedValue{pq::rejecting_law(s, r, p, k, tiny, margin, &activations)[i], activations};
  };
  const auto leftover = [&](const pq::State& s) {
    int activations = 0;
    return GuardedValue{pq::leftover_law(s, pq::ReferenceJets::Zero(), p, k, margin, &activations)[0], activations};
  };
  // Unguarded: u1 = 9.8e4 and u2 = 4.32e6, with no activation.
  expect_clipped(exact(det_L_small(), pq::ReferenceJets::Zero(), 0), 980, "exact_law, det_L");
  expect_clipped(exact(pq::State::Zero(), det_Gamma_small(), 1), 43200, "exact_law, det_Gamma");
  expect_clipped(rejecting(det_L_small(), pq::ReferenceJets::Zero(), 0), 980, "rejecting_law, det_L");
  expect_clipped(rejecting(pq::State::Zero(), det_Gamma_small(), 1), 43200, "rejecting_law, det_Gamma");
  expect_clipped(leftover(det_L_small()), 980, "leftover_law, det_L");
  // The paper form's divisor zeta G22 = u1 cos(theta), at u1 = 1e-4 given as a signal.
  int activations = 0;
  const double u2 = pq::paper_law(pq::State::Zero(), paper_jets(1e-4, 0, 0), det_Gamma_small(), p, k, margin,
                                  &activations)[0];
  expect_clipped({u2, activations}, 43200, "paper_law, det_zeta_G22");
}

TEST(SeedReference, JetsAreExactDerivatives) {
  for (double t : {0.0, 0.3, 1.7, 9.2}) {
    const pq::ReferenceJets r = pq::reference_jets(t);
    EXPECT_NEAR(r(0, 0), std::sin(t), 1e-15);
    EXPECT_NEAR(r(0, 1), std::cos(t), 1e-15);
    EXPECT_NEAR(r(0, 2), -std::sin(t), 1e-15);
    EXPECT_NEAR(r(1, 0), 0.5 * std::sin(2 * t), 1e-15);
    EXPECT_NEAR(r(1, 3), -4 * std::cos(2 * t), 1e-14);
  }
}

TEST(SeedPlant, IsEquation35) {
  hofa_test::RandomPoints random;
  for (int i = 0; i < 100; ++i) {
    pq::State s;
    for (int j = 0; j < pq::kStateSize; ++j) s[j] = random.uniform(-2, 2);
    const pq::Input u(random.uniform(0, 20), random.uniform(-5, 5));
    const pq::State ds = pq::plant(s, u, pq::default_parameters());
    EXPECT_EQ(ds.head<3>(), s.tail<3>());
    EXPECT_DOUBLE_EQ(ds[3], u[0] * std::sin(s[2]));
    EXPECT_DOUBLE_EQ(ds[4], u[0] * std::cos(s[2]) - 9.8);
    EXPECT_DOUBLE_EQ(ds[5], u[1]);
  }
}
