// hofa_bench: derivation, the generated control laws against a hand-written one and against
// the same law without common-subexpression elimination, and closed-loop simulation.
// Reproduce: build/bench/hofa_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <hofa/law_abi.h>  // before the generated headers: enables their law_v1()
#include <bicopter_mission/bicopter_mission.h>
#include <bicopter_tight/bicopter_tight.h>
#include <planar_quadrotor/planar_quadrotor.h>
#include <quadrotor_6dof/quadrotor_6dof.h>
#include <quadrotor_6dof_no_cse/quadrotor_6dof_no_cse.h>

#include <hofa_c/planar_quadrotor/planar_quadrotor.h>                   // the C target, double
#include <hofa_c_float/planar_quadrotor_float/planar_quadrotor_float.h>  // and float

#include <hofa/controllers.h>
#include <hofa/path_design.h>
#include <hofa/reference_path.h>
#include <hofa/simulation.h>
#include <hofa/sweep.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <random>
#include <vector>

#include "cli/tune_command.h"
#include "handwritten/planar_quadrotor_laws.h"
#include "pipeline/pipeline.h"

namespace {

const std::string kModels = HOFA_SOURCE_DIR "/models/";

void BM_Derive(benchmark::State& state, const std::string& model) {
  for (auto _ : state) {
    const hofa::Pipeline pipeline(kModels + model + ".yaml");
    benchmark::DoNotOptimize(pipeline.emission.files.front().content.data());
  }
}
BENCHMARK_CAPTURE(BM_Derive, planar_quadrotor, std::string("planar_quadrotor"))->Name("BM_Derive/planar_quadrotor")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Derive, quadrotor_6dof, std::string("quadrotor_6dof"))->Name("BM_Derive/quadrotor_6dof")
    ->Unit(benchmark::kMillisecond);

// A fixed pool of random operating points away from the singular sets, cycled through.
template <typename State, typename ReferenceJets>
struct Points {
  std::vector<State> states;
  std::vector<ReferenceJets> references;
  explicit Points(double angle) {
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> uniform(-1, 1);
    for (int i = 0; i < 64; ++i) {
      State s;
      for (int j = 0; j < s.size(); ++j) s[j] = angle * uniform(random);
      ReferenceJets r;
      for (int j = 0; j < r.size(); ++j) r.data()[j] = uniform(random);
      states.push_back(s);
      references.push_back(r);
    }
  }
};

// One evaluation of `law(state, reference, parameters, gains)` per iteration, cycling through
// the points.
template <typename State, typename ReferenceJets, typename Parameters, typename Gains, typename Law>
void control(benchmark::State& state, const Points<State, ReferenceJets>& points, const Parameters& p,
             const Gains& k, Law law) {
  std::size_t i = 0;
  for (auto _ : state) {
    const auto u = law(points.states[i], points.references[i], p, k);
    benchmark::DoNotOptimize(u);
    i = (i + 1) & 63;
  }
}

namespace pq = planar_quadrotor;
namespace q6 = quadrotor_6dof;

void BM_Control_planar_quadrotor_generated(benchmark::State& state) {
  control(state, Points<pq::State, pq::ReferenceJets>(0.8), pq::default_parameters(), pq::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) { return pq::exact_law(s, r, p, k); });
}
BENCHMARK(BM_Control_planar_quadrotor_generated)->Name("BM_Control/planar_quadrotor/generated");

void BM_Control_planar_quadrotor_handwritten(benchmark::State& state) {
  control(state, Points<pq::State, pq::ReferenceJets>(0.8), pq::default_parameters(), pq::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) { return handwritten::exact_law(s, r, k, p[0]); });
}
BENCHMARK(BM_Control_planar_quadrotor_handwritten)->Name("BM_Control/planar_quadrotor/handwritten");

