// Every shipped model in closed loop, compiled in: the nonlinear loop under the generated exact
// law against the linear loop the spec assigned. Continuous: the deviation is round-off, each
// output bounded within 100x of its measured figure. Sampled: the fused `sampled_run` of the
// header is the runtime's sample-by-sample loop, and the deviation is the zero-order hold's,
// first order in the period (halving h halves it).

#include <hofa/controllers.h>
#include <hofa/integrators.h>
#include <hofa/simulation.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "generated_laws.h"
#include "test_util.h"

namespace {

struct ShippedModel {
  const hofa_law_v1& law;
  std::vector<double> continuous_bounds;  // per output: 100x the figure measured, at most 1e-12
  double sampled_deviation;  // the largest output's deviation from its linear loop at 1 kHz, measured
};

// Figures measured on the development machine (10 s, Dormand-Prince 5(4), rtol 1e-12), in the
// comments; the bounds are 100x those, capped at 1e-12.
const std::vector<ShippedModel>& shipped() {
  static const std::vector<ShippedModel> models = {
      {hofa_test::laws::planar_quadrotor(), {3e-13, 1e-14}, 1.934e-4},             // x 3.6e-15, z 1.1e-16
      {hofa_test::laws::planar_quadrotor_aggressive(), {1e-12, 1e-14}, 1.733e-3},  // x 5.9e-14, z 1.1e-16
      {hofa_test::laws::planar_quadrotor_rotors(), {3e-13, 8e-15}, 1.934e-4},      // x 3.3e-15, z 8.3e-17
      {hofa_test::laws::planar_quadrotor_forces(), {3e-13, 1e-14}, 1.934e-4},      // x 3.5e-15, z 1.1e-16
      {hofa_test::laws::quadrotor_6dof(), {1e-13, 1e-13, 1e-14, 2e-17}, 2.166e-4}, // x 1.6e-15, y 1.2e-15, z 1.1e-16, psi 2.2e-19
      {hofa_test::laws::two_link_arm(), {1e-14, 1e-14}, 2.775e-4},                 // q1 1.1e-16, q2 1.1e-16
      {hofa_test::laws::flexible_joint(), {6e-13}, 2.563e-3},                      // q1 6.6e-15
      {hofa_test::laws::bicopter_mission(), {4e-13, 3e-14}, 7.388e-4},             // its mission: x 3.6e-15, z 2.2e-16
      {hofa_test::laws::quadrotor_6dof_mission(), {6e-13, 1e-12, 5e-14, 6e-15}, 1.245e-4},  // x 5.3e-15, y 1.3e-14, z 4.4e-16, psi 5.6e-17
      {hofa_test::laws::planar_quadrotor_integral(), {1e-12, 1e-12}, 1.585e-4},   // integral action: x 4.7e-14, z 2.2e-14
  };
  return models;
}

hofa::LoopSettings defaults(const hofa::Law& law) { return {law.default_parameters(), law.default_gains(), 1e-2}; }

hofa::Trajectory run(const hofa_law_v1& c, bool continuous, double rate, double duration = 10) {
  const hofa::Law law(c);
  hofa::ExactController controller(law, defaults(law));
  hofa::SimulationOptions options;
  options.duration = duration;
  options.continuous = continuous;
  options.rate = rate;
  return hofa::simulate(law, controller, defaults(law), Eigen::VectorXd::Zero(law.state_size()), options);
}

// The law without its fused loop: hofa::simulate then runs sample by sample.
hofa_law_v1 unfused(hofa_law_v1 law) {
  law.sampled_run = nullptr;
  return law;
}

}  // namespace

