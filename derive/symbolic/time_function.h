// An expression in one symbol (time) evaluated in doubles at run time, without GiNaC on the
// hot path: the tree is flattened once into a postfix program (the disturbance of `hofa sim
// --disturbance`, evaluated at every plant stage).
#pragma once

#include <ginac/ginac.h>

#include <vector>

namespace hofa {

class TimeFunction {
 public:
  // Throws std::invalid_argument for what it cannot evaluate (another symbol, an unknown
  // function); the caller reports it at the expression's place.
  TimeFunction(const GiNaC::ex& e, const GiNaC::symbol& t);
  // Safe to call from several threads at once (the evaluation stack is the thread's).
  [[nodiscard]] double operator()(double t) const;

 private:
  enum class Op { kConstant, kTime, kAdd, kMultiply, kPower, kFunction };
  struct Instruction {
    Op op;
    double value = 0;          // kConstant
    int count = 0;             // kAdd, kMultiply: operands
    double (*unary)(double) = nullptr;           // kFunction of one argument
    double (*binary)(double, double) = nullptr;  // kFunction of two (atan2)
  };
  void compile(const GiNaC::ex& e, const GiNaC::symbol& t);
  std::vector<Instruction> program_;
};

}  // namespace hofa
