// The flown plant (flown_plant.h): the spec's plant: section compiled for run time and
// integrated over each hold.
#include "cli/flown_plant.h"

#include <hofa/error.h>
#include <hofa/integrators.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "model/design.h"
#include "model/observer.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"
#include "symbolic/compiled_expression.h"

namespace hofa {
namespace {

constexpr double kTolerance = 1e-12;  // Dormand-Prince's, relative and absolute, a hold
constexpr long kMostSteps = 100'000;  // a hold's: a plant stiffer than that (a lag of 1e-9 s) diverges

// A constant of the plant section (a parameter's value, a lag, an initial value) at the spec's
// parameters: finite, or hofa::Error at its text.
double constant(const GiNaC::ex& e, const Model& model, const Text& text, const std::string& what) {
  GiNaC::exmap at;
  for (const Parameter& p : model.parameters) at[p.symbol] = p.value;
  GiNaC::ex value;
  try {
    value = GiNaC::evalf(e.subs(at));
  } catch (const std::exception&) {  // a pole GiNaC throws for
  }
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real() ||
      !std::isfinite(GiNaC::ex_to<GiNaC::numeric>(value).to_double())) {
    throw Error(text.where,
                what + " must be a finite number (an expression of the parameters), got '" + text.text + "'");
  }
  return GiNaC::ex_to<GiNaC::numeric>(value).to_double();
}

// The names of the section's constants: the model's parameters as their symbols (a run's values
// reach them), then the section's parameters in order, each an expression of those above it (or
// --plant NAME=VALUE's number), finite at the spec's values.
Vocabulary plant_terms(const Model& model, const Spec::Plant& plant, const std::map<std::string, double>& given) {
  Vocabulary terms;
  terms.flown = true;
  for (const Parameter& p : model.parameters) terms.add(p.name, {p.symbol});
  terms.context = "in a plant parameter (an expression of the parameters above it)";
  for (const Spec::Parameter& p : plant.parameters) {
    if (const auto value = given.find(p.name.text); value != given.end()) {
      terms.add(p.name.text, {GiNaC::numeric(value->second)});
      continue;
    }
    const GiNaC::ex e = parse_expression(p.value.text, p.value.where, terms);
    (void)constant(e, model, p.value, "a plant parameter");
    terms.add(p.name.text, {e});
  }
  return terms;
}

// Each input's lag (0: none) as an expression of the parameters, from the section's lag: map,
// at least 0 at the spec's values.
std::vector<GiNaC::ex> lag_terms(const Model& model, const Spec::Plant& plant, Vocabulary terms) {
  std::vector<GiNaC::ex> lag(static_cast<std::size_t>(model.r()), GiNaC::ex(0));
  terms.context = "in a lag (an expression of the parameters)";
  for (const Spec::Parameter& l : plant.lag) {
    const std::size_t j = static_cast<std::size_t>(
        std::find(model.input_names.begin(), model.input_names.end(), l.name.text) - model.input_names.begin());
    lag[j] = parse_expression(l.value.text, l.value.where, terms);
    const double tau = constant(lag[j], model, l.value, "a lag");
    if (tau < 0) {
      char value[32];
      std::snprintf(value, sizeof value, "%.15g", tau);
      throw Error(l.value.where, "a lag is a time constant in seconds, at least 0, got '" + printable(l.value.text) +
                                     "'" + (l.value.text == value ? "" : std::string(" = ") + value));
    }
  }
  return lag;
}

}  // namespace

FlownPlant::FlownPlant(std::shared_ptr<const Parts> parts, const Eigen::VectorXd& parameters)
    : parts_(std::move(parts)), parameters_(parameters) {
  for (std::size_t j = 0; j < parts_->lag.size(); ++j) {  // at the run's parameters: 0 or below is none
    lag_.push_back(parts_->lag[j] ? std::max(0.0, (*parts_->lag[j])(parameters_.data())) : 0.0);
    if (lag_.back() > 0) lagged_.push_back(static_cast<int>(j));
  }
  own_.assign(lagged_.size(), 0.0);
  for (const auto& initial : parts_->initial) own_.push_back((*initial)(parameters_.data()));
}

