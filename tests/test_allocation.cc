// The allocation of an input within its limits, u_z2 first (hofa/numerics/allocation.h), against
// a brute-force search over the box's faces: at random P, boxes and commands inside and outside.
#include <gtest/gtest.h>
#include <hofa/control/controllers.h>
#include <hofa/law/law.h>
#include <hofa/numerics/allocation.h>
#include <hofa/numerics/uz1_range.h>
#include <hofa/simulation/simulation.h>

#include <Eigen/Dense>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "allocation_in_float.h"
#include "generated_laws.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Box {
  VectorXd lower, upper;
};

// The points of the box with (Q u)_z2 = w (Q = P^-1, u_z2 its rows uz1..): on each face with r - uz1
// inputs free and the others at a bound, the free ones solved for and kept where inside. A set
// {u : Q2 u = w} of dimension uz1 that meets the box meets such a face, so the points found are
// that set's vertices within the box, and none are found where it misses the box.
std::vector<VectorXd> face_points(const MatrixXd& Q, int uz1, const Box& box, const VectorXd& w) {
  const int r = static_cast<int>(Q.rows()), free = r - uz1;
  const MatrixXd Q2 = Q.bottomRows(free);
  std::vector<VectorXd> points;
  for (int mask = 0; mask < (1 << r); ++mask) {  // the free inputs: mask's bits
    if (__builtin_popcount(static_cast<unsigned>(mask)) != free) continue;
    std::vector<int> fixed, loose;
    for (int i = 0; i < r; ++i) (mask >> i & 1 ? loose : fixed).push_back(i);
    for (int ends = 0; ends < (1 << fixed.size()); ++ends) {
      VectorXd u = VectorXd::Zero(r);
      bool finite = true;
      for (std::size_t f = 0; f < fixed.size(); ++f) {
        u[fixed[f]] = ends >> f & 1 ? box.upper[fixed[f]] : box.lower[fixed[f]];
        finite = finite && std::isfinite(u[fixed[f]]);
      }
      if (!finite) continue;
      MatrixXd A(free, free);
      VectorXd b = w;
      for (int k = 0; k < free; ++k) A.col(k) = Q2.col(loose[k]);
      for (int f : fixed) b -= Q2.col(f) * u[f];
      const Eigen::FullPivLU<MatrixXd> lu(A);  // a face parallel to the set to round-off has none
      if (!lu.isInvertible() || std::abs(lu.determinant()) <= 1e-12 * std::pow(Q2.cwiseAbs().maxCoeff(), free)) continue;
      const VectorXd x = lu.solve(b);
      bool inside = true;
      for (int k = 0; k < free; ++k) {
        u[loose[k]] = x[k];
        const double slack = 1e-9 * (1 + std::abs(x[k]));
        inside = inside && x[k] >= box.lower[loose[k]] - slack && x[k] <= box.upper[loose[k]] + slack;
      }
      if (inside) points.push_back(u);
    }
  }
  return points;
}

// The largest beta in [0, 1] for which face_points(beta w) finds a point: the largest of 200
// steps that has one, then bisection to the next (the betas that have one are an interval); -1
// where no step has one.
double largest_scale(const MatrixXd& Q, int uz1, const Box& box, const VectorXd& w) {
  constexpr int kSteps = 200;
  int step = kSteps;
  while (step >= 0 && face_points(Q, uz1, box, (step / double(kSteps)) * w).empty()) --step;
  if (step < 0) return -1;
  double low = step / double(kSteps), high = std::min(1.0, low + 1.0 / kSteps);
  for (int i = 0; i < 40; ++i) {
    const double middle = 0.5 * (low + high);
    (face_points(Q, uz1, box, middle * w).empty() ? high : low) = middle;
  }
  return low;
}