// The C target's seed law (a call into its static library, compiled -O3 like the rest).
void BM_Control_planar_quadrotor_c_double(benchmark::State& state) {
  control(state, Points<pq::State, pq::ReferenceJets>(0.8), pq::default_parameters(), pq::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) {
            pq::Input u;
            planar_quadrotor_exact_law(s.data(), r.data(), p.data(), k.data(), PLANAR_QUADROTOR_DEFAULT_GUARD_MARGIN,
                                       u.data());
            return u;
          });
}
BENCHMARK(BM_Control_planar_quadrotor_c_double)->Name("BM_Control/planar_quadrotor/c_double");

void BM_Control_planar_quadrotor_c_float(benchmark::State& state) {
  using FloatState = Eigen::Matrix<float, pq::kStateSize, 1>;
  using FloatReferences = Eigen::Matrix<float, pq::kOutputs, pq::kReferenceJets>;
  control(state, Points<FloatState, FloatReferences>(0.8f), pq::default_parameters().cast<float>().eval(),
          pq::default_gains().cast<float>().eval(), [](const auto& s, const auto& r, const auto& p, const auto& k) {
            Eigen::Matrix<float, pq::kInputs, 1> u;
            planar_quadrotor_float_exact_law(s.data(), r.data(), p.data(), k.data(),
                                             PLANAR_QUADROTOR_FLOAT_DEFAULT_GUARD_MARGIN, u.data());
            return u;
          });
}
BENCHMARK(BM_Control_planar_quadrotor_c_float)->Name("BM_Control/planar_quadrotor/c_float");

void BM_Control_6dof_generated(benchmark::State& state) {
  control(state, Points<q6::State, q6::ReferenceJets>(0.5), q6::default_parameters(), q6::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) { return q6::exact_law(s, r, p, k); });
}
BENCHMARK(BM_Control_6dof_generated)->Name("BM_Control/quadrotor_6dof/generated");

void BM_Control_6dof_no_cse(benchmark::State& state) {
  control(state, Points<q6::State, q6::ReferenceJets>(0.5), q6::default_parameters(), q6::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) {
            return quadrotor_6dof_no_cse::exact_law(s, r, p, k);
          });
}
BENCHMARK(BM_Control_6dof_no_cse)->Name("BM_Control/quadrotor_6dof/no_cse");

// The allocation (hofa/numerics/allocation.h) on the bicopter's rotors (0..7 N): the exact law at
// the points, the allocation of those inputs (most outside the box there) alone, and the
// allocated law whole (the saturated law, the allocation, and where u_z1 moved the paper form
// and the allocation again).
namespace bm = bicopter_mission;
const Points<bm::State, bm::ReferenceJets>& bicopter_points() {
  static const Points<bm::State, bm::ReferenceJets> points(0.8);
  return points;
}

void BM_Allocation_bicopter_exact_law(benchmark::State& state) {
  control(state, bicopter_points(), bm::default_parameters(), bm::default_gains(),
          [](const auto& s, const auto& r, const auto& p, const auto& k) { return bm::exact_law(s, r, p, k); });
}
BENCHMARK(BM_Allocation_bicopter_exact_law)->Name("BM_Allocation/bicopter_mission/exact_law");

// The allocation alone, over `commands` within 0..upper N, cycled through.
void allocate(benchmark::State& state, const std::vector<bm::Input>& commands, double upper) {
  const bm::InputMap P = bm::input_map_at(bm::default_parameters());
  const double lower[2] = {0, 0}, uppers[2] = {upper, upper};
  std::size_t i = 0;
  for (auto _ : state) {
    double applied[2], uz[2];
    benchmark::DoNotOptimize(bm::detail::hofa_allocate(2, 1, P.data(), lower, uppers, commands[i].data(), applied, uz));
    benchmark::DoNotOptimize(applied);
    i = i + 1 == commands.size() ? 0 : i + 1;
  }
  long outside = 0;
  for (const auto& u : commands) outside += u[0] < 0 || u[0] > upper || u[1] < 0 || u[1] > upper;
  state.counters["outside"] = static_cast<double>(outside) / static_cast<double>(commands.size());
}

