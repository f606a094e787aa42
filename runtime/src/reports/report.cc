#include "hofa/reports/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "report_text.h"

namespace hofa {

namespace {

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

// The fields every run has in the JSON besides its outputs, each line starting ",\n<indent>".
std::string run_fields(const RunReport& report, const Run& run, const std::string& indent) {
  const Trajectory& tr = run.trajectory;
  std::ostringstream out;
  out << ",\n" << indent << "\"wall_seconds\": " << number(tr.wall_seconds) << ",\n"
      << indent << "\"guard_activations\": " << tr.guard_activations;
  if (report.limited) {
    const std::vector<double> fractions = saturated_fractions(tr);
    out << ",\n" << indent << "\"saturated_fraction\": {";
    for (std::size_t i = 0; i < fractions.size(); ++i) {
      out << (i ? ", " : "") << quoted(report.input_names[i]) << ": " << number(fractions[i]);
    }
    out << "}";
  }
  if (tr.estimation_error.size() > 0) {  // the estimate the controller read, against the state
    std::ostringstream errors;
    for (Eigen::Index i = 0; i < tr.estimation_error.size(); ++i) {
      errors << (i ? ", " : "") << quoted(report.state_names[static_cast<std::size_t>(i)]) << ": "
             << number(tr.estimation_error[i]);
    }
    if (report.estimator == "observer") {
      out << ",\n" << indent << "\"observer\": {\"bandwidth\": {";
      for (std::size_t i = 0; i < report.observer_bandwidth.size(); ++i) {
        out << (i ? ", " : "") << quoted(report.coordinate_names[i]) << ": " << number(report.observer_bandwidth[i]);
      }
      out << "}, \"max_estimation_error\": {" << errors.str() << "}}";
    } else {
      out << ",\n" << indent << "\"estimator\": " << quoted(report.estimator) << ",\n"
          << indent << "\"max_estimation_error\": {" << errors.str() << "}";
    }
  }
  if (tr.divergence) {
    out << ",\n" << indent << "\"diverged_at\": " << number(tr.divergence->time);
    if (!tr.divergence->smallest_divisor.empty()) {
      out << ",\n" << indent << "\"smallest_divisor\": {" << quoted(tr.divergence->smallest_divisor) << ": "
          << number(tr.divergence->divisor_value) << "}";
    }
  }
  return out.str();
}

}  // namespace

static std::string run_notes(const RunReport& report) {
  std::ostringstream out;
  for (const Run& run : report.runs) {
    const Trajectory& tr = run.trajectory;
    if (tr.divergence) {
      out << run.controller << ": " << tr.divergence->message;
      if (!tr.divergence->smallest_divisor.empty()) {
        out << " (the guarded divisor nearest zero for its scale: " << tr.divergence->smallest_divisor << " = "
            << scientific(tr.divergence->divisor_value) << ", from " << scientific(tr.divergence->divisor_start)
            << " at the start)";
      }
      out << "\n";
    }
    const std::vector<double> fractions = saturated_fractions(tr);
    for (std::size_t i = 0; report.limited && i < fractions.size(); ++i) {
      if (fractions[i] == 0) continue;
      char line[160];
      std::snprintf(line, sizeof line, "%s: %s saturated at %.1f%% of the samples\n", run.controller.c_str(),
                    report.input_names[i].c_str(), 100 * fractions[i]);
      out << line;
    }
  }
  return out.str();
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
  return out.str() + run_notes(report);
}

void write_csv(const std::string& path, const Law& law, const Run& run) {
  // Streamed in chunks of about 1 MB: a run of 1e7 samples would be gigabytes of text at once.
  write_output(path, [&](const ChunkSink& put) {
    std::ostringstream out;
    out << "t";
    for (const auto& name : law.state_names()) out << "," << name;
    for (const auto& name : law.input_names()) out << "," << name;
    for (const auto& name : law.output_names()) out << "," << name << "_ref";
    for (const auto& name : law.output_names()) out << "," << name << "_linear";
    out << "\n";
    const Trajectory& tr = run.trajectory;
    for (std::size_t i = 0; i < tr.time.size(); ++i) {
      out << number(tr.time[i]);
      for (Eigen::Index j = 0; j < tr.state.cols(); ++j) out << "," << number(tr.state(i, j));
      for (Eigen::Index j = 0; j < tr.input.cols(); ++j) out << "," << number(tr.input(i, j));
      for (Eigen::Index j = 0; j < tr.reference.cols(); ++j) out << "," << number(tr.reference(i, j));
      for (Eigen::Index j = 0; j < tr.linear_output.cols(); ++j) out << "," << number(tr.linear_output(i, j));
      out << "\n";
      if (out.tellp() > (1 << 20) || i + 1 == tr.time.size()) {
        if (!put(out.str())) return;
        out.str("");
      }
    }
    if (tr.time.empty()) put(out.str());
  });
}

std::string metrics_json(const RunReport& report) {
  const Run& main = report.runs.at(0);
  std::ostringstream out;
  out << "{\n  \"model\": " << quoted(report.model) << ",\n  \"duration\": " << number(report.duration)
      << ",\n  \"mode\": " << quoted(report.mode) << (report.plant.empty() ? "" : ",\n  \"plant\": " + quoted(report.plant))
      << run_fields(report, main, "  ")
      << ",\n  \"outputs\": " << outputs_json(report, main, "  ");
  for (std::size_t r = 1; r < report.runs.size(); ++r) {
    const Run& run = report.runs[r];
    out << ",\n  " << (run.controller == "paper" ? "\"paper_form\"" : "\"baseline\"") << ": {\n    \"controller\": "
        << quoted(run.controller) << run_fields(report, run, "    ") << ",\n    \"outputs\": " << outputs_json(report, run, "    ") << "\n  }";
  }
  out << "\n}\n";
  return out.str();
}

// A value in a plot's data block: 17 significant digits, which read back as the same double (a
// 1e-5 error drawn from 6 digits was a staircase); NaN, which gnuplot skips, where not finite.
static std::string datum(double value) {
  if (!std::isfinite(value)) return "NaN";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string plot_script(const RunReport& report) {
  const std::size_t outputs = report.output_names.size();
  std::ostringstream gp;
  for (std::size_t r = 0; r < report.runs.size(); ++r) {
    gp << "$run" << r << " << EOD\n";
    const Trajectory& tr = report.runs[r].trajectory;
    const std::size_t stride = std::max<std::size_t>(1, tr.time.size() / 4000);
    for (std::size_t i = 0; i < tr.time.size(); i += stride) {
      gp << datum(tr.time[i]);
      for (std::size_t o = 0; o < outputs; ++o) gp << " " << datum(tr.output(i, o)) << " " << datum(tr.reference(i, o));
      for (Eigen::Index j = 0; j < tr.input.cols(); ++j) gp << " " << datum(tr.input(i, j));
      gp << "\n";
    }
    gp << "EOD\n";
  }
  // With limits, a row of panels more per two inputs: each input as applied, its limits dotted.
  const std::size_t inputs = report.limited ? report.input_names.size() : 0, rows = outputs + (inputs + 1) / 2;
  gp << "set terminal pngcairo size 1400," << 380 * rows << " font 'Sans,10'\n"
     << "set output\n"  // stdout
     << "set multiplot layout " << rows << ",2 title " << gnuplot_string(report.model + ": " + report.mode)
     << " noenhanced\n"
     << "set grid\nset key top right opaque box\nset xlabel 'time t [s]'\n";
  for (std::size_t o = 0; o < outputs; ++o) {
    const std::string& y = report.output_names[o];
    const std::string unit = report.units[o].empty() ? "" : " [" + report.units[o] + "]";
    const int col = static_cast<int>(2 + 2 * o);
    gp << "set title " << gnuplot_string("tracking of " + y) << " noenhanced\nset ylabel " << gnuplot_string(y + unit)
       << " noenhanced\nplot $run0 using 1:" << col + 1 << " with lines lw 2 dt 2 lc rgb 'black' title "
       << gnuplot_string(y + "_ref") << " noenhanced";
    for (std::size_t r = 0; r < report.runs.size(); ++r) {
      gp << ", $run" << r << " using 1:" << col << " with lines " << style(report.runs[r].controller) << " title "
         << gnuplot_string(y + " (" + report.runs[r].controller + ")") << " noenhanced";
    }
    gp << "\nset title " << gnuplot_string("tracking error of " + y) << " noenhanced\nset ylabel "
       << gnuplot_string(y + " - " + y + "_ref" + unit) << " noenhanced\nplot ";
    for (std::size_t r = 0; r < report.runs.size(); ++r) {
      gp << (r ? ", " : "") << "$run" << r << " using 1:($" << col << "-$" << col + 1 << ") with lines "
         << style(report.runs[r].controller) << " title " << gnuplot_string(report.runs[r].controller) << " noenhanced";
    }
    gp << "\n";
  }
  for (std::size_t j = 0; j < inputs; ++j) {
    const std::string& u = report.input_names[j];
    const int col = static_cast<int>(2 + 2 * outputs + j);
    gp << "set title " << gnuplot_string(u + " at the plant") << " noenhanced\nset ylabel " << gnuplot_string(u)
       << " noenhanced\nplot ";
    for (std::size_t r = 0; r < report.runs.size(); ++r) {
      gp << (r ? ", " : "") << "$run" << r << " using 1:" << col << " with lines " << style(report.runs[r].controller)
         << " title " << gnuplot_string(report.runs[r].controller) << " noenhanced";
    }
    bool titled = false;
    for (const double bound : {report.input_lower[j], report.input_upper[j]}) {
      if (!std::isfinite(bound)) continue;
      gp << ", " << bound << " with lines dt 3 lc rgb 'black' " << (titled ? "notitle" : "title 'limits'");
      titled = true;
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

void write_plot(const std::string& path, const RunReport& report) {
  // Everything goes through gnuplot's stdin (the data as inline data blocks) and the PNG comes
  // back on its stdout: no temporary file, no shell, no path that gnuplot opens itself.
  write_gnuplot_png(path, plot_script(report));
}

}  // namespace hofa
