// An expression in a few symbols evaluated in doubles at run time, without GiNaC on the hot
// path: the tree is flattened once into a postfix program (the disturbance of `hofa sim
// --disturbance`, a function of t evaluated at every plant stage; a MuJoCo mixer's quantities
// and controls, functions of the state, the inputs and the quantities before them). Sums and
// products take their operands in the canonical order (canonical_order.h): the same numbers in
// every run.
#pragma once

#include <ginac/ginac.h>

#include <memory>
#include <string>
#include <vector>

#include <hofa/error.h>

namespace hofa {

class CanonicalOrder;

class CompiledExpression {
 public:
  // Throws std::invalid_argument for what it cannot evaluate (another symbol, an unknown
  // function); the caller reports it at the expression's place.
  CompiledExpression(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables);
  // The value at variables[i] = values[i]. Safe to call from several threads at once (the
  // evaluation stack is the thread's).
  [[nodiscard]] double operator()(const double* values) const;
  [[nodiscard]] double operator()(double value) const { return (*this)(&value); }  // of one variable

 private:
  enum class Op { kConstant, kVariable, kAdd, kMultiply, kPower, kFunction };
  struct Instruction {
    Op op;
    double value = 0;          // kConstant
    int count = 0;             // kAdd, kMultiply: operands; kVariable: its index
    double (*unary)(double) = nullptr;           // kFunction of one argument
    double (*binary)(double, double) = nullptr;  // kFunction of two (atan2)
  };
  void compile(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables, CanonicalOrder& order);
  std::vector<Instruction> program_;
};

// `e` compiled in `variables`, or hofa::Error at `where`: "WHAT hofa cannot evaluate: ..." (a
// name it has not, CLN's overflow, a pole).
[[nodiscard]] std::shared_ptr<const CompiledExpression> compiled_at(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& variables,
                                                                    const SourceLocation& where, const std::string& what);

}  // namespace hofa
