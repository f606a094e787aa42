// The runtime: integrators on known solutions, the linear closed loop on its closed-form step
// response, and the headline figure: the nonlinear closed loop of the generated seed law
// is the assigned linear one. The laws are compiled in (no GiNaC, no compiler at run time).

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/guard.h>
#include <hofa/linear_closed_loop.h>
#include <hofa/sampled_loop.h>
#include <hofa/simulation.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest-spi.h>

#include "generated_laws.h"
#include "test_util.h"

namespace {

hofa::LoopSettings defaults(const hofa::Law& law) { return {law.default_parameters(), law.default_gains(), 1e-2}; }

Eigen::VectorXd zero_state(const hofa::Law& law) { return Eigen::VectorXd::Zero(law.state_size()); }

double rk4_error(double h) {
  const hofa::Rhs decay = [](double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) { dy = -y; };
  Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
  const int steps = static_cast<int>(std::lround(1.0 / h));
  for (int i = 0; i < steps; ++i) y = hofa::rk4_step(decay, i * h, y, h);
  return std::abs(y[0] - std::exp(-1.0));
}

}  // namespace

// Remark 3's guard (hofa/guard.h, embedded in every generated header): a divisor at least the
// margin passes, a smaller one is clipped to the margin with its sign and counted; a zero of
// either sign and NaN clip to +margin (the sign of a zero depends on the order of a sum).
TEST(Guard, ClipsSmallDivisorsWithTheirSignAndCountsEachClip) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int clips = 0;
  EXPECT_EQ(hofa::detail::guard(0.5, 0.01, &clips), 0.5);
  EXPECT_EQ(hofa::detail::guard(-0.01, 0.01, &clips), -0.01);
  EXPECT_EQ(clips, 0);
  EXPECT_EQ(hofa::detail::guard(0.001, 0.01, &clips), 0.01);
  EXPECT_EQ(hofa::detail::guard(-0.001, 0.01, &clips), -0.01);
  EXPECT_EQ(hofa::detail::guard(0.0, 0.01, &clips), 0.01);
  EXPECT_EQ(hofa::detail::guard(-0.0, 0.01, &clips), 0.01);
  EXPECT_EQ(hofa::detail::guard(nan, 0.01, &clips), 0.01);
  EXPECT_EQ(hofa::detail::guard(-nan, 0.01, &clips), 0.01);
  EXPECT_EQ(clips, 6);
  EXPECT_EQ(hofa::detail::guard(0.0, 0.01, nullptr), 0.01);  // counting is optional
}

TEST(Guard, FiniteOrZeroReplacesEachNonFiniteEntryAndCountsIt) {
  Eigen::Vector4d v(1.0, std::numeric_limits<double>::infinity(), -2.0, std::numeric_limits<double>::quiet_NaN());
  int count = 0;
  hofa::detail::finite_or_zero(v, &count);
  EXPECT_EQ(v, Eigen::Vector4d(1.0, 0.0, -2.0, 0.0));
  EXPECT_EQ(count, 2);
  hofa::detail::finite_or_zero(v, &count);  // finite now: untouched, not counted
  EXPECT_EQ(count, 2);
}

// The tests' own net (test_util.h): a NaN fails every check it enters, and a figure outside its
// bounds fails on either side.
TEST(TestNet, ANaNFailsEveryCheckItEntersAndABoundHoldsBothWays) {
  EXPECT_TRUE(std::isnan(hofa_test::larger(0.0, NAN)));  // std::max(0.0, NAN) is 0
  EXPECT_TRUE(std::isnan(hofa_test::larger(NAN, 1.0)));
  EXPECT_EQ(hofa_test::larger(1.0, 2.0), 2.0);
  EXPECT_NONFATAL_FAILURE(EXPECT_NEAR_FIGURE(NAN, 1.0, 0.1), "the figure 1");
  EXPECT_NONFATAL_FAILURE(EXPECT_NEAR_FIGURE(1.2, 1.0, 0.1), "the figure 1");
  EXPECT_NONFATAL_FAILURE(EXPECT_NEAR_FIGURE(0.8, 1.0, 0.1), "the figure 1");
  EXPECT_NONFATAL_FAILURE(
      {
        hofa_test::Comparison gap;
        gap.absolute(1.0, 0.9, 0);
        gap.absolute(NAN, 0.0, 1);
        gap.expect_within(0.0, 1.0, "gap");
      },
      "gap: 1 non-finite values, the first at point 1");
  EXPECT_NONFATAL_FAILURE(
      {
        hofa_test::Comparison gap;
        gap.absolute(1.0, 0.99, 0);
        gap.expect_within(0.05, 1.0, "gap");
      },
      "bounds [0.05, 1]");
}

