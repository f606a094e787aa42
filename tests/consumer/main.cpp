// Evaluate the generated law once, then close the loop with hofa::runtime and check that the
// nonlinear closed loop is the linear one the spec assigned.
#include <hofa/law_abi.h>  // first: enables planar_quadrotor::law_v1()
#include <planar_quadrotor/planar_quadrotor.h>

#include <hofa/controllers.h>
#include <hofa/simulation.h>

#include <cstdio>

namespace pq = planar_quadrotor;

int main() {
  // The generated API: fixed-size Eigen types, defaults from the spec, noexcept, no allocation.
  pq::State state = pq::State::Zero();
  const pq::ReferenceJets reference = pq::reference_jets(0.0);
  int guard_activations = 0;
  const pq::Input u = pq::exact_law(state, reference, pq::default_parameters(), pq::default_gains(),
                                    pq::kDefaultGuardMargin, &guard_activations);
  std::printf("u at rest: %s = %.6f, %s = %.6f\n", pq::kInputNames[0], u[0], pq::kInputNames[1], u[1]);

  // The runtime: 5 s in continuous time beside the assigned linear closed loop.
  const hofa::Law law(pq::law_v1());
  const hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  hofa::ExactController controller(law, settings);
  hofa::SimulationOptions options;
  options.duration = 5;
  options.continuous = true;
  const auto run = hofa::simulate(law, controller, settings, Eigen::VectorXd::Zero(law.state_size()), options);
  const auto metrics = hofa::output_metrics(run);
  for (std::size_t o = 0; o < metrics.size(); ++o) {
    std::printf("%s: max deviation from linear %.3e\n", law.output_names()[o].c_str(),
                metrics[o].max_deviation_from_linear);
    if (metrics[o].max_deviation_from_linear > 1e-8) return 1;
  }
  return 0;
}
