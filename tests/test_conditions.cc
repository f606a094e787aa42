// The real conditions of a sampled loop (docs/design.md §2 "Real conditions"), on the seed's
// generated law compiled in: the saturated exact law, the input limits and their count, the
// plant's own parameters, a disturbance, the delay and the noise, each against numbers worked
// out by hand, and the fused loop of the header against the runtime's sample-by-sample one.
#include <planar_quadrotor/planar_quadrotor.h>

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/sampled_loop.h>
#include <hofa/simulation.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "generated_laws.h"
#include "test_util.h"

namespace {

hofa::LoopSettings defaults(const hofa::Law& law) { return {law.default_parameters(), law.default_gains(), 1e-2}; }

// u = (t, 0): a controller whose input at a sample is its time, to see the delay line.
class Clock : public hofa::Controller {
 public:
  std::string name() const override { return "clock"; }
  void input(double t, const Eigen::VectorXd&, const Eigen::MatrixXd&, bool, Eigen::Ref<Eigen::VectorXd> u) override {
    u << t, 0;
  }
};

// u = 0: the plant falls freely.
class Off : public hofa::Controller {
 public:
  std::string name() const override { return "off"; }
  void input(double, const Eigen::VectorXd&, const Eigen::MatrixXd&, bool, Eigen::Ref<Eigen::VectorXd> u) override {
    u.setZero();
  }
};

hofa_law_v1 unfused(hofa_law_v1 law) {
  law.sampled_run = nullptr;
  return law;
}

}  // namespace

// Outside its range (above it or below it), u_z1 = u1 is held at the bound and the paper form
// closes the x loop with it: x'''' = u1 (cos(theta) u2 - sin(theta) theta'^2) (u1 constant) equals the assigned
// v1 - a . x^(0~3) at random states; inside, the saturated law is the exact law.
TEST(SaturatedLaw, HoldsUz1AtTheBoundAndStillClosesTheZ1LoopExactly) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  const auto p = planar_quadrotor::default_parameters();
  const auto k = planar_quadrotor::default_gains();
  hofa_test::Comparison closure, exact;
  int saturated = 0;
  for (int trial = 0; trial < 200; ++trial) {
    planar_quadrotor::State s;
    for (int i = 0; i < 6; ++i) s[i] = uniform(random);
    const auto r = planar_quadrotor::reference_jets(4 * uniform(random) + 2);
    const double alpha = planar_quadrotor::leftover_law(s, r, p, k)[0];
    // A range that holds alpha half of the time; the other half alpha lies above it or below it.
    const double shift = 0.5 + 0.5 * uniform(random);
    const double bound = trial % 4 == 0 ? alpha - shift : alpha + shift;  // the one alpha passes
    const planar_quadrotor::Uz1 low = planar_quadrotor::Uz1::Constant(trial % 4 == 2 ? bound : alpha - 1),
                                high = planar_quadrotor::Uz1::Constant(trial % 4 == 0 ? bound : alpha + 1);
    const auto u = planar_quadrotor::saturated_law(s, r, p, k, low, high);
    if (trial % 2) {
      for (int i = 0; i < 2; ++i) exact.relative(u[i], planar_quadrotor::exact_law(s, r, p, k)[i], trial);
      continue;
    }
    ++saturated;
    EXPECT_EQ(u[0], bound);
    const double th = s[2], dth = s[5];
    const double x2 = u[0] * std::sin(th), x3 = u[0] * std::cos(th) * dth;
    const double x4 = u[0] * (std::cos(th) * u[1] - std::sin(th) * dth * dth);
    // v1 - a . x^(0~3), with the x design's gains: a_0..a_3 then b_0..b_2 (36/(s+6)^2 (s+6)^4).
    double v = 0;
    for (int j = 0; j < 3; ++j) v += k[4 + j] * r(0, j);
    const double assigned = v - k[0] * s[0] - k[1] * s[3] - k[2] * x2 - k[3] * x3;
    closure.relative(x4, assigned, trial);
  }
  EXPECT_EQ(saturated, 100);
  closure.expect_at_most(1e-12, "saturated_x_loop_closure");
  exact.expect_at_most(0, "saturated_law_inside_the_range_is_the_exact_law");
}

