// JSON as the commands write it (hofa plan, hofa check --rate): a number in its 17 significant
// digits (null where it is not finite: JSON has no infinity), a string quoted.
#pragma once

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace hofa {

inline std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

inline std::string json_quoted(const std::string& text) {
  std::string q = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

}  // namespace hofa
