#include "cli/plan_command.h"

#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <hofa/error.h>
#include <hofa/output_file.h>

#include "cli/closed_loop_evaluator.h"
#include "cli/json_text.h"
#include "cli/law_cache.h"
#include "cli/sim_command.h"
#include "symbolic/compiled_expression.h"

namespace hofa {
namespace {

std::string shown(double x, int digits = 6) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

// The linear loops y_o^(d) = -a_o y_o^(0~d-1) + b_o r_o^(0~p) (eq. 34, 42), their states
// output after output as the output jets are, over [t, t + h] by RK4 in `steps` steps.
class LinearLoops {
 public:
  LinearLoops(const Derivation& d, const std::vector<double>& gains, const ClosedLoopEvaluator& evaluator)
      : evaluator_(evaluator) {
    std::size_t at = 0;
    for (const LoopDesign& loop : d.loops) {
      const int degree = loop.degree(), terms = static_cast<int>(loop.numerator.size());
      a_.emplace_back(gains.begin() + static_cast<std::ptrdiff_t>(at), gains.begin() + static_cast<std::ptrdiff_t>(at) + degree);
      b_.emplace_back(gains.begin() + static_cast<std::ptrdiff_t>(at) + degree,
                      gains.begin() + static_cast<std::ptrdiff_t>(at) + degree + terms);
      at += static_cast<std::size_t>(degree + terms);
    }
  }
  void advance(double t, double h, int steps, Eigen::VectorXd& w) const {
    const double dt = h / steps;
    for (int i = 0; i < steps; ++i, t += dt) {
      derivative(t, w, k1_);
      derivative(t + dt / 2, w + dt / 2 * k1_, k2_);
      derivative(t + dt / 2, w + dt / 2 * k2_, k3_);
      derivative(t + dt, w + dt * k3_, k4_);
      w += dt / 6 * (k1_ + 2 * k2_ + 2 * k3_ + k4_);
    }
  }

 private:
  void derivative(double t, const Eigen::VectorXd& w, Eigen::VectorXd& dw) const {
    evaluator_.reference_jets(t, r_);
    dw.resize(w.size());
    Eigen::Index offset = 0;
    for (std::size_t o = 0; o < a_.size(); ++o) {
      const auto d = static_cast<Eigen::Index>(a_[o].size());
      double top = 0;
      for (Eigen::Index k = 0; k < d; ++k) top -= a_[o][static_cast<std::size_t>(k)] * w[offset + k];
      for (std::size_t j = 0; j < b_[o].size(); ++j) top += b_[o][j] * r_(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(j));
      for (Eigen::Index k = 0; k + 1 < d; ++k) dw[offset + k] = w[offset + k + 1];
      dw[offset + d - 1] = top;
      offset += d;
    }
  }
  const ClosedLoopEvaluator& evaluator_;
  std::vector<std::vector<double>> a_, b_;
  mutable Eigen::MatrixXd r_;
  mutable Eigen::VectorXd k1_, k2_, k3_, k4_;
};

}  // namespace

Plan plan_mission(const Pipeline& pipeline, double duration, double rate, const std::vector<double>& gains) {
  const ClosedLoopEvaluator evaluator(pipeline, detail::kDefaultGuardMargin, gains);
  const Model& model = pipeline.model;
  const int n = evaluator.state_size(), coordinates = model.n(), r = evaluator.inputs();
  // The unknowns: the state, then the integrals of the loops with integral action (which the
  // law reads after the reference jets; the outputs' top jets depend on them).
  const std::vector<int>& integral = evaluator.integral_outputs();
  const int unknowns = n + static_cast<int>(integral.size());
  if (evaluator.output_jet_count() != unknowns) {
    throw Error({pipeline.spec.path, 0, 0}, "hofa plan needs outputs whose jets determine the state (" +
                                                std::to_string(evaluator.output_jet_count()) + " jets, " +
                                                std::to_string(unknowns) + " state entries and integrals)");
  }
  Plan plan;
  plan.model = model.name;
  plan.duration = duration;
  plan.rate = rate;
  // What is watched: the state, the coordinates' m-th derivatives, the inputs.
  std::vector<std::string> names = model.state_names();
  for (int i = 0; i < coordinates; ++i) names.push_back(jet_name(model.coordinate_names[static_cast<std::size_t>(i)], model.order));
  names.insert(names.end(), model.input_names.begin(), model.input_names.end());
  const auto unit_of = [&](const std::string& name) {
    for (const auto& [key, value] : pipeline.spec.units)
      if (key == name) return value;
    return std::string();
  };
  for (const std::string& name : names) plan.peaks.push_back({name, unit_of(name), 0, 0});
  // The plant's q^(m) = f + B u at the spec's values.
  std::vector<GiNaC::symbol> plant_variables;
  for (int k = 0; k < model.order; ++k)
    for (int i = 0; i < coordinates; ++i) plant_variables.push_back(model.q[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)]);
  GiNaC::exmap values;
  const std::vector<double> parameters = spec_parameter_values(model);
  for (std::size_t i = 0; i < model.parameters.size(); ++i) values[model.parameters[i].symbol] = parameters[i];
  for (int j = 0; j < r; ++j) plant_variables.push_back(model.u[static_cast<std::size_t>(j)][0]);
  std::vector<CompiledExpression> accelerations;
  for (int i = 0; i < coordinates; ++i) {
    GiNaC::ex e = model.f[static_cast<std::size_t>(i)];
    for (int j = 0; j < r; ++j) e += model.B[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] * model.u[static_cast<std::size_t>(j)][0];
    accelerations.emplace_back(e.subs(values), plant_variables);
  }
  const LoopSettings settings = spec_settings(pipeline, detail::kDefaultGuardMargin);
  plan.limited = settings.limited();

