// The baselines beside the exact law, compiled in: the linear baseline (pole placement on the
// linearization at the first reference, linear_baseline.h) has the design's closed-loop poles on
// every shipped model and tracks the seed like the exact law; its other paths (MIMO pole
// placement, the refusals) on hand-made laws; the cascaded PID reads a raw-force model's mass
// and inertia from the plant.

#include <hofa/controllers.h>
#include <hofa/error.h>
#include <hofa/linear_baseline.h>
#include <hofa/pole_placement.h>
#include <hofa/simulation.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "generated_laws.h"
#include "test_util.h"

namespace {

hofa::LoopSettings defaults(const hofa::Law& law) { return {law.default_parameters(), law.default_gains(), 1e-2}; }

// The roots of the design's characteristic polynomials, all outputs.
std::vector<std::complex<double>> design_roots(const hofa::Law& law, const Eigen::VectorXd& gains) {
  const hofa::detail::GainsLayout layout = law.gains_layout();
  std::vector<std::complex<double>> roots;
  for (int o = 0; o < law.outputs(); ++o) {
    const Eigen::VectorXcd r = hofa::polynomial_roots(gains.segment(layout.characteristic(o), layout.degrees[o]));
    roots.insert(roots.end(), r.data(), r.data() + r.size());
  }
  return roots;
}

std::vector<std::complex<double>> sorted(std::vector<std::complex<double>> z) {
  std::sort(z.begin(), z.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return z;
}

// Values grouped where within 5% of each other (the designs' distinct roots are further apart),
// each group's mean and count, in the order of the sorted values.
struct Cluster {
  std::complex<double> mean;
  int count;
};

std::vector<Cluster> clusters(const std::vector<std::complex<double>>& values) {
  std::vector<Cluster> result;
  std::vector<std::complex<double>> first;
  for (const auto& z : values) {
    std::size_t i = 0;
    while (i < first.size() && std::abs(z - first[i]) > 0.05 * std::abs(z)) ++i;
    if (i == first.size()) first.push_back(z), result.push_back({0, 0});
    result[i].mean += z, ++result[i].count;
  }
  for (Cluster& c : result) c.mean /= double(c.count);
  return result;
}

// How far the eigenvalues of A - B K are from the design's roots, relative to the root:
//   eigenvalues   each beside the root of the same rank (both sorted): a k-fold root is only
//                 determined to about the k-th root of round-off, so this one is recorded;
//   clusters      the mean of each cluster of eigenvalues against the mean of the design's
//                 roots there, with as many members (well conditioned, like the coefficients);
//   coefficients  det(s I - (A - B K)) against the product of the design's polynomials.
struct PoleErrors {
  double eigenvalues = 0, clusters = 0, coefficients = 0;
};

PoleErrors pole_errors(const hofa::Law& law, const Eigen::VectorXd& gains, const Eigen::MatrixXd& closed_loop) {
  const Eigen::VectorXcd computed = Eigen::EigenSolver<Eigen::MatrixXd>(closed_loop, false).eigenvalues();
  const auto eigenvalues = sorted({computed.data(), computed.data() + computed.size()});
  const auto roots = sorted(design_roots(law, gains));
  PoleErrors errors;
  EXPECT_EQ(eigenvalues.size(), roots.size()) << law.model();
  for (std::size_t i = 0; i < std::min(eigenvalues.size(), roots.size()); ++i) {
    errors.eigenvalues = hofa_test::larger(errors.eigenvalues, std::abs(eigenvalues[i] - roots[i]) / std::abs(roots[i]));
  }
  const auto design = clusters(roots), closed = clusters(eigenvalues);
  EXPECT_EQ(design.size(), closed.size()) << law.model();
  for (std::size_t i = 0; i < std::min(design.size(), closed.size()); ++i) {
    EXPECT_EQ(closed[i].count, design[i].count) << law.model() << ": eigenvalues near " << design[i].mean;
    errors.clusters = hofa_test::larger(errors.clusters, std::abs(closed[i].mean - design[i].mean) / std::abs(design[i].mean));
  }
  Eigen::VectorXd target(0);
  const hofa::detail::GainsLayout layout = law.gains_layout();
  for (int o = 0; o < law.outputs(); ++o) {
    target = hofa::polynomial_product(target, gains.segment(layout.characteristic(o), layout.degrees[o]));
  }
  errors.coefficients = hofa::polynomial_distance(hofa::characteristic_polynomial(closed_loop), target);
  return errors;
}

}  // namespace

// On every shipped model the linearization at the first reference is decouplable with the
// design's degrees, and A - B K has the design's poles: each cluster of eigenvalues at a root and
// the coefficients to 1e-6 relative (a single eigenvalue of the quadruple root of (s+6)^4 only to
// about the fourth root of round-off: recorded, bounded loosely).
TEST(LinearBaseline, ClosedLoopPolesAreTheDesignsOnEveryModel) {
  for (const hofa_law_v1* c : {&hofa_test::laws::planar_quadrotor(), &hofa_test::laws::planar_quadrotor_rotors(),
                               &hofa_test::laws::planar_quadrotor_forces(), &hofa_test::laws::two_link_arm(),
                               &hofa_test::laws::flexible_joint(), &hofa_test::laws::quadrotor_6dof()}) {
    const hofa::Law law(*c);
    const hofa::LinearBaseline baseline(law, defaults(law));
    EXPECT_EQ(baseline.construction(), hofa::LinearBaseline::Construction::decoupled) << law.model();
    const hofa::Linearization& lin = baseline.linearization();
    const PoleErrors errors = pole_errors(law, law.default_gains(), lin.A - lin.B * baseline.feedback());
    std::printf("%s: eigenvalues %.3g, clusters %.3g, coefficients %.3g (relative)\n", law.model().c_str(),
                errors.eigenvalues, errors.clusters, errors.coefficients);
    RecordProperty(law.model() + "_eigenvalue_error", hofa_test::figure(errors.eigenvalues));
    RecordProperty(law.model() + "_cluster_error", hofa_test::figure(errors.clusters));
    RecordProperty(law.model() + "_coefficient_error", hofa_test::figure(errors.coefficients));
    EXPECT_LE(errors.clusters, 1e-6) << law.model();
    EXPECT_LE(errors.coefficients, 1e-6) << law.model();
    EXPECT_LE(errors.eigenvalues, 1e-2) << law.model();
  }
}

// The seed at 1 kHz: the linear baseline tracks like the cascaded PID, whose hover linearization
// has the same poles and transfer (x and z steady RMS within 1%), and within 5% of the exact law,
// measured beside both.
TEST(LinearBaseline, TracksTheSeedLikeThePidAndTheExactLaw) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  hofa::ExactController exact(law, defaults(law));
  hofa::PidController pid(law, defaults(law));
  hofa::LinearBaseline linear(law, defaults(law));
  std::vector<std::vector<hofa::OutputMetrics>> metrics;
  for (hofa::Controller* controller : std::vector<hofa::Controller*>{&exact, &pid, &linear}) {
    metrics.push_back(hofa::output_metrics(
        hofa::simulate(law, *controller, defaults(law), Eigen::VectorXd::Zero(law.state_size()), {})));
  }
  for (int o = 0; o < law.outputs(); ++o) {
    const double hofa_rms = metrics[0][o].steady_rms_error, pid_rms = metrics[1][o].steady_rms_error,
                 linear_rms = metrics[2][o].steady_rms_error;
    const std::string name = law.output_names()[o];
    std::printf("%s steady RMS: hofa %.4e, pid %.4e, linear %.4e\n", name.c_str(), hofa_rms, pid_rms, linear_rms);
    RecordProperty(name + "_steady_rms_hofa", hofa_test::figure(hofa_rms));
    RecordProperty(name + "_steady_rms_pid", hofa_test::figure(pid_rms));
    RecordProperty(name + "_steady_rms_linear", hofa_test::figure(linear_rms));
    EXPECT_LE(std::abs(linear_rms - pid_rms), 0.01 * pid_rms) << name;
    EXPECT_LE(std::abs(linear_rms - hofa_rms), 0.05 * hofa_rms) << name;
  }
}