// At the random points: most of the exact law's inputs there are outside 0..7 N.
void BM_Allocation_bicopter_allocation(benchmark::State& state) {
  const auto& points = bicopter_points();
  std::vector<bm::Input> commands;
  for (int i = 0; i < 64; ++i) {
    commands.push_back(bm::exact_law(points.states[i], points.references[i], bm::default_parameters(), bm::default_gains()));
  }
  allocate(state, commands, 7);
}
BENCHMARK(BM_Allocation_bicopter_allocation)->Name("BM_Allocation/bicopter_mission/allocation");

// Along a flight: the saturated law's inputs at each sample of the mission flown with 10% more
// mass than the law knows on 0..6.5 N rotors (test AllocatedLaw.TheFusedLoopIsTheRuntimesSample...).
void BM_Allocation_bicopter_allocation_in_flight(benchmark::State& state) {
  const hofa::Law law(bm::law_v1());
  hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  settings.input_lower = Eigen::VectorXd::Zero(2);
  settings.input_upper = Eigen::VectorXd::Constant(2, 6.5);
  hofa::SimulationOptions options;
  options.duration = 14;
  options.effects.plant_parameters = settings.parameters;
  options.effects.plant_parameters[1] *= 1.1;  // m
  Eigen::VectorXd start = Eigen::VectorXd::Zero(law.state_size());
  start[1] = 1;
  hofa::ExactController controller(law, settings);
  const hofa::Trajectory run = hofa::simulate(law, controller, settings, start, options);
  const bm::Uz1 uz1_lower = bm::Uz1::Constant(0), uz1_upper = bm::Uz1::Constant(13 / 1.2);
  std::vector<bm::Input> commands;
  for (Eigen::Index k = 0; k < run.state.rows(); ++k) {
    const bm::State s = run.state.row(k).transpose();
    commands.push_back(bm::saturated_law(s, bm::reference_jets(run.time[static_cast<std::size_t>(k)]),
                                         bm::default_parameters(), bm::default_gains(), uz1_lower, uz1_upper));
  }
  allocate(state, commands, 6.5);
}
BENCHMARK(BM_Allocation_bicopter_allocation_in_flight)->Name("BM_Allocation/bicopter_mission/allocation_in_flight");

void BM_Allocation_bicopter_allocated_law(benchmark::State& state) {
  const bm::Uz1 uz1_lower = bm::Uz1::Constant(0), uz1_upper = bm::Uz1::Constant(14 / 1.2);
  const bm::Input lower = bm::Input::Zero(), upper = bm::Input::Constant(7);
  control(state, bicopter_points(), bm::default_parameters(), bm::default_gains(),
          [&](const auto& s, const auto& r, const auto& p, const auto& k) {
            return bm::allocated_law(s, r, p, k, uz1_lower, uz1_upper, lower, upper);
          });
}
BENCHMARK(BM_Allocation_bicopter_allocated_law)->Name("BM_Allocation/bicopter_mission/allocated_law");

// Along the mission it was built for: the 7 N bicopter (docs/figures/bicopter_tight.yaml) flown
// allocated as `hofa sim` flies it (test Sim.TheTightBicopterKeepsItsAttitudeOnItsRotorsLimits),
// and at each of its samples the exact law, and the allocation of the saturated law's input
// (what allocated_law allocates), each cycled through the flight's 12,001 samples.
namespace bt = bicopter_tight;
struct TightFlight {
  std::vector<bt::State> states;
  std::vector<bt::ReferenceJets> references;
  std::vector<bt::Input> commands;
  TightFlight() {
    const hofa::Law law(bt::law_v1());
    hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
    settings.input_lower = Eigen::VectorXd::Zero(2);
    settings.input_upper = Eigen::VectorXd::Constant(2, 7);
    hofa::SimulationOptions options;
    options.duration = 12;
    Eigen::VectorXd start = Eigen::VectorXd::Zero(law.state_size());
    start[1] = 1;  // z
    hofa::ExactController controller(law, settings);
    const hofa::Trajectory run = hofa::simulate(law, controller, settings, start, options);
    const bt::Uz1 lower = bt::Uz1::Constant(0), upper = bt::Uz1::Constant(14 / 1.2);  // (f1 + f2) / m
    for (Eigen::Index k = 0; k < run.state.rows(); ++k) {
      states.push_back(run.state.row(k).transpose());
      references.push_back(bt::reference_jets(run.time[static_cast<std::size_t>(k)]));
      commands.push_back(bt::saturated_law(states.back(), references.back(), bt::default_parameters(),
                                           bt::default_gains(), lower, upper));
    }
  }
};
const TightFlight& tight_flight() {
  static const TightFlight flight;
  return flight;
}