  const long samples = std::lround(duration * rate);
  const double h = 1 / rate;
  Eigen::VectorXd state = Eigen::VectorXd::Zero(unknowns), w, target, residual, u, trial, at;
  state.head(n) = initial_state(pipeline);  // the integrals 0
  Eigen::MatrixXd reference;
  // The state of the unknowns x, their integrals into the reference's last column.
  const auto in = [&](const Eigen::VectorXd& x) -> const Eigen::VectorXd& {
    for (std::size_t i = 0; i < integral.size(); ++i) {
      reference(integral[i], evaluator.reference_jets()) = x[n + static_cast<Eigen::Index>(i)];
    }
    at = x.head(n);
    return at;
  };
  evaluator.reference_jets(0, reference);
  evaluator.output_jets(in(state), reference, target);  // the linear loops start where the closed loop does
  const LinearLoops loops(pipeline.derivation, gains, evaluator);
  Eigen::PartialPivLU<Eigen::MatrixXd> jacobian;
  bool fresh = false;
  const auto factor = [&](double t) {  // the output jets' Jacobian in the state, by differences
    Eigen::MatrixXd J(unknowns, unknowns);
    evaluator.output_jets(in(state), reference, w);
    for (int i = 0; i < unknowns; ++i) {
      trial = state;
      const double step = 1e-7 * (1 + std::abs(state[i]));
      trial[i] += step;
      Eigen::VectorXd moved;
      evaluator.output_jets(in(trial), reference, moved);
      J.col(i) = (moved - w) / step;
    }
    jacobian.compute(J);
    if (!(std::abs(jacobian.determinant()) > 0) || !J.allFinite()) {
      throw Error({pipeline.spec.path, 0, 0}, "the closed loop reaches a singular point at t = " + shown(t) +
                                                  ": its output jets do not determine the state there");
    }
    fresh = true;
  };
  Eigen::VectorXd previous = state;
  for (long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) * h;
    if (k > 0) {
      loops.advance(t - h, h, 4, target);
      evaluator.reference_jets(t, reference);
      const Eigen::VectorXd guess = 2 * state - previous;  // the last step's line, continued
      previous = state;
      state = guess;
      const double tolerance = 1e-11 * (1 + target.lpNorm<Eigen::Infinity>());
      fresh = false;
      int iterations = 0;
      for (;; ++iterations) {
        evaluator.output_jets(in(state), reference, w);
        residual = w - target;
        if (residual.lpNorm<Eigen::Infinity>() <= tolerance) break;
        if (iterations == 40 || !residual.allFinite()) {
          throw Error({pipeline.spec.path, 0, 0}, "the closed loop reaches a singular point at t = " + shown(t) +
                                                      ": its output jets do not determine the state there");
        }
        if (iterations == 4 && !fresh) factor(t);  // the chord's Jacobian, renewed where it no longer converges
        state -= jacobian.solve(residual);
      }
    } else {
      factor(0);
    }
    evaluator.exact_law(in(state), reference, u);
    if (!u.allFinite()) {
      throw Error({pipeline.spec.path, 0, 0}, "the closed loop reaches a singular point at t = " + shown(t) +
                                                  ": the exact law has no finite input there");
    }
    Eigen::VectorXd watched(static_cast<Eigen::Index>(names.size()));
    watched.head(n) = state.head(n);
    std::vector<double> point(state.data(), state.data() + n);
    point.insert(point.end(), u.data(), u.data() + r);
    for (int i = 0; i < coordinates; ++i) watched[n + i] = accelerations[static_cast<std::size_t>(i)](point.data());
    watched.tail(r) = u;
    for (Eigen::Index i = 0; i < watched.size(); ++i) {
      Plan::Peak& peak = plan.peaks[static_cast<std::size_t>(i)];
      if (k == 0 || std::abs(watched[i]) > std::abs(peak.value)) peak.value = watched[i], peak.t = t;
    }
    for (int j = 0; j < r && settings.limited(); ++j) {
      const double lower = settings.input_lower[j], upper = settings.input_upper[j];
      const double slack = 1e-9 * (1 + std::abs(u[j]));
      if (u[j] >= lower - slack && u[j] <= upper + slack) continue;
      const bool above = u[j] > upper;
      const std::string& input = model.input_names[static_cast<std::size_t>(j)];
      auto found = std::find_if(plan.violations.begin(), plan.violations.end(),
                                [&](const Plan::Violation& v) { return v.input == input && v.upper == above; });
      if (found == plan.violations.end()) {
        plan.violations.push_back({input, unit_of(input), above ? upper : lower, above, t, u[j], t});
      } else if (std::abs(u[j] - found->bound) > std::abs(found->value - found->bound)) {
        found->value = u[j], found->t = t;
      }
    }
  }
  return plan;
}

