// The observer and the rejecting law of a spec's `observer:` (docs/design.md §2 "The observer")
// on the models that have one: the rejecting law at zero disturbance is the exact law to the
// bit; the observer's linearized error has the assigned poles at 20 Hz, 1 kHz and 10 kHz; it
// converges to the state and to constant disturbances; and in closed loop the rejecting law
// given the disturbances tracks as the exact law does without them. Eigen only.
#include <planar_quadrotor/planar_quadrotor.h>
#include <planar_quadrotor_aggressive/planar_quadrotor_aggressive.h>
#include <planar_quadrotor_forces/planar_quadrotor_forces.h>
#include <quadrotor_6dof/quadrotor_6dof.h>

#include <Eigen/LU>

#include <array>
#include <vector>

#include "test_util.h"

namespace {

// A model's namespace as a type, for the templates below (a namespace cannot be an argument).
#define HOFA_MODEL(NS)                                                                                  \
  struct NS {                                                                                           \
    using State = ::NS::State;                                                                          \
    using Input = ::NS::Input;                                                                          \
    using Estimate = ::NS::Estimate;                                                                    \
    using Coordinates = ::NS::Coordinates;                                                              \
    using Disturbances = ::NS::Disturbances;                                                            \
    using ReferenceJets = ::NS::ReferenceJets;                                                          \
    static constexpr int kStateSize = ::NS::kStateSize, kCoordinates = ::NS::kCoordinates;              \
    static constexpr int kDisturbances = ::NS::kDisturbances, kOrder = ::NS::kOrder;                    \
    static constexpr int kDisturbanceJets = ::NS::kDisturbanceJets;                                     \
    static constexpr const char* const* kStateNames = ::NS::kStateNames;                                \
    static constexpr const char* const* kDisturbanceNames = ::NS::kDisturbanceNames;                    \
    static constexpr const double* kObserverBandwidth = ::NS::kObserverBandwidth;                       \
    static auto default_parameters() { return ::NS::default_parameters(); }                             \
    static auto default_gains() { return ::NS::default_gains(); }                                       \
    static ReferenceJets reference_jets(double t) { return ::NS::reference_jets(t); }                   \
    static Estimate observer_step(const Estimate& e, const Coordinates& y, const Input& u, double h) {  \
      return ::NS::observer_step(e, y, u, default_parameters(), h);                                     \
    }                                                                                                   \
    static Input exact_law(const State& s, const ReferenceJets& r) {                                    \
      return ::NS::exact_law(s, r, default_parameters(), default_gains());                              \
    }                                                                                                   \
    static State plant(const State& s, const Input& u) { return ::NS::plant(s, u, default_parameters()); } \
    static Input rejecting_law(const State& s, const ReferenceJets& r, const Disturbances& d) {         \
      return ::NS::rejecting_law(s, r, default_parameters(), default_gains(), d);                       \
    }                                                                                                   \
  }
namespace models {
HOFA_MODEL(planar_quadrotor);
HOFA_MODEL(planar_quadrotor_aggressive);
HOFA_MODEL(planar_quadrotor_forces);
HOFA_MODEL(quadrotor_6dof);
}  // namespace models
#undef HOFA_MODEL
using pq = models::planar_quadrotor;
using pa = models::planar_quadrotor_aggressive;
using pf = models::planar_quadrotor_forces;
using q6 = models::quadrotor_6dof;

constexpr std::array<double, 3> kPeriods = {0.05, 1e-3, 1e-4};  // 20 Hz, 1 kHz, 10 kHz

// A random state of model M near hover (angles within 1 rad, rates and positions within 2).
template <class M>
typename M::State random_state(hofa_test::RandomPoints& random) {
  typename M::State s;
  for (int i = 0; i < s.size(); ++i) s[i] = random.uniform(-2, 2);
  for (int i = 0; i < s.size(); ++i) {
    const std::string name = M::kStateNames[i];
    if (name.find("theta") == 0 || name.find("phi") == 0 || name.find("psi") == 0) s[i] = random.uniform(-1, 1);
  }
  return s;
}

// The linearized error map of observer_step at (estimate, input): the Jacobian of the step in
// the estimate (the measurement enters additively), by central differences; its characteristic
// polynomial det(z I - J) against prod_i (z - e^(-b_i h))^(N_i), N_i = m, or m + the
// disturbance's jets, at five points z away from the poles: the largest relative difference (the
// polynomial's values are well conditioned where its repeated roots are not), into `compare` at
// `point` (a NaN step fails there).
template <class M>
void compare_poles(hofa_test::Comparison& compare, long point, const typename M::Estimate& estimate,
                   const typename M::Input& u, double h) {
  constexpr int n = M::kStateSize + M::kDisturbances;
  const typename M::Coordinates measured = estimate.template head<M::kCoordinates>();
  Eigen::Matrix<double, n, n> jacobian;
  for (int j = 0; j < n; ++j) {
    // A large step: the map's nonlinearity (the trigonometry of the angles) lies in the blocks
    // off the diagonal, which the characteristic polynomial does not see, and the disturbance
    // jets' gains (up to 5e4 at 20 Hz) make rounding the error that matters.
    const double step = 1e-3 * std::max(1.0, std::abs(estimate[j]));
    typename M::Estimate plus = estimate, minus = estimate;
    plus[j] += step;
    minus[j] -= step;
    jacobian.col(j) = (M::observer_step(plus, measured, u, h) - M::observer_step(minus, measured, u, h)) / (2 * step);
  }
  std::vector<double> assigned;
  for (int i = 0; i < M::kCoordinates; ++i) {
    bool disturbed = false;
    for (int j = 0; j < M::kDisturbances / M::kDisturbanceJets; ++j) {
      disturbed = disturbed || std::string(M::kDisturbanceNames[j]) == M::kStateNames[i];
    }
    for (int k = 0; k < M::kOrder + (disturbed ? M::kDisturbanceJets : 0); ++k) {
      assigned.push_back(std::exp(-M::kObserverBandwidth[i] * h));
    }
  }
  EXPECT_EQ(assigned.size(), static_cast<std::size_t>(n));
  // det(z I - J) against prod (z - z0) at points away from the poles, relatively.
  for (const double z : {-1.0, -0.5, 1.5, 2.0, 3.0}) {
    const double actual = (z * Eigen::Matrix<double, n, n>::Identity() - jacobian).partialPivLu().determinant();
    double expected = 1;
    for (const double pole : assigned) expected *= z - pole;
    compare.difference(std::abs(actual - expected) / std::abs(expected), actual, expected, point);
  }
}

}  // namespace