// The general path on a real linearization: place_poles() on the seed's (A, B), with the product
// of the design's polynomials, gives it those poles too (the decoupled law is not the only K).
TEST(LinearBaseline, PolePlacementGivesTheSeedsLinearizationTheDesignsPoles) {
  const hofa::Law law(hofa_test::laws::planar_quadrotor());
  const hofa::LinearBaseline baseline(law, defaults(law));
  const hofa::Linearization& lin = baseline.linearization();
  EXPECT_EQ(hofa::controllability_rank(lin.A, lin.B), law.state_size());
  const Eigen::MatrixXd K = hofa::place_poles(lin.A, lin.B, baseline.target_polynomial());
  const PoleErrors errors = pole_errors(law, law.default_gains(), lin.A - lin.B * K);
  RecordProperty("cluster_error", hofa_test::figure(errors.clusters));
  RecordProperty("coefficient_error", hofa_test::figure(errors.coefficients));
  EXPECT_LE(errors.clusters, 1e-6);
  EXPECT_LE(errors.coefficients, 1e-6);
}

namespace {

// Hand-made laws of two coordinates, one input and one output y = q1 (order 2, no parameters),
// for the paths no shipped model takes: the plant, the design's degree (2 or 4) with the
// characteristic (s+2)^d and transfer 1, and the reference.
using Plant = void (*)(const double* s, const double* u, const double* p, double* ds);
using References = void (*)(double t, double* r);

hofa_law_v1 hand_made(Plant plant, int degree, References reference) {
  static const char* const state_names[] = {"q1", "q2", "q1'", "q2'"};
  static const char* const input_names[] = {"u"};
  static const char* const output_names[] = {"y"};
  static const char* const gain_names[] = {"a_0", "a_1", "a_2", "a_3", "b_0"};
  static const int degrees[] = {2, 4};
  static const double gains[][5] = {{4, 4, 4}, {16, 32, 24, 8, 16}};  // (s+2)^2, (s+2)^4; b_0 = a_0
  static const int one = 1;
  static const double output_map[] = {1, 0}, input_map[] = {1};
  const int which = degree == 4;
  hofa_law_v1 c{};
  c.abi_version = HOFA_LAW_ABI_VERSION;
  c.model = "hand_made", c.tool_version = "test", c.spec_digest = "0", c.method = "none";
  c.order = 2, c.coordinates = 2, c.inputs = 1, c.state_size = 4, c.parameters = 0, c.outputs = 1;
  c.reference_jet_count = 1, c.gains = degree + 1, c.output_jet_count = degree;
  c.state_names = state_names, c.input_names = input_names, c.output_names = output_names;
  c.gain_names = gain_names;
  c.output_degrees = &degrees[which], c.numerator_terms = &one, c.default_gains = gains[which];
  c.output_map = output_map, c.input_map = input_map;
  c.plant = plant;
  c.reference_jets = reference;
  // The linear loop starts from (y, y', 0, 0): only the tracking figures are read here.
  c.output_jets = [](const double* s, const double*, const double*, const double*, double, double* jets) {
    jets[0] = s[0], jets[1] = s[2];
    return 0;
  };
  return c;
}

void step_up(double t, double* r) { r[0] = 1 - 0.5 * std::exp(-t); }  // 0.5 at t = 0, then 1

// q1'' = sin(q2) + u, q2'' = u: u reaches y'' directly (relative degree 2, design degree 4),
// controllable through q2.
void coupled(const double* s, const double* u, const double*, double* ds) {
  ds[0] = s[2], ds[1] = s[3], ds[2] = std::sin(s[1]) + u[0], ds[3] = u[0];
}

// q1'' = u, q2'' = -q2 - q2': q2 is beyond any input.
void uncontrollable(const double* s, const double* u, const double*, double* ds) {
  ds[0] = s[2], ds[1] = s[3], ds[2] = u[0], ds[3] = -s[1] - s[3];
}

// q1'' = u, q2'' = 1: q2 accelerates whatever the input.
void falling(const double* s, const double* u, const double*, double* ds) {
  ds[0] = s[2], ds[1] = s[3], ds[2] = u[0], ds[3] = 1;
}

// y'' = -y - y' + q2', q2'' = -q2 - q2' + u: y = s u / (s^2 + s + 1)^2, a zero at s = 0.
void washout(const double* s, const double* u, const double*, double* ds) {
  ds[0] = s[2], ds[1] = s[3], ds[2] = -s[0] - s[2] + s[3], ds[3] = -s[1] - s[3] + u[0];
}

void at_rest(double, double* r) { r[0] = 0; }

std::string refusal(const hofa_law_v1& c) {
  const hofa::Law law(c);
  try {
    const hofa::LinearBaseline baseline(law, defaults(law));
  } catch (const hofa::Error& e) {
    return e.what();
  }
  return "no refusal";
}

}  // namespace

