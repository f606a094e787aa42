// The C header for firmware (hofa derive --target c): the index macros read the spec's entries,
// the limits are the spec's, and <model>_control_step takes each sample the way hofa sim takes
// it (the runtime's sampled loop under ExactController, with the same C law): on the rotor-force
// model, whose spec limits each rotor to [0, 0.8 m g] and whose P holds parameters, and on the
// seed, which has no limits; and with integral action, whose step keeps the integrals.
#include <hofa/controllers.h>
#include <hofa/sampled_loop.h>  // detail::limit_input: the plant's input
#include <hofa/simulation.h>
#include <hofa_c/planar_quadrotor/planar_quadrotor.h>
#include <hofa_c/planar_quadrotor_integral/planar_quadrotor_integral.h>
#include <hofa_c/planar_quadrotor_rotors/planar_quadrotor_rotors.h>
#include <planar_quadrotor_rotors/planar_quadrotor_rotors.h>  // the C++ header's index constants

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_util.h"

extern "C" const hofa_law_v1* planar_quadrotor_rotors_law_v1_entry(void);  // the C laws (tests/CMakeLists.txt)
extern "C" const hofa_law_v1* planar_quadrotor_integral_law_v1_entry(void);

namespace {

namespace pr = planar_quadrotor_rotors;

// The rotors' C law in the runtime, as hofa sim runs it, with the limits of `parameters`.
struct RuntimeLoop {
  explicit RuntimeLoop(const Eigen::VectorXd& parameters)
      : law(*planar_quadrotor_rotors_law_v1_entry()), settings{parameters, law.default_gains(), 1e-2} {
    settings.input_lower.resize(PLANAR_QUADROTOR_ROTORS_INPUTS);
    settings.input_upper.resize(PLANAR_QUADROTOR_ROTORS_INPUTS);
    planar_quadrotor_rotors_input_limits(parameters.data(), settings.input_lower.data(), settings.input_upper.data());
  }
  hofa::Law law;
  hofa::LoopSettings settings;
};

}  // namespace

// Each macro indexes the entry it names, in the spec's order: parameters {g, m, L, J}, the
// state (x, z, theta, x', z', theta'), the gains per output a_0.., then b_0...
TEST(CHeader, IndexMacrosReadTheSpecsEntries) {
  EXPECT_EQ(planar_quadrotor_default_parameters[PLANAR_QUADROTOR_PARAMETER_G], 9.8);
  EXPECT_EQ(planar_quadrotor_rotors_default_parameters[PLANAR_QUADROTOR_ROTORS_PARAMETER_G], 9.8);
  EXPECT_EQ(planar_quadrotor_rotors_default_parameters[PLANAR_QUADROTOR_ROTORS_PARAMETER_M], 1.5);
  EXPECT_EQ(planar_quadrotor_rotors_default_parameters[PLANAR_QUADROTOR_ROTORS_PARAMETER_L], 0.25);
  EXPECT_EQ(planar_quadrotor_rotors_default_parameters[PLANAR_QUADROTOR_ROTORS_PARAMETER_J], 0.02);
  EXPECT_EQ(PLANAR_QUADROTOR_ROTORS_PARAMETER_J, 3);
  EXPECT_EQ(std::string(planar_quadrotor_state_names[PLANAR_QUADROTOR_STATE_THETA_D1]), "theta'");
  EXPECT_EQ(PLANAR_QUADROTOR_STATE_X_D1, 3);
  EXPECT_EQ(std::string(planar_quadrotor_input_names[PLANAR_QUADROTOR_INPUT_U2]), "u2");
  EXPECT_EQ(std::string(planar_quadrotor_rotors_input_names[PLANAR_QUADROTOR_ROTORS_INPUT_F2]), "f2");
  EXPECT_EQ(planar_quadrotor_default_gains[PLANAR_QUADROTOR_GAIN_A_X_0], 1296.0);  // (s+6)^4
  EXPECT_EQ(planar_quadrotor_default_gains[PLANAR_QUADROTOR_GAIN_B_X_1], 432.0);   // 36/(s+6)^2 (s+6)^4
  EXPECT_EQ(planar_quadrotor_default_gains[PLANAR_QUADROTOR_GAIN_A_Z_1], 16.0);    // s^2 + 16 s + 64
  EXPECT_EQ(planar_quadrotor_default_gains[PLANAR_QUADROTOR_GAIN_B_Z_1], 8.0);     // 8/(s+8) (s^2 + 16 s + 64)
  EXPECT_EQ(std::string(planar_quadrotor_gain_names[PLANAR_QUADROTOR_GAIN_B_Z_0]), "b_z_0");
  EXPECT_EQ(std::string(planar_quadrotor_output_names[PLANAR_QUADROTOR_OUTPUT_Z]), "z");
  EXPECT_EQ(std::string(planar_quadrotor_singularity_names[PLANAR_QUADROTOR_SINGULARITY_DET_GAMMA]), "det_Gamma");
  EXPECT_EQ(std::string(planar_quadrotor_disturbance_names[PLANAR_QUADROTOR_DISTURBANCE_THETA]), "theta");
  // The reference's (o, k) at o + k outputs: r_z'' of the seed's 0.5 sin 2t at t = 0.3 is -2 sin 0.6.
  double reference[PLANAR_QUADROTOR_REFERENCE_SIZE];
  planar_quadrotor_reference_jets(0.3, reference);
  EXPECT_DOUBLE_EQ(reference[PLANAR_QUADROTOR_REFERENCE_Z_D2], -2 * std::sin(0.6));
  EXPECT_DOUBLE_EQ(reference[PLANAR_QUADROTOR_REFERENCE_X_D1], std::cos(0.3));
  // The C++ header's constants are the macros.
  static_assert(pr::index::PARAMETER_J == PLANAR_QUADROTOR_ROTORS_PARAMETER_J && pr::index::STATE_THETA_D1 == 5);
  EXPECT_EQ(pr::kDefaultParameters[pr::index::PARAMETER_M], 1.5);
  EXPECT_EQ(std::string(pr::kGainNames[pr::index::GAIN_B_X_2]), "b_x_2");
}