// The limits clip the input at the plant, and the count is of the samples at a limit: a thrust
// limited to [0, 5] under u1 = t is at its upper limit from t = 5 on.
TEST(Limits, ClipAtThePlantAndCountTheSamplesAtALimit) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  hofa::LoopSettings settings = defaults(law);
  settings.input_lower = Eigen::Vector2d(0, -1);
  settings.input_upper = Eigen::Vector2d(5, 1);
  Clock clock;
  hofa::SimulationOptions options;
  options.duration = 8;
  options.rate = 100;
  options.divergence_limit = 1e9;
  const hofa::Trajectory run = hofa::simulate(law, clock, settings, Eigen::VectorXd::Zero(6), options);
  ASSERT_FALSE(run.divergence) << run.divergence->message;
  EXPECT_EQ(run.input.col(0).maxCoeff(), 5);
  EXPECT_EQ(run.input(300, 0), 3);  // within the limits: as commanded
  // u1 = 0 at t = 0 (the lower limit) and 5 for t >= 5: 1 + 301 of 801 samples; u2 = 0 never is.
  EXPECT_EQ(run.saturated_samples, (std::vector<long>{302, 0}));
  EXPECT_DOUBLE_EQ(hofa::saturated_fractions(run)[0], 302.0 / 801.0);
}

// The plant's own parameters and a disturbance, with no input: z'' = d - g_plant, so that
// z(t) = (d - g_plant) t^2 / 2 whatever the law's g; x and theta stay at rest. (A controller of
// its own runs sample by sample; the fused loop under the same effects is the next test's.)
TEST(Plant, ItsOwnParametersAndTheDisturbanceMoveItAsWorkedOut) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  Off off;
  hofa::SimulationOptions options;
  options.duration = 2;
  options.rate = 50;
  options.effects.plant_parameters = Eigen::VectorXd::Constant(1, 9.0);  // g of the plant
  options.effects.plant_tolerance = 1e-12;  // per step: 1e-10 over the 100 holds at most
  options.effects.disturbance = [](double t, double* a) { a[1] += 2 + std::sin(t); };
  const hofa::Trajectory run = hofa::simulate(law, off, defaults(law), Eigen::VectorXd::Zero(6), options);
  hofa_test::Comparison z;
  for (std::size_t k = 0; k < run.time.size(); ++k) {
    const double t = run.time[k];
    z.absolute(run.state(k, 1), (2 - 9.0) * t * t / 2 + t - std::sin(t), static_cast<long>(k));
    EXPECT_EQ(run.state(k, 0), 0);
    EXPECT_EQ(run.state(k, 2), 0);
  }
  z.expect_at_most(1e-10, "disturbed_fall_of_a_plant_with_g_9");
}

// u = (1, 0) from t_1 on, 0 at t_0: a step of thrust a sample in.
class Step : public hofa::Controller {
 public:
  std::string name() const override { return "step"; }
  void input(double t, const Eigen::VectorXd&, const Eigen::MatrixXd&, bool, Eigen::Ref<Eigen::VectorXd> u) override {
    u << (t > 0 ? 1 : 0), 0;
  }
};

