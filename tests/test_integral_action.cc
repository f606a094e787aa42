// Integral action (docs/design.md §2 "Integral action"): a loop that integrates its tracking error
// leaves no steady error under a constant disturbance or a parameter error, where the same loop
// without it leaves centimetres. The planar quadrotor in thrust and torque
// (models/planar_quadrotor_integral.yaml, both loops integral) against planar_quadrotor_forces
// (the same plant without integral action), each holding a point with 10% more mass than its law
// knows and a 0.5 m/s^2 wind on x, sampled at 1 kHz.
#include <planar_quadrotor_forces/planar_quadrotor_forces.h>
#include <planar_quadrotor_integral/planar_quadrotor_integral.h>

#include <gtest/gtest.h>

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/reference_path.h>
#include <hofa/simulation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "generated_laws.h"
#include "test_util.h"

namespace {

constexpr double kHeldX = 1, kHeldZ = 0.5;  // the point the integral spec's references step to

// The run under the wind and the mass error, from `start`, for `duration` seconds.
hofa::Trajectory windy(const hofa::Law& law, int mass, const Eigen::VectorXd& start, double duration) {
  const hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  hofa::ExactController controller(law, settings);
  hofa::SimulationOptions options;
  options.duration = duration;
  options.effects.plant_parameters = settings.parameters;
  options.effects.plant_parameters[mass] *= 1.1;
  options.effects.disturbance = [](double, double* accelerations) { accelerations[0] = 0.5; };  // on x''
  return hofa::simulate(law, controller, settings, start, options);
}

// The largest |y_o - r_o| over the run's last second.
double last_second_error(const hofa::Trajectory& run, int o) {
  double worst = 0;
  for (std::size_t k = 0; k < run.time.size(); ++k) {
    if (run.time[k] < run.time.back() - 1) continue;
    const Eigen::Index row = static_cast<Eigen::Index>(k);
    worst = std::max(worst, std::abs(run.output(row, o) - run.reference(row, o)));
  }
  return worst;
}

}  // namespace

TEST(IntegralAction, AHeldPointUnderMassErrorAndWindLeavesNoSteadyError) {
  const hofa::Law integral(hofa_test::laws::planar_quadrotor_integral());
  const hofa::Trajectory with = windy(integral, planar_quadrotor_integral::index::PARAMETER_M,
                                      Eigen::VectorXd::Zero(integral.state_size()), 30);
  ASSERT_FALSE(with.divergence.has_value());
  EXPECT_EQ(with.reference(with.time.size() - 1, 0), kHeldX);
  EXPECT_EQ(with.reference(with.time.size() - 1, 1), kHeldZ);

  // Without integral action: the forces model held at the same point from rest there.
  const hofa::Law forces(hofa_test::laws::planar_quadrotor_forces());
  std::vector<std::optional<hofa::PiecewisePolynomial>> held(2);
  held[0] = hofa::PiecewisePolynomial{{0, 30}, 0, {kHeldX}};
  held[1] = hofa::PiecewisePolynomial{{0, 30}, 0, {kHeldZ}};
  const hofa::Law holding = forces.with_reference_path(std::make_shared<const hofa::ReferencePath>(held, forces.c().reference_jet_count));
  Eigen::VectorXd start = Eigen::VectorXd::Zero(forces.state_size());
  start[planar_quadrotor_forces::index::STATE_X] = kHeldX;
  start[planar_quadrotor_forces::index::STATE_Z] = kHeldZ;
  const hofa::Trajectory without = windy(holding, planar_quadrotor_forces::index::PARAMETER_M, start, 30);
  ASSERT_FALSE(without.divergence.has_value());

  for (int o = 0; o < 2; ++o) {
    const double steady = last_second_error(with, o), sag = last_second_error(without, o);
    std::printf("%s: steady error %.3g with integral action, %.3g without\n", o == 0 ? "x" : "z", steady, sag);
    ::testing::Test::RecordProperty(o == 0 ? "x_with" : "z_with", hofa_test::figure(steady));
    ::testing::Test::RecordProperty(o == 0 ? "x_without" : "z_without", hofa_test::figure(sag));
    EXPECT_LE(steady, 1e-6) << o;
    EXPECT_GE(sag, 1e-2) << o;  // centimetres
  }
}

