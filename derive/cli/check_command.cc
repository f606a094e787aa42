#include "cli/check_command.h"

#include <hofa/error.h>
#include <hofa/output_file.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/derive_command.h"
#include "cli/json_text.h"
#include "cli/mujoco_command.h"
#include "cli/sim_command.h"

namespace hofa {
namespace {

std::string shown(double x, int digits = 3) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

}  // namespace

std::vector<LoopMargins> loop_margins(const Derivation& derivation, double rate) {
  std::vector<LoopMargins> margins;
  for (const LoopDesign& loop : derivation.loops) {
    LoopMargins m;
    m.output = loop.output;
    for (const GiNaC::numeric& c : loop.characteristic) m.characteristic.push_back(c.to_double());
    m.continuous = continuous_margins(m.characteristic);
    // A loop whose margin passes what sampled_margins computes is refused before any other's work.
    if (m.continuous.delay_s * rate > static_cast<double>(kMostDelaySamples)) {
      (void)sampled_margins(m.characteristic, 1 / rate, loop.integral);
    }
    m.integral = loop.integral;
    margins.push_back(std::move(m));
  }
  for (LoopMargins& m : margins) m.sampled = sampled_margins(m.characteristic, 1 / rate, m.integral);
  return margins;
}

std::string margins_table(const std::vector<LoopMargins>& margins, double rate) {
  std::size_t width = 0;
  for (const LoopMargins& m : margins) width = std::max(width, m.output.size());
  std::ostringstream out;
  out << "margins at " << shown(rate, 6) << " Hz:\n";
  for (const LoopMargins& m : margins) {
    out << "  " << std::left << std::setw(static_cast<int>(width)) << m.output << "  ";
    const SampledMargins& s = m.sampled;
    if (s.stable) {
      out << "delay " << shown(s.delay_s) << " s (" << s.delay_samples << (s.delay_samples == 1 ? " sample" : " samples")
          << "), gain " << shown(s.gain_lower) << " .. " << shown(s.gain_upper);
    } else {
      out << "unstable at this rate";
    }
    out << ", continuous: delay " << shown(m.continuous.delay_s) << " s, phase margin "
        << shown(m.continuous.phase_margin_deg) << " deg\n";
  }
  return out.str();
}

std::string margins_json(const std::string& model, double rate, const std::vector<LoopMargins>& margins) {
  std::ostringstream out;
  out << "{\n  \"model\": " << json_quoted(model) << ",\n  \"rate\": " << json_number(rate) << ",\n  \"margins\": {";
  for (std::size_t i = 0; i < margins.size(); ++i) {
    const LoopMargins& m = margins[i];
    const SampledMargins& s = m.sampled;
    const auto sampled = [&](double x) { return s.stable ? json_number(x) : std::string("null"); };
    out << (i ? "," : "") << "\n    " << json_quoted(m.output) << ": {\"delay_s\": " << sampled(s.delay_s)
        << ", \"delay_samples\": " << (s.stable ? std::to_string(s.delay_samples) : "null")
        << ", \"gain_lower\": " << sampled(s.gain_lower) << ", \"gain_upper\": " << sampled(s.gain_upper)
        << ", \"continuous_delay_s\": " << json_number(m.continuous.delay_s)
        << ", \"phase_margin_deg\": " << json_number(m.continuous.phase_margin_deg)
        << ", \"stable\": " << (s.stable ? "true" : "false") << ", \"characteristic\": [";
    for (std::size_t k = 0; k < m.characteristic.size(); ++k) out << (k ? ", " : "") << json_number(m.characteristic[k]);
    out << "]" << (m.integral ? ", \"integral\": true" : "") << "}";
  }
  out << (margins.empty() ? "" : "\n  ") << "}\n}\n";
  return out.str();
}

int run_check(const CheckArguments& a) {
  if (a.rate) require_positive(*a.rate, "--rate");
  if (!a.json.empty() && !a.rate) {
    throw Error({}, "hofa check: --json needs --rate (what it writes is the margins of the sampled loops)");
  }
  if (!a.plant.empty()) {
    if (a.rate) {
      throw Error({}, "hofa check: --rate does not go with --plant mujoco (the margins are the assigned loops')");
    }
    std::cout << check_against_mujoco(a.spec_path, a.limits).text;
    return 0;
  }
  check_outputs({{"--json", a.json}}, {{"the spec", a.spec_path}});
  const auto pipeline = checked_pipeline(a.spec_path, a.limits);
  std::ostream& out = table_stream({a.json});
  if (!a.rate) {
    out << derivation_summary(*pipeline);
    return 0;
  }
  const std::vector<LoopMargins> margins = loop_margins(pipeline->derivation, *a.rate);  // before a word
  out << derivation_summary(*pipeline) << margins_table(margins, *a.rate) << std::flush;
  if (!a.json.empty()) write_output(a.json, margins_json(pipeline->model.name, *a.rate, margins));
  return 0;
}

}  // namespace hofa
