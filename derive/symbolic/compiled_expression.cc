#include "symbolic/compiled_expression.h"

#include <hofa/smoothstep.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "symbolic/canonical_order.h"
#include "symbolic/evaluate.h"

namespace hofa {
namespace {

double (*unary_function(const std::string& name))(double) {
  static const std::map<std::string, double (*)(double)> functions = {
      {"sin", [](double x) { return std::sin(x); }},   {"cos", [](double x) { return std::cos(x); }},
      {"tan", [](double x) { return std::tan(x); }},   {"asin", [](double x) { return std::asin(x); }},
      {"acos", [](double x) { return std::acos(x); }}, {"atan", [](double x) { return std::atan(x); }},
      {"sinh", [](double x) { return std::sinh(x); }}, {"cosh", [](double x) { return std::cosh(x); }},
      {"tanh", [](double x) { return std::tanh(x); }}, {"exp", [](double x) { return std::exp(x); }},
      {"log", [](double x) { return std::log(x); }},   {"abs", [](double x) { return std::abs(x); }},
      {"sqrt", [](double x) { return std::sqrt(x); }},
      // GiNaC writes abs(v)^2 as v conjugate(v): the values here are real
      {"conjugate", [](double x) { return x; }},
  };
  const auto found = functions.find(name);
  return found == functions.end() ? nullptr : found->second;
}

}  // namespace

CompiledExpression::CompiledExpression(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables) {
  CanonicalOrder order;
  compile(e, variables, order);
}

void CompiledExpression::compile(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables, CanonicalOrder& order) {
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    for (std::size_t i = 0; i < variables.size(); ++i) {
      if (e.is_equal(variables[i])) {
        program_.push_back({Op::kVariable, 0, static_cast<int>(i)});
        return;
      }
    }
    std::string names;
    for (const GiNaC::symbol& v : variables) names += (names.empty() ? "" : ", ") + v.get_name();
    throw std::invalid_argument("'" + GiNaC::ex_to<GiNaC::symbol>(e).get_name() + "' is not " + names);
  }
  const bool constant = std::none_of(variables.begin(), variables.end(), [&](const GiNaC::symbol& v) { return e.has(v); });
  if (constant) {  // a constant subtree: one number
    const GiNaC::ex value = evaluated_precisely(e);
    if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real()) {
      throw std::invalid_argument("not a real constant");
    }
    program_.push_back({Op::kConstant, GiNaC::ex_to<GiNaC::numeric>(value).to_double()});
    return;
  }
  // A sum's or a product's operands in the canonical order: GiNaC's depends on the address space,
  // and a sum of three or more terms rounds by its order (the same run, the same numbers). Keys
  // are of names and numbers, so only two symbols of one name could tie; a spec's names are
  // distinct.
  for (const GiNaC::ex& operand : order.operands(e)) compile(operand, variables, order);
  const int count = static_cast<int>(e.nops());
  if (GiNaC::is_a<GiNaC::add>(e)) {
    program_.push_back({Op::kAdd, 0, count});
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    program_.push_back({Op::kMultiply, 0, count});
  } else if (GiNaC::is_a<GiNaC::power>(e)) {
    program_.push_back({Op::kPower});
  } else if (GiNaC::is_a<GiNaC::function>(e)) {
    const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
    Instruction call{Op::kFunction};
    if (count == 1) call.unary = unary_function(name);
    if (count == 2 && name == "atan2") call.binary = [](double y, double x) { return std::atan2(y, x); };
    if (count == 2 && name == "hofa_smoothstep") call.binary = [](double n, double x) { return ::hofa_smoothstep(n, x); };
    if (call.unary == nullptr && call.binary == nullptr) throw std::invalid_argument("no numeric '" + name + "'");
    program_.push_back(call);
  } else {
    throw std::invalid_argument("an expression hofa cannot evaluate numerically");
  }
}

double CompiledExpression::operator()(const double* values) const {
  thread_local std::vector<double> stack_;  // reused: no allocation once it has grown
  stack_.clear();
  for (const Instruction& i : program_) {
    switch (i.op) {
      case Op::kConstant: stack_.push_back(i.value); break;
      case Op::kVariable: stack_.push_back(values[i.count]); break;
      case Op::kAdd:
      case Op::kMultiply: {
        double value = stack_[stack_.size() - i.count];
        for (std::size_t k = stack_.size() - i.count + 1; k < stack_.size(); ++k) {
          value = i.op == Op::kAdd ? value + stack_[k] : value * stack_[k];
        }
        stack_.resize(stack_.size() - i.count);
        stack_.push_back(value);
        break;
      }
      case Op::kPower: {
        const double exponent = stack_.back();
        stack_.pop_back();
        stack_.back() = std::pow(stack_.back(), exponent);
        break;
      }
      case Op::kFunction:
        if (i.unary != nullptr) {
          stack_.back() = i.unary(stack_.back());
        } else {
          const double x = stack_.back();
          stack_.pop_back();
          stack_.back() = i.binary(stack_.back(), x);
        }
        break;
    }
  }
  return stack_.back();
}

std::shared_ptr<const CompiledExpression> compiled_at(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables,
                                                     const SourceLocation& where, const std::string& what) {
  try {
    return std::make_shared<const CompiledExpression>(e, variables);
  } catch (const std::exception& failure) {
    throw Error(where, what + " hofa cannot evaluate: " + failure.what());
  }
}

}  // namespace hofa
