// The text forms the reports share (report.cc, sweep_report.cc): JSON numbers and strings,
// gnuplot strings and styles, and the one way a plot is made.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "hofa/base/error.h"
#include "hofa/base/output_file.h"
#include "hofa/base/process.h"

namespace hofa {

// A double as JSON: the shortest text that reads back as the same double (%.17g), null if not finite.
inline std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

inline std::string scientific(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", value);
  return buffer;
}

// A JSON string: quotes and backslashes escaped, control characters as \u00XX.
inline std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += escape;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// One look per controller in every panel: its colour, and its line (width, dash and colour).
inline std::string colour(const std::string& controller) {
  if (controller == "hofa") return "lc rgb '#1f77b4'";
  if (controller == "pid") return "lc rgb '#d62728'";
  if (controller == "linear") return "lc rgb '#9467bd'";
  return "lc rgb '#2ca02c'";
}
inline std::string style(const std::string& controller) {
  if (controller == "hofa") return "lw 2 " + colour(controller);
  if (controller == "pid") return "lw 1.5 " + colour(controller);
  if (controller == "linear") return "lw 1.5 dt 2 " + colour(controller);
  return "lw 1.5 dt 3 " + colour(controller);
}

// A gnuplot single-quoted string: no escapes are interpreted inside one but '' (a quote), so
// text from the spec (names, units) stays text. Line breaks, which would end the command,
// are refused by the spec reader and replaced here all the same.
inline std::string gnuplot_string(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else {
      out += (static_cast<unsigned char>(c) < 0x20 ? ' ' : c);
    }
  }
  return out + "'";
}

// The gnuplot script run with the PNG on its stdout: everything through pipes, no temporary
// file, no shell, no path that gnuplot opens itself (SECURITY.md); the image checked, then
// written to `path`.
inline void write_gnuplot_png(const std::string& path, const std::string& script) {
  const ProcessResult gnuplot = run_process({"gnuplot"}, script);
  if (gnuplot.exit_status != 0) throw Error({path, 0, 0}, "gnuplot failed: " + gnuplot.errors);
  static const std::string kPngSignature = "\x89PNG\r\n\x1a\n";
  if (gnuplot.output.size() <= kPngSignature.size() || gnuplot.output.compare(0, kPngSignature.size(), kPngSignature) != 0) {
    throw Error({path, 0, 0}, "gnuplot wrote no PNG image" + (gnuplot.errors.empty() ? "" : ": " + gnuplot.errors));
  }
  write_output(path, gnuplot.output);
}

}  // namespace hofa