// A lag of tau on the thrust, in a plant without gravity: the actuator a starts at u(t_0) = 0 and
// follows the step from t_1 = h on, a = 1 - e^(-s / tau) (s = t - h), so z'' = a gives
// z = s^2 / 2 - tau s + tau^2 (1 - e^(-s / tau)), whatever the holds; x and theta stay at rest.
// Without the lag z = s^2 / 2 (to round-off: RK4 is exact on it). 2 s at 100 Hz, tau = 30 ms:
// three holds a time constant, the plant's tolerance 1e-12 a step, 1e-10 over the 200 holds.
TEST(Lag, ItsActuatorFollowsTheStepAsWorkedOut) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  const double tau = 0.03, h = 0.01;
  for (const bool lagged : {true, false}) {
    Step step;
    hofa::SimulationOptions options;
    options.duration = 2;
    options.rate = 1 / h;
    options.effects.plant_parameters = Eigen::VectorXd::Zero(1);  // g
    options.effects.plant_tolerance = 1e-12;
    if (lagged) options.effects.input_lag = Eigen::Vector2d(tau, 0);
    const hofa::Trajectory run = hofa::simulate(law, step, defaults(law), Eigen::VectorXd::Zero(6), options);
    hofa_test::Comparison z;
    for (std::size_t k = 0; k < run.time.size(); ++k) {
      const double s = std::max(run.time[k] - h, 0.0);
      z.absolute(run.state(k, 1), s * s / 2 - (lagged ? tau * s - tau * tau * (1 - std::exp(-s / tau)) : 0),
                 static_cast<long>(k));
      EXPECT_EQ(run.state(k, 0), 0);
      EXPECT_EQ(run.state(k, 2), 0);
    }
    z.expect_at_most(lagged ? 1e-10 : 1e-14, lagged ? "lagged_step" : "step_without_lag");
  }
}

// A lag is an effect of the sampled loop, one time constant >= 0 per input.
TEST(Lag, IsRefusedWhereItCannotAct) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  Off off;
  for (const auto& [lag, continuous, message] : std::vector<std::tuple<Eigen::VectorXd, bool, std::string>>{
           {Eigen::VectorXd::Constant(1, 0.1), false, "error: simulate: the input lag needs a finite time constant >= 0 per input"},
           {Eigen::Vector2d(0.1, -1e-3), false, "error: simulate: the input lag needs a finite time constant >= 0 per input"},
           {Eigen::Vector2d(0.1, std::nan("")), false, "error: simulate: the input lag needs a finite time constant >= 0 per input"},
           {Eigen::Vector2d(0.1, 0), true, "error: simulate: noise, delay, lags and estimation are effects of a sampled loop, not of --continuous"}}) {
    hofa::SimulationOptions options;
    options.duration = 1;
    options.continuous = continuous;
    options.effects.input_lag = lag;
    try {
      (void)hofa::simulate(law, off, defaults(law), Eigen::VectorXd::Zero(6), options);
      ADD_FAILURE() << message;
    } catch (const hofa::Error& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
}

// The exact law's fused loop (the header's sampled_run) under every effect at once -- limits that
// bind (the saturated law), the plant's own g, a disturbance, a delay, noise and the actuators'
// lags -- is the runtime's sample-by-sample loop, number for number.
TEST(Effects, TheFusedLoopIsTheSampleBySampleLoopUnderEveryEffect) {
  const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  std::vector<hofa::Trajectory> runs;
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &plain}) {
    const hofa::Law law(*c);
    hofa::LoopSettings settings = defaults(law);
    settings.input_lower = Eigen::Vector2d(9.5, -50);  // hover is 9.8: the thrust limits bind
    settings.input_upper = Eigen::Vector2d(10.2, 50);
    hofa::ExactController controller(law, settings);
    hofa::SimulationOptions options;
    options.duration = 3;
    options.effects.plant_parameters = Eigen::VectorXd::Constant(1, 9.6);
    options.effects.disturbance = [](double t, double* a) { a[0] += 0.3 * std::sin(5 * t); };
    options.effects.delay_samples = 2;
    options.effects.noise_sigma = Eigen::VectorXd::Constant(6, 1e-4);
    options.effects.noise_seed = 11;
    options.effects.input_lag = Eigen::Vector2d(0.03, 0.01);
    runs.push_back(hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(6), options));
  }
  ASSERT_FALSE(runs[0].divergence) << runs[0].divergence->message;
  EXPECT_GT(runs[0].saturated_samples[0], 100);
  EXPECT_EQ(runs[0].saturated_samples, runs[1].saturated_samples);
  EXPECT_EQ(runs[0].state, runs[1].state);
  EXPECT_EQ(runs[0].input, runs[1].input);
}