// The run's metrics on seven samples written by hand (t = 0..6 s, so the steady state is t >= 3:
// the last four), errors e = y - r of 1, -2, 2, 3, -4, 0, 1 and the linear loop 1 off at t = 3:
// rms = sqrt(35 / 7), steady rms = sqrt(26 / 4), the largest |e| 4, the deviation 1.
TEST(OutputMetrics, AreTheFormulasOnASmallRunComputedByHand) {
  hofa::Trajectory run;
  run.time = {0, 1, 2, 3, 4, 5, 6};
  run.reference = Eigen::MatrixXd::Constant(7, 1, 10);
  run.output.resize(7, 1);
  run.output << 11, 8, 12, 13, 6, 10, 11;
  run.linear_output = run.output;
  run.linear_output(3, 0) = 12;
  const auto metrics = hofa::output_metrics(run);
  ASSERT_EQ(metrics.size(), 1u);
  EXPECT_DOUBLE_EQ(metrics[0].rms_error, std::sqrt(35.0 / 7));
  EXPECT_DOUBLE_EQ(metrics[0].steady_rms_error, std::sqrt(26.0 / 4));
  EXPECT_EQ(metrics[0].max_error, 4);
  EXPECT_EQ(metrics[0].max_deviation_from_linear, 1);
  run.linear_output(1, 0) = NAN;  // a NaN is not dropped from the maximum it enters
  EXPECT_TRUE(std::isnan(hofa::output_metrics(run)[0].max_deviation_from_linear));
  EXPECT_EQ(hofa::output_metrics(run)[0].max_error, 4);
}

// The range test of u_z1 (the saturated law holds u_z1 where it is outside its range): outside
// on either side, and for NaN; inside at the bounds themselves.
TEST(Uz1Range, OutsideIsEitherSideOfTheRangeAndNaN) {
  const double lower[2] = {0, -1}, upper[2] = {15.68, 1};
  EXPECT_FALSE(hofa::detail::outside(Eigen::Vector2d(1, 0), lower, upper));
  EXPECT_FALSE(hofa::detail::outside(Eigen::Vector2d(0, -1), lower, upper));
  EXPECT_FALSE(hofa::detail::outside(Eigen::Vector2d(15.68, 1), lower, upper));
  EXPECT_TRUE(hofa::detail::outside(Eigen::Vector2d(-1e-9, 0), lower, upper));
  EXPECT_TRUE(hofa::detail::outside(Eigen::Vector2d(15.69, 0), lower, upper));
  EXPECT_TRUE(hofa::detail::outside(Eigen::Vector2d(1, 1.5), lower, upper));
  EXPECT_TRUE(hofa::detail::outside(Eigen::Vector2d(1, NAN), lower, upper));
}

TEST(Rk4, ErrorFallsSixteenfoldWhenTheStepHalves) {
  const double ratio = rk4_error(0.1) / rk4_error(0.05);
  EXPECT_GT(ratio, 15.0);
  EXPECT_LT(ratio, 17.0);
}

TEST(DormandPrince, MeetsItsToleranceOnTheHarmonicOscillator) {
  const hofa::Rhs oscillator = [](double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
    dy.resize(2);
    dy << y[1], -y[0];
  };
  for (double tolerance : {1e-6, 1e-9, 1e-12}) {
    hofa::DormandPrince integrator({tolerance, tolerance});
    Eigen::VectorXd y(2);
    y << 1, 0;
    std::vector<double> times;
    for (int i = 0; i <= 100; ++i) times.push_back(0.1 * i);
    hofa_test::Comparison compare;
    long point = 0;
    integrator.integrate(oscillator, 0, 10, y, times, [&](double t, const Eigen::VectorXd& yt) {
      compare.absolute(yt[0], std::cos(t), point);
      compare.absolute(yt[1], -std::sin(t), point++);
    });
    // Local tolerance per step; over ~a period and a half the global error stays within 100x.
    compare.expect_at_most(100 * tolerance, "max_error_rtol_" + hofa_test::figure(tolerance));
    EXPECT_LT(std::abs(y[0] - std::cos(10.0)), 100 * tolerance);
  }
}