void BM_Allocation_tight_exact_law(benchmark::State& state) {
  const TightFlight& flight = tight_flight();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bt::exact_law(flight.states[i], flight.references[i], bt::default_parameters(), bt::default_gains()));
    i = i + 1 == flight.states.size() ? 0 : i + 1;
  }
}
BENCHMARK(BM_Allocation_tight_exact_law)->Name("BM_Allocation/bicopter_tight/exact_law_in_flight");

void BM_Allocation_tight_allocation(benchmark::State& state) {
  const TightFlight& flight = tight_flight();
  const bt::InputMap P = bt::input_map_at(bt::default_parameters());
  const double lower[2] = {0, 0}, upper[2] = {7, 7};
  std::size_t i = 0;
  for (auto _ : state) {
    double applied[2], uz[2];
    benchmark::DoNotOptimize(bt::detail::hofa_allocate(2, 1, P.data(), lower, upper, flight.commands[i].data(), applied, uz));
    benchmark::DoNotOptimize(applied);
    i = i + 1 == flight.commands.size() ? 0 : i + 1;
  }
  long outside = 0;
  for (const auto& u : flight.commands) outside += u[0] < 0 || u[0] > 7 || u[1] < 0 || u[1] > 7;
  state.counters["outside"] = static_cast<double>(outside) / static_cast<double>(flight.commands.size());
}
BENCHMARK(BM_Allocation_tight_allocation)->Name("BM_Allocation/bicopter_tight/allocation_in_flight");

// The allocation of the 6-DOF's four inputs (u_z1 of two entries) at BM_Control/quadrotor_6dof/
// generated's points, within a box of each input's quartiles over them: most commands leave it
// (counter "outside"). Its P a permutation: entry by entry. Through a rotor mixer c = M u (an X
// quadrotor's four rotors: thrust, roll, pitch and yaw differentials), the box on c: M P dense, the
// closed form for two entries (hofa_allocation_plane), as an MJCF model's actuators allocate.
void allocate_6dof(benchmark::State& state, const Eigen::Matrix4d& M) {
  const Points<q6::State, q6::ReferenceJets> points(0.5);
  std::vector<q6::Input> commands;
  for (int i = 0; i < 64; ++i) {
    commands.push_back(M * q6::exact_law(points.states[i], points.references[i], q6::default_parameters(),
                                         q6::default_gains()));
  }
  double lower[q6::kInputs], upper[q6::kInputs];
  for (int j = 0; j < q6::kInputs; ++j) {
    std::vector<double> values;
    for (const auto& u : commands) values.push_back(u[j]);
    std::sort(values.begin(), values.end());
    lower[j] = values[16], upper[j] = values[48];
  }
  const q6::InputMap P = M * q6::input_map_at(q6::default_parameters());
  std::size_t i = 0;
  for (auto _ : state) {
    double applied[q6::kInputs], uz[q6::kInputs];
    benchmark::DoNotOptimize(
        q6::detail::hofa_allocate(q6::kInputs, q6::kUz1, P.data(), lower, upper, commands[i].data(), applied, uz));
    benchmark::DoNotOptimize(applied);
    i = i + 1 == commands.size() ? 0 : i + 1;
  }
  long outside = 0;
  for (const auto& u : commands) {
    bool out = false;
    for (int j = 0; j < q6::kInputs; ++j) out = out || u[j] < lower[j] || u[j] > upper[j];
    outside += out;
  }
  state.counters["outside"] = static_cast<double>(outside) / static_cast<double>(commands.size());
}
void BM_Allocation_6dof_allocation(benchmark::State& state) { allocate_6dof(state, Eigen::Matrix4d::Identity()); }
BENCHMARK(BM_Allocation_6dof_allocation)->Name("BM_Allocation/quadrotor_6dof/allocation");

