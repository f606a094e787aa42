#include "hofa/sweeps/tune_report.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "../reports/report_text.h"

namespace hofa {

std::string tune_json(const TuneReport& report) {
  std::ostringstream out;
  out << "{\n  \"model\": " << quoted(report.model) << ",\n  \"trials\": " << report.trials
      << ",\n  \"settings\": " << quoted(report.settings) << ",\n  \"tolerance\": {";
  for (std::size_t o = 0; o < report.outputs.size(); ++o) {
    out << (o ? ", " : "") << quoted(report.outputs[o]) << ": " << number(report.tolerance[o]);
  }
  out << "},\n  \"designs\": [";
  for (std::size_t d = 0; d < report.designs.size(); ++d) {
    const TunedDesign& design = report.designs[d];
    out << (d ? "," : "") << "\n    {\"loop\": " << (design.loop.empty() ? "null" : quoted(design.loop))
        << ", \"bandwidth\": " << (design.loop.empty() ? "null" : number(design.bandwidth))
        << ", \"shape\": " << (design.loop.empty() ? "null" : quoted(design.shape))
        << ", \"success_rate\": " << number(design.figures.success_rate)
        << ", \"relative_success_rate\": " << number(design.figures.relative_success_rate)
        << ", \"diverged\": " << design.figures.diverged << ", \"p95\": {";
    for (std::size_t o = 0; o < report.outputs.size(); ++o) {
      out << (o ? ", " : "") << quoted(report.outputs[o]) << ": " << number(design.figures.steady_rms[o].p95);
    }
    out << "}, \"chosen\": " << (design.chosen ? "true" : "false") << "}";
  }
  out << "\n  ],\n  \"control\": " << quoted(report.control) << "\n}\n";
  return out.str();
}

namespace {

// A p95 as plot data: "NaN" (gnuplot's missing value here) where it is no positive number.
std::string plotted(double p95) {
  std::ostringstream text;
  text.precision(17);
  if (std::isfinite(p95) && p95 > 0) {
    text << p95;
  } else {
    text << "NaN";
  }
  return text.str();
}

}  // namespace

std::string tune_plot_script(const TuneReport& report) {
  std::vector<std::string> loops;  // in the order tuned, each once
  for (const TunedDesign& d : report.designs) {
    if (!d.loop.empty() && std::find(loops.begin(), loops.end(), d.loop) == loops.end()) loops.push_back(d.loop);
  }
  std::ostringstream gp;
  gp.precision(17);
  int block = 0;
  std::vector<std::vector<std::pair<std::string, int>>> curves(loops.size());  // per loop: (shape, data block)
  std::vector<int> chosen(loops.size(), -1);
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const std::size_t o = static_cast<std::size_t>(
        std::find(report.outputs.begin(), report.outputs.end(), loops[l]) - report.outputs.begin());
    std::size_t end = report.designs.size();  // the loop's last pass: its last run of rows
    while (report.designs[end - 1].loop != loops[l]) --end;
    std::size_t begin = end;
    while (begin > 0 && report.designs[begin - 1].loop == loops[l]) --begin;
    std::vector<std::string> shapes;
    for (std::size_t d = begin; d < end; ++d)
      if (std::find(shapes.begin(), shapes.end(), report.designs[d].shape) == shapes.end()) shapes.push_back(report.designs[d].shape);
    for (const std::string& shape : shapes) {  // bandwidth, p95, success in %
      gp << "$d" << block << " << EOD\n";
      for (std::size_t d = begin; d < end; ++d) {
        const TunedDesign& design = report.designs[d];
        if (design.shape != shape) continue;
        gp << design.bandwidth << " " << plotted(design.figures.steady_rms[o].p95) << " " << 100 * design.figures.success_rate
           << "\n";
      }
      gp << "EOD\n";
      curves[l].push_back({shape, block++});
    }
    for (std::size_t d = begin; d < end; ++d) {
      const TunedDesign& design = report.designs[d];
      if (!design.chosen) continue;
      gp << "$d" << block << " << EOD\n" << design.bandwidth << " " << plotted(design.figures.steady_rms[o].p95) << " "
         << 100 * design.figures.success_rate << "\nEOD\n";
      chosen[l] = block++;
    }
  }
  const std::size_t panels = std::max<std::size_t>(loops.size(), 1);
  gp << "set terminal pngcairo size " << 700 * panels << ",480 font 'Sans,10'\nset output\n"
     << "set multiplot layout 1," << panels << " title "
     << gnuplot_string(report.model + ": designs tried over " + std::to_string(report.trials) + " trials") << " noenhanced\n"
     << "set grid\nset logscale x\nset logscale y\nset key top left opaque box\nset datafile missing 'NaN'\n"
     << "set y2range [0:105]\nset y2tics\nset ytics nomirror\nset y2label 'success (%), dashed'\n";
  if (loops.empty()) gp << "plot NaN notitle\n";
  for (std::size_t l = 0; l < loops.size(); ++l) {
    double low = INFINITY, high = 0;
    for (const TunedDesign& d : report.designs)
      if (d.loop == loops[l]) low = std::min(low, d.bandwidth), high = std::max(high, d.bandwidth);
    const std::size_t o = static_cast<std::size_t>(
        std::find(report.outputs.begin(), report.outputs.end(), loops[l]) - report.outputs.begin());
    gp << "set xrange [" << low / 1.25 << ":" << high * 1.25 << "]\n"
       << "set title " << gnuplot_string("loop " + loops[l]) << " noenhanced\n"
       << "set xlabel " << gnuplot_string("bandwidth of " + loops[l] + " (rad/s)") << " noenhanced\n"
       << "set ylabel " << gnuplot_string("p95 steady RMS of " + loops[l] + " - r, solid") << " noenhanced\nplot ";
    for (std::size_t c = 0; c < curves[l].size(); ++c) {
      const auto& [shape, data] = curves[l][c];
      gp << (c ? ", " : "") << "$d" << data << " using 1:2 with linespoints lw 1.5 lc " << c + 1 << " title "
         << gnuplot_string(shape) << " noenhanced, $d" << data << " using 1:3 axes x1y2 with lines lw 1 dt 2 lc " << c + 1
         << " notitle";
    }
    if (chosen[l] >= 0) gp << ", $d" << chosen[l] << " using 1:2 with points pt 7 ps 2 lc rgb 'black' title 'chosen'";
    gp << ", " << report.tolerance[o] << " with lines lw 1 dt 3 lc rgb 'black' title 'tolerance'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

void write_tune_plot(const std::string& path, const TuneReport& report) { write_gnuplot_png(path, tune_plot_script(report)); }

}  // namespace hofa