// The step control's exponent is the method's: where the error estimate is exactly C h^5 at a
// constant scale (y' = 5 t^4, the embedded 4th-order pair exact to degree 3; an absolute tolerance
// alone), h_next = 0.9 h (C h^5 / tol)^(-1/5) is the same step whatever h was, so once the growth
// (at most 5x a step) stops, every step is that one until the last, cut to end at t1. Another
// exponent (1/4, 1/6) settles only geometrically, its steps differing by percents.
TEST(DormandPrince, ItsStepSettlesInOneStepWhereTheErrorIsFifthOrder) {
  const hofa::Rhs quartic = [](double t, const Eigen::VectorXd&, Eigen::VectorXd& dy) {
    dy.resize(1);
    dy[0] = 5 * t * t * t * t;
  };
  std::vector<double> times;
  hofa::DormandPrince integrator({0, 1e-10});
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  integrator.integrate(quartic, 0, 1, y, {}, {}, [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&) {
    times.push_back(t);
  });
  std::vector<double> steps;
  for (std::size_t i = 1; i + 1 < times.size(); ++i) steps.push_back(times[i] - times[i - 1]);  // the last cut
  std::size_t settled = 1;
  while (settled < steps.size() && std::abs(steps[settled] / (5 * steps[settled - 1]) - 1) < 1e-12) ++settled;  // growth
  ASSERT_GE(steps.size(), settled + 8) << "too few steps after the growth to see the control settle";
  double spread = 0;
  for (std::size_t i = settled + 1; i < steps.size(); ++i) {
    spread = hofa_test::larger(spread, std::abs(steps[i] / steps[settled] - 1));
  }
  EXPECT_LE(spread, 1e-6) << steps.size() - settled << " steps after the growth, from h = " << steps[settled];
  EXPECT_EQ(integrator.statistics().rejected, 0);
  EXPECT_NEAR(y[0], 1.0, 1e-9);
  std::printf("y' = 5 t^4 at tolerance 1e-10: %zu settled steps of %.6g, spread %.1e\n", steps.size() - settled,
              steps[settled], spread);
}

TEST(DormandPrince, FailsWithTheTimeOfABlowUpInsteadOfHanging) {
  const hofa::Rhs blow_up = [](double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) { dy = y.cwiseProduct(y); };
  hofa::DormandPrince integrator;
  Eigen::VectorXd y = Eigen::VectorXd::Ones(1);  // y = 1 / (1 - t)
  try {
    integrator.integrate(blow_up, 0, 2, y, {}, {});
    FAIL() << "no error";
  } catch (const hofa::Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("error: integration failed at t = 0.99", 0), 0u) << what;
  }
}

TEST(LinearClosedLoop, MatchesTheClosedFormStepResponse) {
  // y'' + 16 y' + 64 y = 64 r, r = 1: y = 1 - exp(-8t) (1 + 8t).
  Eigen::VectorXd gains(3);
  gains << 64, 16, 64;
  const hofa::LinearClosedLoop loop({2}, {1}, gains);
  const Eigen::MatrixXd step = Eigen::MatrixXd::Ones(1, 1);
  const hofa::Rhs rhs = [&](double, const Eigen::VectorXd& w, Eigen::VectorXd& dw) {
    dw.resize(2);
    loop.derivative(step, w, dw);
  };
  hofa::DormandPrince integrator({1e-12, 1e-14});
  Eigen::VectorXd w = Eigen::VectorXd::Zero(2);
  hofa_test::Comparison compare;
  long point = 0;
  std::vector<double> times;
  for (int i = 0; i <= 200; ++i) times.push_back(0.01 * i);
  integrator.integrate(rhs, 0, 2, w, times, [&](double t, const Eigen::VectorXd& wt) {
    compare.absolute(loop.outputs(wt)[0], 1 - std::exp(-8 * t) * (1 + 8 * t), point++);
  });
  compare.expect_at_most(1e-12, "max_error");
}