TEST(ClosedLoops, EveryModelFollowsItsLinearLoopContinuously) {
  for (const ShippedModel& model : shipped()) {
    const hofa::Trajectory trajectory = run(model.law, true, 1000);
    const auto metrics = hofa::output_metrics(trajectory);
    ASSERT_EQ(metrics.size(), model.continuous_bounds.size()) << model.law.model;
    for (std::size_t o = 0; o < metrics.size(); ++o) {
      hofa_test::Comparison deviation;
      deviation.difference(metrics[o].max_deviation_from_linear, 0, 0, static_cast<long>(o));
      deviation.expect_at_most(model.continuous_bounds[o],
                               std::string(model.law.model) + "_" + model.law.output_names[o] + "_max_deviation_from_linear");
    }
    EXPECT_EQ(trajectory.guard_activations, 0) << model.law.model;
  }
}

// The fused loop is the runtime's loop over the same law functions: the same trajectory, entry
// by entry (the same arithmetic in another order: round-off apart).
TEST(ClosedLoops, EveryFusedSampledRunIsTheSampleBySampleLoop) {
  for (const ShippedModel& model : shipped()) {
    ASSERT_NE(model.law.sampled_run, nullptr) << model.law.model;
    const hofa::Trajectory fused = run(model.law, false, 1000, 3);
    const hofa::Trajectory plain = run(unfused(model.law), false, 1000, 3);
    ASSERT_EQ(fused.time, plain.time) << model.law.model;
    hofa_test::Comparison compare;
    for (const auto& [a, b] : {std::pair{&fused.state, &plain.state}, {&fused.input, &plain.input},
                               {&fused.output, &plain.output}, {&fused.linear_output, &plain.linear_output}}) {
      ASSERT_EQ(a->size(), b->size()) << model.law.model;
      for (Eigen::Index i = 0; i < a->size(); ++i) compare.relative(a->data()[i], b->data()[i], static_cast<long>(i));
    }
    compare.expect_at_most(1e-12, std::string(model.law.model) + "_fused_vs_sample_by_sample");
    EXPECT_EQ(fused.reference, plain.reference) << model.law.model;
    EXPECT_EQ(fused.guard_activations, plain.guard_activations) << model.law.model;
  }
}

// The envelope ends a run at the first sample outside it, in the fused sampled_run as in the
// sample-by-sample loop (the same sample and entry, its value round-off apart), and in the
// continuous loop within the sample before: the seed's pitch within +-0.2 rad, passed at t = 0.225 s.
TEST(ClosedLoops, EveryLoopLeavesTheEnvelopeWhereTheOthersDo) {
  const auto left = [](const hofa_law_v1& c, bool continuous) {
    const hofa::Law law(c);
    hofa::ExactController controller(law, defaults(law));
    hofa::SimulationOptions options;
    options.duration = 1;
    options.continuous = continuous;
    const double inf = std::numeric_limits<double>::infinity();
    options.effects.envelope_lower = Eigen::VectorXd::Constant(law.state_size(), -inf);
    options.effects.envelope_upper = Eigen::VectorXd::Constant(law.state_size(), inf);
    options.effects.envelope_lower[2] = -0.2;  // theta
    options.effects.envelope_upper[2] = 0.2;
    return hofa::simulate(law, controller, defaults(law), Eigen::VectorXd::Zero(law.state_size()), options);
  };
  const hofa::Trajectory fused = left(hofa_test::laws::planar_quadrotor(), false);
  const hofa::Trajectory plain = left(unfused(hofa_test::laws::planar_quadrotor()), false);
  const hofa::Trajectory continuous = left(hofa_test::laws::planar_quadrotor(), true);
  for (const hofa::Trajectory* run : {&fused, &plain, &continuous}) {
    ASSERT_TRUE(run->divergence.has_value());
    EXPECT_EQ(run->divergence->envelope_entry, "theta");
    EXPECT_TRUE(run->divergence->smallest_divisor.empty());  // nothing diverged
    EXPECT_GE(run->divergence->envelope_value, 0.2);
    EXPECT_LT(run->divergence->envelope_value, 0.2005);
  }
  EXPECT_EQ(fused.divergence->time, 0.225);
  EXPECT_EQ(plain.divergence->time, fused.divergence->time);
  EXPECT_EQ(fused.time.size(), 225u);  // the rows before it
  EXPECT_EQ(plain.time.size(), 225u);
  EXPECT_NEAR(plain.divergence->envelope_value, fused.divergence->envelope_value, 1e-13);
  EXPECT_EQ(fused.divergence->message, "left the envelope at t = 0.225: theta = 0.200422 (envelope [-0.2, 0.2])");
  EXPECT_EQ(plain.divergence->message, fused.divergence->message);
  EXPECT_GT(continuous.divergence->time, 0.224);
  EXPECT_LE(continuous.divergence->time, 0.225);
  // Without the envelope the run goes on: 0.2 rad is no bound of the loop's.
  EXPECT_FALSE(run(hofa_test::laws::planar_quadrotor(), false, 1000, 1).divergence.has_value());
}