std::shared_ptr<ExternalPlant> FlownPlant::for_run(const Eigen::VectorXd& values) const {
  return std::make_shared<FlownPlant>(parts_, values);
}

void FlownPlant::advance(const double* input, double h, double* state) {
  const Parts& parts = *parts_;
  const int n = parts.coordinates, m = parts.order, size = n * m, inputs = static_cast<int>(parts.lag.size());
  const int lags = static_cast<int>(lagged_.size()), extra = static_cast<int>(parts.derivatives.size());
  if (holds_ == 0) {  // an actuator at rest at the first command
    for (int a = 0; a < lags; ++a) own_[static_cast<std::size_t>(a)] = input[lagged_[static_cast<std::size_t>(a)]];
  }
  Eigen::VectorXd y(size + lags + extra);
  for (int i = 0; i < size; ++i) y[i] = state[i];
  for (int i = 0; i < lags + extra; ++i) y[size + i] = own_[static_cast<std::size_t>(i)];
  const std::size_t at_parameters = static_cast<std::size_t>(1 + size + inputs + extra);
  std::vector<double> values(at_parameters + static_cast<std::size_t>(parameters_.size()));
  for (Eigen::Index p = 0; p < parameters_.size(); ++p)
    values[at_parameters + static_cast<std::size_t>(p)] = parameters_[p];
  std::vector<double> pushed(static_cast<std::size_t>(n));
  const Rhs rhs = [&](double t, const Eigen::VectorXd& s, Eigen::VectorXd& ds) {
    values[0] = t;
    for (int i = 0; i < size; ++i) values[static_cast<std::size_t>(1 + i)] = s[i];
    for (int j = 0, a = 0; j < inputs; ++j) {
      const bool lagged = a < lags && lagged_[static_cast<std::size_t>(a)] == j;
      values[static_cast<std::size_t>(1 + size + j)] = lagged ? s[size + a++] : input[j];
    }
    for (int e = 0; e < extra; ++e) values[static_cast<std::size_t>(1 + size + inputs + e)] = s[size + lags + e];
    ds.resize(s.size());
    for (int i = 0; i < size - n; ++i) ds[i] = s[n + i];
    std::fill(pushed.begin(), pushed.end(), 0.0);
    if (parts.disturbance) parts.disturbance(t, pushed.data());
    for (const auto& [i, d] : parts.disturbances) pushed[static_cast<std::size_t>(i)] += (*d)(values.data());
    for (int i = 0; i < n; ++i) {
      ds[size - n + i] =
          (*parts.accelerations[static_cast<std::size_t>(i)])(values.data()) + pushed[static_cast<std::size_t>(i)];
    }
    for (int a = 0; a < lags; ++a) {
      const int j = lagged_[static_cast<std::size_t>(a)];
      ds[size + a] = (input[j] - s[size + a]) / lag_[static_cast<std::size_t>(j)];
    }
    for (int e = 0; e < extra; ++e)
      ds[size + lags + e] = (*parts.derivatives[static_cast<std::size_t>(e)])(values.data());
  };
  const double t0 = static_cast<double>(holds_) * h;  // t = k h: no sum of h's drifts
  AdaptiveOptions options;
  options.relative_tolerance = options.absolute_tolerance = kTolerance;
  options.initial_step = h / 4;
  options.max_steps = kMostSteps;
  try {
    DormandPrince(options).integrate(rhs, t0, t0 + h, y, {}, {});
  } catch (const Error&) {  // a derivative gone bad, a step too small, too many: the run diverged
    y.setConstant(std::nan(""));
  }
  for (int i = 0; i < size; ++i) state[i] = y[i];
  for (int i = 0; i < lags + extra; ++i) own_[static_cast<std::size_t>(i)] = y[size + i];
  ++holds_;
}

