// The flown plant (flown_plant.h): the spec's plant: section compiled for run time and
// integrated over each hold.
#include "cli/flown_plant.h"

#include <hofa/error.h>
#include <hofa/integrators.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "model/design.h"
#include "model/observer.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"
#include "symbolic/compiled_expression.h"

namespace hofa {
namespace {

constexpr double kTolerance = 1e-12;  // Dormand-Prince's, relative and absolute, a hold

// A constant of the plant section (a parameter's value, a lag, an initial value): an
// expression of the model's parameters and the section's parameters before it, finite.
double constant(const GiNaC::ex& e, const Text& text, const std::string& what) {
  const GiNaC::ex value = GiNaC::evalf(e);
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real() ||
      !std::isfinite(GiNaC::ex_to<GiNaC::numeric>(value).to_double())) {
    throw Error(text.where, what + " must be a finite number (an expression of the parameters), got '" + text.text + "'");
  }
  return GiNaC::ex_to<GiNaC::numeric>(value).to_double();
}

// NAME=VALUE of --plant naming a parameter of the plant section, as a number.
std::optional<double> overridden(const ConditionArguments& conditions, const std::string& name) {
  for (const std::string& text : conditions.plant) {
    if (text.substr(0, text.find('=')) != name) continue;
    char* end = nullptr;
    const std::string value = text.substr(text.find('=') + 1);
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) throw Error({}, "--plant: '" + value + "' is not a finite number");
    return v;
  }
  return std::nullopt;
}

// The parameters' values by name: the model's at `values`, then the section's in order (each
// an expression of those above it, or --plant NAME=VALUE's).
Vocabulary plant_numbers(const Model& model, const Spec::Plant& plant, const ConditionArguments& conditions,
                         const std::vector<double>& values) {
  Vocabulary numbers;
  for (std::size_t p = 0; p < model.parameters.size(); ++p) numbers.add(model.parameters[p].name, {GiNaC::numeric(values[p])});
  numbers.context = "in a plant parameter (an expression of the parameters above it)";
  for (const Spec::Parameter& p : plant.parameters) {
    const std::optional<double> given = overridden(conditions, p.name.text);
    const double value = given ? *given : constant(parse_expression(p.value.text, p.value.where, numbers), p.value, "a plant parameter");
    numbers.add(p.name.text, {GiNaC::numeric(value)});
  }
  return numbers;
}

// Each input's lag (0: none), from the section's lag: map.
std::vector<double> lag_constants(const Model& model, const Spec::Plant& plant, Vocabulary numbers) {
  std::vector<double> lag(static_cast<std::size_t>(model.r()), 0.0);
  numbers.context = "in a lag (an expression of the parameters)";
  for (const Spec::Parameter& l : plant.lag) {
    const std::size_t j = static_cast<std::size_t>(
        std::find(model.input_names.begin(), model.input_names.end(), l.name.text) - model.input_names.begin());
    lag[j] = constant(parse_expression(l.value.text, l.value.where, numbers), l.value, "a lag");
    if (lag[j] < 0) throw Error(l.value.where, "a lag is a time constant in seconds, at least 0, got '" + l.value.text + "'");
  }
  return lag;
}

}  // namespace

FlownPlant::FlownPlant(std::shared_ptr<const Parts> parts, const Eigen::VectorXd& parameters)
    : parts_(std::move(parts)), parameters_(parameters) {
  for (std::size_t j = 0; j < parts_->lag.size(); ++j) {
    if (parts_->lag[j] > 0) lagged_.push_back(static_cast<int>(j));
  }
  own_.assign(lagged_.size(), 0.0);
  own_.insert(own_.end(), parts_->initial.begin(), parts_->initial.end());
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
  for (Eigen::Index p = 0; p < parameters_.size(); ++p) values[at_parameters + static_cast<std::size_t>(p)] = parameters_[p];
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
      ds[size - n + i] = (*parts.accelerations[static_cast<std::size_t>(i)])(values.data()) + pushed[static_cast<std::size_t>(i)];
    }
    for (int a = 0; a < lags; ++a) {
      const int j = lagged_[static_cast<std::size_t>(a)];
      ds[size + a] = (input[j] - s[size + a]) / parts.lag[static_cast<std::size_t>(j)];
    }
    for (int e = 0; e < extra; ++e) ds[size + lags + e] = (*parts.derivatives[static_cast<std::size_t>(e)])(values.data());
  };
  const double t0 = static_cast<double>(holds_) * h;  // t = k h: no sum of h's drifts
  AdaptiveOptions options;
  options.relative_tolerance = options.absolute_tolerance = kTolerance;
  options.initial_step = h / 4;
  DormandPrince(options).integrate(rhs, t0, t0 + h, y, {}, {});
  for (int i = 0; i < size; ++i) state[i] = y[i];
  for (int i = 0; i < lags + extra; ++i) own_[static_cast<std::size_t>(i)] = y[size + i];
  ++holds_;
}