// A disturbance that throws: the run stops, and its exception reaches the caller, from the fused
// loop (noexcept, through the C struct) as from the sample-by-sample one.
TEST(Effects, ADisturbanceThatThrowsReachesTheCaller) {
  const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &plain}) {
    const hofa::Law law(*c);
    hofa::ExactController controller(law, defaults(law));
    hofa::SimulationOptions options;
    options.duration = 1;
    options.effects.disturbance = [](double t, double*) {
      if (t > 0.5) throw std::runtime_error("no wind data past 0.5 s");
    };
    try {
      (void)hofa::simulate(law, controller, defaults(law), Eigen::VectorXd::Zero(6), options);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "no wind data past 0.5 s");
    }
  }
}

// A delay of D samples applies u(t_k) at t_(k + D), and u(t_0) before: under u1 = t at 100 Hz
// with D = 3, the applied u1 at t_k is t_(k-3), 0 for k < 3; the fused loop delays alike.
TEST(Delay, AppliesEachInputDSamplesLater) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  Clock clock;
  hofa::SimulationOptions options;
  options.duration = 1;
  options.rate = 100;
  options.effects.delay_samples = 3;
  const hofa::Trajectory run = hofa::simulate(law, clock, defaults(law), Eigen::VectorXd::Zero(6), options);
  ASSERT_EQ(run.time.size(), 101u);
  for (long k = 0; k <= 100; ++k) EXPECT_DOUBLE_EQ(run.input(k, 0), k < 3 ? 0 : run.time[k - 3]) << k;
  // The exact law, fused and sample by sample, with the same delay.
  const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  std::vector<hofa::Trajectory> runs;
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &plain}) {
    const hofa::Law l(*c);
    hofa::ExactController controller(l, defaults(l));
    options.duration = 3;
    options.effects.delay_samples = 2;
    runs.push_back(hofa::simulate(l, controller, defaults(l), Eigen::VectorXd::Zero(6), options));
  }
  EXPECT_EQ(runs[0].state, runs[1].state);
  EXPECT_EQ(runs[0].input.row(1), runs[0].input.row(0));  // u(t_0) until t_2
}

// The noise: a standard normal sequence from its seed, the same on every platform (its own
// generator): its moments, its tails (the ziggurat's wedges and its tail beyond r = 3.654) and
// its distribution (Kolmogorov-Smirnov against the normal CDF) are the normal's; the same seed
// gives the same run, fused or not, another seed another run, and noise takes x away from its
// assigned linear loop.
TEST(Noise, IsSeededGaussianAndHurtsTrackingAsItGrows) {
  hofa::detail::NormalSequence normal(42), again(42);
  constexpr int kDraws = 1000000;
  std::vector<double> draws(kDraws);
  double sum = 0, squares = 0, fourth = 0;
  for (double& x : draws) {
    x = normal.next();
    ASSERT_EQ(x, again.next());
    sum += x;
    squares += x * x;
    fourth += x * x * x * x;
  }
  const double n = kDraws;
  EXPECT_LT(std::abs(sum / n), 5 / std::sqrt(n));  // 5 standard errors each
  EXPECT_LT(std::abs(squares / n - 1), 5 * std::sqrt(2 / n));
  EXPECT_LT(std::abs(fourth / n - 3), 5 * std::sqrt(96 / n));  // var(x^4) = 105 - 9
  for (const double a : {1.0, 2.0, 3.0, 3.6541528853610088, 4.0, 4.5}) {
    const double p = std::erfc(a / std::sqrt(2.0));  // P(|x| > a)
    const double beyond = static_cast<double>(std::count_if(draws.begin(), draws.end(), [a](double x) { return std::abs(x) > a; }));
    EXPECT_LT(std::abs(beyond - n * p), 5 * std::sqrt(n * p * (1 - p)) + 1) << "P(|x| > " << a << ")";
  }
  std::sort(draws.begin(), draws.end());
  double distance = 0;  // the Kolmogorov-Smirnov statistic
  for (int i = 0; i < kDraws; ++i) {
    const double cdf = 0.5 * std::erfc(-draws[static_cast<std::size_t>(i)] / std::sqrt(2.0));
    distance = hofa_test::larger(distance, std::max(std::abs(cdf - i / n), std::abs((i + 1) / n - cdf)));
  }
  EXPECT_LT(distance, 1.95 / std::sqrt(n));  // the 0.1% critical value
  EXPECT_NE(hofa::detail::NormalSequence(43).next(), hofa::detail::NormalSequence(42).next());

  const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  const auto deviation = [&](const hofa_law_v1& c, double sigma, std::uint64_t seed, hofa::Trajectory* out = nullptr) {
    const hofa::Law law(c);
    hofa::ExactController controller(law, defaults(law));
    hofa::SimulationOptions options;
    options.duration = 4;
    options.effects.noise_sigma = Eigen::VectorXd::Constant(6, sigma);
    options.effects.noise_seed = seed;
    const hofa::Trajectory run = hofa::simulate(law, controller, defaults(law), Eigen::VectorXd::Zero(6), options);
    if (out != nullptr) *out = run;
    return hofa::output_metrics(run)[0].max_deviation_from_linear;
  };
  hofa::Trajectory fused, sample_by_sample, other;
  (void)deviation(hofa_test::laws::planar_quadrotor(), 1e-3, 5, &fused);
  (void)deviation(plain, 1e-3, 5, &sample_by_sample);
  (void)deviation(hofa_test::laws::planar_quadrotor(), 1e-3, 6, &other);
  EXPECT_EQ(fused.state, sample_by_sample.state);
  EXPECT_NE(fused.state, other.state);
  const double quiet = deviation(hofa_test::laws::planar_quadrotor(), 0, 0), noisy = deviation(hofa_test::laws::planar_quadrotor(), 1e-2, 0);
  std::printf("x's deviation from its linear loop: %.4g without noise, %.4g with sigma 1e-2\n", quiet, noisy);
  EXPECT_NEAR_FIGURE(quiet, 1.934e-4, 0.1);  // the sampled loop's O(h) deviation at 1 kHz
  EXPECT_NEAR_FIGURE(noisy, 1.285e-3, 0.1);  // measured
}

