#include "hofa/report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "hofa/error.h"

namespace hofa {

namespace fs = std::filesystem;

namespace {

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string scientific(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", value);
  return buffer;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string outputs_json(const RunReport& report, const Run& run, const std::string& indent) {
  std::ostringstream out;
  out << "{";
  for (std::size_t o = 0; o < run.metrics.size(); ++o) {
    const OutputMetrics& m = run.metrics[o];
    out << (o ? "," : "") << "\n" << indent << "  " << quoted(report.output_names[o]) << ": {"
        << "\"rms_error\": " << number(m.rms_error) << ", \"steady_rms_error\": " << number(m.steady_rms_error)
        << ", \"max_error\": " << number(m.max_error)
        << ", \"max_deviation_from_linear\": " << number(m.max_deviation_from_linear) << "}";
  }
  out << "\n" << indent << "}";
  return out.str();
}

}  // namespace

void write_atomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path partial = target.parent_path() / ("." + target.filename().string() + "." + std::to_string(::getpid()));
  {
    std::ofstream out(partial, std::ios::binary);
    out << text;
    if (!out) {
      std::error_code ignored;
      fs::remove(partial, ignored);
      throw Error({path, 0, 0}, "cannot write");
    }
  }
  std::error_code error;
  fs::rename(partial, target, error);
  if (error) {
    fs::remove(partial, error);
    throw Error({path, 0, 0}, "cannot write");
  }
}

std::string metrics_table(const RunReport& report) {
  std::ostringstream out;
  out << report.model << ": " << report.duration << " s, " << report.mode << "\n";
  char line[160];
  std::snprintf(line, sizeof line, "%-8s %-10s %12s %12s %12s %15s %8s\n", "output", "controller", "rms_error",
                "steady_rms", "max_error", "max_dev_linear", "guards");
  out << line;
  for (std::size_t o = 0; o < report.output_names.size(); ++o) {
    for (const Run& run : report.runs) {
      const OutputMetrics& m = run.metrics[o];
      std::snprintf(line, sizeof line, "%-8s %-10s %12s %12s %12s %15s %8d\n", report.output_names[o].c_str(),
                    run.controller.c_str(), scientific(m.rms_error).c_str(), scientific(m.steady_rms_error).c_str(),
                    scientific(m.max_error).c_str(), scientific(m.max_deviation_from_linear).c_str(),
                    run.trajectory.guard_activations);
      out << line;
    }
  }
  return out.str();
}

void write_csv(const std::string& path, const Law& law, const Run& run) {
  std::ostringstream out;
  out << "t";
  for (const auto& name : law.state_names()) out << "," << name;
  for (const auto& name : law.input_names()) out << "," << name;
  for (const auto& name : law.output_names()) out << "," << name << "_ref";
  out << "\n";
  const Trajectory& tr = run.trajectory;
  for (std::size_t i = 0; i < tr.time.size(); ++i) {
    out << number(tr.time[i]);
    for (Eigen::Index j = 0; j < tr.state.cols(); ++j) out << "," << number(tr.state(i, j));
    for (Eigen::Index j = 0; j < tr.input.cols(); ++j) out << "," << number(tr.input(i, j));
    for (Eigen::Index j = 0; j < tr.reference.cols(); ++j) out << "," << number(tr.reference(i, j));
    out << "\n";
  }
  write_atomically(path, out.str());
}

std::string metrics_json(const RunReport& report) {
  const Run& main = report.runs.at(0);
  std::ostringstream out;
  out << "{\n  \"model\": " << quoted(report.model) << ",\n  \"duration\": " << number(report.duration)
      << ",\n  \"mode\": " << quoted(report.mode) << ",\n  \"wall_seconds\": " << number(main.trajectory.wall_seconds)
      << ",\n  \"guard_activations\": " << main.trajectory.guard_activations
      << ",\n  \"outputs\": " << outputs_json(report, main, "  ");
  for (std::size_t r = 1; r < report.runs.size(); ++r) {
    const Run& run = report.runs[r];
    out << ",\n  " << (run.controller == "paper" ? "\"paper_form\"" : "\"baseline\"") << ": {\n    \"controller\": "
        << quoted(run.controller) << ",\n    \"wall_seconds\": " << number(run.trajectory.wall_seconds)
        << ",\n    \"guard_activations\": " << run.trajectory.guard_activations
        << ",\n    \"outputs\": " << outputs_json(report, run, "    ") << "\n  }";
  }
  out << "\n}\n";
  return out.str();
}

// One look per controller in every panel.
static std::string style(const std::string& controller) {
  if (controller == "hofa") return "lw 2 lc rgb '#1f77b4'";
  if (controller == "pid") return "lw 1.5 lc rgb '#d62728'";
  return "lw 1.5 dt 3 lc rgb '#2ca02c'";
}

void write_plot(const std::string& path, const RunReport& report) {
  const fs::path scratch = fs::temp_directory_path() / ("hofa_plot_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  const std::size_t outputs = report.output_names.size();
  for (std::size_t r = 0; r < report.runs.size(); ++r) {
    std::ofstream data(scratch / (report.runs[r].controller + ".dat"));
    const Trajectory& tr = report.runs[r].trajectory;
    const std::size_t stride = std::max<std::size_t>(1, tr.time.size() / 4000);
    for (std::size_t i = 0; i < tr.time.size(); i += stride) {
      data << tr.time[i];
      for (std::size_t o = 0; o < outputs; ++o) data << " " << tr.output(i, o) << " " << tr.reference(i, o);
      data << "\n";
    }
  }
  const fs::path partial = fs::path(path).parent_path() / ("." + fs::path(path).filename().string() + ".partial.png");
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400," << 380 * outputs << " font 'Sans,10'\n"
     << "set output '" << partial.string() << "'\n"
     << "set multiplot layout " << outputs << ",2 title \"" << report.model << ": " << report.mode << "\" noenhanced\n"
     << "set grid\nset key top right opaque box\nset xlabel 'time t [s]'\n";
  for (std::size_t o = 0; o < outputs; ++o) {
    const std::string& y = report.output_names[o];
    const std::string unit = report.units[o].empty() ? "" : " [" + report.units[o] + "]";
    const int col = static_cast<int>(2 + 2 * o);
    gp << "set title 'tracking of " << y << "'\nset ylabel '" << y << unit << "'\nplot ";
    gp << "'" << (scratch / (report.runs[0].controller + ".dat")).string() << "' using 1:" << col + 1
       << " with lines lw 2 dt 2 lc rgb 'black' title '" << y << "_{ref}'";
    for (const Run& run : report.runs) {
      gp << ", '" << (scratch / (run.controller + ".dat")).string() << "' using 1:" << col << " with lines " << style(run.controller)
         << " title '" << y << " (" << run.controller << ")'";
    }
    gp << "\nset title 'tracking error of " << y << "'\nset ylabel '" << y << " - " << y << "_{ref}" << unit
       << "'\nplot ";
    for (std::size_t r = 0; r < report.runs.size(); ++r) {
      gp << (r ? ", " : "") << "'" << (scratch / (report.runs[r].controller + ".dat")).string() << "' using 1:($" << col
         << "-$" << col + 1 << ") with lines " << style(report.runs[r].controller) << " title '"
         << report.runs[r].controller << "'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  std::ofstream(scratch / "plot.gp") << gp.str();
  const std::string command = "gnuplot '" + (scratch / "plot.gp").string() + "' 2>'" + (scratch / "log").string() + "'";
  const int status = std::system(command.c_str());
  std::error_code error;
  if (status != 0) {
    std::ifstream in(scratch / "log");
    std::ostringstream log;
    log << in.rdbuf();
    fs::remove_all(scratch, error);
    fs::remove(partial, error);
    throw Error({path, 0, 0}, "gnuplot failed: " + log.str());
  }
  fs::remove_all(scratch, error);
  fs::rename(partial, path, error);
  if (error) throw Error({path, 0, 0}, "cannot write the plot");
}

}  // namespace hofa