// Not decouplable (relative degree 2, design degree 4) but controllable: the MIMO pole placement
// places (s+2)^4, and the static feedforward makes y follow r from 0.5 to 1 (from rest at y = 0).
TEST(LinearBaseline, PlacesThePolesWhereTheLinearizationIsNotDecouplable) {
  const hofa_law_v1 c = hand_made(coupled, 4, step_up);
  const hofa::Law law(c);
  hofa::LinearBaseline baseline(law, defaults(law));
  EXPECT_EQ(baseline.construction(), hofa::LinearBaseline::Construction::pole_placement);
  const hofa::Linearization& lin = baseline.linearization();
  EXPECT_NEAR(lin.state[0], 0.5, 1e-12);  // y = r(0)
  const PoleErrors errors = pole_errors(law, law.default_gains(), lin.A - lin.B * baseline.feedback());
  RecordProperty("cluster_error", hofa_test::figure(errors.clusters));
  RecordProperty("coefficient_error", hofa_test::figure(errors.coefficients));
  EXPECT_LE(errors.clusters, 1e-6);
  EXPECT_LE(errors.coefficients, 1e-6);
  hofa::SimulationOptions options;
  options.duration = 20;
  const auto run = hofa::simulate(law, baseline, defaults(law), Eigen::VectorXd::Zero(4), options);
  const auto metrics = hofa::output_metrics(run);
  const double final_error = std::abs(run.output(run.time.size() - 1, 0) - run.reference(run.time.size() - 1, 0));
  std::printf("steady RMS %.3g, final error %.3g\n", metrics[0].steady_rms_error, final_error);
  RecordProperty("steady_rms_error", hofa_test::figure(metrics[0].steady_rms_error));
  EXPECT_LE(metrics[0].steady_rms_error, 1e-3);
  EXPECT_LE(final_error, 1e-6);
}

