#include "hofa/sweeps/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "../reports/report_text.h"

namespace hofa {
namespace {

std::string list(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + number(values[i]);
  return text + "]";
}

std::string names(const std::vector<std::string>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + quoted(values[i]);
  return text + "]";
}

}  // namespace

std::string sweep_json(const SweepHeader& header, const SweepSummary& summary) {
  std::ostringstream out;
  out << "{\n  \"model\": " << quoted(header.model) << ",\n  \"trials\": " << header.trials << ",\n  \"controllers\": {";
  for (std::size_t c = 0; c < summary.controllers.size(); ++c) {
    const SweepSummary::Controller& s = summary.controllers[c];
    out << (c ? "," : "") << "\n    " << quoted(s.name) << ": {\"success_rate\": " << number(s.success_rate)
        << ", \"relative_success_rate\": " << number(s.relative_success_rate) << ", \"diverged\": " << s.diverged << ",\n      \"saturated_fraction\": {";
    for (std::size_t i = 0; i < header.inputs.size(); ++i) {
      out << (i ? ", " : "") << quoted(header.inputs[i]) << ": "
          << number(i < s.saturated_fraction.size() ? s.saturated_fraction[i] : 0.0);
    }
    if (s.name == "hofa" && s.authority_lost.size() == 3) {  // the z1 loops lost it at every kind, the z2 at the last two
      const std::vector<double>& a = s.authority_lost;
      out << "},\n      \"authority_lost\": {\"z1\": " << number(a[0] + a[1] + a[2]) << ", \"z2\": " << number(a[1] + a[2])
          << ", \"clipped\": " << number(a[2]);
    }
    out << "},\n      \"steady_rms\": {";
    for (std::size_t o = 0; o < header.outputs.size(); ++o) {
      const SweepSummary::Distribution& d = s.steady_rms[o];
      out << (o ? "," : "") << "\n        " << quoted(header.outputs[o]) << ": {\"median\": " << number(d.median)
          << ", \"p95\": " << number(d.p95) << ", \"max\": " << number(d.max) << "}";
    }
    for (const auto& [key, bounds] : {std::pair{"tolerance", &header.tolerance.absolute},
                                      std::pair{"relative_tolerance", &header.tolerance.relative}}) {
      out << "},\n      " << quoted(key) << ": {";
      for (std::size_t o = 0; o < header.outputs.size(); ++o) {
        out << (o ? ", " : "") << quoted(header.outputs[o]) << ": " << number((*bounds)[c][o]);
      }
    }
    out << "}}";
  }
  out << "\n  }\n}\n";
  return out.str();
}

std::string shard_json(const SweepHeader& header, const std::string& shard, const std::vector<TrialRecord>& records) {
  std::ostringstream out;
  out << "{\n  \"hofa_sweep_shard\": 3,\n  \"model\": " << quoted(header.model) << ",\n  \"trials\": " << header.trials
      << ",\n  \"shard\": " << quoted(shard) << ",\n  \"settings\": " << quoted(header.settings)
      << ",\n  \"controllers\": " << names(header.controllers) << ",\n  \"outputs\": " << names(header.outputs)
      << ",\n  \"inputs\": " << names(header.inputs) << ",\n  \"tolerance\": [";
  for (std::size_t c = 0; c < header.tolerance.absolute.size(); ++c) out << (c ? ", " : "") << list(header.tolerance.absolute[c]);
  out << "],\n  \"relative_tolerance\": [";
  for (std::size_t c = 0; c < header.tolerance.relative.size(); ++c) out << (c ? ", " : "") << list(header.tolerance.relative[c]);
  out << "],\n  \"records\": [";
  for (std::size_t r = 0; r < records.size(); ++r) {
    out << (r ? "," : "") << "\n    {\"trial\": " << records[r].trial << ", \"outcomes\": [";
    for (std::size_t c = 0; c < records[r].controllers.size(); ++c) {
      const RunOutcome& o = records[r].controllers[c];
      out << (c ? ", " : "") << "{\"diverged\": " << (o.diverged ? "true" : "false")
          << ", \"finite\": " << (o.finite ? "true" : "false") << ", \"steady_rms\": " << list(o.steady_rms)
          << ", \"saturated_fraction\": " << list(o.saturated_fraction)
          << ", \"authority_lost\": " << list(o.authority_lost) << "}";
    }
    out << "]}";
  }
  out << "\n  ]\n}\n";
  return out.str();
}

std::string sweep_plot_script(const SweepHeader& header, const std::vector<TrialRecord>& records) {
  const std::size_t outputs = header.outputs.size();
  std::ostringstream gp;
  gp.precision(17);
  for (std::size_t c = 0; c < header.controllers.size(); ++c)
    for (std::size_t o = 0; o < outputs; ++o) {
      std::vector<double> values;
      for (const TrialRecord& r : records) {
        const RunOutcome& t = r.controllers[c];
        if (!t.diverged && std::isfinite(t.steady_rms[o]) && t.steady_rms[o] > 0) values.push_back(t.steady_rms[o]);
      }
      std::sort(values.begin(), values.end());
      gp << "$c" << c << "o" << o << " << EOD\n";
      for (std::size_t i = 0; i < values.size(); ++i) {
        gp << values[i] << " " << static_cast<double>(i + 1) / static_cast<double>(records.size()) << "\n";
      }
      if (values.empty()) gp << "1 0\n";  // every trial diverged: a flat curve at 0
      gp << "EOD\n";
      // The tolerances as vertical segments of data, so that the autoscaled axis includes them:
      // the absolute one, every controller's, and the controller's relative one (none where its
      // ideal run diverged, or from a shard that says null).
      const double relative = header.tolerance.relative[c][o];
      if (std::isfinite(relative) && relative > 0) gp << "$r" << c << "o" << o << " << EOD\n" << relative << " 0\n" << relative << " 1\nEOD\n";
      if (c == 0) {
        const double absolute = header.tolerance.absolute[0][o];
        gp << "$t" << o << " << EOD\n" << absolute << " 0\n" << absolute << " 1\nEOD\n";
      }
    }
  gp << "set terminal pngcairo size " << 700 * outputs << ",480 font 'Sans,10'\n"
     << "set output\n"
     << "set multiplot layout 1," << outputs << " title "
     << gnuplot_string(header.model + ": " + std::to_string(header.trials) + " trials") << " noenhanced\n"
     << "set grid\nset logscale x\nset key bottom right opaque box\nset yrange [0:1]\n"
     << "set ylabel 'fraction of trials (diverged trials never arrive)'\n";
  for (std::size_t o = 0; o < outputs; ++o) {
    gp << "set title " << gnuplot_string("steady RMS error of " + header.outputs[o]) << " noenhanced\n"
       << "set xlabel " << gnuplot_string("steady RMS of " + header.outputs[o] + " - r") << " noenhanced\nplot ";
    for (std::size_t c = 0; c < header.controllers.size(); ++c) {
      gp << (c ? ", " : "") << "$c" << c << "o" << o << " using 1:2 with steps " << style(header.controllers[c])
         << " title " << gnuplot_string(header.controllers[c]) << " noenhanced";
      if (std::isfinite(header.tolerance.relative[c][o]) && header.tolerance.relative[c][o] > 0) {
        gp << ", $r" << c << "o" << o << " using 1:2 with lines lw 1 dt 3 " << colour(header.controllers[c])
           << " title " << gnuplot_string(header.controllers[c] + " relative tolerance") << " noenhanced";
      }
    }
    if (header.tolerance.absolute[0][o] > 0) gp << ", $t" << o << " using 1:2 with lines lw 2 dt 2 lc rgb 'black' title 'tolerance'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

void write_sweep_plot(const std::string& path, const SweepHeader& header, const std::vector<TrialRecord>& records) {
  write_gnuplot_png(path, sweep_plot_script(header, records));
}

}  // namespace hofa
