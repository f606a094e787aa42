// The partition search's second stage (docs/spec.md "The partition search"): where no single
// input fits, u_z1 and u_z2 as combinations of the inputs read off B. The rotor-force models
// derive without their hofa: sections, and the law found flies the vehicle as the written one:
// the same inputs at random states and references (the partitions scale u_z differently).
#include <gtest/gtest.h>

#include <random>

#include "cli/closed_loop_evaluator.h"
#include "codegen/emit_controller.h"
#include "pipeline/pipeline.h"
#include "pipeline_util.h"

using hofa_test::without_partition;

TEST(PartitionSearch, FindsTheRotorForcePartitionsAmongInputCombinationsWithTheSameLaw) {
  for (const std::string model : {"planar_quadrotor_rotors", "bicopter_mission"}) {
    const hofa::Pipeline given(std::string(HOFA_SOURCE_DIR) + "/models/" + model + ".yaml");
    const hofa::Pipeline searched(without_partition(model));
    ASSERT_FALSE(searched.spec.partition.has_value());
    const hofa::Partition& p = searched.derivation.partition;
    EXPECT_EQ(p.z_names, given.derivation.partition.z_names) << model;
    ASSERT_EQ(p.uz_written.size(), 2u);
    EXPECT_EQ(p.uz_written[0].text, "f1 + f2") << model;
    EXPECT_EQ(p.uz_written[1].text, "-f1 + f2") << model;
    const hofa::ClosedLoopEvaluator a(given, 1e-2, hofa::spec_gain_values(given.derivation));
    const hofa::ClosedLoopEvaluator b(searched, 1e-2, hofa::spec_gain_values(searched.derivation));
    ASSERT_EQ(a.state_size(), b.state_size());
    std::mt19937 random(11);
    std::uniform_real_distribution<double> near(-0.5, 0.5);
    double worst = 0;
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd state(a.state_size());
      for (Eigen::Index i = 0; i < state.size(); ++i) state[i] = near(random);
      Eigen::MatrixXd r(a.outputs(), a.reference_jets());
      for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = near(random);
      Eigen::VectorXd ua, ub;
      a.exact_law(state, r, ua);
      b.exact_law(state, r, ub);
      ASSERT_EQ(ua.size(), ub.size());
      worst = std::max(worst, (ua - ub).cwiseAbs().maxCoeff() / (1 + ua.cwiseAbs().maxCoeff()));
    }
    EXPECT_LE(worst, 1e-12) << model;
  }
}