// One of the random allocations: r of 2 to 4 inputs, u_z1 of 1 to 3 entries, P well conditioned
// (one in seven a scaled permutation: zeros in u_z1's columns; one in eleven two rows parallel in
// them, as a rotor mixer's; one in eleven an input that u_z1 does not move), a box about 0 (one in
// ten away from it: u_z2 = 0 outside, often; one in five an input without an upper limit) and a
// command inside it or not.
struct Case {
  int r, uz1;
  MatrixXd P;
  Box box;
  VectorXd command;
};
constexpr int kTrials = 3000;
Case random_case(int trial, std::mt19937_64& random) {
  std::uniform_real_distribution<double> unit(-1, 1);
  const int r = 2 + trial % 3, uz1 = 1 + (trial / 3) % std::min(3, r - 1);
  MatrixXd P = MatrixXd::Identity(r, r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) P(i, j) += 0.7 * unit(random);
  if (trial % 7 == 3) {
    P.setZero();
    for (int i = 0; i < r; ++i) P(i, (i + trial / 7) % r) = (unit(random) < 0 ? -1 : 1) * (0.5 + std::abs(unit(random)));
  } else if (trial % 11 == 5) {
    for (int j = 0; j < uz1; ++j) P(1, j) = -2 * P(0, j);  // exactly
  } else if (trial % 11 == 8) {
    for (int j = 0; j < uz1; ++j) P(0, j) = 0;
  }
  Box box{VectorXd(r), VectorXd(r)};
  for (int i = 0; i < r; ++i) {
    box.lower[i] = (trial % 10 == 0 ? 0.5 : -0.1) - std::abs(unit(random));
    box.upper[i] = box.lower[i] + 0.2 + 2 * std::abs(unit(random));
  }
  if (trial % 5 == 2) box.upper[trial % r] = HUGE_VAL;
  const VectorXd command = VectorXd::NullaryExpr(r, [&] { return (trial % 4 == 0 ? 0.3 : 2.5) * unit(random); });
  return {r, uz1, P, box, command};
}

TEST(Allocation, KeepsUz2WhereTheBoxCanAndMovesUz1TheLeastAgainstABruteForceSearchOverItsFaces) {
  std::mt19937_64 random(35);
  int feasible = 0, moved = 0, scaled = 0, clipped = 0, nearest_at_scale = 0;
  int dense[4][2] = {};  // u_z2 kept, scaled, by u_z1's entries, P not a permutation: each closed form's
  for (int trial = 0; trial < kTrials; ++trial) {
    const Case c = random_case(trial, random);
    const int r = c.r, uz1 = c.uz1;
    const MatrixXd& P = c.P;
    const Box& box = c.box;
    const VectorXd& command = c.command;
    VectorXd applied(r), uz(r);
    const int result = hofa::detail::hofa_allocate(r, uz1, P.data(), box.lower.data(), box.upper.data(), command.data(),
                                                   applied.data(), uz.data());
    if (result != HOFA_ALLOCATION_FEASIBLE) {  // uz is what is applied
      EXPECT_LT((P * uz - applied).cwiseAbs().maxCoeff(), 1e-9) << trial;
    }
    const MatrixXd Q = P.inverse();
    const VectorXd wanted = Q * command, w = wanted.tail(r - uz1);
    if ((command.array() >= box.lower.array()).all() && (command.array() <= box.upper.array()).all()) {
      EXPECT_EQ(result, HOFA_ALLOCATION_FEASIBLE);
      EXPECT_EQ(applied, command);  // bit for bit
      ++feasible;
      continue;
    }
    const std::vector<VectorXd> points = face_points(Q, uz1, box, w);
    if (!points.empty()) {  // u_z2 kept exactly, u_z1 no farther than any point of the box with it
      ASSERT_EQ(result, HOFA_ALLOCATION_UZ1_MOVED) << trial;
      EXPECT_LT((uz.tail(r - uz1) - w).cwiseAbs().maxCoeff(), 1e-9 * (1 + w.cwiseAbs().maxCoeff())) << trial;
      const double distance = (uz.head(uz1) - wanted.head(uz1)).norm();
      for (std::size_t a = 0; a < points.size(); ++a) {
        for (std::size_t b = a; b < points.size(); ++b) {  // the vertices and the segments between them
          for (double t : {0.0, 0.25, 0.5}) {
            const VectorXd point = (1 - t) * points[a] + t * points[b];
            EXPECT_LE(distance, ((Q * point).head(uz1) - wanted.head(uz1)).norm() + 1e-9 * (1 + distance)) << trial;
          }
        }
      }
      ++moved;
      dense[uz1][0] += trial % 7 != 3;
      continue;
    }
    const double beta = largest_scale(Q, uz1, box, w);       // no point has u_z2: the largest scale one has
    if (beta < 0 && result == HOFA_ALLOCATION_UZ2_SCALED) {  // a scale between the steps: a point has it
      const double found = uz.tail(r - uz1).dot(w) / w.squaredNorm();
      EXPECT_FALSE(face_points(Q, uz1, box, found * w).empty()) << trial;
      ++scaled;
      continue;
    }
    if (beta < 0) {  // no scale in [0, 1]: clipped
      EXPECT_EQ(result, HOFA_ALLOCATION_CLIPPED) << trial;
      EXPECT_EQ(applied, command.cwiseMax(box.lower).cwiseMin(box.upper)) << trial;
      ++clipped;
      continue;
    }
    ASSERT_EQ(result, HOFA_ALLOCATION_UZ2_SCALED) << trial;
    EXPECT_LT((uz.tail(r - uz1) - beta * w).cwiseAbs().maxCoeff(), 1e-6 * (1 + w.cwiseAbs().maxCoeff())) << trial;
    const double found = uz.tail(r - uz1).dot(w) / w.squaredNorm(), distance = (uz.head(uz1) - wanted.head(uz1)).norm();
    const std::vector<VectorXd> at_scale = face_points(Q, uz1, box, found * w);
    for (const VectorXd& point : at_scale) {  // u_z1 the nearest at that scale
      EXPECT_LE(distance, ((Q * point).head(uz1) - wanted.head(uz1)).norm() + 1e-6 * (1 + distance)) << trial;
    }
    double spread = 0;  // a set of more than one point at that scale: a nearest to compare
    for (const VectorXd& point : at_scale) spread = std::max(spread, (point - at_scale.front()).norm());
    nearest_at_scale += spread > 1e-6;
    ++scaled;
    dense[uz1][1] += trial % 7 != 3;
  }
  for (int entries = 1; entries <= 3; ++entries) {
    EXPECT_GT(dense[entries][0], 50) << entries;
    EXPECT_GT(dense[entries][1], 50) << entries;
    std::printf("u_z1 of %d entries, P dense: u_z2 kept %d, scaled %d\n", entries, dense[entries][0], dense[entries][1]);
  }
  EXPECT_GT(feasible, 50);  // every kind of command met often
  EXPECT_GT(moved, 200);
  EXPECT_GT(scaled, 200);
  EXPECT_GT(clipped, 5);
  EXPECT_GT(nearest_at_scale, 200);
  std::printf("feasible %d, u_z1 moved %d, u_z2 scaled %d (%d with points to compare), clipped %d\n", feasible, moved,
              scaled, nearest_at_scale, clipped);
}