TEST(LinearBaseline, RefusesWhatItCannotPlace) {
  EXPECT_EQ(refusal(hand_made(uncontrollable, 4, step_up)),
            "error: --baseline linear: the linearization at the first reference is neither decouplable (output 'y' "
            "has relative degree 2 on it, its design degree 4) nor controllable (rank 2 of 4)");
  EXPECT_EQ(refusal(hand_made(coupled, 2, step_up)),
            "error: --baseline linear: the design's closed-loop degrees sum to 2 but the state has 4 entries (the "
            "baseline places exactly the design's poles)");
  EXPECT_EQ(refusal(hand_made(falling, 4, step_up)),
            "error: --baseline linear: no equilibrium at the first reference (Newton's method from u = 0 ends with a "
            "residual of 1 in q2'' = 0)");
  hofa_law_v1 integral = hand_made(coupled, 4, step_up);
  const int integral_action[] = {1};
  integral.integral_action = integral_action;
  EXPECT_EQ(refusal(integral),
            "error: --baseline linear: the design has integral action, whose poles the baseline's state feedback "
            "cannot place (it has no integrators): compare the baseline with the design without integral: true");
  hofa_law_v1 two_inputs = hand_made(coupled, 4, step_up);
  two_inputs.inputs = 2;  // for one output: the equilibrium's equations would not be square
  EXPECT_EQ(refusal(two_inputs),
            "error: --baseline linear: the equilibrium needs as many controlled outputs as inputs (outputs: 1, "
            "inputs: 2)");
  EXPECT_EQ(refusal(hand_made(washout, 4, at_rest)),
            "error: --baseline linear: the linearization's DC gain is singular (a zero at s = 0): no static "
            "feedforward tracks the reference");
}

// The cascaded PID reads gravity and the input gains from the plant: on the raw-force model
// (F = m u1, tau = I u2) its loops are the seed's, so it tracks with the seed's figures.
TEST(PidBaseline, ReadsTheMassAndInertiaOfARawForceModel) {
  const hofa::Law seed(hofa_test::laws::planar_quadrotor()), forces(hofa_test::laws::planar_quadrotor_forces());
  std::vector<std::vector<hofa::OutputMetrics>> metrics;
  for (const hofa::Law* law : {&seed, &forces}) {
    hofa::PidController pid(*law, defaults(*law));
    metrics.push_back(hofa::output_metrics(
        hofa::simulate(*law, pid, defaults(*law), Eigen::VectorXd::Zero(law->state_size()), {})));
  }
  hofa_test::Comparison compare;
  for (int o = 0; o < seed.outputs(); ++o) {
    std::printf("%s steady RMS: seed %.6e, forces %.6e\n", seed.output_names()[o].c_str(),
                metrics[0][o].steady_rms_error, metrics[1][o].steady_rms_error);
    compare.relative(metrics[1][o].steady_rms_error, metrics[0][o].steady_rms_error, o);
    compare.relative(metrics[1][o].max_error, metrics[0][o].max_error, o);
  }
  compare.expect_at_most(1e-9, "steady_rms_and_max_error");
}