// Anti-windup by conditional integration: over a hold whose input was at a limit the integrals
// keep their values. The climb of the integral spec with the thrust limited to 17.5 N (hover
// takes 16.2 N of the plant's 10% heavier frame) saturates; the fused loop's inputs are, to the
// bit, those of the controller given integrals kept by hand with that rule, and not those of
// integrals that wind up.
TEST(IntegralAction, IntegralsHoldWhileTheInputIsAtALimit) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor_integral());
  hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  settings.input_lower = Eigen::Vector2d(0, -1);
  settings.input_upper = Eigen::Vector2d(17.5, 1);
  hofa::ExactController controller(law, settings);
  hofa::SimulationOptions options;
  options.duration = 10;
  options.effects.plant_parameters = settings.parameters;
  options.effects.plant_parameters[planar_quadrotor_integral::index::PARAMETER_M] *= 1.1;
  const hofa::Trajectory run = hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(law.state_size()), options);
  ASSERT_FALSE(run.divergence.has_value());
  ASSERT_GE(run.saturated_samples[0], 100);  // the climb is at the thrust limit

  const int jets = law.c().reference_jet_count;
  const Eigen::Map<const Eigen::MatrixXd> C(law.c().output_map, law.outputs(), law.coordinates());
  for (const bool hold : {true, false}) {
    hofa::ExactController by_hand(law, settings);
    Eigen::Vector2d xi = Eigen::Vector2d::Zero(), last_error = Eigen::Vector2d::Zero(), u;
    bool limited = false;
    long differing = 0;
    double before = 0;
    for (Eigen::Index k = 0; k < run.state.rows(); ++k) {
      const double t = run.time[static_cast<std::size_t>(k)];
      const Eigen::VectorXd state = run.state.row(k).transpose();
      Eigen::MatrixXd r = law.reference_jets(t);
      const Eigen::Vector2d error = C * state.head(law.coordinates()) - r.col(0);
      if (k > 0 && !(hold && limited)) xi += (last_error + error) * (0.5 * (t - before));
      last_error = error, before = t;
      r.col(jets) = xi;
      by_hand.input(t, state, r, true, u);
      limited = false;
      for (int i = 0; i < 2; ++i) {
        limited = limited || u[i] <= settings.input_lower[i] || u[i] >= settings.input_upper[i];
        u[i] = std::min(std::max(u[i], settings.input_lower[i]), settings.input_upper[i]);
        differing += u[i] != run.input(k, i);
      }
    }
    std::printf("integrals %s: %ld inputs differ from the loop's\n", hold ? "held at the limits" : "winding up", differing);
    if (hold) {
      EXPECT_EQ(differing, 0);
    } else {
      EXPECT_GT(differing, 100);
    }
  }
  double overshoot = 0;  // z beyond its held 0.5 m
  for (Eigen::Index k = 0; k < run.state.rows(); ++k) overshoot = std::max(overshoot, run.output(k, 1) - kHeldZ);
  RecordProperty("z_overshoot", hofa_test::figure(overshoot));
  std::printf("z overshoot %.3g m with anti-windup\n", overshoot);
}

// The paper form differences alpha at past instants: sampled, each its own integrals; the
// continuous loop keeps none of the past, so that run is refused.
TEST(IntegralAction, ThePaperFormRunsSampled) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor_integral());
  const hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  hofa::PaperFormController paper(law, settings, 1e-3);
  hofa::SimulationOptions options;
  options.duration = 1;
  options.continuous = true;
  try {
    (void)hofa::simulate(law, paper, settings, Eigen::VectorXd::Zero(law.state_size()), options);
    ADD_FAILURE() << "no refusal";
  } catch (const hofa::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "error: simulate: the paper form runs sampled with integral action (its differences need past integrals)");
  }
  options.continuous = false;
  const hofa::Trajectory sampled = hofa::simulate(law, paper, settings, Eigen::VectorXd::Zero(law.state_size()), options);
  EXPECT_FALSE(sampled.divergence.has_value());
}