// The spec's limits, f1 and f2 within [0, 0.8 m g]: at its values 11.76 N exactly rounded (the
// bounds hofa sim applies), and evaluated at other parameters by input_limits.
TEST(CHeader, TheLimitsAreTheSpecs) {
  EXPECT_EQ(PLANAR_QUADROTOR_LIMITED, 0);
  EXPECT_EQ(PLANAR_QUADROTOR_ROTORS_LIMITED, 1);
  for (int i = 0; i < PLANAR_QUADROTOR_ROTORS_INPUTS; ++i) {
    EXPECT_EQ(planar_quadrotor_rotors_default_input_lower[i], 0.0);
    EXPECT_EQ(planar_quadrotor_rotors_default_input_upper[i], 11.76);
  }
  double parameters[PLANAR_QUADROTOR_ROTORS_PARAMETERS], lower[2], upper[2];
  for (int i = 0; i < PLANAR_QUADROTOR_ROTORS_PARAMETERS; ++i) parameters[i] = planar_quadrotor_rotors_default_parameters[i];
  planar_quadrotor_rotors_input_limits(parameters, lower, upper);
  EXPECT_EQ(lower[PLANAR_QUADROTOR_ROTORS_INPUT_F1], 0.0);
  EXPECT_NEAR(upper[PLANAR_QUADROTOR_ROTORS_INPUT_F2], 11.76, 2e-15);  // 0.8 g m in double
  parameters[PLANAR_QUADROTOR_ROTORS_PARAMETER_M] = 3.0;  // twice the mass: twice the rotors' reach
  planar_quadrotor_rotors_input_limits(parameters, lower, upper);
  EXPECT_NEAR(upper[PLANAR_QUADROTOR_ROTORS_INPUT_F1], 23.52, 4e-15);
  // u_z1 = (f1 + f2)/m: from 0 to 2 0.8 g = 15.68 m/s^2, whatever the mass.
  double uz1_lower[1], uz1_upper[1];
  EXPECT_EQ(planar_quadrotor_rotors_uz1_range(parameters, lower, upper, 1e-2, uz1_lower, uz1_upper), 0);
  EXPECT_EQ(uz1_lower[0], 0.0);
  EXPECT_NEAR(uz1_upper[0], 15.68, 4e-15);
}