void BM_Allocation_6dof_allocation_in_rotors(benchmark::State& state) {
  Eigen::Matrix4d M;  // rows: the rotors; columns: F, tau_phi, tau_theta, tau_psi
  M << 0.25, -1, 1, 0.5, 0.25, 1, 1, -0.5, 0.25, 1, -1, 0.5, 0.25, -1, -1, -0.5;
  allocate_6dof(state, M);
}
BENCHMARK(BM_Allocation_6dof_allocation_in_rotors)->Name("BM_Allocation/quadrotor_6dof/allocation_in_rotors");

// 10 s of the seed model at 1 kHz, zero-order hold, the plant by error-controlled RK4 (1e-11),
// no I/O, into a reused Trajectory;
// real_time_factor = simulated seconds per second.
void BM_Simulate_planar_quadrotor(benchmark::State& state) {
  const hofa::Law law(planar_quadrotor::law_v1());
  const hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  hofa::SimulationOptions options;
  options.duration = 10;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(law.state_size());
  hofa::Trajectory run;  // reused, as a batch of runs would
  for (auto _ : state) {
    hofa::ExactController controller(law, settings);
    hofa::simulate(law, controller, settings, x0, options, run);
    benchmark::DoNotOptimize(run.state.data());
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(10.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Simulate_planar_quadrotor)->Name("BM_Simulate/planar_quadrotor")->Unit(benchmark::kMillisecond);

// A sweep of the seed model: 1000 trials of 10 s at 1 kHz, each with its plant (g within +-10%),
// its sensor noise (sigma 1e-3 on every state entry) and its start, on one thread, through
// hofa::run_trials as `hofa sweep` runs them, both inputs behind first-order lags of `lag`
// seconds where it is not 0; real_time_factor = simulated seconds per second, and with lags the
// nominal trial's RK4 steps a hold.
void sweep_planar_quadrotor(benchmark::State& state, double lag) {
  const hofa::Law law(planar_quadrotor::law_v1());
  const hofa::LoopSettings settings{law.default_parameters(), law.default_gains(), 1e-2};
  hofa::SweepOptions options;
  options.trials = 1000;
  options.mismatch = Eigen::VectorXd::Constant(1, 0.1);  // g, the seed's one parameter
  options.simulation.effects.noise_sigma = options.start = Eigen::VectorXd::Constant(law.state_size(), 1e-3);
  if (lag != 0) options.simulation.effects.input_lag = Eigen::VectorXd::Constant(2, lag);
  options.simulation.duration = 10;
  const hofa::ControllerFactory make = [&](const std::string&) {
    return std::make_unique<hofa::ExactController>(law, settings);
  };
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(law.state_size());
  for (auto _ : state) {
    const auto records = hofa::run_trials(law, settings, {"hofa"}, make, x0, options, 0, options.trials, 1);
    benchmark::DoNotOptimize(records.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(
      10.0 * static_cast<double>(options.trials) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  if (lag == 0) return;
  hofa::ExactController controller(law, settings);
  const hofa::Trajectory run = hofa::simulate(law, controller, settings, x0, options.simulation);
  state.counters["steps_a_hold"] = static_cast<double>(run.plant_steps) / static_cast<double>(run.time.size() - 1);
}
void BM_Sweep_planar_quadrotor(benchmark::State& state) { sweep_planar_quadrotor(state, 0); }
BENCHMARK(BM_Sweep_planar_quadrotor)->Name("BM_Sweep/planar_quadrotor")->Unit(benchmark::kSecond)->Iterations(1);
// With lags of 20 ms (LoopEffects::input_lag: the flown plant of docs/figures/seed_rotor_lag.yaml,
// a plant: section of lags alone, at tau = 0.02).
void BM_Sweep_planar_quadrotor_lag(benchmark::State& state) { sweep_planar_quadrotor(state, 0.02); }
BENCHMARK(BM_Sweep_planar_quadrotor_lag)->Name("BM_Sweep/planar_quadrotor_lag")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

// The references per sample: the seed's closed forms (sin t, 0.5 sin 2t and their jets) against
// the same two outputs on waypoint paths (one waypoint a second on each sine, minimum snap, the
// seed's 4 jets), evaluated as a run's are (hofa_path_jets_at, its cursor), at 64 instants in turn.
std::vector<double> instants() {
  std::vector<double> t;
  for (int i = 0; i < 64; ++i) t.push_back(0.15625 * i);
  return t;
}

void BM_Reference_planar_quadrotor_closed_form(benchmark::State& state) {
  const std::vector<double> t = instants();
  std::size_t i = 0;
  for (auto _ : state) {
    const pq::ReferenceJets r = pq::reference_jets(t[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & 63;
  }
}
BENCHMARK(BM_Reference_planar_quadrotor_closed_form)->Name("BM_Reference/planar_quadrotor/closed_form");

void BM_Reference_planar_quadrotor_waypoints(benchmark::State& state) {
  std::vector<std::optional<hofa::PiecewisePolynomial>> paths;
  for (const auto& [amplitude, frequency] : {std::pair{1.0, 1.0}, std::pair{0.5, 2.0}}) {
    hofa::PathProblem problem;
    for (int k = 0; k <= 12; ++k) {
      problem.knots.push_back(k);
      problem.conditions.push_back({k, 0, amplitude * std::sin(frequency * k)});
    }
    for (int m = 1; m <= 3; ++m) problem.conditions.push_back({0, m, 0}), problem.conditions.push_back({12, m, 0});
    paths.push_back(hofa::minimum_derivative_path(problem));
  }
  const hofa::ReferencePath path(paths, pq::kReferenceJets);
  const std::vector<double> t = instants();
  std::size_t i = 0;
  hofa_path_cursor cursor{};
  for (auto _ : state) {
    pq::ReferenceJets r;
    path.jets(t[i], r.data(), cursor);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & 63;
  }
}
BENCHMARK(BM_Reference_planar_quadrotor_waypoints)->Name("BM_Reference/planar_quadrotor/waypoints");

// hofa tune of the bicopter's mission as the command runs it: 20 designs (x at its spec's
// bandwidth and z at 9 from 2 to 16 rad/s, binomial and Butterworth, one pass) x 200 trials of
// 14 s under 10% mismatch, noise 1e-3 and a 20 ms delay, on two threads; the derivation and the
// law from the cache included, the table discarded.
void BM_Tune_bicopter_mission(benchmark::State& state) {
  hofa::TuneArguments a;
  a.sweep.spec_path = std::string(HOFA_SOURCE_DIR) + "/models/bicopter_mission.yaml";
  a.sweep.trials = 200;
  a.sweep.mismatch = {"0.1"};
  a.sweep.noise = {"1e-3"};
  a.sweep.delay = 0.02;
  a.sweep.jobs = 2;
  a.bandwidths = {"x=3:3:1", "z=2:16:9"};
  a.shapes = {"binomial", "butterworth"};
  a.passes = 1;
  std::ostringstream discarded;
  std::streambuf* out = std::cout.rdbuf(discarded.rdbuf());
  std::streambuf* err = std::cerr.rdbuf(discarded.rdbuf());
  (void)hofa::run_tune(a);  // the law into the cache
  for (auto _ : state) benchmark::DoNotOptimize(hofa::run_tune(a));
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
}
BENCHMARK(BM_Tune_bicopter_mission)->Name("BM_Tune/bicopter_mission")->Unit(benchmark::kSecond)->Iterations(1);

BENCHMARK_MAIN();