// The allocation in other units: box and command times 2^20 (PWM microseconds, a heavy lifter's
// newtons; a power of two, so that only the allocation's own tolerances see the units) give the
// input times 2^20; in float, at 1 and at 2^10, the input of double to float's round-off.
TEST(Allocation, GivesTheSameInputInOtherUnitsAndInFloat) {
  std::mt19937_64 random(35);
  constexpr double kUnits = 1 << 20;
  double worst_units = 0, worst_float = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Case c = random_case(trial, random);
    VectorXd applied(c.r), uz(c.r), big(c.r);
    (void)hofa::detail::hofa_allocate(c.r, c.uz1, c.P.data(), c.box.lower.data(), c.box.upper.data(), c.command.data(),
                                      applied.data(), uz.data());
    const double size = 1 + applied.cwiseAbs().maxCoeff();
    const VectorXd lower = kUnits * c.box.lower, upper = kUnits * c.box.upper, command = kUnits * c.command;
    (void)hofa::detail::hofa_allocate(c.r, c.uz1, c.P.data(), lower.data(), upper.data(), command.data(), big.data(),
                                      uz.data());
    worst_units = std::max(worst_units, (big / kUnits - applied).cwiseAbs().maxCoeff() / size);
    EXPECT_LT((big / kUnits - applied).cwiseAbs().maxCoeff(), 1e-9 * size) << trial;
    for (const double units : {1.0, 1024.0}) {
      const Eigen::MatrixXf P = c.P.cast<float>();
      const Eigen::VectorXf lower_f = (units * c.box.lower).cast<float>(), upper_f = (units * c.box.upper).cast<float>(),
                            command_f = (units * c.command).cast<float>();
      Eigen::VectorXf applied_f(c.r), uz_f(c.r);
      (void)allocate_in_float(c.r, c.uz1, P.data(), lower_f.data(), upper_f.data(), command_f.data(), applied_f.data(),
                              uz_f.data());
      const double deviation = (applied_f.cast<double>() / units - applied).cwiseAbs().maxCoeff() / size;
      worst_float = std::max(worst_float, deviation);
      EXPECT_LT(deviation, 1e-4) << trial << " in units of " << units;
    }
  }
  std::printf("the input in units of 2^20: %.2g off; in float: %.2g off (of 1 + its largest entry)\n", worst_units,
              worst_float);
}