// At random states and times, half of them far from hover so that the limits act: the C control
// step is the runtime's sample to the bit (ExactController's input, the allocated law: u_z1
// held, the input allocated within the limits, then the clip at the plant's input), its
// saturation flags and guard activations too.
TEST(CHeader, TheControlStepIsTheRuntimesSample) {
  const RuntimeLoop loop(Eigen::Map<const Eigen::VectorXd>(planar_quadrotor_rotors_default_parameters, 4));
  hofa_test::RandomPoints random;
  int at_lower = 0, at_upper = 0, free = 0, activations = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double spread = trial % 2 == 0 ? 0.1 : 1.0;
    Eigen::VectorXd state(PLANAR_QUADROTOR_ROTORS_STATE_SIZE);
    for (int i = 0; i < state.size(); ++i) state[i] = random.uniform(-spread, spread);
    const double t = random.uniform(0, 10), margin = trial % 10 == 0 ? 1e6 : 1e-2;  // a tenth clipped by the guard
    Eigen::MatrixXd reference(PLANAR_QUADROTOR_ROTORS_OUTPUTS, PLANAR_QUADROTOR_ROTORS_REFERENCE_JETS);
    loop.law.c().reference_jets(t, reference.data());
    hofa::LoopSettings settings = loop.settings;
    settings.guard_margin = margin;
    hofa::ExactController runtime(loop.law, settings);  // its u_z1 range counted once, as the step counts it
    Eigen::VectorXd expected(PLANAR_QUADROTOR_ROTORS_INPUTS);
    runtime.input(t, state, reference, true, expected);
    int expected_saturated[2];
    for (int i = 0; i < 2; ++i) {
      expected_saturated[i] = hofa::detail::limit_input(expected[i], settings.input_lower[i], settings.input_upper[i]);
    }
    double input[2];
    int saturated[2];
    const int counted = planar_quadrotor_rotors_control_step(state.data(), t, settings.parameters.data(),
                                                             settings.gains.data(), margin, input, saturated);
    EXPECT_EQ(counted, runtime.guard_activations()) << trial;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(input[i], expected[i]) << "trial " << trial << " input " << i;
      EXPECT_EQ(saturated[i], expected_saturated[i]) << "trial " << trial << " input " << i;
      at_lower += saturated[i] && input[i] == settings.input_lower[i];
      at_upper += saturated[i] && input[i] == settings.input_upper[i];
      free += !saturated[i];
    }
    activations += counted;
  }
  RecordProperty("at_lower", at_lower), RecordProperty("at_upper", at_upper), RecordProperty("free", free);
  EXPECT_GE(at_lower, 100);
  EXPECT_GE(at_upper, 100);
  EXPECT_GE(free, 100);
  EXPECT_GE(activations, 100);
}

