// The baselines beside the exact law, compiled in: the cascaded PID reads a raw-force model's
// mass and inertia from the plant.
#include <hofa/law_abi.h>  // before the generated headers: enables their law_v1()
#include <planar_quadrotor/planar_quadrotor.h>
#include <planar_quadrotor_forces/planar_quadrotor_forces.h>

#include <hofa/controllers.h>
#include <hofa/simulation.h>

#include <cmath>
#include <vector>

#include "test_util.h"

namespace {

hofa::LoopSettings defaults(const hofa::Law& law) { return {law.default_parameters(), law.default_gains(), 1e-2}; }

}  // namespace

// The cascaded PID reads gravity and the input gains from the plant: on the raw-force model
// (F = m u1, tau = I u2) its loops are the seed's, so it tracks with the seed's figures.
TEST(PidBaseline, ReadsTheMassAndInertiaOfARawForceModel) {
  const hofa::Law seed(planar_quadrotor::law_v1()), forces(planar_quadrotor_forces::law_v1());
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
