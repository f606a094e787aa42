#include "cli/conditions.h"

#include <hofa/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <tuple>

#include "model/design.h"
#include "model/envelope.h"
#include "model/limits.h"
#include "model/observer.h"
#include "spec/expression_parser.h"
#include "symbolic/code_block.h"
#include "symbolic/evaluate.h"
#include "symbolic/compiled_expression.h"

namespace hofa {
namespace {

// NAME=VALUE split at the first '=', the name one of `names` and not in `given` (the option's
// earlier names, which it joins): a name given twice is refused, as the spec refuses a repeat.
std::pair<std::size_t, std::string> named(const std::string& option, const std::string& text,
                                          const std::vector<std::string>& names, const std::string& kind,
                                          std::vector<std::string>& given) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos) throw Error({}, option + " needs NAME=VALUE, got '" + text + "'");
  const std::string name = text.substr(0, equals);
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    throw Error({}, option + ": '" + name + "' is not " + kind + " (" + join(names, ", ") + ")");
  }
  if (std::find(given.begin(), given.end(), name) != given.end()) {
    throw Error({}, option + ": '" + name + "' is given twice; give each name once");
  }
  given.push_back(name);
  return {static_cast<std::size_t>(found - names.begin()), text.substr(equals + 1)};
}

// Refuses plant parameters at which the dynamics divide by zero whatever the state (m = 0 in
// u/m): GiNaC throws for the pole as the values are substituted.
void check_plant_defined(const Model& model, const Eigen::VectorXd& values, const std::vector<std::string>& given) {
  GiNaC::exmap at;
  for (std::size_t p = 0; p < model.parameters.size(); ++p) {
    at[model.parameters[p].symbol] = GiNaC::numeric(values[static_cast<Eigen::Index>(p)]);
  }
  for (int i = 0; i < model.n(); ++i) {
    try {
      (void)model.f[i].subs(at);
      for (int j = 0; j < model.r(); ++j) (void)model.B[i][j].subs(at);
    } catch (const std::exception&) {
      throw Error({}, "--plant " + join(given, ", ") + ": the dynamics of '" + model.coordinate_names[static_cast<std::size_t>(i)] +
                          "' divide by zero at these values; give values at which the plant is defined");
    }
  }
}

// Refuses a disturbance that is not finite at a time the run reads it: t = 0, where the loop
// starts, and each sample instant and half-step (RK4's stages) of [0, duration] at `rate`.
void check_disturbance_finite(const std::string& text, const GiNaC::ex& e, const CompiledExpression& f,
                              const SourceLocation& where, double duration, double rate) {
  bool finite = false;
  try {
    const GiNaC::ex value = evaluated_precisely(e.subs(time_symbol() == 0));
    finite = GiNaC::is_a<GiNaC::numeric>(value) && GiNaC::ex_to<GiNaC::numeric>(value).is_real() &&
             std::isfinite(GiNaC::ex_to<GiNaC::numeric>(value).to_double());
  } catch (const std::exception&) {  // a pole GiNaC throws for
  }
  double at = 0;
  const long steps = std::lround(2 * duration * rate);
  for (long k = 1; finite && k <= steps; ++k) {
    at = static_cast<double>(k) / (2 * rate);
    finite = std::isfinite(f(at));
  }
  if (!finite) {
    std::ostringstream message;
    message << "the disturbance " << text << " has no finite real value at t = " << at << (at == 0 ? ", where the loop starts" : "")
            << "; a disturbance must be finite at every sample and half-step of the run";
    throw Error(where, message.str());
  }
}

// Whether `name` is a parameter of the spec's plant: section.
bool is_flown_plant_parameter(const Spec& spec, const std::string& name) {
  if (!spec.plant) return false;
  const auto& own = spec.plant->parameters;
  return std::any_of(own.begin(), own.end(), [&](const Spec::Parameter& p) { return p.name.text == name; });
}

// A finite double written whole.
double number(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(value)) {
    throw Error({}, option + ": '" + text + "' is not a finite number");
  }
  return value;
}

}  // namespace