// The sampled step (exact discretization, v cubic through t - 2h .. t + h) against the
// continuous loop integrated by Dormand-Prince at tight tolerances, v = 64 sin(3t).
TEST(LinearClosedLoop, SampledStepMatchesTheContinuousLoop) {
  Eigen::VectorXd gains(3);
  gains << 64, 16, 64;
  hofa::LinearClosedLoop loop({2}, {1}, gains);
  const double h = 1e-3;
  loop.discretize(h);
  const auto reference = [](double t) { return Eigen::MatrixXd::Constant(1, 1, std::sin(3 * t)); };
  const hofa::Rhs rhs = [&](double t, const Eigen::VectorXd& w, Eigen::VectorXd& dw) {
    dw.resize(2);
    loop.derivative(reference(t), w, dw);
  };
  std::vector<double> times;
  for (int i = 0; i <= 2000; ++i) times.push_back(i * h);
  std::vector<double> continuous;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(2);
  hofa::DormandPrince({1e-13, 1e-15}).integrate(rhs, 0, 2, w, times, [&](double, const Eigen::VectorXd& wt) {
    continuous.push_back(loop.outputs(wt)[0]);
  });
  Eigen::MatrixXd v_history(1, 4);
  for (int i = 0; i < 3; ++i) loop.inputs(reference((i - 2) * h), &v_history(0, i));
  w.setZero();
  hofa_test::Comparison compare;
  for (int k = 0; k < 2000; ++k) {
    loop.inputs(reference((k + 1) * h), &v_history(0, 3));
    Eigen::VectorXd next(2);
    loop.step(v_history, w, next);
    w = next;
    compare.absolute(loop.outputs(w)[0], continuous[k + 1], k);
    for (int i = 0; i < 3; ++i) v_history(0, i) = v_history(0, i + 1);
  }
  compare.expect_at_most(1e-11, "max_difference");
}

// Aggressive scenario (x_ref = 2 sin 2t, transfer 1) at 1 kHz: the exact law's steady RMS
// error is at most 0.1% of the cascaded PID's, whose hover linearization has the same poles.
TEST(ClosedLoop, AggressiveScenarioBeatsThePidBaselineThousandfold) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor_aggressive());
  hofa::SimulationOptions options;
  hofa::ExactController hofa_law(law, defaults(law));
  hofa::PidController pid(law, defaults(law));
  const auto exact = hofa::output_metrics(hofa::simulate(law, hofa_law, defaults(law), zero_state(law), options));
  const auto baseline = hofa::output_metrics(hofa::simulate(law, pid, defaults(law), zero_state(law), options));
  hofa_test::Comparison ratio;  // figure 1.7e-4 (docs/seed_experiment.md), bound within 10x of it
  ratio.difference(exact[0].steady_rms_error / baseline[0].steady_rms_error, exact[0].steady_rms_error,
                   baseline[0].steady_rms_error, 0);
  ratio.expect_at_most(1e-3, "steady_rms_ratio");
}

// The PID's gains reproduce the HOFA poles at hover: for small motions the two loops agree.
TEST(PidBaseline, LinearizationAtHoverHasTheHofaClosedLoop) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  hofa::LoopSettings settings = defaults(law);
  // No references: hover, and a small initial offset of x decays.
  settings.gains[4] = settings.gains[5] = settings.gains[6] = settings.gains[9] = settings.gains[10] = 0;
  hofa::ExactController hofa_law(law, settings);
  hofa::PidController pid(law, settings);
  Eigen::VectorXd x0 = zero_state(law);
  x0[0] = 1e-4;
  hofa::SimulationOptions options;
  options.duration = 3;
  options.continuous = true;
  const auto a = hofa::simulate(law, hofa_law, settings, x0, options);
  const auto b = hofa::simulate(law, pid, settings, x0, options);
  hofa_test::Comparison compare;
  for (std::size_t i = 0; i < a.time.size(); ++i) compare.absolute(b.output(i, 0), a.output(i, 0), static_cast<long>(i));
  compare.expect_at_most(1e-12, "max_difference");  // second order in the amplitude 1e-4, and more
}