namespace {

// The seed's exact law in a sampled run with these effects, fused or sample by sample, with
// input limits where torque_limit > 0.
hofa::Trajectory seed_run(const hofa::LoopEffects& effects, bool fused = true, double duration = 6,
                          const Eigen::VectorXd& start = Eigen::VectorXd::Zero(6), double torque_limit = 0) {
  static const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  const hofa::Law law(fused ? hofa_test::laws::planar_quadrotor() : plain);
  hofa::LoopSettings settings = defaults(law);
  if (torque_limit > 0) {  // and the thrust within [0.1 g, 3 g]
    settings.input_lower = Eigen::Vector2d(0.98, -torque_limit), settings.input_upper = Eigen::Vector2d(29.4, torque_limit);
  }
  hofa::ExactController controller(law, settings);
  hofa::SimulationOptions options;
  options.duration = duration;
  options.effects = effects;
  return hofa::simulate(law, controller, settings, start, options);
}

// The largest difference of the outputs (x, z) of two runs from time `from` on.
double largest_gap(const hofa::Trajectory& a, const hofa::Trajectory& b, double from) {
  double gap = 0;
  for (std::size_t k = 0; k < a.time.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    if (a.time[k] >= from) gap = hofa_test::larger(gap, (a.output.row(row) - b.output.row(row)).cwiseAbs().maxCoeff());
  }
  return gap;
}

// The largest |u_i| over the first `until` seconds.
double largest_input(const hofa::Trajectory& t, int i, double until) {
  double largest = 0;
  for (std::size_t k = 0; k < t.time.size() && t.time[k] <= until; ++k) {
    largest = hofa_test::larger(largest, std::abs(t.input(static_cast<Eigen::Index>(k), i)));
  }
  return largest;
}

}  // namespace

