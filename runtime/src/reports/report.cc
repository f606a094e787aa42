#include "hofa/reports/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

#include "report_text.h"

namespace hofa {

namespace {

// Which loops lost authority to the limits, and for how long (Trajectory::allocation_samples).
struct AuthorityLost {
  const char* key;                       // "z1", "z2", "clipped"
  const std::vector<std::string>* loops;  // NULL for "clipped"
  long samples;
  double fraction, seconds;
};

std::vector<AuthorityLost> authority_lost(const RunReport& report, const Run& run) {
  const Trajectory& tr = run.trajectory;  // the exact law's run: the others' inputs are clipped
  if (!(report.limited || report.actuators_allocated) || report.z1_names.empty() || run.controller != "hofa" || tr.allocation_samples.size() != 3) return {};
  const std::vector<long>& a = tr.allocation_samples;
  const double rows = static_cast<double>(std::max<std::size_t>(tr.time.size(), 1));
  const double h = tr.time.size() > 1 ? tr.time[1] - tr.time[0] : 0.0;
  const auto lost = [&](const char* key, const std::vector<std::string>* loops, long samples) {
    return AuthorityLost{key, loops, samples, static_cast<double>(samples) / rows, static_cast<double>(samples) * h};
  };
  return {lost("z1", &report.z1_names, a[0] + a[1] + a[2]), lost("z2", &report.z2_names, a[1] + a[2]),
          lost("clipped", nullptr, a[2])};
}

// Each MJCF actuator's control of largest size over the run (signed; finite controls only), and
// the fraction of the run's samples at which MuJoCo clamped it (Run::controls).
struct Actuation {
  double peak = 0, clamped_fraction = 0;
};

std::vector<Actuation> actuation(const Run& run) {
  std::vector<Actuation> actuators(static_cast<std::size_t>(run.controls.cols()));
  const double rows = static_cast<double>(std::max<Eigen::Index>(run.controls.rows(), 1));
  for (Eigen::Index a = 0; a < run.controls.cols(); ++a) {
    Actuation& x = actuators[static_cast<std::size_t>(a)];
    for (Eigen::Index k = 0; k < run.controls.rows(); ++k) {
      const double c = run.controls(k, a);
      if (std::isfinite(c) && std::abs(c) > std::abs(x.peak)) x.peak = c;
    }
    x.clamped_fraction = static_cast<double>(run.clamped_samples.at(static_cast<std::size_t>(a))) / rows;
  }
  return actuators;
}

std::string outputs_json(const RunReport& report, const Run& run, const std::string& indent) {
  std::ostringstream out;
  out << "{";
  for (std::size_t o = 0; o < run.metrics.size(); ++o) {
    const OutputMetrics& m = run.metrics[o];
    out << (o ? "," : "") << "\n" << indent << "  " << quoted(report.output_names[o]) << ": {"
        << "\"rms_error\": " << number(m.rms_error) << ", \"steady_rms_error\": " << number(m.steady_rms_error)
        << ", \"max_error\": " << number(m.max_error)
        << ", \"max_deviation_from_linear\": " << number(m.max_deviation_from_linear)
        << (std::isnan(m.max_deviation_from_design) ? ""
                                                    : ", \"max_deviation_from_design\": " + number(m.max_deviation_from_design))
        << "}";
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
  const std::vector<Actuation> actuators = actuation(run);
  if (!actuators.empty()) {
    out << ",\n" << indent << "\"actuators\": {";
    for (std::size_t a = 0; a < actuators.size(); ++a) {
      out << (a ? ", " : "") << quoted(report.actuator_names.at(a)) << ": {\"peak\": " << number(actuators[a].peak)
          << ", \"clamped_fraction\": " << number(actuators[a].clamped_fraction) << "}";
    }
    out << "}";
  }
  const std::vector<AuthorityLost> lost = authority_lost(report, run);
  if (!lost.empty()) {
    out << ",\n" << indent << "\"authority_lost\": {";
    for (std::size_t i = 0; i < lost.size(); ++i) {
      out << (i ? ", " : "") << quoted(lost[i].key) << ": {";
      if (lost[i].loops != nullptr) {
        out << "\"loops\": [";
        for (std::size_t j = 0; j < lost[i].loops->size(); ++j) out << (j ? ", " : "") << quoted((*lost[i].loops)[j]);
        out << "], ";
      }
      out << "\"fraction\": " << number(lost[i].fraction) << ", \"seconds\": " << number(lost[i].seconds) << "}";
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
    if (!tr.divergence->envelope_entry.empty()) {
      out << ",\n" << indent << "\"left_envelope\": {\"t\": " << number(tr.divergence->time)
          << ", \"name\": " << quoted(tr.divergence->envelope_entry) << ", \"value\": " << number(tr.divergence->envelope_value)
          << "}";
    }
    if (!tr.divergence->contact.empty()) {
      out << ",\n" << indent << "\"contact\": {\"t\": " << number(tr.divergence->time) << ", \"bodies\": [";
      for (std::size_t i = 0; i < tr.divergence->contact.size(); ++i) out << (i ? ", " : "") << quoted(tr.divergence->contact[i]);
      out << "]}";
    }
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
    const std::vector<Actuation> actuators = actuation(run);
    for (std::size_t a = 0; a < actuators.size(); ++a) {
      const double lower = report.actuator_lower.at(a), upper = report.actuator_upper.at(a);
      char line[240];
      std::snprintf(line, sizeof line, "%s: actuator %s peaked at %.4g", run.controller.c_str(),
                    printable(report.actuator_names[a]).c_str(), actuators[a].peak);
      out << line;
      if (std::isfinite(lower) || std::isfinite(upper)) {
        std::snprintf(line, sizeof line, " (its range %.4g to %.4g, clamped at %.1f%% of the samples)", lower, upper,
                      100 * actuators[a].clamped_fraction);
        out << line;
      } else if (report.actuator_clamps.at(a)) {  // a forcerange alone
        std::snprintf(line, sizeof line, " (its force clamped at %.1f%% of the samples)", 100 * actuators[a].clamped_fraction);
        out << line;
      }
      out << "\n";
    }
    for (const AuthorityLost& lost : authority_lost(report, run)) {
      if (lost.samples == 0) continue;
      std::string loops = "every loop (the input clipped)";
      if (lost.loops != nullptr) {
        loops = std::string("the ") + lost.key + (lost.loops->size() > 1 ? " loops (" : " loop (");
        for (std::size_t j = 0; j < lost.loops->size(); ++j) loops += (j ? ", " : "") + (*lost.loops)[j];
        loops += ")";
      }
      char line[240];
      std::snprintf(line, sizeof line, "%s: %s lost authority to the limits at %.1f%% of the samples (%.3g s in all)\n",
                    run.controller.c_str(), loops.c_str(), 100 * lost.fraction, lost.seconds);
      out << line;
    }
  }
  return out.str();
}

std::string metrics_table(const RunReport& report) {
  std::ostringstream out;
  out << report.model << ": " << report.duration << " s, " << report.mode << "\n";
  char line[160];
  const bool design = report.plant == "spec";  // a flown plant apart from the design model: its deviation
  std::snprintf(line, sizeof line, "%-8s %-10s %12s %12s %12s %15s %8s", "output", "controller", "rms_error",
                "steady_rms", "max_error", "max_dev_linear", "guards");
  out << line << (design ? "  max_dev_design\n" : "\n");  // %15s
  for (std::size_t o = 0; o < report.output_names.size(); ++o) {
    for (const Run& run : report.runs) {
      const OutputMetrics& m = run.metrics[o];
      std::snprintf(line, sizeof line, "%-8s %-10s %12s %12s %12s %15s %8d", report.output_names[o].c_str(),
                    run.controller.c_str(), scientific(m.rms_error).c_str(), scientific(m.steady_rms_error).c_str(),
                    scientific(m.max_error).c_str(), scientific(m.max_deviation_from_linear).c_str(),
                    run.trajectory.guard_activations);
      out << line;
      if (design) {
        std::snprintf(line, sizeof line, " %15s", scientific(m.max_deviation_from_design).c_str());
        out << line;
      }
      out << "\n";
    }
  }
  return out.str() + run_notes(report);
}

void write_csv(const std::string& path, const Law& law, const Run& run, const std::vector<std::string>& actuators) {
  // Streamed in chunks of about 1 MB: a run of 1e7 samples would be gigabytes of text at once.
  write_output(path, [&](const ChunkSink& put) {
    std::ostringstream out;
    out << "t";
    for (const auto& name : law.state_names()) out << "," << name;
    for (const auto& name : law.input_names()) out << "," << name;
    for (const auto& name : law.output_names()) out << "," << name << "_ref";
    for (const auto& name : law.output_names()) out << "," << name << "_linear";
    for (std::string name : actuators) {  // an MJCF model's name: printable, no comma
      name = printable(name);
      std::replace(name.begin(), name.end(), ',', '_');
      out << "," << name << "_control";
    }
    out << "\n";
    const Trajectory& tr = run.trajectory;
    for (std::size_t i = 0; i < tr.time.size(); ++i) {
      out << number(tr.time[i]);
      for (Eigen::Index j = 0; j < tr.state.cols(); ++j) out << "," << number(tr.state(i, j));
      for (Eigen::Index j = 0; j < tr.input.cols(); ++j) out << "," << number(tr.input(i, j));
      for (Eigen::Index j = 0; j < tr.reference.cols(); ++j) out << "," << number(tr.reference(i, j));
      for (Eigen::Index j = 0; j < tr.linear_output.cols(); ++j) out << "," << number(tr.linear_output(i, j));
      for (Eigen::Index j = 0; j < run.controls.cols(); ++j) out << "," << number(run.controls(static_cast<Eigen::Index>(i), j));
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
      << (report.actuators_allocated ? ",\n  \"actuators_allocated\": true" : "")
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

namespace {

// The column of the state holding `name`; none where the report does not name it.
std::optional<std::size_t> state_column(const RunReport& report, const std::string& name) {
  const auto found = std::find(report.state_names.begin(), report.state_names.end(), name);
  if (found == report.state_names.end()) return std::nullopt;
  return static_cast<std::size_t>(found - report.state_names.begin());
}

// An axis label: the name and the unit units[i] in brackets, the name alone where no unit is known.
std::string labelled(const std::string& name, const std::vector<std::string>& units, std::size_t i) {
  return i < units.size() && !units[i].empty() ? name + " [" + units[i] + "]" : name;
}
constexpr double kNoLimit = std::numeric_limits<double>::quiet_NaN();

// A value of the trajectory's matrix, NaN past its columns (a run that recorded fewer).
double entry(const Eigen::MatrixXd& m, std::size_t row, std::size_t col) {
  return static_cast<Eigen::Index>(col) < m.cols() ? m(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(col))
                                                   : std::nan("");
}

// The y-range of an input's panel: its values in every run and its finite limits, padded by 8%
// of their span each side, so that no limit line lies on the frame.
std::pair<double, double> input_range(const RunReport& report, std::size_t j) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const auto hold = [&](double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const Run& run : report.runs)
    for (std::size_t i = 0; i < run.trajectory.time.size(); ++i) hold(entry(run.trajectory.input, i, j));
  if (report.limited && j < report.input_lower.size()) hold(report.input_lower[j]);
  if (report.limited && j < report.input_upper.size()) hold(report.input_upper[j]);
  if (lo > hi) return {-1, 1};  // nothing finite to show
  const double pad = hi > lo ? 0.08 * (hi - lo) : 0.08 * std::max(1.0, std::abs(hi));
  return {lo - pad, hi + pad};
}

}  // namespace

std::string plot_script(const RunReport& report) {
  const std::size_t outputs = report.output_names.size(), inputs = report.input_names.size(),
                    states = report.state_names.size();
  // Each run's data block: t, each output and its reference, the inputs as applied, the state.
  const auto output_col = [](std::size_t o) { return 2 + 2 * o; };
  const auto input_col = [&](std::size_t j) { return 2 + 2 * outputs + j; };
  const auto state_col = [&](std::size_t s) { return 2 + 2 * outputs + inputs + s; };
  std::ostringstream gp;
  for (std::size_t r = 0; r < report.runs.size(); ++r) {
    gp << "$run" << r << " << EOD\n";
    const Trajectory& tr = report.runs[r].trajectory;
    const std::size_t stride = std::max<std::size_t>(1, tr.time.size() / 4000);
    for (std::size_t i = 0; i < tr.time.size(); i += stride) {
      gp << datum(tr.time[i]);
      for (std::size_t o = 0; o < outputs; ++o) gp << " " << datum(entry(tr.output, i, o)) << " " << datum(entry(tr.reference, i, o));
      for (std::size_t j = 0; j < inputs; ++j) gp << " " << datum(entry(tr.input, i, j));
      for (std::size_t s = 0; s < states; ++s) gp << " " << datum(entry(tr.state, i, s));
      gp << "\n";
    }
    gp << "EOD\n";
  }
  // The waypoints: t, then each of waypoint_outputs; a marker each where a panel shows them.
  const bool waypoints = !report.waypoints.empty() && !report.waypoint_outputs.empty();
  if (waypoints) {
    gp << "$waypoints << EOD\n";
    for (const std::vector<double>& row : report.waypoints) {
      for (std::size_t k = 0; k <= report.waypoint_outputs.size(); ++k)
        gp << (k ? " " : "") << datum(k < row.size() ? row[k] : std::nan(""));
      gp << "\n";
    }
    gp << "EOD\n";
  }
  const auto waypoint_col = [&](const std::string& name) -> std::optional<std::size_t> {
    const auto found = std::find(report.waypoint_outputs.begin(), report.waypoint_outputs.end(), name);
    if (!waypoints || found == report.waypoint_outputs.end()) return std::nullopt;
    return 2 + static_cast<std::size_t>(found - report.waypoint_outputs.begin());
  };
  const auto markers = [](const std::string& columns) {
    return ", $waypoints using " + columns + " with points pt 7 ps 1.5 lc rgb 'black' title 'waypoints'";
  };
  const auto each_run = [&](std::ostringstream& out, const std::string& using_columns, const std::string& label) {
    for (std::size_t r = 0; r < report.runs.size(); ++r) {
      const std::string& controller = report.runs[r].controller;
      out << (r ? ", " : "") << "$run" << r << " using " << using_columns << " with lines " << style(controller)
          << " title " << gnuplot_string(label.empty() ? controller : label + " (" + controller + ")") << " noenhanced";
    }
  };
  std::vector<std::string> panels;  // each: its settings and its plot command
  std::string path;                 // the path's panel, where the model has one
  for (std::size_t o = 0; o < outputs; ++o) {
    const std::string& y = report.output_names[o];
    const std::size_t col = output_col(o);
    std::ostringstream tracking, error;
    tracking << "set title " << gnuplot_string("tracking of " + y) << " noenhanced\nset xlabel 'time t [s]'\nset ylabel "
             << gnuplot_string(labelled(y, report.units, o)) << " noenhanced\nplot $run0 using 1:" << col + 1
             << " with lines lw 2 dt 2 lc rgb 'black' title " << gnuplot_string(y + "_ref") << " noenhanced, ";
    each_run(tracking, "1:" + std::to_string(col), y);
    if (const auto w = waypoint_col(y)) tracking << markers("1:" + std::to_string(*w));
    panels.push_back(tracking.str());
    error << "set title " << gnuplot_string("tracking error of " + y) << " noenhanced\nset xlabel 'time t [s]'\nset ylabel "
          << gnuplot_string(labelled(y + " - " + y + "_ref", report.units, o))
          << " noenhanced\nplot ";
    each_run(error, "1:($" + std::to_string(col) + "-$" + std::to_string(col + 1) + ")", "");
    panels.push_back(error.str());
  }
  // Every coordinate that no output shows (the seed's pitch angle theta), from the state.
  for (std::size_t c = 0; c < report.coordinate_names.size(); ++c) {
    const std::string& q = report.coordinate_names[c];
    const std::optional<std::size_t> s = state_column(report, q);
    if (!s || std::find(report.output_names.begin(), report.output_names.end(), q) != report.output_names.end()) continue;
    std::ostringstream panel;
    panel << "set title " << gnuplot_string("coordinate " + q) << " noenhanced\nset xlabel 'time t [s]'\nset ylabel "
          << gnuplot_string(labelled(q, report.coordinate_units, c)) << " noenhanced\nplot ";
    each_run(panel, "1:" + std::to_string(state_col(*s)), "");
    panels.push_back(panel.str());
  }
  // Every input as applied, its limits dotted, inside the panel's range.
  for (std::size_t j = 0; j < inputs; ++j) {
    const std::string& u = report.input_names[j];
    const auto [lo, hi] = input_range(report, j);
    std::ostringstream panel;
    panel << "set title " << gnuplot_string(u + " as applied at the plant") << " noenhanced\nset xlabel 'time t [s]'\n"
          << "set ylabel " << gnuplot_string(labelled(u, report.input_units, j)) << " noenhanced\nset yrange ["
          << datum(lo) << ":" << datum(hi) << "]\nplot ";
    each_run(panel, "1:" + std::to_string(input_col(j)), "");
    bool titled = false;
    for (const double bound : {report.limited && j < report.input_lower.size() ? report.input_lower[j] : kNoLimit,
                               report.limited && j < report.input_upper.size() ? report.input_upper[j] : kNoLimit}) {
      if (!std::isfinite(bound)) continue;
      panel << ", " << datum(bound) << " with lines lw 1.5 dt 3 lc rgb 'black' " << (titled ? "notitle" : "title 'limits'");
      titled = true;
    }
    panel << "\nset autoscale y";
    panels.push_back(panel.str());
  }
  // The path at equal scale: z against x for a planar model (coordinates x and z, no y), the top
  // view y against x for one with x, y and z (its altitude z is a panel of its own above); the
  // reference path dashed where both are outputs.
  const auto index_of = [](const std::vector<std::string>& names, const std::string& name) -> std::optional<std::size_t> {
    const auto found = std::find(names.begin(), names.end(), name);
    if (found == names.end()) return std::nullopt;
    return static_cast<std::size_t>(found - names.begin());
  };
  const std::vector<std::string>& coordinates = report.coordinate_names;
  const std::optional<std::size_t> qx = index_of(coordinates, "x"), qy = index_of(coordinates, "y"),
                                   qz = index_of(coordinates, "z");
  const std::optional<std::size_t> qv = qx && qy && qz ? qy : qx && qz ? qz : std::nullopt;  // the vertical axis
  if (qv && state_column(report, "x") && state_column(report, coordinates[*qv])) {
    const std::string& v = coordinates[*qv];
    const auto columns = [](std::size_t a, std::size_t b) { return std::to_string(a) + ":" + std::to_string(b); };
    std::ostringstream panel;
    panel << "set title " << gnuplot_string(v == "y" ? "path seen from above (y against x)" : "path (z against x)")
          << " noenhanced\nset xlabel " << gnuplot_string(labelled("x", report.coordinate_units, *qx))
          << " noenhanced\nset ylabel " << gnuplot_string(labelled(v, report.coordinate_units, *qv))
          << " noenhanced\nplot ";
    const std::optional<std::size_t> ox = index_of(report.output_names, "x"), ov = index_of(report.output_names, v);
    if (ox && ov) {
      panel << "$run0 using " << columns(output_col(*ox) + 1, output_col(*ov) + 1)
            << " with lines lw 2 dt 2 lc rgb 'black' title 'reference path', ";
    }
    each_run(panel, columns(state_col(*state_column(report, "x")), state_col(*state_column(report, v))), "");
    if (const auto wx = waypoint_col("x"), wv = waypoint_col(v); wx && wv) panel << markers(columns(*wx, *wv));
    path = panel.str();
  }
  // Two panels a row, each 1400/2 x 360 pixels (a model's panels stay readable however many it
  // has), under the title; the path below them across the width, twice as tall, at equal scale.
  constexpr int kWidth = 1400, kRow = 360, kTitle = 30;
  const int rows = static_cast<int>((panels.size() + 1) / 2), path_height = path.empty() ? 0 : 2 * kRow;
  const int height = kTitle + rows * kRow + path_height;
  gp << "set terminal pngcairo size " << kWidth << "," << height << " font 'Sans,10'\n"
     << "set output\n"  // stdout
     << "set multiplot title " << gnuplot_string(report.model + ": " + report.mode) << " noenhanced\n"
     << "set grid\nset key outside right top vertical\n"
     << "set autoscale noextend\nset offsets 0, 0, graph 0.05, graph 0.05\n";  // autoscaled data off the frame
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int bottom = height - kTitle - (static_cast<int>(i / 2) + 1) * kRow;
    gp << "set origin " << (i % 2 ? "0.5" : "0") << "," << bottom << ".0/" << height << "\nset size 0.5," << kRow << ".0/"
       << height << "\n" << panels[i] << "\n";
  }
  if (!path.empty()) {
    gp << "set origin 0,0\nset size ratio -1 1," << path_height << ".0/" << height << "\n"
       << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n" << path << "\n";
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
