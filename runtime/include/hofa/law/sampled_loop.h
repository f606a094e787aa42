// The sampled closed loop under zero-order hold (docs/design.md §2 "The sampled loop"), written
// once: hofa::simulate runs it for every controller at the law's run-time sizes, and each
// generated header embeds the text between the embed markers into its namespace `detail`, where
// its `sampled_run` runs it at the law's fixed sizes (so that the compiler unrolls it); the line
// `// hofa:embed <header>` stands for that header's embedded text (derive/CMakeLists.txt).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "hofa/numerics/backward_differences.h"
#include "hofa/numerics/lanes.h"
#include "hofa/numerics/normal_sequence.h"
#include "hofa/law/loop_effects.h"
#include "hofa/law/linear_loops.h"
#include "hofa/law/loop_system.h"

namespace hofa {
namespace detail {
// hofa:embed begin
// hofa:embed law/linear_loops.h
// Where a run writes: row k of each column-major array of `rows` rows.
struct SampledRecord {
  long rows;
  double* states;
  double* inputs;
  double* references;      // r_o(t_k)
  double* linear_outputs;  // y_o(t_k) of the linear closed loops
};

// What a sweep keeps of a run in place of its rows: per lane l and output o, steady_squares[l
// outputs + o], the sum of (y_o - r_o)^2 (y = C q) over t_k in the effects' steady window (by
// default t_k >= t_samples / 2), in the order of k; finite[l], whether every state, output and
// input applied was finite until the run ended (a run that stopped has no steady state).
struct SampledSummary {
  const double* output_map;  // outputs x coordinates, column-major
  double* steady_squares;
  int* finite;
};

// u within [lower, upper] (NaN passes, for the bound test); whether it is then at a limit.
inline bool limit_input(double& u, double lower, double upper) noexcept {
  if (u != u) return false;
  u = u < lower ? lower : u > upper ? upper : u;
  return u == lower || u == upper;
}

// Whether an entry of v lies outside [lower, upper] (the range of u_z1 the limits allow).
template <class Vector>
inline bool outside(const Vector& v, const double* lower, const double* upper) noexcept {
  for (int j = 0; j < v.size(); ++j) {
    if (!(v[j] >= lower[j] && v[j] <= upper[j])) return true;
  }
  return false;
}

// hofa:embed numerics/normal_sequence.h
// The arithmetic of sampled_loop() besides the system's calls, without effects. Per sample: the bound
// test (2 per state entry), v (a product per numerator term, a sum between), the linear step
// (likewise per row of each step matrix, one more sum). Per plant step, besides the three
// plant evaluations of its inner stages: the derivative at its end from the plant's parts (2 per
// input per entry), the three stages and the update (2, 2, 2 and 7 per entry), the error (6 per
// entry and 1) and the step size (a division, two roots and 6 more).
constexpr int sampled_loop_operations(const GainsLayout& layout, int state_size) {
  int operations = 2 * state_size;
  for (int o = 0; o < layout.outputs; ++o) {
    const int d = layout.degrees[o];
    operations += 2 * layout.numerator_terms[o] - 1 + d * (2 * (d + 4) - 1);
  }
  return operations;
}
constexpr int plant_step_operations(int state_size, int inputs) {
  return (2 * inputs + 2 + 2 + 2 + 7 + 6) * state_size + 9;
}

// hofa:embed numerics/backward_differences.h
// hofa:embed law/loop_system.h
// The step's factor from its error: 0.9 error^(-1/4) (two roots, not a power) within [0.2, 5],
// 0.2 for NaN; for lanes every lane's (the roots computed in each).
inline double step_factor(double error) noexcept {
  return error <= 1.04976e-3 ? 5                                // (0.9 / 5)^4
         : error <= 410.0625 ? 0.9 / std::sqrt(std::sqrt(error))  // (0.9 / 0.2)^4
                             : 0.2;
}
template <int L>
inline Lanes<L> step_factor(const Lanes<L>& error) noexcept {
  std::int64_t small = 1;  // the common case at 1 kHz: every lane grows by 5, no root
  for (int l = 0; l < L; ++l) small &= error.v[l] <= 1.04976e-3 ? 1 : 0;
  if (small != 0) return Lanes<L>(5);
  Lanes<L> factor;
  for (int l = 0; l < L; ++l) {
    const double e = error.v[l], root = 0.9 / std::sqrt(std::sqrt(e));
    factor.v[l] = e <= 1.04976e-3 ? 5 : e <= 410.0625 ? root : 0.2;
  }
  return factor;
}

// The sampled closed loop for k = 0..samples: at t_k = k h the system's input at its reference jets
// and the state it measures (the state, plus the effects' noise), applied to the plant after the
// effects' delay and within their limits, and held over [t_k, t_k + h) while the plant (its own
// parameters, plus the effects' disturbance) is integrated to the effects' tolerance; the linear
// loops advanced from `linear_state` by `linear_step`. With the effects' estimator, the controller
// reads q only (plus its noise) and the rest of the state is estimated, by backward differences or
// by the system's observer (whose disturbance estimate, ramped in over the effects'
// disturbance_ramp, the controller is given to cancel); the references the system's and the
// effects' path's. Writes row k of `record` (the state, the input applied), or, without records,
// adds sample k to the summary; returns k at the first state with an entry beyond `limit`, NaN or
// outside the effects' envelope (its state row written), else samples + 1. `linear_state` ends at
// the last sample's (the linear loops run with the records only).
//
// The plant's integration: classical RK4 steps with their embedded third-order estimate (the
// weights (1/6, 1/3, 1/3, 0, 1/6) over the four stages and the derivative at the step's end, so the
// error is dt/6 (k4 - k5)), the step controlled to `tolerance` on that estimate (mixed absolute and
// relative, in every entry) and carried from hold to hold. The plant is affine in u, so the step's
// end is evaluated as its parts (drift, B): k5 is the parts under the held u, and the same parts
// under the next sample's u are the next hold's first stage; the inner stages are one evaluation of
// the plant each (System::plant), or, for a system without one, of its parts. At 1 kHz this is one
// step of four evaluations a hold for the shipped models but the stiff flexible joint (3.5 steps).
// With the effects' input_lag, what drives the dynamics is each actuator a, which follows the
// applied u by a' = (u - a) / tau: over a hold a(t_k + s) = u + (a(t_k) - u) e^(-s / tau) exactly,
// evaluated at each stage's time (the plant then not autonomous within the hold, which RK4 and its
// estimate take as they are), a(t_0) = u(t_0); a is continuous, so the step's end still gives the
// next hold's first stage.
//
// System: the types State, Input, PlantParts (state x (1 + inputs)), ReferenceJets (outputs x
// jets), Window (outputs x 4), LinearState, Coordinates and Estimate (state and disturbances),
// Eigen matrices of fixed or dynamic size (or LaneMatrix of lanes); Real, the scalar of the state
// (double, or Lanes for trials side by side); state_size(), coordinates(), inputs(),
// reference_jets(), disturbances() (the observer's, 0 without one), layout(), gains() and
//   void reference(double t, ReferenceJets& r);     r(o, k) = r_o^(k)(t)
//   void input(double t, const State& s, const Real* d, const ReferenceJets& r, Input& u);
//        the controller, given the estimated disturbances d (NULL: none)
//   void observe(const Coordinates& q, const Input& u, double h, Estimate& e);   one observer step
//   void plant_parts(const State& s, PlantParts& p);   ds/dt = p.col(0) + p.rightCols(r) u (2)
//   void plant(const State& s, const Input& u, State& ds);   ds/dt at (s, u) (2), if it has one
// and, for lanes, void retire(int lane) where a lane diverged (its guard count then stands).
//
// With lanes, each lane is a trial of its own: effects[l], records[l] (or the summary's lane l) and
// finished[l] (what the scalar form returns) are lane l's, its linear state is at linear_state +
// l * (its size), and lane l's numbers are those of its trial run alone (every step, the step
// control and the bound test are per lane). The kinds of effects (noise or not, the delay, the
// estimator, an envelope or not...) are effects[0]'s for all.
template <class System>
void sampled_loop(System& system, const typename System::State& initial, long samples, double h, double limit,
                  const hofa_loop_effects* effects, const double* linear_step, double* linear_state,
                  const SampledRecord* records, const SampledSummary* summary, long* finished) {  // throws what the system throws
  using Real = typename System::Real;
  using Mask = typename LaneTraits<Real>::Mask;
  using State = typename System::State;
  using Input = typename System::Input;
  constexpr int L = LaneTraits<Real>::kLanes;
  const hofa_loop_effects& kinds = effects[0];
  const int n = system.state_size(), coordinates = system.coordinates();
  const GainsLayout& layout = system.layout();
  const int linear_size = layout.linear_state(layout.outputs);
  State state = initial, measured = state, stage = State::Zero(n), next_state = stage;
  State k1 = stage, k2 = stage, k3 = stage, k4 = stage, k5 = stage;
  Input u = Input::Zero(system.inputs()), applied = u;
  // The actuators' lags: per lane 1 / tau (infinite where an input has none), e^(-s / tau) at the
  // common s = h / 2 and h (a hold of one step), a at the hold's start, a at a step's middle and end.
  bool lagged = false;  // any lane's (a lane without: none)
  for (int l = 0; l < L; ++l) lagged = lagged || effects[l].input_lag != nullptr;
  Input rate = u, decay_half = u, decay_whole = u, actuator = u, acting_half = u, acting_end = u;
  typename System::PlantParts parts = System::PlantParts::Zero(n, 1 + system.inputs()), end_parts = parts;
  typename System::ReferenceJets reference = System::ReferenceJets::Zero(layout.outputs, system.reference_jets());
  typename System::Window window = System::Window::Zero(layout.outputs, 4);  // v, t_(k-3) .. t_k
  typename System::LinearState w = System::LinearState::Zero(linear_size);
  typename System::LinearState next = w;
  const bool rows = records != nullptr;  // else the summary, and no linear loops
  for (int i = 0; i < linear_size && rows; ++i)
    for (int l = 0; l < L; ++l) lane(w[i], l) = linear_state[l * linear_size + i];
  Real squares[16];  // the summary's, per output (at most 16, as a spec has coordinates)
  for (Real& sum : squares) sum = 0.0;
  Mask finite = every_lane<Real>(true);
  const bool windowed = kinds.steady_end > kinds.steady_start;  // the summary's instants: [from, to]
  const double steady_from = windowed ? kinds.steady_start : static_cast<double>(samples) * h / 2,
               steady_to = windowed ? kinds.steady_end : static_cast<double>(samples) * h;
  hofa_path_cursor cursor{};  // each output's last piece on the path (t advances)
  const auto reference_at = [&](double t) {  // the system's, then the path's for the outputs on it
    system.reference(t, reference);
    if (kinds.reference_path != nullptr) hofa_path_jets_at(kinds.reference_path, &cursor, t, reference.data());
  };
  for (int column = 2; column < 4; ++column) {  // v at -2h, -h
    reference_at((column - 4) * h);
    for (int o = 0; o < layout.outputs; ++o) {
      window(o, column) = linear_input(layout, system.gains(), reference, o);
    }
  }
  typename System::Coordinates measured_q = System::Coordinates::Zero(coordinates);
  typename System::Estimate estimate = System::Estimate::Zero(n + system.disturbances());
  typename System::Estimate disturbance_estimate = System::Estimate::Zero(n + system.disturbances());
  State history = State::Zero(n);  // q as measured at t_k, t_(k-1), ..., t_(k-m+1)
  NormalLanes<L> noise;
  State sigma = State::Zero(n);  // each lane's noise, per state entry
  for (int i = 0; i < n && kinds.noise_sigma != nullptr; ++i)
    for (int l = 0; l < L; ++l) lane(sigma[i], l) = effects[l].noise_sigma[i];
  const bool enveloped = kinds.envelope_lower != nullptr;
  State lowest = State::Zero(n), highest = lowest;  // each lane's envelope, per state entry
  for (int i = 0; i < n && enveloped; ++i)
    for (int l = 0; l < L; ++l) lane(lowest[i], l) = effects[l].envelope_lower[i], lane(highest[i], l) = effects[l].envelope_upper[i];
  Mask active = every_lane<Real>(true);  // the lanes still running (one that diverged stands)
  long plant_steps[L] = {};
  for (int l = 0; l < L; ++l) noise.seed(l, effects[l].noise_seed), finished[l] = samples + 1;
  const double inverse_tolerance = 1 / (kinds.plant_tolerance > 0 ? kinds.plant_tolerance : 1e-11);
  // The disturbance's accelerations on q^(m) at t, lane by lane (at most 16 coordinates), once per
  // stage time, before the stages, which add the whole vector (zeros without one: -0 becomes +0): a
  // branch, or an update of entries just stored, would keep the stage's derivative in memory.
  const bool disturbed = kinds.disturbance != nullptr;
  const auto disturbance_at = [&](const Real& t, State& pushed) {
    double accelerations[16];
    for (int l = 0; l < L; ++l) {
      for (int i = 0; i < coordinates; ++i) accelerations[i] = 0;
      effects[l].disturbance(effects[l].disturbance_context, lane(t, l), accelerations);
      for (int i = 0; i < coordinates; ++i) lane(pushed[n - coordinates + i], l) = accelerations[i];
    }
  };
  for (int j = 0; j < rate.size() && lagged; ++j) {
    for (int l = 0; l < L; ++l) {
      const double tau = effects[l].input_lag != nullptr ? effects[l].input_lag[j] : 0;
      const double r = lane(rate[j], l) = tau > 0 ? 1 / tau : HUGE_VAL;
      lane(decay_half[j], l) = std::exp(-r * (h / 2)), lane(decay_whole[j], l) = std::exp(-r * h);
    }
  }
  const auto lag = [&](const Real& s, Input& a) {  // a(t_k + s) over the hold
    const bool half = all(s == h / 2), whole = all(s == h);
    for (int j = 0; j < a.size(); ++j) {
      Real decay = half ? decay_half[j] : decay_whole[j];
      for (int l = 0; l < L && !half && !whole; ++l) {  // a lane's step shorter than the hold
        const double at = lane(s, l);
        lane(decay, l) = at == h ? lane(decay_whole[j], l) : at == h / 2 ? lane(decay_half[j], l)
                                                                       : std::exp(-lane(rate[j], l) * at);
      }
      a[j] = applied[j] + (actuator[j] - applied[j]) * decay;
    }
  };
  const auto disturb = [&](const State& pushed, State& ds) {
    const int first = L == 1 ? 0 : disturbed ? n - coordinates : n;  // lanes are in memory anyway
    for (int i = first; i < n; ++i) ds[i] += pushed[i];
  };
  // ds/dt from the plant's parts, under the input `a` at the dynamics (the held input, or its
  // actuators'); at an inner stage, the plant at the stage where the system has it (one
  // evaluation), else from its parts.
  const auto derivative = [&](const typename System::PlantParts& p, const Input& a, State& ds) {
    for (int i = 0; i < n; ++i) {  // scalar loops here and below: the entries were just stored one
      Real value = p(i, 0);        // by one, and a packet load of them would wait for the stores
      for (int j = 0; j < a.size(); ++j) value += p(i, 1 + j) * a[j];
      ds[i] = value;
    }
  };
  const auto stage_derivative = [&](const State& s, const State& pushed, const Input& a, State& ds) {
    if (!planted(system, s, a, ds, 0)) {
      system.plant_parts(s, parts);
      derivative(parts, a, ds);
    }
    disturb(pushed, ds);
  };
  State pushed_start = State::Zero(n), pushed_half = pushed_start, pushed_end = pushed_start;  // t, +dt/2, +dt
  // Lane l diverged at sample k: its state row k is written, its counts and linear state stop.
  const auto retire = [&](int l, long k) {
    finished[l] = k;
    lane(active, l) = false;
    retired(system, l, 0);
    for (int i = 0; i < linear_size && rows; ++i) linear_state[l * linear_size + i] = lane(w[i], l);
    if (effects[l].plant_steps != nullptr) *effects[l].plant_steps += plant_steps[l];
    for (int i = 0; i < n; ++i) lane(state[i], l) = lane(initial[i], l);  // finite from here on
  };
  system.plant_parts(state, end_parts);  // the parts at the state, reused by the first hold
  Real step = h;  // the plant's step, carried from hold to hold
  long k = 0;
  for (;; ++k) {
    const double t = static_cast<double>(k) * h;
    reference_at(t);
    for (int l = 0; l < L && rows; ++l) {
      if (!lane(active, l)) continue;
      for (int i = 0; i < n; ++i) records[l].states[i * records[l].rows + k] = lane(state[i], l);
    }
    Mask out = every_lane<Real>(false);  // the bound test, and the envelope's
    for (int i = 0; i < n; ++i) out = out || !(abs(state[i]) <= limit);
    for (int i = 0; i < n && enveloped; ++i) out = out || !(state[i] >= lowest[i] && state[i] <= highest[i]);
    if (any(out && active)) {
      for (int l = 0; l < L; ++l) {
        if (lane(out, l) && lane(active, l)) retire(l, k);
      }
      if (!any(active)) break;
    }
    if (!rows) {  // sample k in the summary, for the lanes still running
      for (int i = 0; i < n; ++i) finite = finite && (state[i] - state[i] == 0.0 || !active);
      for (int o = 0; o < layout.outputs; ++o) {
        Real y = summary->output_map[o] * state[0];
        for (int j = 1; j < coordinates; ++j) y += summary->output_map[o + j * layout.outputs] * state[j];
        finite = finite && (y - y == 0.0 || !active);
        if (t >= steady_from && t <= steady_to) {
          const Real e = y - reference(o, 0);
          squares[o] += e * e;
        }
      }
    }
    if (kinds.estimator == 0) {  // the state, plus noise
      if (kinds.noise_sigma != nullptr) {
        for (int i = 0; i < n; ++i) {
          Real error = 0.0;
          noise.next(error);
          measured[i] = state[i] + sigma[i] * error;
        }
        system.input(t, measured, nullptr, reference, u);
      } else {
        system.input(t, state, nullptr, reference, u);
      }
    } else {  // q, plus noise, and the rest estimated
      for (int i = 0; i < coordinates; ++i) {
        Real error = 0.0;
        if (kinds.noise_sigma != nullptr) {
          noise.next(error);
          for (int l = 0; l < L; ++l) lane(error, l) *= effects[l].noise_sigma[i];
        }
        measured_q[i] = state[i] + error;
      }
      const Real* rejected = nullptr;
      if (kinds.estimator == 1) {
        estimate_by_differences(measured_q, k, h, history, measured);
      } else {
        if (k == 0) {
          for (int i = 0; i < estimate.size(); ++i) {
            for (int l = 0; l < L; ++l) {
              const double* start = effects[l].observer_start;
              lane(estimate[i], l) = start != nullptr ? start[i] : i < coordinates ? lane(measured_q[i], l) : 0.0;
            }
          }
        } else {
          system.observe(measured_q, applied, h, estimate);  // over the last hold, under its input
        }
        for (int i = 0; i < n; ++i) measured[i] = estimate[i];
        const double ramp = kinds.disturbance_ramp > t ? t / kinds.disturbance_ramp : 1.0;
        for (int j = 0; j < estimate.size() - n; ++j) disturbance_estimate[j] = ramp * estimate[n + j];
        rejected = estimate.size() > n ? disturbance_estimate.data() : nullptr;
      }
      for (int l = 0; l < L; ++l) {
        double* largest = effects[l].estimation_error;
        if (largest == nullptr || !lane(active, l)) continue;
        for (int i = 0; i < n; ++i) {
          const double error = std::abs(lane(measured[i], l) - lane(state[i], l));
          if (k == 0 || !(error <= largest[i])) largest[i] = error;
        }
      }
      system.input(t, measured, rejected, reference, u);
    }
    // The input that reaches the plant: u of delay samples ago (u(t_0) before), within the limits.
    applied = u;
    for (int l = 0; l < L; ++l) {
      const hofa_loop_effects& e = effects[l];
      if (kinds.delay_samples > 0) {
        if (k == 0) {
          for (long i = 0; i < e.delay_samples * u.size(); ++i) e.delay_line[i] = lane(u[i % u.size()], l);
        }
        double* slot = e.delay_line + (k % e.delay_samples) * u.size();
        for (int i = 0; i < u.size(); ++i) lane(applied[i], l) = slot[i], slot[i] = lane(u[i], l);
      }
      if (kinds.input_lower != nullptr) {
        for (int i = 0; i < u.size(); ++i) {
          const bool bound = limit_input(lane(applied[i], l), e.input_lower[i], e.input_upper[i]);
          if (bound && e.saturated_samples != nullptr && lane(active, l)) ++e.saturated_samples[i];
        }
      }
      if (!lane(active, l) || !rows) continue;
      for (int i = 0; i < u.size(); ++i) records[l].inputs[i * records[l].rows + k] = lane(applied[i], l);
    }
    for (int i = 0; i < u.size() && !rows; ++i) finite = finite && (applied[i] - applied[i] == 0.0 || !active);
    // The linear loops' step from t_(k-1) to t_k, over v at t_(k-3) .. t_k.
    for (int column = 0; column < 3 && rows; ++column) window.col(column) = window.col(column + 1);
    for (int o = 0; o < layout.outputs && rows; ++o) {
      window(o, 3) = linear_input(layout, system.gains(), reference, o);
    }
    if (k > 0 && rows) {
      step_linear_loops(layout, linear_step, window, w.data(), next.data());
      w = next;
    }
    for (int l = 0; l < L && rows; ++l) {
      if (!lane(active, l)) continue;
      for (int o = 0, offset = 0; o < layout.outputs; offset += layout.degrees[o], ++o) {
        records[l].references[o * records[l].rows + k] = reference(o, 0);
        records[l].linear_outputs[o * records[l].rows + k] = lane(w[offset], l);
      }
    }
    if (k == samples) break;
    if (advanced(system, applied, h, state, 0)) continue;  // a plant that integrates itself
    // The plant over [t, t + h) with `applied` held: RK4 steps, a third-order estimate, per lane.
    Real done = 0.0;
    Mask running = active;
    for (int j = 0; j < applied.size() && lagged; ++j) {  // a(t_0) = u(t_0); a = u where no lag
      for (int l = 0; l < L; ++l) {
        if (k == 0 || !(lane(rate[j], l) < HUGE_VAL)) lane(actuator[j], l) = lane(applied[j], l);
      }
    }
    const Input& at_half = lagged ? acting_half : applied;
    const Input& at_end = lagged ? acting_end : applied;
    derivative(end_parts, lagged ? actuator : applied, k1);
    if (disturbed) disturbance_at(Real(t), pushed_start);
    disturb(pushed_start, k1);
    for (long tries = 0; any(running); ++tries) {
      const Mask last = step >= (h - done) * (1 - 1e-12);
      const Real dt = select(last, h - done, step), at = t + done;
      const Real half = dt / 2, sixth = dt / 6;
      if (disturbed) {
        disturbance_at(at + half, pushed_half);
        disturbance_at(at + dt, pushed_end);
      }
      if (lagged) lag(done + half, acting_half), lag(done + dt, acting_end);
      for (int i = 0; i < n; ++i) stage[i] = state[i] + half * k1[i];
      stage_derivative(stage, pushed_half, at_half, k2);
      for (int i = 0; i < n; ++i) stage[i] = state[i] + half * k2[i];
      stage_derivative(stage, pushed_half, at_half, k3);
      for (int i = 0; i < n; ++i) stage[i] = state[i] + dt * k3[i];
      stage_derivative(stage, pushed_end, at_end, k4);
      for (int i = 0; i < n; ++i) {
        next_state[i] = state[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
      }
      system.plant_parts(next_state, parts);
      derivative(parts, at_end, k5);
      disturb(pushed_end, k5);
      // The error: the largest |estimate| / (1 + |entry|) over the entries, over the tolerance
      // (mixed absolute and relative); NaN with a NaN entry.
      Real largest = 0.0;
      Mask finite = every_lane<Real>(true);
      for (int i = 0; i < n; ++i) {
        const Real a = abs(state[i]), b = abs(next_state[i]), larger = select(a > b, a, b);
        const Real ratio = abs(sixth * (k4[i] - k5[i])) / (1 + larger);
        finite = finite && ratio == ratio;
        largest = select(ratio > largest, ratio, largest);
      }
      const Real error = select(finite, largest * inverse_tolerance, Real(std::nan("")));
      // No step meets the tolerance (the state is leaving every bound), or a million steps have
      // not reached the hold's end (a plant too stiff to integrate): the state becomes NaN, which
      // the bound test reports.
      const Mask failed = running && ((!(error <= 1) && dt <= 1e-9 * h) || every_lane<Real>(tries == 1'000'000));
      if (any(failed)) {
        for (int i = 0; i < n; ++i) state[i] = select(failed, Real(std::nan("")), state[i]);
        running = running && !failed;
      }
      const Mask accept = running && error <= 1;
      if (all(accept)) {  // the common case (and one trial's): a copy, not a choice per entry
        state = next_state, end_parts = parts, k1 = k5;
      } else if (any(accept)) {
        for (int i = 0; i < n; ++i) {
          state[i] = select(accept, next_state[i], state[i]);
          k1[i] = select(accept, k5[i], k1[i]);
        }
        for (int i = 0; i < end_parts.size(); ++i) end_parts.data()[i] = select(accept, parts.data()[i], end_parts.data()[i]);
      }
      done = select(accept, select(last, Real(h), done + dt), done);
      for (int l = 0; l < L; ++l) plant_steps[l] += lane(accept, l) ? 1 : 0;
      // The next step: 0.9 error^(-1/4) (a third-order estimate), between 0.2 and 5 times this
      // one (0.2 for NaN); no growth after a rejection, and no shrinking below dt where the last
      // step was cut short to end the hold.
      const Real factor = step_factor(error);
      const Real proposal = dt * select(accept || factor < 1, factor, Real(1));
      step = select(running, select(accept && last && dt < step && step > proposal, step, proposal), step);
      running = running && done < h;
    }
    if (lagged) lag(Real(h), actuator);  // a at the next hold's start
  }
  for (int l = 0; l < L; ++l) {
    if (!rows) {
      for (int o = 0; o < layout.outputs; ++o) summary->steady_squares[l * layout.outputs + o] = lane(squares[o], l);
      summary->finite[l] = lane(finite, l) ? 1 : 0;
    }
    if (!lane(active, l)) continue;
    for (int i = 0; i < linear_size && rows; ++i) linear_state[l * linear_size + i] = lane(w[i], l);
    if (effects[l].plant_steps != nullptr) *effects[l].plant_steps += plant_steps[l];
  }
}

// The loop for one trial: k where the loop above stops, else samples + 1.
template <class System>
long sampled_loop(System& system, const typename System::State& initial, long samples, double h,
                  double limit, const hofa_loop_effects& effects, const double* linear_step,
                  double* linear_state, const SampledRecord& record) {  // throws what the system throws
  long finished = 0;
  sampled_loop(system, initial, samples, h, limit, &effects, linear_step, linear_state, &record, nullptr, &finished);
  return finished;
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