// With d = 0 the rejecting law returns the exact law's bits (it calls it).
template <class M>
void expect_rejecting_law_at_zero_is_exact_law(hofa_test::RandomPoints& random, double scale) {
  const typename M::State s = random_state<M>(random) * scale;
  const typename M::ReferenceJets r = M::reference_jets(random.uniform(0, 10));
  const typename M::Input exact = M::exact_law(s, r);
  EXPECT_EQ(M::rejecting_law(s, r, M::Disturbances::Zero()), exact);
  // Its own formula, at a disturbance too small to matter, rounds to within 1e-13 of it.
  const typename M::Input tiny = M::rejecting_law(s, r, M::Disturbances::Constant(1e-300));
  for (int i = 0; i < exact.size(); ++i) EXPECT_RELATIVELY_CLOSE(tiny[i], exact[i], 1e-13);
}
TEST(Observer, RejectingLawWithoutDisturbancesIsTheExactLawToTheBit) {
  hofa_test::RandomPoints random;
  for (int i = 0; i < 1000; ++i) {
    expect_rejecting_law_at_zero_is_exact_law<pq>(random, 1);
    expect_rejecting_law_at_zero_is_exact_law<pa>(random, 1);
    expect_rejecting_law_at_zero_is_exact_law<q6>(random, 0.5);
  }
}

// The planar models' error dynamics are triangular (theta's chain drives x's and z's, never
// back), so the linearized error map has exactly the assigned poles: each coordinate's chain
// at e^(-b h), with its own bandwidth in the aggressive model (30, 30, 60 rad/s; theta without a
// disturbance, a chain of two), and chains of five in the raw-thrust model, whose disturbances
// are estimated with two derivatives.
TEST(Observer, LinearizedErrorHasTheAssignedPolesAtEverySamplePeriod) {
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  long point = 0;
  for (int i = 0; i < 60; ++i, ++point) {
    const double h = kPeriods[static_cast<std::size_t>(i % 3)];
    pq::Estimate e;
    e << random_state<pq>(random), random.uniform(-2, 2), random.uniform(-2, 2), random.uniform(-2, 2);
    compare_poles<pq>(compare, point, e, pq::Input(random.uniform(0, 20), random.uniform(-5, 5)), h);
    pa::Estimate ea;
    ea << random_state<pa>(random), random.uniform(-2, 2), random.uniform(-2, 2);
    compare_poles<pa>(compare, point, ea, pa::Input(random.uniform(0, 20), random.uniform(-5, 5)), h);
    pf::Estimate ef;  // chains of five: q, q', d, d', d''
    ef.head<pf::kStateSize>() = random_state<pf>(random);
    for (int j = pf::kStateSize; j < ef.size(); ++j) ef[j] = random.uniform(-2, 2);
    compare_poles<pf>(compare, point, ef, pf::Input(random.uniform(0, 30), random.uniform(-0.1, 0.1)), h);
  }
  compare.expect_at_most(1e-6, "largest_characteristic_polynomial_error");
}