// Rows that stay constant along a bound's line, at the largest scale, sit on their bounds to
// round-off of those bounds' size: an input without u_z1 in units of 1e6 and 1e3, in double and
// in float, and a pair of parallel rows in units of 1e6, in double.
TEST(Allocation, KeepsTheLargestScaleWhereRowsSitOnTheirBoundsInLargeUnits) {
  const Eigen::Matrix3d without = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 1, 1, 1, 0).finished();  // row 0: u = w
  for (const double units : {1e6, 1e3}) {  // u_z = (0, 0, units): w scaled to row 0's bound
    const double lower[3] = {-units, -units, -units}, upper[3] = {units, units, units};
    const double command[3] = {3 * units + 0.4, 5 * units + 0.4, 2 * units};
    const Eigen::Vector3d expected(units, units, 0);
    Eigen::Vector3d applied, uz;
    EXPECT_EQ(hofa::detail::hofa_allocate(3, 2, without.data(), lower, upper, command, applied.data(), uz.data()),
              HOFA_ALLOCATION_UZ2_SCALED);
    EXPECT_LT((applied - expected).cwiseAbs().maxCoeff(), 1e-9 * units) << units;
    const Eigen::Matrix3f P = without.cast<float>();
    const Eigen::Vector3f lower_f = Eigen::Vector3d(lower).cast<float>(), upper_f = Eigen::Vector3d(upper).cast<float>(),
                          command_f = Eigen::Vector3d(command).cast<float>();
    Eigen::Vector3f applied_f, uz_f;
    EXPECT_EQ(allocate_in_float(3, 2, P.data(), lower_f.data(), upper_f.data(), command_f.data(), applied_f.data(),
                                uz_f.data()),
              HOFA_ALLOCATION_UZ2_SCALED);
    EXPECT_LT((applied_f.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5 * units) << units;
  }
  // u = (s1 + w, s1 - w, s2) with the first two in [1e6, 2e6]: w scaled to 1e6 / 2, s1 to 1.5e6
  const Eigen::Matrix3d parallel = (Eigen::Matrix3d() << 1, 0, 1, 1, 0, -1, 0, 1, 0).finished();
  const double lower[3] = {1e6, 1e6, -1}, upper[3] = {2e6, 2e6, 1}, command[3] = {4800000.3, 2400000, 0.5};
  Eigen::Vector3d applied, uz;
  EXPECT_EQ(hofa::detail::hofa_allocate(3, 2, parallel.data(), lower, upper, command, applied.data(), uz.data()),
            HOFA_ALLOCATION_UZ2_SCALED);
  EXPECT_LT((applied - Eigen::Vector3d(2e6, 1e6, 0.5)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(uz[2], 1e6 / 2, 1e-3);
}

// The rotor-force bicopter's mixer (u_z1 = (f1 + f2)/m, u_z2 = L (f2 - f1)/J, 0 <= f <= 7 N): a
// differential command beyond what 7 N leaves is kept by trading collective thrust; one beyond
// 7 N of difference is scaled to it.
TEST(Allocation, TheBicoptersRotorsKeepTheAttitudeCommandFirst) {
  const double m = 1.2, L = 0.2, J = 0.015, lower[2] = {0, 0}, upper[2] = {7, 7};
  Eigen::Matrix2d P;  // u = P u_z: f1 = (m T - J a / L)/2, f2 = (m T + J a / L)/2
  P << m / 2, -J / (2 * L), m / 2, J / (2 * L);
  Eigen::Vector2d applied, uz;
  const Eigen::Vector2d climb = P * Eigen::Vector2d(12, 80);  // f = (4.2, 10.2): over 7
  EXPECT_EQ(hofa::detail::hofa_allocate(2, 1, P.data(), lower, upper, climb.data(), applied.data(), uz.data()),
            HOFA_ALLOCATION_UZ1_MOVED);
  EXPECT_NEAR(uz[1], 80, 1e-12);      // the attitude command whole
  EXPECT_NEAR(applied[1], 7, 1e-12);  // the thrust the most it leaves: f2 at 7, f1 = 7 - J a / L
  EXPECT_NEAR(applied[0], 7 - 80 * J / L, 1e-12);
  const Eigen::Vector2d flip = P * Eigen::Vector2d(8, 1000);  // a difference of 75 N: none holds it
  EXPECT_EQ(hofa::detail::hofa_allocate(2, 1, P.data(), lower, upper, flip.data(), applied.data(), uz.data()),
            HOFA_ALLOCATION_UZ2_SCALED);
  EXPECT_NEAR(uz[1], 7 * L / J, 1e-9);  // scaled to 7 N of difference
  EXPECT_NEAR(applied[0], 0, 1e-12);
  EXPECT_NEAR(applied[1], 7, 1e-12);
}

}  // namespace

namespace {

// hofa::ExactController without its fused loop: the runtime's sample by sample.
class SampleBySample final : public hofa::Controller {
 public:
  explicit SampleBySample(hofa::ExactController& exact) : exact_(exact) {}
  std::string name() const override { return "sample by sample"; }
  void input(double t, const VectorXd& state, const MatrixXd& reference, bool sample, Eigen::Ref<VectorXd> u) override {
    exact_.estimated_disturbances(disturbances_);  // the observer's, where the loop has one
    exact_.input(t, state, reference, sample, u);
    authority_lost_ = exact_.authority_lost();
  }

 private:
  hofa::ExactController& exact_;
};

// The bicopter's mission (models/bicopter_mission.yaml) flown with 10% more mass than the law
// knows on rotors limited to 0..6.5 N (not 7), which the climbs reach.
struct HeavyBicopter {
  explicit HeavyBicopter(const hofa::Law& law)
      : settings{law.default_parameters(), law.default_gains(), 1e-2}, start(VectorXd::Zero(law.state_size())) {
    settings.input_lower = VectorXd::Zero(2);
    settings.input_upper = VectorXd::Constant(2, 6.5);
    options.duration = 14;
    options.effects.plant_parameters = settings.parameters;
    options.effects.plant_parameters[1] *= 1.1;  // m
    start[1] = 1;                                // z, the spec's start
  }
  hofa::LoopSettings settings;
  hofa::SimulationOptions options;
  VectorXd start;
};

}  // namespace

// The heavy bicopter: the allocated law's fused loop is the runtime's sample by sample, to the bit.
TEST(AllocatedLaw, TheFusedLoopIsTheRuntimesSampleBySampleWhereTheRotorsSaturate) {
  const hofa::Law law(hofa_test::laws::bicopter_mission());
  const HeavyBicopter flight(law);
  const hofa::LoopSettings& settings = flight.settings;
  const hofa::SimulationOptions& options = flight.options;
  const VectorXd& start = flight.start;
  hofa::ExactController allocated(law, settings);
  const hofa::Trajectory fused = hofa::simulate(law, allocated, settings, start, options);
  hofa::ExactController again(law, settings);
  SampleBySample one_by_one(again);
  const hofa::Trajectory runtime = hofa::simulate(law, one_by_one, settings, start, options);
  ASSERT_FALSE(fused.divergence);
  ASSERT_FALSE(runtime.divergence);
  EXPECT_EQ(fused.state, runtime.state);
  EXPECT_EQ(fused.input, runtime.input);
  EXPECT_EQ(fused.saturated_samples, runtime.saturated_samples);
  EXPECT_GT(fused.saturated_samples[0] + fused.saturated_samples[1], 1000);  // the limits act
  EXPECT_EQ(fused.allocation_samples, runtime.allocation_samples);  // where the loops lost authority
  ASSERT_EQ(fused.allocation_samples.size(), 3U);
  EXPECT_GT(fused.allocation_samples[0], 100);  // u_z1 held or moved
  RecordProperty("uz1_moved", static_cast<int>(fused.allocation_samples[0]));
  RecordProperty("uz2_scaled", static_cast<int>(fused.allocation_samples[1]));
  RecordProperty("clipped", static_cast<int>(fused.allocation_samples[2]));
}

// A law without an allocated law (a C target from a spec without limits, given limits at run
// time) runs saturated, not unlimited: u_z1 held within its range, the input clipped at the
// plant, every loop's authority lost where it is, as --limits saturate flies the full law.
TEST(AllocatedLaw, ALawWithoutOneRunsSaturated) {
  hofa_law_v1 without = hofa_test::laws::bicopter_mission();
  without.allocated_law = nullptr;
  const hofa::Law full(hofa_test::laws::bicopter_mission()), bare(without);
  const HeavyBicopter flight(full);
  const hofa::LoopSettings& settings = flight.settings;
  const hofa::SimulationOptions& options = flight.options;
  const VectorXd& start = flight.start;
  hofa::ExactController fallback(bare, settings), allocated(full, settings);
  const hofa::Trajectory a = hofa::simulate(bare, fallback, settings, start, options);
  const hofa::Trajectory b = hofa::simulate(full, allocated, settings, start, options);
  hofa::LoopSettings saturating = settings;
  saturating.limiting = hofa::LoopSettings::Limiting::saturated;
  hofa::ExactController saturated(full, saturating);
  const hofa::Trajectory c = hofa::simulate(full, saturated, saturating, start, options);
  EXPECT_EQ(a.state, c.state);
  EXPECT_EQ(a.allocation_samples, c.allocation_samples);
  EXPECT_GT(a.allocation_samples[2], 100);  // clipped behind the law
  EXPECT_NE(a.state, b.state);  // not the allocated law's flight
  EXPECT_EQ(b.allocation_samples[2], 0);
}