Eigen::VectorXd FlownPlant::input_lags() const {
  if (!parts_->lags_only) return {};
  return Eigen::Map<const Eigen::VectorXd>(lag_.data(), static_cast<Eigen::Index>(lag_.size()));
}

std::string FlownPlant::description(double) const {
  if (parts_->lags_only) return "the model's RK4 to 1e-11 a step, its inputs' lags exact over each hold";
  std::ostringstream text;
  text << "Dormand-Prince 5(4) to " << kTolerance << " a hold";
  return text.str();
}

std::map<std::string, double> plant_values(const Spec& spec, const std::vector<std::string>& given) {
  std::map<std::string, double> values;
  if (!spec.plant) return values;
  for (const std::string& text : given) {
    const std::string name = text.substr(0, text.find('='));
    const auto& own = spec.plant->parameters;
    if (std::none_of(own.begin(), own.end(), [&](const Spec::Parameter& p) { return p.name.text == name; })) continue;
    const std::string value = text.substr(text.find('=') + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || value.find_first_not_of("0123456789.eE+-") != std::string::npos || *end != '\0' ||
        !std::isfinite(v)) {
      throw Error({}, "--plant: '" + printable(value) + "' is not a finite number");
    }
    if (!values.emplace(name, v).second) throw Error({}, "--plant: '" + name + "' is given twice; give each name once");
  }
  return values;
}

bool flies_own_plant(const Pipeline& pipeline, const ConditionArguments& conditions) {
  const Model& model = pipeline.model;
  for (const std::string& text : conditions.disturbance) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) continue;  // read_effects says so
    if (reads_state(model, parse_disturbance(model, text.substr(equals + 1),
                                             {"--disturbance", 1, static_cast<int>(equals + 2)}))) {
      return true;
    }
  }
  if (!pipeline.spec.plant) return false;
  const Spec::Plant& plant = *pipeline.spec.plant;
  if (!plant.dynamics.empty() || !plant.states.empty()) return true;
  const std::vector<GiNaC::ex> lags =
      lag_terms(model, plant, plant_terms(model, plant, plant_values(pipeline.spec, conditions.plant)));
  return std::any_of(lags.begin(), lags.end(), [&](const GiNaC::ex& tau) { return !tau.is_zero(); });
}

