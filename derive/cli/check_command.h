// `hofa check SPEC`: every structural check and the derivation summary (or, with --plant mujoco,
// the comparison with the MJCF model); with --rate HZ, the margins of each assigned loop sampled
// at that rate (hofa/numerics/loop_margins.h, docs/design.md §2 "Margins of the sampled loop"),
// printed and, with --json F|-, written.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <hofa/loop_margins.h>

#include "method/derivation.h"
#include "symbolic/budget.h"

namespace hofa {

struct CheckArguments {
  std::string spec_path;
  std::optional<double> rate;  // samples a second: the margins of the sampled loops
  std::string json;            // "-": stdout (the summary and the margins then to stderr); needs rate
  std::string plant;           // "mujoco": compare with the MJCF model instead
  BudgetLimits limits;
};

// One assigned loop's margins: its characteristic a_0 .. a_{d-1} as doubles, the continuous
// loop's and the sampled loop's at the rate.
struct LoopMargins {
  std::string output;
  std::vector<double> characteristic;
  bool integral = false;  // integral action: the controller's integrator in the loop
  ContinuousMargins continuous;
  SampledMargins sampled;
};
// Every loop of the derivation at `rate` Hz, in the derivation's order of outputs.
[[nodiscard]] std::vector<LoopMargins> loop_margins(const Derivation& derivation, double rate);
// "margins at 1000 Hz:", then a line per output:
// "  x  delay 0.0366 s (36 samples), gain 0.201 .. 62.5, continuous: delay 0.0371 s, phase margin 68.6 deg"
[[nodiscard]] std::string margins_table(const std::vector<LoopMargins>& margins, double rate);
// {"model", "rate", "margins": {OUTPUT: {"delay_s", "delay_samples", "gain_lower", "gain_upper",
// "continuous_delay_s", "phase_margin_deg", "stable", "characteristic"}}}: null where a number is
// not finite (an unbounded gain) or the loop is unstable at the rate.
[[nodiscard]] std::string margins_json(const std::string& model, double rate, const std::vector<LoopMargins>& margins);

// Prints what hofa check prints (and writes the JSON); returns 0. Throws hofa::Error for a rate
// that is not positive and finite, --json without --rate, --rate with --plant mujoco.
int run_check(const CheckArguments& arguments);

}  // namespace hofa