// A --plant value of a parameter the dynamics do not read (one only the law reads: its limits,
// observer bandwidths or partition) would change nothing.
std::vector<std::string> dynamics_parameters(const Model& model) {
  std::vector<std::string> names;
  for (const Parameter& p : model.parameters) {
    bool read = false;
    for (int i = 0; i < model.n() && !read; ++i) {
      read = model.f[i].has(p.symbol);
      for (int j = 0; j < model.r() && !read; ++j) read = model.B[i][j].has(p.symbol);
    }
    if (read) names.push_back(p.name);
  }
  return names;
}

void read_limits(const Pipeline& pipeline, Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  const std::vector<std::optional<InputLimit>> limits = read_input_limits(pipeline.spec, pipeline.model);
  if (limits.empty()) return;
  const double inf = std::numeric_limits<double>::infinity();
  lower = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(limits.size()), -inf);
  upper = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(limits.size()), inf);
  for (std::size_t i = 0; i < limits.size(); ++i) {
    if (!limits[i]) continue;
    lower[static_cast<Eigen::Index>(i)] = limits[i]->lower_value;
    upper[static_cast<Eigen::Index>(i)] = limits[i]->upper_value;
  }
}

void read_envelope(const Pipeline& pipeline, Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  const std::vector<std::optional<std::pair<double, double>>> envelope = read_envelope(pipeline.spec, pipeline.model);
  if (envelope.empty()) return;
  const double inf = std::numeric_limits<double>::infinity();
  lower = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(envelope.size()), -inf);
  upper = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(envelope.size()), inf);
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    if (envelope[i]) std::tie(lower[static_cast<Eigen::Index>(i)], upper[static_cast<Eigen::Index>(i)]) = *envelope[i];
  }
}

GiNaC::ex parse_disturbance(const Model& model, const std::string& expression, const SourceLocation& where) {
  Vocabulary vocabulary;
  vocabulary.context = "in a disturbance (an expression in t and the state)";
  vocabulary.flown = true;
  vocabulary.add("t", {time_symbol()});
  for (int i = 0; i < model.n(); ++i) {
    const std::vector<GiNaC::symbol>& q = model.q[static_cast<std::size_t>(i)];
    vocabulary.add(model.coordinate_names[static_cast<std::size_t>(i)], {q.begin(), q.begin() + model.order});
  }
  return parse_expression(expression, where, vocabulary);
}

bool reads_state(const Model& model, const GiNaC::ex& e) {
  for (const std::vector<GiNaC::symbol>& q : model.q) {
    for (const GiNaC::symbol& jet : q) {
      if (e.has(jet)) return true;
    }
  }
  return false;
}