std::string FlownPlant::description(double) const {
  std::ostringstream text;
  text << "Dormand-Prince 5(4) to " << kTolerance << " a hold";
  return text.str();
}

bool flies_own_plant(const Pipeline& pipeline, const ConditionArguments& conditions) {
  const Model& model = pipeline.model;
  for (const std::string& text : conditions.disturbance) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos) continue;  // read_effects says so
    if (reads_state(model, parse_disturbance(model, text.substr(equals + 1), {"--disturbance", 1, static_cast<int>(equals + 2)}))) {
      return true;
    }
  }
  if (!pipeline.spec.plant) return false;
  const Spec::Plant& plant = *pipeline.spec.plant;
  std::vector<double> values;
  for (const Parameter& p : model.parameters) values.push_back(p.value.to_double());
  const std::vector<double> lags = lag_constants(model, plant, plant_numbers(model, plant, conditions, values));
  return !plant.dynamics.empty() || !plant.states.empty() || std::any_of(lags.begin(), lags.end(), [](double tau) { return tau != 0; });
}

std::shared_ptr<FlownPlant> flown_plant(const Pipeline& pipeline, const ConditionArguments& conditions,
                                        std::function<void(double t, double* accelerations)> disturbance) {
  const Model& model = pipeline.model;
  const int n = model.n(), m = model.order;
  const Spec::Plant plant = pipeline.spec.plant.value_or(Spec::Plant{});  // none: the model, disturbed
  std::vector<double> values;  // the spec's: the plant section's constants are of these
  for (const Parameter& p : model.parameters) values.push_back(p.value.to_double());
  FlownPlant::Parts parts;
  parts.coordinates = n;
  parts.order = m;
  parts.disturbance = std::move(disturbance);

  Vocabulary numbers = plant_numbers(model, plant, conditions, values);
  parts.lag = lag_constants(model, plant, numbers);

  // The variables: t, the state, the inputs at the plant, the extra states.
  std::vector<GiNaC::symbol> variables{time_symbol()};
  Vocabulary vocabulary = numbers;
  vocabulary.flown = true;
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
  for (const Parameter& p : model.parameters) {  // a run's own values (for_run): a sweep's trial draws them
    variables.push_back(p.symbol);
    vocabulary.add(p.name, {p.symbol});
  }

  vocabulary.context = "in the plant's dynamics (an expression of t, the state, the inputs, the plant's states and parameters)";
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
        e += model.B[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] * model.u[static_cast<std::size_t>(j)][0];
      }
      parts.accelerations.push_back(compiled_at(e, variables, model.dynamics_where[static_cast<std::size_t>(i)],
                                             "the model's dynamics"));
    }
  }
  vocabulary.context = "in a plant state's derivative (an expression of t, the state, the inputs, the plant's states and parameters)";
  for (const Spec::Parameter& s : plant.states) {
    parts.derivatives.push_back(compiled_at(parse_expression(s.value.text, s.value.where, vocabulary), variables, s.value.where,
                                         "a plant state's derivative"));
    const auto initial = std::find_if(plant.initial.begin(), plant.initial.end(),
                                      [&](const Spec::Parameter& i) { return i.name.text == s.name.text; });
    numbers.context = "in a plant state's initial value (an expression of the parameters)";
    parts.initial.push_back(initial == plant.initial.end()
                                ? 0.0
                                : constant(parse_expression(initial->value.text, initial->value.where, numbers),
                                           initial->value, "an initial value"));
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
  return std::make_shared<FlownPlant>(std::make_shared<const FlownPlant::Parts>(std::move(parts)),
                                      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
}

}  // namespace hofa