// What the controller reads: q only, the derivatives by backward differences (q' = (q_k -
// q_(k-1)) / h, so its error is h/2 |q''| at most, positions exact) or through the spec's observer;
// the noise then on q only. Fused and sample by sample agree to the bit either way.
TEST(Estimation, BackwardDifferencesAndTheObserverRunFusedAsSampleBySample) {
  hofa::LoopEffects effects;
  effects.estimator = hofa::LoopEffects::kDifferences;
  const hofa::Trajectory differences = seed_run(effects);
  ASSERT_FALSE(differences.divergence.has_value());
  ASSERT_EQ(differences.estimation_error.size(), 6);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(differences.estimation_error[i], 0) << i;
  double largest_acceleration = 0;  // |q''| over the run, from the plant
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  for (Eigen::Index k = 0; k < differences.state.rows(); ++k) {
    const Eigen::VectorXd ds = law.plant(differences.state.row(k).transpose(), differences.input.row(k).transpose(),
                                         law.default_parameters());
    largest_acceleration = hofa_test::larger(largest_acceleration, ds.tail(3).cwiseAbs().maxCoeff());
  }
  for (int i = 3; i < 6; ++i) {
    EXPECT_GT(differences.estimation_error[i], 0) << i;
    EXPECT_LE(differences.estimation_error[i], 1e-3 / 2 * largest_acceleration * 1.01) << i;
  }
  effects.noise_sigma = Eigen::VectorXd::Constant(6, 1e-3);
  effects.noise_seed = 3;
  for (const int estimator : {hofa::LoopEffects::kDifferences, hofa::LoopEffects::kObserver}) {
    effects.estimator = estimator;
    EXPECT_EQ(seed_run(effects).state, seed_run(effects, false).state) << estimator;
  }
}

// Without noise the observer, started from the measured q at rest (as the seed starts), sees the
// state as it is: the run is the full-state run to the integration's accuracy.
TEST(Estimation, WithoutNoiseTheObserverRunIsTheFullStateRun) {
  hofa::LoopEffects effects;
  const hofa::Trajectory full = seed_run(effects);
  effects.estimator = hofa::LoopEffects::kObserver;
  const hofa::Trajectory observed = seed_run(effects);
  const double gap = largest_gap(full, observed, 0);
  std::printf("observer run against the full-state run: %.3g; estimation error x' %.3g\n", gap,
              observed.estimation_error[3]);
  EXPECT_LT(gap, 1e-9);
  EXPECT_LT(observed.estimation_error.maxCoeff(), 1e-9);
}

// A constant wind of 0.5 m/s^2 on x: the exact law leaves the assigned loop by what it does to x;
// through the observer the rejecting law cancels it, and the run returns to the undisturbed one.
TEST(Estimation, TheObserverEstimatesAndCancelsAConstantWind) {
  hofa::LoopEffects effects;
  const hofa::Trajectory calm = seed_run(effects, true, 8);
  effects.disturbance = [](double, double* accelerations) { accelerations[0] += 0.5; };
  const hofa::Trajectory ignored = seed_run(effects, true, 8);
  effects.estimator = hofa::LoopEffects::kObserver;
  const hofa::Trajectory cancelled = seed_run(effects, true, 8);
  const double without = largest_gap(calm, ignored, 5), with = largest_gap(calm, cancelled, 5);
  std::printf("wind 0.5 on x, from 5 s: %.3g off the calm run without the observer, %.3g with it\n", without, with);
  EXPECT_NEAR_FIGURE(without, 8.33e-2, 0.1);  // measured
  EXPECT_NEAR_FIGURE(with, 2.15e-6, 0.1);     // the holds' O(h) error differs
}