namespace {

// The seed's plant with constant disturbances d on (x'', z'', theta''), by RK4 in `substeps`
// steps of h / substeps under the held input.
pq::State disturbed_plant_step(const pq::State& s, const pq::Input& u, const Eigen::Vector3d& d, double h, int substeps) {
  const auto rate = [&](const pq::State& x) {
    pq::State r = ::planar_quadrotor::plant(x, u, pq::default_parameters());
    r.tail<3>() += d;
    return r;
  };
  pq::State x = s;
  const double dt = h / substeps;
  for (int k = 0; k < substeps; ++k) {
    const pq::State k1 = rate(x), k2 = rate(x + dt / 2 * k1), k3 = rate(x + dt / 2 * k2), k4 = rate(x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

}  // namespace

// From a zero estimate, with exact position measurements of the seed flying under a varying
// input and constant disturbances, the estimate of the state and of the disturbances converges
// (bandwidth 30 rad/s: after 1 s the error has shrunk by e^-30 times a polynomial), at 20 Hz
// too; what is left is the plant's integration within a sample, which the observer's one RK4
// step does not reproduce exactly.
TEST(Observer, ConvergesToTheStateAndToConstantDisturbances) {
  const Eigen::Vector3d d(0.5, -0.3, 0.2);
  for (const double h : kPeriods) {
    pq::State s = pq::State::Zero();
    s[1] = 0.2;  // the estimate starts 0.2 m off in z, and at rest
    pq::Estimate estimate = pq::Estimate::Zero();
    const long samples = static_cast<long>(std::lround(1.5 / h));
    for (long k = 0; k < samples; ++k) {
      const double t = static_cast<double>(k) * h;
      const pq::Input u(9.8 + std::sin(t), 0.1 * std::cos(3 * t));
      const pq::State next = disturbed_plant_step(s, u, d, h, 20);
      estimate = pq::observer_step(estimate, next.head<3>(), u, h);
      s = next;
    }
    const double state_error = (estimate.head<6>() - s).cwiseAbs().maxCoeff();
    const double disturbance_error = (estimate.tail<3>() - d).cwiseAbs().maxCoeff();
    std::printf("h = %g: largest state error %.3g, disturbance error %.3g after 1.5 s\n", h, state_error, disturbance_error);
    EXPECT_LT(state_error, h > 0.01 ? 1e-7 : 1e-11) << h;  // measured: 1.2e-8, then 1.6e-13
    EXPECT_LT(disturbance_error, h > 0.01 ? 1e-7 : 1e-10) << h;  // 1.4e-8, then 1.8e-12
  }
}

// In closed loop the rejecting law, given the plant's constant disturbances, makes the outputs
// follow the same assigned loops as the exact law on the undisturbed plant: once the start's
// transient has died (the seed's after 5 s, the 6-DOF's, a fourfold pole at -3, after 12 s), the
// two runs' outputs agree to the integration's accuracy over the next 3 s, while the exact law on
// the disturbed plant is off by what d does to it. The seed with d on x'', z'', theta''; the 6-DOF
// with d on all six coordinates.
template <class M>
void expect_cancelled(const typename M::Disturbances& d, const std::vector<int>& outputs, double settled,
                      double cancelled_bound, double ignored_low, double ignored_high) {
  const double h = 1e-3;
  const auto run = [&](const typename M::Disturbances& disturbance, bool rejecting) {
    typename M::State s = M::State::Zero();
    std::vector<typename M::State> trajectory;
    const auto rate = [&](const typename M::State& x, double t) {
      const typename M::ReferenceJets r = M::reference_jets(t);
      typename M::State dx = M::plant(x, rejecting ? M::rejecting_law(x, r, disturbance) : M::exact_law(x, r));
      for (int j = 0; j < M::kDisturbances / M::kDisturbanceJets; ++j) {  // d, the first of each jet
        for (int i = 0; i < M::kCoordinates; ++i) {
          if (std::string(M::kDisturbanceNames[j]) == M::kStateNames[i]) {
            dx[M::kStateSize - M::kCoordinates + i] += disturbance[j * M::kDisturbanceJets];
          }
        }
      }
      return dx;
    };
    for (long k = 0; k < std::lround((settled + 3) / h); ++k) {  // the law inside RK4's stages: the continuous loop
      const double t = static_cast<double>(k) * h;
      const typename M::State k1 = rate(s, t), k2 = rate(s + h / 2 * k1, t + h / 2), k3 = rate(s + h / 2 * k2, t + h / 2),
                              k4 = rate(s + h * k3, t + h);
      s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      trajectory.push_back(s);
    }
    return trajectory;
  };
  const auto ideal = run(M::Disturbances::Zero(), false), cancelled = run(d, true), ignored = run(d, false);
  hofa_test::Comparison cancelled_gap, ignored_gap;  // the outputs after `settled` s, absolutely
  for (std::size_t k = static_cast<std::size_t>(std::lround(settled / h)); k < ideal.size(); ++k) {
    for (const int i : outputs) {
      cancelled_gap.absolute(cancelled[k][i], ideal[k][i], static_cast<long>(k));
      ignored_gap.absolute(ignored[k][i], ideal[k][i], static_cast<long>(k));
    }
  }
  std::printf("outputs over the last 3 s after %g s, off the undisturbed run:\n", settled);
  cancelled_gap.expect_at_most(cancelled_bound, "with_the_disturbances_cancelled");
  ignored_gap.expect_within(ignored_low, ignored_high, "with_the_disturbances_ignored");
}

// The seed's figures are docs/observer.md's ("within 1.8e-11 of the undisturbed run; 0.087 off
// without"); the 6-DOF's measured 3.0e-13 and 0.318.
TEST(Observer, RejectingLawCancelsConstantDisturbancesInClosedLoop) {
  expect_cancelled<pq>(pq::Disturbances(0.5, -0.3, 0.2), {0, 1}, 5, 2e-10, 0.078, 0.096);  // cancelled: round-off, 1.8e-11 measured
  q6::Disturbances d;
  d << 0.5, -0.4, 0.3, 0.2, -0.2, 0.1;
  expect_cancelled<q6>(d, {0, 1, 2, 5}, 12, 3e-12, 0.29, 0.35);  // 3.0e-13 measured
}

// With the disturbances' derivatives estimated (the raw-thrust model: d, d', d''), the rejecting
// law cancels a disturbance that varies: given the jets of d_x(t) = 0.5 + 0.1 t - 0.02 t^2 (whose
// third derivative is zero) the outputs follow the undisturbed run; told only its value (d' =
// d'' = 0, as an observer of constant disturbances would), they do not.
TEST(Observer, RejectingLawWithDisturbanceJetsCancelsAVaryingDisturbance) {
  namespace f = ::planar_quadrotor_forces;
  const double h = 1e-3;
  const auto jets = [](double t, bool all) {
    f::Disturbances d = f::Disturbances::Zero();
    d[0] = 0.5 + 0.1 * t - 0.02 * t * t;
    if (all) d[1] = 0.1 - 0.04 * t, d[2] = -0.04;
    return d;
  };
  const auto run = [&](bool disturbed, bool all) {
    f::State s = f::State::Zero();
    std::vector<f::State> trajectory;
    const auto rate = [&](const f::State& x, double t) {
      const f::ReferenceJets r = f::reference_jets(t);
      const f::Input u = disturbed ? f::rejecting_law(x, r, f::default_parameters(), f::default_gains(), jets(t, all))
                                   : f::exact_law(x, r, f::default_parameters(), f::default_gains());
      f::State dx = f::plant(x, u, f::default_parameters());
      if (disturbed) dx[3] += jets(t, true)[0];
      return dx;
    };
    for (long k = 0; k < 8000; ++k) {
      const double t = static_cast<double>(k) * h;
      const f::State k1 = rate(s, t), k2 = rate(s + h / 2 * k1, t + h / 2), k3 = rate(s + h / 2 * k2, t + h / 2),
                     k4 = rate(s + h * k3, t + h);
      s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      trajectory.push_back(s);
    }
    return trajectory;
  };
  const auto calm = run(false, false), cancelled = run(true, true), value_only = run(true, false);
  hofa_test::Comparison cancelled_gap, value_gap;  // x, z over 5-8 s, absolutely
  for (std::size_t k = 5000; k < calm.size(); ++k) {
    for (const int i : {0, 1}) {
      cancelled_gap.absolute(cancelled[k][i], calm[k][i], static_cast<long>(k));
      value_gap.absolute(value_only[k][i], calm[k][i], static_cast<long>(k));
    }
  }
  std::printf("x, z over 5-8 s, off the calm run:\n");
  cancelled_gap.expect_at_most(2e-10, "with_the_jets_of_d_cancelled");  // round-off: 1.8e-11 measured
  value_gap.expect_within(3.2e-3, 4.0e-3, "with_the_value_of_d_only");   // 3.6e-3
}
