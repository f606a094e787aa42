// Trials side by side (hofa/lanes.h, hofa/sine.h, hofa/sampled_loop.h): the sine of every law
// against the C library's, the lanes' noise against one sequence at a time, and a sweep's groups
// of trials against each trial run alone, to the last bit.

#include <gtest/gtest.h>

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/lanes.h>
#include <hofa/sampled_loop.h>
#include <hofa/simulation.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "generated_laws.h"
#include "test_util.h"

namespace {

constexpr int kLanes = HOFA_LAW_LANES;
using Lanes = hofa::detail::Lanes<kLanes>;

// The distance between a and b in units in the last place of b.
double ulps(double a, double b) {
  if (a == b) return 0;
  const double b_ulp = std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) - std::abs(b);
  return std::abs(a - b) / b_ulp;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Within 1 ulp of the C library's (glibc's are correctly rounded but in rare cases), for a
// double and in every lane alike, over arguments from tiny to the reduction's reach.
TEST(Sine, IsWithinAnUlpOfTheCLibrarysAndTheSameInEveryLane) {
  std::mt19937_64 random(7);
  std::vector<double> points;
  for (const double scale : {1e-300, 1e-8, 0.1, 0.7, 1.0, 3.0, 100.0, 1e4, 8e5}) {
    std::uniform_real_distribution<double> uniform(-scale, scale);
    for (int i = 0; i < 100'000; ++i) points.push_back(uniform(random));
  }
  for (int k = -2000; k <= 2000; ++k) points.push_back(k * 1.5707963267948966);  // near the quadrants' edges
  for (const double x : {0.0, -0.0, 0.3, 0.78125, 1e-320, 823549.6})
    points.push_back(x);
  double worst = 0;
  long off = 0, count = 0;
  for (std::size_t at = 0; at + kLanes <= points.size(); at += kLanes) {
    Lanes x;
    for (int l = 0; l < kLanes; ++l) x.v[l] = points[at + l];
    const auto lanes = hofa::detail::sin_cos(x);
    for (int l = 0; l < kLanes; ++l) {
      const double a = points[at + l];
      const auto one = hofa::detail::sin_cos(a);
      ASSERT_TRUE(same_bits(one.sine, lanes.sine.v[l]) && same_bits(one.cosine, lanes.cosine.v[l])) << a;
      const double d = hofa_test::larger(ulps(one.sine, std::sin(a)), ulps(one.cosine, std::cos(a)));
      worst = hofa_test::larger(worst, d);
      off += d > 0 ? 1 : 0;
      ++count;
    }
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_LT(static_cast<double>(off) / static_cast<double>(count), 0.05) << off << " of " << count;
  EXPECT_TRUE(same_bits(hofa::detail::sin(-0.0), -0.0));
  EXPECT_EQ(hofa::detail::cos(-0.0), 1.0);
}

// Beyond 2^19 pi/2, and for Inf and NaN, the C library's, in a double and in a lane.
TEST(Sine, TakesTheCLibrarysBeyondItsReach) {
  const double far[] = {823549.7, -1e6, 1e300, std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(), std::nan("")};
  Lanes x = 0.5;
  for (const double a : far) {
    x.v[3] = a;
    const auto lanes = hofa::detail::sin_cos(x);
    const auto one = hofa::detail::sin_cos(a);
    EXPECT_TRUE(same_bits(one.sine, std::sin(a)) && same_bits(one.cosine, std::cos(a))) << a;
    EXPECT_TRUE(same_bits(lanes.sine.v[3], std::sin(a)) && same_bits(lanes.cosine.v[3], std::cos(a))) << a;
    EXPECT_TRUE(same_bits(lanes.sine.v[2], hofa::detail::sin(0.5))) << a;  // the near lanes keep theirs
  }
}

// Lane l's deviates are those of NormalSequence(seed l), bit for bit, the ziggurat's wedges and
// tail (1.5% of the draws) included.
TEST(NormalLanes, GiveEachLaneTheNumbersOfItsOwnSequence) {
  hofa::detail::NormalLanes<kLanes> lanes;
  std::vector<hofa::detail::NormalSequence> alone;
  for (int l = 0; l < kLanes; ++l) {
    const std::uint64_t seed = 0x9E37ull * static_cast<std::uint64_t>(l) + 11;
    lanes.seed(l, seed);
    alone.emplace_back(seed);
  }
  double largest = 0;
  for (int draw = 0; draw < 200'000; ++draw) {
    Lanes deviates;
    lanes.next(deviates);
    for (int l = 0; l < kLanes; ++l) {
      const double x = alone[static_cast<std::size_t>(l)].next();
      ASSERT_TRUE(same_bits(deviates.v[l], x)) << "draw " << draw << ", lane " << l;
      largest = hofa_test::larger(largest, std::abs(x));
    }
  }
  EXPECT_GT(largest, 3.6541528853610088);  // the tail was drawn
}

// A group of trials side by side (simulate_lanes) gives each trial's outcome to the bit, as that
// trial run alone and read from its rows: trials with their own plant, noise and start, one that
// leaves the bound and one whose start is refused, with the input limits (the saturated law, lane
// by lane) and without, with an envelope of each lane's own (the pitch within +-envelope rad,
// wider lane by lane) where `envelope` is not 0, and with the inputs' lags `lag` (slower lane by
// lane, lane 0 without any) where given.
void expect_lanes_are_trials_alone(const hofa::LoopSettings& settings, int diverging, bool some_saturate,
                                   double envelope = 0, const hofa_law_v1& c = hofa_test::laws::planar_quadrotor(),
                                   const Eigen::VectorXd& lag = {}) {
  const hofa::Law law(c);
  std::vector<Eigen::VectorXd> starts;
  std::vector<hofa::SimulationOptions> options;
  for (int l = 0; l < kLanes; ++l) {
    hofa::SimulationOptions o;
    o.duration = 2;
    o.divergence_limit = 20;
    o.effects.plant_parameters = settings.parameters * (1 + 0.03 * l);
    o.effects.noise_sigma = Eigen::VectorXd::Constant(law.state_size(), 1e-3 * (l + 1));
    o.effects.noise_seed = 100 + static_cast<std::uint64_t>(l);
    if (lag.size() > 0 && l > 0) o.effects.input_lag = lag * (1 + 0.1 * l);  // lane 0 without
    starts.push_back(Eigen::VectorXd::Constant(law.state_size(), 0.01 * l));
    if (envelope != 0) {
      const double inf = std::numeric_limits<double>::infinity();
      o.effects.envelope_lower = Eigen::VectorXd::Constant(law.state_size(), -inf);
      o.effects.envelope_upper = Eigen::VectorXd::Constant(law.state_size(), inf);
      o.effects.envelope_lower[2] = -(envelope + 0.005 * l);  // theta
      o.effects.envelope_upper[2] = envelope + 0.005 * l;
    }
    options.push_back(o);
  }
  starts[5][0] = 25;  // refused: beyond the bound at t = 0
  options[6].effects.noise_sigma.setConstant(0.5);  // a sensor 500 times worse: leaves the bound
  hofa::ExactController lanes_controller(law, settings);
  std::vector<hofa::RunOutcome> side_by_side;
  ASSERT_TRUE(hofa::simulate_lanes(law, lanes_controller, settings, starts, options, side_by_side));
  ASSERT_EQ(side_by_side.size(), static_cast<std::size_t>(kLanes));
  int diverged = 0, saturated = 0, lost = 0;
  for (int l = 0; l < kLanes; ++l) {
    hofa::RunOutcome alone;
    hofa::ExactController controller(law, settings);
    hofa::Trajectory run;
    try {
      hofa::simulate(law, controller, settings, starts[l], options[l], run);
      alone = hofa::outcome(run);
    } catch (const hofa::Error&) {
      alone = hofa::refused_outcome(law);
    }
    const hofa::RunOutcome& lane = side_by_side[static_cast<std::size_t>(l)];
    EXPECT_EQ(lane.diverged, alone.diverged) << "lane " << l;
    EXPECT_EQ(lane.finite, alone.finite) << "lane " << l;
    ASSERT_EQ(lane.steady_rms.size(), alone.steady_rms.size());
    for (std::size_t o = 0; o < alone.steady_rms.size(); ++o) {
      EXPECT_TRUE(same_bits(lane.steady_rms[o], alone.steady_rms[o]))
          << "lane " << l << ", output " << o << ": " << lane.steady_rms[o] << " against " << alone.steady_rms[o];
    }
    EXPECT_EQ(lane.saturated_fraction, alone.saturated_fraction) << "lane " << l;
    EXPECT_EQ(lane.authority_lost, alone.authority_lost) << "lane " << l;  // until it ended
    diverged += alone.diverged ? 1 : 0;
    saturated += !alone.saturated_fraction.empty() && alone.saturated_fraction[0] > 0 ? 1 : 0;
    lost += alone.authority_lost[0] > 0 ? 1 : 0;
  }
  EXPECT_EQ(diverged, diverging);
  EXPECT_EQ(saturated > 0, some_saturate) << saturated;
  EXPECT_EQ(lost > 0, some_saturate) << lost;  // the thrust held where the climb saturates it
}

// The seed's settings with u1 (thrust per mass) within [0.1 g, 1.05 g]: the limits saturate the climb.
hofa::LoopSettings climb_limited() {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  const double g = settings.parameters[0];
  settings.input_lower = Eigen::Vector2d(0.1 * g, -100);
  settings.input_upper = Eigen::Vector2d(1.05 * g, 100);
  return settings;
}

TEST(LanesOfASweep, AreEachTrialAloneToTheBit) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  expect_lanes_are_trials_alone({law.default_parameters(), law.default_gains(), 1e-2}, 2, false);  // lanes 5 and 6
}

TEST(LanesOfASweep, AreEachTrialAloneToTheBitWithTheInputLimits) {
  expect_lanes_are_trials_alone(climb_limited(), 1, true);  // lane 5: the limits keep lane 6 bounded
}

// Lanes that leave their envelope while the limits act: what they counted stands as it was then.
TEST(LanesOfASweep, AreEachTrialAloneToTheBitWithTheInputLimitsAndAnEnvelope) {
  expect_lanes_are_trials_alone(climb_limited(), 7, true, 0.15);  // lane 5, and six that leave their envelope
}

TEST(LanesOfASweep, AreEachTrialAloneToTheBitWithAnEnvelope) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  // lanes 5 and 6, and four of the others that leave their envelope (0.15 to 0.225 rad)
  expect_lanes_are_trials_alone({law.default_parameters(), law.default_gains(), 1e-2}, 6, false, 0.15);
}

// Each lane's actuators lag by their own time constants (8 to 20 ms on the thrust, a fifth of
// that on the pitch), with the limits binding.
TEST(LanesOfASweep, AreEachTrialAloneToTheBitWithLaggedInputs) {
  expect_lanes_are_trials_alone(climb_limited(), 1, true, 0, hofa_test::laws::planar_quadrotor(), Eigen::Vector2d(8e-3, 1.6e-3));
}

// With integral action each lane keeps its own integrals (the law then runs lane by lane).
TEST(LanesOfASweep, AreEachTrialAloneToTheBitWithIntegralAction) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor_integral());
  expect_lanes_are_trials_alone({law.default_parameters(), law.default_gains(), 1e-2}, 2, false, 0,
                                hofa_test::laws::planar_quadrotor_integral());  // lanes 5 and 6
}

}  // namespace
