// `hofa plan SPEC`: what a mission (or any reference) asks of the vehicle along the assigned
// closed loop, before anything is compiled or flown (docs/usage.md "hofa plan"): the linear
// loops' outputs from the start, the state whose closed-loop output jets they are (solved at each
// sample), the exact law's input there and the plant's accelerations; their peaks and whether
// the spec's `limits:` hold.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa {

struct PlanArguments {
  std::string spec_path;
  std::string json;                // "-": stdout (the table then to stderr)
  std::optional<double> duration;  // unset: the spec's, else 10 s
  double rate = 1000;              // samples a second
  BudgetLimits limits;
};

struct Plan {
  std::string model;
  double duration = 0, rate = 0;
  struct Peak {
    std::string name;  // a state entry (x, x'), a coordinate's m-th derivative (x''), an input
    std::string unit;
    double value = 0;  // the signed value where |value| is largest
    double t = 0;
  };
  std::vector<Peak> peaks;
  struct Violation {
    std::string input, unit;
    double bound = 0;  // the limit it passes
    bool upper = true;
    double first = 0;  // when it first passes it
    double value = 0, t = 0;  // its farthest beyond, and when
  };
  std::vector<Violation> violations;  // per input beyond a limit
  bool limited = false;               // the spec has limits: they were checked
  [[nodiscard]] bool feasible() const { return violations.empty(); }
};

// The plan of the pipeline's spec over `duration` s at `rate` Hz, its loops of `gains`
// (spec_gain_values' layout). Throws hofa::Error where the closed loop meets a point at which
// its output jets do not determine the state.
[[nodiscard]] Plan plan_mission(const Pipeline& pipeline, double duration, double rate, const std::vector<double>& gains);
// "the mission asks f1 = 7.31 N at t = 3.2 s, above its upper limit 7 N (first beyond it at t = 3.05 s)"
[[nodiscard]] std::string violation_text(const Plan::Violation& v);
[[nodiscard]] std::string plan_table(const Plan& plan);
// {"model", "duration", "rate", "feasible", "peaks": {NAME: {"value", "t"}}, "violations": [...]}
[[nodiscard]] std::string plan_json(const Plan& plan);

// Prints the table (and writes the JSON); returns 0 where the mission is feasible, else 2.
int run_plan(const PlanArguments& arguments);

}  // namespace hofa