// Peaking: an observer started wrong (zero velocities where the seed starts at x' = 1, z' = 0.5,
// and 0.2 m off in x) drives its estimate through a transient of the bandwidth's size (x' off by
// 5.4 at its worst). hofa ramps the disturbance estimate into the law over ten time constants
// (hofa sim's default, 0.33 s at 30 rad/s), which keeps the part of the transient that the
// estimated d carries out of the law: the torque's peak falls to a third (measured: 757 at once,
// 265 ramped, 44 with the state known). The state estimate is used as it is. With the thrust
// within [0.1 g, 3 g] and the torque within +-30, the law fed the transient stays bounded and
// the run converges to the one that knew the state.
TEST(Estimation, TheObserversStartTransientIsRampedOutOfTheLaw) {
  Eigen::VectorXd start = Eigen::VectorXd::Zero(6);
  start[3] = 1, start[4] = 0.5;
  hofa::LoopEffects effects;
  effects.estimator = hofa::LoopEffects::kObserver;
  effects.observer_start = Eigen::VectorXd::Zero(9);
  effects.observer_start[0] = 0.2;
  const hofa::Trajectory at_once = seed_run(effects, true, 8, start);
  effects.disturbance_ramp = 10.0 / 30;
  const hofa::Trajectory ramped = seed_run(effects, true, 8, start);
  const hofa::Trajectory known = seed_run(hofa::LoopEffects{}, true, 8, start);
  std::printf("from a wrong estimate: largest |u1| %.3g at once, %.3g ramped (%.3g with the state known), |u2| %.3g, "
              "%.3g (%.3g) in the first second; largest estimation error of x' %.3g\n",
              largest_input(at_once, 0, 1), largest_input(ramped, 0, 1), largest_input(known, 0, 1),
              largest_input(at_once, 1, 1), largest_input(ramped, 1, 1), largest_input(known, 1, 1),
              ramped.estimation_error[3]);
  // docs/observer.md's figures: x' off by 5.4; the torque's peak 757 at once, 265 ramped, 44 known.
  EXPECT_NEAR_FIGURE(ramped.estimation_error[3], 5.4, 0.1);
  EXPECT_NEAR_FIGURE(largest_input(at_once, 1, 1), 757, 0.1);
  EXPECT_NEAR_FIGURE(largest_input(ramped, 1, 1), 265, 0.1);
  EXPECT_NEAR_FIGURE(largest_input(known, 1, 1), 44, 0.1);
  const hofa::Trajectory limited = seed_run(effects, true, 8, start, 30);
  const hofa::Trajectory limited_known = seed_run(hofa::LoopEffects{}, true, 8, start, 30);
  ASSERT_FALSE(limited.divergence.has_value());
  EXPECT_TRUE(limited.state.allFinite() && limited.input.allFinite());
  EXPECT_NEAR_FIGURE(hofa::saturated_fractions(limited)[1], 0.0444, 0.1);  // the torque met its limit
  const double gap = largest_gap(limited_known, limited, 5);
  std::printf("limited: torque at its limit on %.3g of the samples; from 5 s %.3g off the known-state run\n",
              hofa::saturated_fractions(limited)[1], gap);
  EXPECT_LT(gap, 1e-6);
}

// With the thrust limited to at most 1.1 g (at a limit on 65% of the samples), the seed's alpha
// leaves u_z1's range in its climbs: there the observer's law gives way to the saturated law
// (which cancels nothing), fused and sample by sample alike, and the run stays finite.
TEST(Estimation, WhileUz1IsHeldTheSaturatedLawRunsInsteadOfTheRejectingLaw) {
  static const hofa_law_v1 plain = unfused(hofa_test::laws::planar_quadrotor());
  std::vector<hofa::Trajectory> runs;
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &plain}) {
    const hofa::Law law(*c);
    hofa::LoopSettings settings = defaults(law);
    settings.input_lower = Eigen::Vector2d(0.98, -1e3), settings.input_upper = Eigen::Vector2d(1.1 * 9.8, 1e3);
    hofa::ExactController controller(law, settings);
    hofa::SimulationOptions options;
    options.duration = 6;
    options.effects.estimator = hofa::LoopEffects::kObserver;
    options.effects.disturbance_ramp = 10.0 / 30;
    options.effects.disturbance = [](double, double* accelerations) { accelerations[0] += 0.3; };
    runs.push_back(hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(6), options));
  }
  ASSERT_FALSE(runs[0].divergence.has_value());
  const double held = hofa::saturated_fractions(runs[0])[0];
  std::printf("thrust at its limit on %.3g of the samples\n", held);
  EXPECT_NEAR_FIGURE(held, 0.645, 0.1);
  EXPECT_TRUE(runs[0].state.allFinite() && runs[0].input.allFinite());
  EXPECT_EQ(runs[0].state, runs[1].state);
  EXPECT_EQ(runs[0].input, runs[1].input);
}