TEST(PaperForm, FollowsTheExactLawClosely) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  hofa::PaperFormController paper(law, defaults(law), 1e-3);
  hofa::SimulationOptions options;
  options.continuous = true;
  options.duration = 10;
  const auto m = hofa::output_metrics(hofa::simulate(law, paper, defaults(law), zero_state(law), options));
  // Backward differences of u1 (step 1 ms): O(h) from the exact loop, never exact. Figure 5.8e-5 over 10 s.
  std::printf("paper form max deviation from linear %.4g\n", m[0].max_deviation_from_linear);
  RecordProperty("max_deviation_from_linear", hofa_test::figure(m[0].max_deviation_from_linear));
  EXPECT_LT(m[0].max_deviation_from_linear, 1e-4);
  EXPECT_GT(m[0].max_deviation_from_linear, 3e-5);
}

namespace {
class Runaway : public hofa::Controller {
 public:
  std::string name() const override { return "runaway"; }
  void input(double, const Eigen::VectorXd&, const Eigen::MatrixXd&, bool, Eigen::Ref<Eigen::VectorXd> u) override {
    u.setConstant(1e8);
  }
};
}  // namespace

// A run that diverges is a result: the trajectory up to the last finite instant, the time and the
// state where it left the bound, and the guarded divisor nearest zero there, by name.
TEST(ClosedLoop, DivergenceIsAResultWithTheTimeTheStateAndTheSmallestDivisor) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  Runaway runaway;
  const hofa::Trajectory run = hofa::simulate(law, runaway, defaults(law), zero_state(law), {});
  ASSERT_TRUE(run.divergence.has_value());
  const hofa::Divergence& d = *run.divergence;
  EXPECT_EQ(d.message.rfind("the simulation diverged at t = ", 0), 0u) << d.message;
  EXPECT_NE(d.message.find("theta' = "), std::string::npos) << d.message;
  // The rows before it, all finite; the divergence one sample after the last.
  ASSERT_GT(run.time.size(), 1u);
  EXPECT_LT(run.time.size(), 10001u);
  EXPECT_DOUBLE_EQ(d.time, run.time.back() + 1e-3);
  EXPECT_TRUE(run.state.allFinite() && run.input.allFinite() && run.output.allFinite());
  EXPECT_EQ(run.state.rows(), static_cast<Eigen::Index>(run.time.size()));
  // The smallest |measure| at the last row, recomputed.
  const hofa_law_v1& c = law.c();
  const Eigen::VectorXd last = run.state.bottomRows(1).transpose();
  const Eigen::MatrixXd r = law.reference_jets(run.time.back());
  Eigen::VectorXd measures(c.singularities);
  c.singularity_measures(last.data(), r.data(), law.default_parameters().data(), law.default_gains().data(), 1e-2,
                         measures.data());
  Eigen::Index smallest = 0;
  (void)measures.cwiseAbs().minCoeff(&smallest);
  EXPECT_EQ(d.smallest_divisor, c.singularity_names[smallest]);
  EXPECT_EQ(d.divisor_value, measures[smallest]);
}

namespace {

// The law without its fused loop: hofa::simulate then runs sample by sample.
hofa_law_v1 unfused(hofa_law_v1 law) {
  law.sampled_run = nullptr;
  return law;
}

}  // namespace

// A hold too slow for the design (5 Hz) makes the loop diverge: the fused loop stops where the
// sample-by-sample one does, with the same record.
TEST(ClosedLoop, FusedSampledLoopDivergesWithTheSameRecord) {
  const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  std::vector<hofa::Trajectory> runs;
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &plain}) {
    const hofa::Law law(*c);
    hofa::ExactController controller(law, defaults(law));
    hofa::SimulationOptions options;
    options.rate = 5;
    options.duration = 60;
    runs.push_back(hofa::simulate(law, controller, defaults(law), zero_state(law), options));
  }
  ASSERT_TRUE(runs[0].divergence && runs[1].divergence);
  EXPECT_EQ(runs[0].divergence->message.rfind("the simulation diverged at t = ", 0), 0u) << runs[0].divergence->message;
  EXPECT_EQ(runs[0].divergence->message, runs[1].divergence->message);
  EXPECT_EQ(runs[0].divergence->smallest_divisor, runs[1].divergence->smallest_divisor);
  EXPECT_EQ(runs[0].state, runs[1].state);
  EXPECT_EQ(runs[0].input, runs[1].input);
}