std::shared_ptr<FlownPlant> flown_plant(const Pipeline& pipeline, const ConditionArguments& conditions,
                                        std::function<void(double t, double* accelerations)> disturbance) {
  const Model& model = pipeline.model;
  const int n = model.n(), m = model.order;
  const Spec::Plant plant = pipeline.spec.plant.value_or(Spec::Plant{});  // none: the model, disturbed
  FlownPlant::Parts parts;
  parts.coordinates = n;
  parts.order = m;
  std::vector<GiNaC::symbol> parameters;  // the constants' variables
  for (const Parameter& p : model.parameters) parameters.push_back(p.symbol);
  Vocabulary vocabulary = plant_terms(model, plant, plant_values(pipeline.spec, conditions.plant));
  for (const GiNaC::ex& tau : lag_terms(model, plant, vocabulary)) {
    parts.lag.push_back(tau.is_zero() ? nullptr : compiled_at(tau, parameters, plant.where, "a lag"));
  }

  // The variables: t, the state, the inputs at the plant, the extra states, the parameters (a
  // run's own values, for_run: a sweep's trial draws them).
  std::vector<GiNaC::symbol> variables{time_symbol()};
  vocabulary.add("t", {time_symbol()});
  for (int k = 0; k < m; ++k) {
    for (int i = 0; i < n; ++i) variables.push_back(model.q[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)]);
  }
  for (int i = 0; i < n; ++i) {
    const std::vector<GiNaC::symbol>& q = model.q[static_cast<std::size_t>(i)];
    vocabulary.add(model.coordinate_names[static_cast<std::size_t>(i)], {q.begin(), q.begin() + m});
  }
  for (int j = 0; j < model.r(); ++j) {
    variables.push_back(model.u[static_cast<std::size_t>(j)][0]);
    vocabulary.add(model.input_names[static_cast<std::size_t>(j)], {model.u[static_cast<std::size_t>(j)][0]});
  }
  std::vector<GiNaC::symbol> extra;
  for (const Spec::Parameter& s : plant.states) {
    extra.emplace_back(s.name.text);
    variables.push_back(extra.back());
    vocabulary.add(s.name.text, {extra.back()});
  }
  variables.insert(variables.end(), parameters.begin(), parameters.end());

  vocabulary.context =
      "in the plant's dynamics (an expression of t, the state, the inputs, the plant's states and parameters)";
  for (int i = 0; i < n; ++i) {
    const std::string& name = model.coordinate_names[static_cast<std::size_t>(i)];
    const auto given = std::find_if(plant.dynamics.begin(), plant.dynamics.end(),
                                    [&](const Spec::Dynamics& d) { return d.coordinate.text == name; });
    if (given != plant.dynamics.end()) {
      const GiNaC::ex e = parse_expression(given->expression.text, given->expression.where, vocabulary);
      parts.accelerations.push_back(compiled_at(e, variables, given->expression.where, "a plant dynamics expression"));
    } else {  // the model's own, eq. (2)
      GiNaC::ex e = model.f[static_cast<std::size_t>(i)];
      for (int j = 0; j < model.r(); ++j) {
        e +=
            model.B[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] * model.u[static_cast<std::size_t>(j)][0];
      }
      parts.accelerations.push_back(
          compiled_at(e, variables, model.dynamics_where[static_cast<std::size_t>(i)], "the model's dynamics"));
    }
  }
  vocabulary.context =
      "in a plant state's derivative (an expression of t, the state, the inputs, the plant's states and parameters)";
  Vocabulary constants = plant_terms(model, plant, plant_values(pipeline.spec, conditions.plant));
  constants.context = "in a plant state's initial value (an expression of the parameters)";
  for (const Spec::Parameter& s : plant.states) {
    parts.derivatives.push_back(compiled_at(parse_expression(s.value.text, s.value.where, vocabulary), variables,
                                            s.value.where, "a plant state's derivative"));
    const auto initial = std::find_if(plant.initial.begin(), plant.initial.end(),
                                      [&](const Spec::Parameter& i) { return i.name.text == s.name.text; });
    GiNaC::ex value = 0;
    if (initial != plant.initial.end()) {
      value = parse_expression(initial->value.text, initial->value.where, constants);
      (void)constant(value, model, initial->value, "an initial value");
    }
    parts.initial.push_back(compiled_at(value, parameters, s.value.where, "an initial value"));
  }
  for (const std::string& text : conditions.disturbance) {
    const std::size_t equals = text.find('=');
    const SourceLocation where{"--disturbance", 1, static_cast<int>(equals + 2)};
    const GiNaC::ex e = parse_disturbance(model, text.substr(equals + 1), where);
    if (!reads_state(model, e)) continue;  // the effects' disturbance of t
    const std::size_t i = static_cast<std::size_t>(
        std::find(model.coordinate_names.begin(), model.coordinate_names.end(), text.substr(0, equals)) -
        model.coordinate_names.begin());
    parts.disturbances.emplace_back(static_cast<int>(i), compiled_at(e, variables, where, "a disturbance"));
  }
  parts.lags_only = plant.dynamics.empty() && plant.states.empty() && parts.disturbances.empty();
  if (!parts.lags_only) parts.disturbance = std::move(disturbance);
  std::vector<double> values;  // the spec's
  for (const Parameter& p : model.parameters) values.push_back(p.value.to_double());
  return std::make_shared<FlownPlant>(
      std::make_shared<const FlownPlant::Parts>(std::move(parts)),
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
}

}  // namespace hofa