// A closed loop started 1 m low and tilted: hofa::simulate with the C law (what hofa sim runs)
// applies at each sample what the C control step gives for the recorded state, and the samples
// at a limit are those it flags.
TEST(CHeader, TheControlStepFliesTheRuntimesLoop) {
  const RuntimeLoop loop(Eigen::Map<const Eigen::VectorXd>(planar_quadrotor_rotors_default_parameters, 4));
  hofa::ExactController controller(loop.law, loop.settings);
  hofa::SimulationOptions options;
  options.duration = 3;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(PLANAR_QUADROTOR_ROTORS_STATE_SIZE);
  start[PLANAR_QUADROTOR_ROTORS_STATE_Z] = -1;
  start[PLANAR_QUADROTOR_ROTORS_STATE_THETA] = 0.3;
  const hofa::Trajectory run = hofa::simulate(loop.law, controller, loop.settings, start, options);
  ASSERT_FALSE(run.divergence) << run.divergence->message;
  long saturated_samples[2] = {0, 0}, differing = 0;
  int activations = 0;
  for (Eigen::Index k = 0; k < run.state.rows(); ++k) {
    const Eigen::VectorXd state = run.state.row(k).transpose();
    double input[2];
    int saturated[2];
    activations += planar_quadrotor_rotors_control_step(state.data(), run.time[static_cast<std::size_t>(k)],
                                                        loop.settings.parameters.data(), loop.settings.gains.data(),
                                                        loop.settings.guard_margin, input, saturated);
    for (int i = 0; i < 2; ++i) {
      differing += input[i] != run.input(k, i);
      saturated_samples[i] += saturated[i];
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(saturated_samples[0], run.saturated_samples[0]);
  EXPECT_EQ(saturated_samples[1], run.saturated_samples[1]);
  EXPECT_EQ(activations, run.guard_activations);
  RecordProperty("saturated_f1", static_cast<int>(run.saturated_samples[0]));
  RecordProperty("saturated_f2", static_cast<int>(run.saturated_samples[1]));
  EXPECT_GE(run.saturated_samples[0] + run.saturated_samples[1], 10);  // the climb hits a limit
}

// With integral action the control step keeps the integrals in the memory it is handed: over
// the states of hofa::simulate with the same C law (the held point, 10% more mass than the law
// knows, the thrust limited to fmax = 17.5 N, which the climb reaches), it gives the inputs
// applied and their limits' flags, to the bit, its integrals doing work and held at the limits.
TEST(CHeader, TheIntegralControlStepFliesTheRuntimesLoop) {
  const hofa::Law law(*planar_quadrotor_integral_law_v1_entry());
  hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  settings.parameters[PLANAR_QUADROTOR_INTEGRAL_PARAMETER_FMAX] = 17.5;
  settings.input_lower.resize(PLANAR_QUADROTOR_INTEGRAL_INPUTS);
  settings.input_upper.resize(PLANAR_QUADROTOR_INTEGRAL_INPUTS);
  planar_quadrotor_integral_input_limits(settings.parameters.data(), settings.input_lower.data(), settings.input_upper.data());
  hofa::ExactController controller(law, settings);
  hofa::SimulationOptions options;
  options.duration = 5;
  options.effects.plant_parameters = settings.parameters;
  options.effects.plant_parameters[PLANAR_QUADROTOR_INTEGRAL_PARAMETER_M] *= 1.1;
  const hofa::Trajectory run = hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(law.state_size()), options);
  ASSERT_FALSE(run.divergence) << run.divergence->message;
  planar_quadrotor_integral_integrals memory{};
  long differing = 0, saturated_samples = 0, held = 0;
  double largest = 0;
  for (Eigen::Index k = 0; k < run.state.rows(); ++k) {
    const Eigen::VectorXd state = run.state.row(k).transpose();
    double input[PLANAR_QUADROTOR_INTEGRAL_INPUTS];
    int saturated[PLANAR_QUADROTOR_INTEGRAL_INPUTS];
    (void)planar_quadrotor_integral_control_step(state.data(), &memory, run.time[static_cast<std::size_t>(k)],
                                                 settings.parameters.data(), settings.gains.data(), settings.guard_margin,
                                                 input, saturated);
    for (int i = 0; i < PLANAR_QUADROTOR_INTEGRAL_INPUTS; ++i) {
      differing += input[i] != run.input(k, i);
      saturated_samples += saturated[i];
    }
    held += memory.held;
    for (const double xi : memory.xi) largest = std::max(largest, std::abs(xi));
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(saturated_samples, run.saturated_samples[0] + run.saturated_samples[1]);
  EXPECT_GE(held, 100);       // the climb at the thrust limit
  EXPECT_GT(largest, 1e-3);  // the integrals hold the mass error's thrust
  RecordProperty("held_steps", static_cast<int>(held));
  RecordProperty("largest_integral", hofa_test::figure(largest));
}

// Without limits the control step is the exact law at the references of t, unclipped.
TEST(CHeader, WithoutLimitsTheControlStepIsTheExactLaw) {
  hofa_test::RandomPoints random;
  for (int trial = 0; trial < 1000; ++trial) {
    double state[PLANAR_QUADROTOR_STATE_SIZE], reference[PLANAR_QUADROTOR_REFERENCE_SIZE];
    for (double& s : state) s = random.uniform(-2, 2);
    const double t = random.uniform(0, 10);
    planar_quadrotor_reference_jets(t, reference);
    double expected[2], input[2];
    int saturated[2] = {-1, -1};
    const int counted = planar_quadrotor_exact_law(state, reference, planar_quadrotor_default_parameters,
                                                   planar_quadrotor_default_gains, 1e-2, expected);
    EXPECT_EQ(planar_quadrotor_control_step(state, t, planar_quadrotor_default_parameters, planar_quadrotor_default_gains,
                                            1e-2, input, saturated),
              counted);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(input[i], expected[i]) << trial;
      EXPECT_EQ(saturated[i], 0) << trial;
    }
  }
}