LoopEffects read_effects(const Pipeline& pipeline, const ConditionArguments& arguments, double rate, bool continuous) {
  const Model& model = pipeline.model;
  LoopEffects effects;
  read_envelope(pipeline, effects.envelope_lower, effects.envelope_upper);
  std::vector<std::string> parameters, given;
  for (const Parameter& p : model.parameters) parameters.push_back(p.name);
  const std::vector<std::string> plant_reads = dynamics_parameters(model);
  for (const std::string& text : arguments.plant) {
    if (is_flown_plant_parameter(pipeline.spec, text.substr(0, text.find('=')))) continue;  // flown_plant.h's
    if (effects.plant_parameters.size() == 0) {
      effects.plant_parameters.resize(static_cast<Eigen::Index>(parameters.size()));
      for (std::size_t i = 0; i < parameters.size(); ++i) effects.plant_parameters[i] = model.parameters[i].value.to_double();
    }
    const auto [i, value] = named("--plant", text, parameters, "a parameter", given);
    if (std::find(plant_reads.begin(), plant_reads.end(), parameters[i]) == plant_reads.end()) {
      throw Error({}, "--plant: the dynamics do not read '" + parameters[i] +
                          "' (only the law does: its limits, observer or partition), so the plant would not change; "
                          "a plant parameter is one of " + (plant_reads.empty() ? std::string("none") : join(plant_reads, ", ")));
    }
    effects.plant_parameters[static_cast<Eigen::Index>(i)] = number("--plant", value);
  }
  if (effects.plant_parameters.size() > 0) check_plant_defined(model, effects.plant_parameters, arguments.plant);
  const std::vector<std::string> states = model.state_names();
  std::vector<std::string> noised;
  for (const std::string& text : arguments.noise) {
    if (effects.noise_sigma.size() == 0) effects.noise_sigma = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(states.size()));
    const bool one = text.find('=') != std::string::npos;
    if (!one && arguments.noise.size() > 1) {
      throw Error({}, "--noise " + text + " sets every state entry: give it alone, or each entry as --noise NAME=SIGMA");
    }
    const auto [i, value] = one ? named("--noise", text, states, "a state entry", noised) : std::pair{std::size_t{0}, text};
    const double sigma = number("--noise", value);
    if (sigma < 0) throw Error({}, "--noise: a standard deviation cannot be negative, got " + value);
    if (one) {
      if (static_cast<int>(i) >= model.n() && (arguments.observer || arguments.measure == "coordinates")) {
        throw Error({}, "--noise: only the coordinates are measured (--observer, --measure coordinates), not '" +
                            states[i] + "'");
      }
      effects.noise_sigma[static_cast<Eigen::Index>(i)] = sigma;
    } else {
      effects.noise_sigma.setConstant(sigma);
    }
  }
  effects.noise_seed = arguments.seed;
  if (!(std::isfinite(arguments.delay) && arguments.delay >= 0)) {
    std::ostringstream text;
    text << "--delay must be a non-negative finite number of seconds, got " << arguments.delay;
    throw Error({}, text.str());
  }
  const double periods = arguments.delay * rate;
  if (std::abs(periods - std::round(periods)) > 1e-9 * std::max(1.0, periods) || periods > 1e6) {
    std::ostringstream text;
    text << "--delay " << arguments.delay << " s is "
         << (periods > 1e6 ? "more than 1e6 sample periods" : "not a multiple of the sample period") << " (" << 1 / rate
         << " s)";
    throw Error({}, text.str());
  }
  effects.delay_samples = std::lround(periods);
  if (continuous && effects.noise_sigma.size() > 0) {
    throw Error({}, "--noise acts at the samples of a sampled loop, not with --continuous");
  }
  if (continuous && effects.delay_samples > 0) {
    throw Error({}, "--delay acts at the samples of a sampled loop, not with --continuous");
  }
  std::vector<std::pair<int, std::shared_ptr<CompiledExpression>>> disturbances;
  std::vector<std::string> disturbed;
  for (const std::string& text : arguments.disturbance) {
    const auto [i, expression] = named("--disturbance", text, model.coordinate_names, "a coordinate", disturbed);
    const SourceLocation where{"--disturbance", 1, static_cast<int>(text.find('=') + 2)};
    const GiNaC::ex e = parse_disturbance(model, expression, where);
    if (reads_state(model, e)) continue;  // the flown plant's (flown_plant.h)
    try {
      disturbances.emplace_back(static_cast<int>(i), std::make_shared<CompiledExpression>(e, std::vector<GiNaC::symbol>{time_symbol()}));
    } catch (const std::exception& failure) {
      throw Error(where, std::string("a disturbance hofa cannot evaluate: ") + failure.what());
    }
    check_disturbance_finite(printable(text), e, *disturbances.back().second, where, arguments.duration, rate);
  }
  if (!disturbances.empty()) {
    effects.disturbance = [disturbances](double t, double* accelerations) {
      for (const auto& [i, f] : disturbances) accelerations[i] += (*f)(t);
    };
  }
  // What the controller reads: with --observer or --measure coordinates only q, its noise the
  // first `coordinates` sigmas; the observer's disturbance estimate ramped in over ten of its
  // slowest time constants, which keeps its start's transient (peaking) out of the law.
  if (arguments.observer && !pipeline.observer) {
    throw Error({}, "--observer: the spec has no observer (add observer: {bandwidth: ...})");
  }
  if (arguments.observer && arguments.measure == "state") {
    throw Error({}, "--observer reads the coordinates only: --measure state contradicts it");
  }
  if (arguments.observer || arguments.measure == "coordinates") {
    if (continuous) {
      throw Error({}, std::string(arguments.observer ? "--observer acts" : "--measure coordinates acts") +
                          " at the samples of a sampled loop, not with --continuous");
    }
    effects.estimator = arguments.observer ? LoopEffects::kObserver : LoopEffects::kDifferences;
  }
  if (arguments.observer) {
    const std::vector<double>& bandwidth = pipeline.observer->bandwidth;
    effects.disturbance_ramp = 10 / *std::min_element(bandwidth.begin(), bandwidth.end());
  }
  return effects;
}

}  // namespace hofa