// The zero-order hold alone accounts for the sampled deviation: it is O(h), halving the period
// halves it (within 10%) from 250 Hz to 500 Hz to 1 kHz, where it is the size measured (within
// 10%: the seed's 1.9e-4 and the aggressive model's 1.7e-3 are docs/seed_experiment.md's 2e-4 and 2e-3).
TEST(ClosedLoops, SampledDeviationIsFirstOrderInThePeriod) {
  for (const ShippedModel& model : shipped()) {
    double previous = 0;
    for (const double rate : {250.0, 500.0, 1000.0}) {
      double worst = 0;
      for (const auto& m : hofa::output_metrics(run(model.law, false, rate))) {
        ASSERT_TRUE(std::isfinite(m.max_deviation_from_linear)) << model.law.model;
        worst = std::max(worst, m.max_deviation_from_linear);
      }
      std::printf("%s at %g Hz: max deviation from linear %.4g\n", model.law.model, rate, worst);
      ::testing::Test::RecordProperty(std::string(model.law.model) + "_deviation_" + hofa_test::figure(rate) + "_Hz",
                                      hofa_test::figure(worst));
      if (previous > 0) {
        EXPECT_NEAR(previous / worst, 2.0, 0.2) << model.law.model << " from " << rate / 2 << " to " << rate << " Hz";
      }
      previous = worst;
    }
    EXPECT_NEAR_FIGURE(previous, model.sampled_deviation, 0.1) << model.law.model << " at 1 kHz";
  }
}

// Between samples the plant is integrated as the continuous system it is. At 20 Hz, each hold
// of the sampled run is its input, held, integrated from the same state by the adaptive
// integrator (Dormand-Prince, rtol 1e-12), to 1e-8 for every model; and the whole run replayed
// from its start, hold after hold, to 1e-8 (docs/design.md §2 "The sampled loop"), but for the
// two-link arm, whose sampled loop at 20 Hz amplifies a difference by about 3e4 in 3 s (2.5e-9
// a hold, 7e-5 at the end): its replay measures that sensitivity, not the integration.
TEST(ClosedLoops, SampledPlantIsTheContinuousPlantUnderTheHeldInputs) {
  for (const ShippedModel& model : shipped()) {
    const hofa::Law law(model.law);
    const hofa::LoopSettings settings = defaults(law);
    const hofa::Trajectory sampled = run(model.law, false, 20, 3);
    ASSERT_EQ(sampled.time.size(), 61u) << model.law.model;
    hofa::AdaptiveOptions tight;
    tight.relative_tolerance = 1e-12;
    tight.absolute_tolerance = 1e-14;
    Eigen::VectorXd replayed = sampled.state.row(0).transpose(), u(law.inputs());
    hofa_test::Comparison per_hold, from_start;
    for (Eigen::Index k = 0; k + 1 < sampled.state.rows(); ++k) {
      u = sampled.input.row(k).transpose();
      const hofa::Rhs held = [&](double, const Eigen::VectorXd& state, Eigen::VectorXd& derivative) {
        derivative.resize(state.size());
        model.law.plant(state.data(), u.data(), settings.parameters.data(), derivative.data());
      };
      Eigen::VectorXd hold = sampled.state.row(k).transpose();
      hofa::DormandPrince(tight).integrate(held, sampled.time[k], sampled.time[k + 1], hold, {}, {});
      hofa::DormandPrince(tight).integrate(held, sampled.time[k], sampled.time[k + 1], replayed, {}, {});
      for (Eigen::Index i = 0; i < hold.size(); ++i) {
        per_hold.relative(sampled.state(k + 1, i), hold[i], k);
        from_start.relative(sampled.state(k + 1, i), replayed[i], k);
      }
    }
    const std::string name = model.law.model;
    per_hold.expect_at_most(1e-8, name + "_each_hold_at_20_Hz");
    if (name != "two_link_arm") {
      from_start.expect_at_most(1e-8, name + "_replayed_from_the_start_at_20_Hz");
    } else {
      std::printf("%s replayed from the start at 20 Hz: %.3g (the loop's sensitivity)\n", name.c_str(), from_start.worst());
    }
  }
}