std::string violation_text(const Plan::Violation& v) {
  const std::string unit = v.unit.empty() ? "" : " " + v.unit;
  return "the mission asks " + v.input + " = " + shown(v.value, 4) + unit + " at t = " + shown(v.t, 4) + " s, " +
         (v.upper ? "above its upper" : "below its lower") + " limit " + shown(v.bound) + unit +
         " (first beyond it at t = " + shown(v.first, 4) + " s)";
}

std::string plan_table(const Plan& plan) {
  std::ostringstream out;
  out << plan.model << ": along the assigned closed loop, " << shown(plan.duration) << " s at " << shown(plan.rate)
      << " Hz (no plant simulated, nothing compiled)\n";
  out << std::left << std::setw(12) << "name" << std::right << std::setw(14) << "peak" << std::setw(11) << "at t [s]"
      << "  unit\n";
  for (const Plan::Peak& p : plan.peaks) {
    out << std::left << std::setw(12) << p.name << std::right << std::setw(14) << std::scientific << std::setprecision(4)
        << p.value << std::setw(11) << std::fixed << std::setprecision(3) << p.t << "  " << p.unit << "\n";
  }
  out << std::defaultfloat;
  if (!plan.limited) {
    out << "feasible: the spec gives no limits to check\n";
  } else if (plan.feasible()) {
    out << "feasible: every input stays within its limits\n";
  } else {
    for (const Plan::Violation& v : plan.violations) out << "not feasible: " << violation_text(v) << "\n";
  }
  return out.str();
}

std::string plan_json(const Plan& plan) {
  std::ostringstream out;
  out << "{\n  \"model\": " << json_quoted(plan.model) << ",\n  \"duration\": " << json_number(plan.duration)
      << ",\n  \"rate\": " << json_number(plan.rate) << ",\n  \"feasible\": " << (plan.feasible() ? "true" : "false")
      << ",\n  \"peaks\": {";
  for (std::size_t i = 0; i < plan.peaks.size(); ++i) {
    const Plan::Peak& p = plan.peaks[i];
    out << (i ? "," : "") << "\n    " << json_quoted(p.name) << ": {\"value\": " << json_number(p.value)
        << ", \"t\": " << json_number(p.t) << "}";
  }
  out << "\n  },\n  \"violations\": [";
  for (std::size_t i = 0; i < plan.violations.size(); ++i) {
    const Plan::Violation& v = plan.violations[i];
    out << (i ? "," : "") << "\n    {\"input\": " << json_quoted(v.input) << ", \"limit\": " << json_number(v.bound)
        << ", \"side\": " << (v.upper ? "\"upper\"" : "\"lower\"") << ", \"first\": " << json_number(v.first)
        << ", \"value\": " << json_number(v.value) << ", \"t\": " << json_number(v.t) << "}";
  }
  out << (plan.violations.empty() ? "" : "\n  ") << "]\n}\n";
  return out.str();
}

int run_plan(const PlanArguments& arguments) {
  require_positive(arguments.rate, "--rate");
  if (arguments.duration) require_positive(*arguments.duration, "--duration");
  check_outputs({{"--json", arguments.json}}, {{"the spec", arguments.spec_path}});
  const Pipeline pipeline = watched_pipeline(arguments.spec_path, law_options(), arguments.limits);
  const double duration = arguments.duration.value_or(pipeline.spec.simulation.duration.value_or(10.0));
  if (duration * arguments.rate > 1e7) throw Error({}, "hofa plan takes at most 1e7 samples (--duration times --rate)");
  const Plan plan = plan_mission(pipeline, duration, arguments.rate, spec_gain_values(pipeline.derivation));
  table_stream({arguments.json}) << plan_table(plan) << std::flush;
  if (!arguments.json.empty()) write_output(arguments.json, plan_json(plan));
  return plan.feasible() ? 0 : 2;
}

}  // namespace hofa