// Every emitted function of every model, through the plain-C view, at random points (states,
// references, parameters jittered, gains, u_z1 jets): every number it returns is finite. A law
// guards its divisors and replaces a non-finite result (Remark 3), so a NaN anywhere is a bug.
TEST(ClosedLoops, EveryEmittedFunctionIsFiniteAtRandomPoints) {
  hofa_test::RandomPoints random;
  for (const ShippedModel& model : shipped()) {
    const hofa_law_v1& c = model.law;
    const std::string name = c.model;
    std::vector<double> state(c.state_size), reference(c.outputs * hofa::Law(c).reference_columns()), parameters(c.parameters),
        gains(c.gains), input(c.inputs), derivative(c.state_size), uz1(c.uz1), uz1_jets(c.uz1 * (c.order + 1)),
        uz2(c.uz2), jets(c.output_jet_count), measures(c.singularities);
    long non_finite = 0, evaluations = 0;
    const auto check = [&](const std::vector<double>& values) {
      for (double v : values) non_finite += std::isfinite(v) ? 0 : 1;
      ++evaluations;
    };
    for (int i = 0; i < 1000; ++i) {
      for (double& s : state) s = random.uniform(-1, 1);
      for (double& r : reference) r = random.uniform(-1, 1);
      for (int p = 0; p < c.parameters; ++p) parameters[p] = c.default_parameters[p] * random.uniform(0.5, 1.5);
      for (int k = 0; k < c.gains; ++k) gains[k] = c.default_gains[k] * random.uniform(0.5, 1.5);
      for (double& u : uz1_jets) u = random.uniform(1, 20);
      for (double& u : input) u = random.uniform(-10, 10);
      c.plant(state.data(), input.data(), parameters.data(), derivative.data());
      check(derivative);
      c.exact_law(state.data(), reference.data(), parameters.data(), gains.data(), 1e-2, input.data());
      check(input);
      if (c.leftover_law) {
        c.leftover_law(state.data(), reference.data(), parameters.data(), gains.data(), 1e-2, uz1.data());
        check(uz1);
      }
      if (c.paper_law) {
        c.paper_law(state.data(), uz1_jets.data(), reference.data(), parameters.data(), gains.data(), 1e-2, uz2.data());
        check(uz2);
      }
      c.reference_jets(random.uniform(0, 10), reference.data());
      check(reference);
      c.output_jets(state.data(), reference.data(), parameters.data(), gains.data(), 1e-2, jets.data());
      check(jets);
      c.singularity_measures(state.data(), reference.data(), parameters.data(), gains.data(), 1e-2, measures.data());
      check(measures);
    }
    std::printf("%s: %ld evaluations, %ld non-finite numbers\n", name.c_str(), evaluations, non_finite);
    EXPECT_EQ(non_finite, 0) << name;
  }
}
