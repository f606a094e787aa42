// docs/paper_figures.md reproduced: its table and the figures its prose quotes come out of
// `hofa sim` for the three specs scripts/paper_figures.sh flies, to the digits printed (a change
// of a figure fails here until the page says the new one). The script itself is not run: its
// PNGs need gnuplot and its PID trajectories the Python package, while its table is the runs'
// --json, which these runs give.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"
#include "test_util.h"

using hofa_test::printed_like;

namespace fs = std::filesystem;
using hofa_test::run_hofa;
using hofa_test::slurp;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

// The specs of scripts/paper_figures.sh, by the names it gives them.
const std::map<std::string, std::string> kSpecs = {
    {"eq44", "models/planar_quadrotor.yaml"},
    {"eq45", "docs/figures/paper_eq45.yaml"},
    {"poor", "docs/figures/paper_poorly_tuned.yaml"},
};

// An output's figures in one controller's run, as its --json gives them.
struct Figures {
  double rms = NAN, steady = NAN, max = NAN, deviation = NAN;
};

// (controller: "hofa" or "pid", output) -> its figures, of `hofa sim SPEC --baseline pid --json`.
using Runs = std::map<std::pair<std::string, std::string>, Figures>;

Runs sim_figures(const fs::path& dir, const std::string& spec) {
  const hofa_test::Run run = run_hofa("sim '" + (kSource / spec).string() + "' --baseline pid --json out.json", dir,
                                      "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  EXPECT_EQ(run.status, 0) << spec << ": " << run.err;
  const std::string json = slurp(dir / "out.json");
  const std::size_t baseline = json.find("\"baseline\": {");
  EXPECT_NE(baseline, std::string::npos) << spec << ": no baseline in\n" << json;
  const std::map<std::string, std::string> sections = {
      {"hofa", json.substr(0, baseline)},
      {"pid", baseline == std::string::npos ? std::string() : json.substr(baseline)},
  };
  Runs runs;
  for (const auto& [controller, section] : sections) {
    for (const char* output : {"x", "z"}) {
      const std::size_t at = section.find(std::string("\"") + output + "\": {");
      EXPECT_NE(at, std::string::npos) << spec << ", " << controller << ": no output " << output << " in\n" << section;
      const std::string figures = at == std::string::npos ? std::string() : section.substr(at);
      runs[{controller, output}] = {hofa_test::number_after(figures, "\"rms_error\": "),
                                    hofa_test::number_after(figures, "\"steady_rms_error\": "),
                                    hofa_test::number_after(figures, "\"max_error\": "),
                                    hofa_test::number_after(figures, "\"max_deviation_from_linear\": ")};
    }
  }
  return runs;
}

// The exact law's error in x over the run of `spec` (its --csv): the largest |x - x_ref|, when
// it comes, and the largest over the second half (t >= 5 s, the settled peaks).
struct ErrorOfX {
  double largest = 0, at = NAN, settled = 0;
};

ErrorOfX error_of_x(const fs::path& dir, const std::string& spec) {
  const hofa_test::Run run = run_hofa("sim '" + (kSource / spec).string() + "' --csv -", dir,
                                      "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  EXPECT_EQ(run.status, 0) << spec << ": " << run.err;
  std::istringstream csv(run.out);  // the CSV alone: the table goes to stderr
  std::string line;
  std::getline(csv, line);
  std::map<std::string, std::size_t> column;
  {
    std::istringstream names(line);
    std::size_t index = 0;
    for (std::string name; std::getline(names, name, ','); ++index) column[name] = index;
  }
  EXPECT_EQ(column.count("t") + column.count("x") + column.count("x_ref"), 3u) << spec << ": the CSV's header is " << line;
  ErrorOfX error;
  while (std::getline(csv, line)) {
    std::vector<double> values;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stod(cell));
    if (values.size() != column.size()) {
      ADD_FAILURE() << spec << ": a CSV row of " << values.size() << " values: " << line;
      break;
    }
    const double t = values[column["t"]], e = std::abs(values[column["x"]] - values[column["x_ref"]]);
    if (t >= 5) error.settled = hofa_test::larger(error.settled, e);
    if (!std::isnan(error.largest) && (std::isnan(e) || e > error.largest)) {  // a NaN stays, and fails the figure
      error.largest = e;
      error.at = t;
    }
  }
  return error;
}


std::string flattened(const std::string& text) {  // every run of white space as one space
  return std::regex_replace(text, std::regex("\\s+"), " ");
}

// `text` with its `{}` (where it has one) replaced by `figure`: the page's words around a figure.
std::string quoted_text(const char* text, const char* figure) {
  std::string quoted = text;
  const std::size_t at = quoted.find("{}");
  if (at != std::string::npos) quoted.replace(at, 2, figure);
  return quoted;
}

// How the table prints a figure: 2.314e-01.
const char* const kTableFigure = "0.000e-01";

class PaperFigures : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = hofa_test::fresh_directory("paper_figures");
    for (const auto& [name, spec] : kSpecs) runs[name] = sim_figures(dir, spec);
  }
  void TearDown() override { fs::remove_all(dir); }
  // The figures of output `output` of `controller` ("hofa" or "pid") in the run `name`.
  const Figures& of(const std::string& name, const std::string& controller, const std::string& output) {
    return runs.at(name).at({controller, output});
  }
  fs::path dir;
  std::map<std::string, Runs> runs;
  const std::string page = slurp(kSource / "docs/paper_figures.md");
};

}  // namespace

// Each row of the table: its controller's run, the curve the script names, the three figures.
TEST_F(PaperFigures, TheTableIsWhatHofaSimPrintsNow) {
  const struct {
    const char* curve;  // with {} for the output
    const char* name;
    const char* controller;
  } rows[] = {{"{} in Figs. 3-6", "eq44", "hofa"}, {"{}_h in Figs. 3-4", "poor", "pid"},
              {"{}_a in Figs. 5-6", "eq45", "hofa"}, {"{}_h in Figs. 5-6", "eq44", "pid"},
              {"not drawn", "poor", "hofa"},         {"not drawn", "eq45", "pid"}};
  const std::map<std::string, std::size_t> controllers = {
      {"HOFA, eq. (44)", 0}, {"PID, poorly tuned", 1}, {"HOFA, eq. (45)", 2}, {"PID, well tuned", 3},
      {"HOFA, the poorly tuned PID's design", 4}, {"PID, tuned to eq. (45)", 5}};
  const std::string header =
      "| output | controller | curve | RMS error [m] | steady RMS, t >= 5 s [m] | max error [m] |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  const std::size_t at = page.find(header);
  ASSERT_NE(at, std::string::npos) << "docs/paper_figures.md no longer has the table";
  std::istringstream lines(page.substr(at + header.size()));
  const std::regex row(R"(\| (x|z) \| ([^|]+) \| ([^|]+) \| ([^ |]+) \| ([^ |]+) \| ([^ |]+) \|)");
  std::map<std::pair<std::string, std::string>, int> seen;
  int count = 0;
  for (std::string line; std::getline(lines, line) && line.rfind("| ", 0) == 0; ++count) {
    std::smatch cells;
    ASSERT_TRUE(std::regex_match(line, cells, row)) << "a row this test does not read: " << line;
    const std::string output = cells[1], controller = cells[2];
    ASSERT_EQ(controllers.count(controller), 1u) << "a controller this test does not run: " << line;
    ++seen[{output, controller}];
    const auto& expected = rows[controllers.at(controller)];
    EXPECT_EQ(cells[3].str(), quoted_text(expected.curve, output.c_str())) << line;
    const Figures& figures = of(expected.name, expected.controller, output);
    const double values[] = {figures.rms, figures.steady, figures.max};
    for (int column = 0; column < 3; ++column) {
      const std::string cell = cells[static_cast<std::size_t>(column + 4)];
      EXPECT_EQ(printed_like(values[column], cell), cell)
          << output << ", " << controller << ", column " << column << ": hofa sim gives " << values[column];
    }
  }
  EXPECT_EQ(count, 12);
  for (const char* output : {"x", "z"}) {
    for (const auto& [controller, index] : controllers) {
      const int times = seen[{output, controller}];
      EXPECT_EQ(times, 1) << output << ", " << controller << " (row " << index << ")";
    }
  }
}

// Each figure the page's prose and its side-by-side table quote, with the runs it comes from.
TEST_F(PaperFigures, TheFiguresQuotedInTheProseAreWhatHofaSimPrintsNow) {
  const ErrorOfX eq45_x = error_of_x(dir, kSpecs.at("eq45")), eq44_x = error_of_x(dir, kSpecs.at("eq44"));
  const auto rms = [&](const char* name, const char* controller, const char* output) {
    return of(name, controller, output).rms;
  };
  const struct {
    const char* text;  // the page's words, with the figure as {}
    const char* figure;
    double value;
  } quoted[] = {
      // Figs. 3-4
      {"HOFA's RMS error is {}x smaller in x", "2.3", rms("poor", "pid", "x") / rms("eq44", "hofa", "x")},
      {"smaller in x and {}x smaller in z |", "2.9", rms("poor", "pid", "z") / rms("eq44", "hofa", "z")},
      {"tracks with an RMS error {}x smaller in x", "2.3", rms("poor", "pid", "x") / rms("eq44", "hofa", "x")},
      {"and {}x smaller in z than the poorly tuned PID", "2.9", rms("poor", "pid", "z") / rms("eq44", "hofa", "z")},
      {"(its RMS error is {}x the PID's)", "1.05", rms("poor", "hofa", "x") / rms("poor", "pid", "x")},
      // Figs. 5-6
      {"eq. (45)'s RMS error in x is {}x smaller than eq. (44)'s", "3.1", rms("eq44", "hofa", "x") / rms("eq45", "hofa", "x")},
      {"and {}x smaller than the well-tuned PID's; in z", "2.9", rms("eq44", "pid", "x") / rms("eq45", "hofa", "x")},
      {"in z {}x smaller than either", "1.5", rms("eq44", "hofa", "z") / rms("eq45", "hofa", "z")},
      {"in z {}x smaller than either", "1.5", rms("eq44", "pid", "z") / rms("eq45", "hofa", "z")},
      {"In x its RMS error is {}x the exact law's", "0.96", rms("eq44", "pid", "x") / rms("eq44", "hofa", "x")},
      {"departs from the assigned loop by {} where", "1.8e-2", of("eq44", "pid", "x").deviation},
      {"the exact law stays within {}, ", "2e-4", of("eq44", "hofa", "x").deviation},
      {"with an RMS error {}x smaller than eq. (44)'s", "3.1", rms("eq44", "hofa", "x") / rms("eq45", "hofa", "x")},
      {"and {}x smaller than the well-tuned PID's in x", "2.9", rms("eq44", "pid", "x") / rms("eq45", "hofa", "x")},
      {"in x, {}x smaller in z.", "1.5", rms("eq44", "hofa", "z") / rms("eq45", "hofa", "z")},
      {"in x, {}x smaller in z.", "1.5", rms("eq44", "pid", "z") / rms("eq45", "hofa", "z")},
      {"Its largest error in x, {} m at t", "0.16", of("eq45", "hofa", "x").max},
      {"Its largest error in x, {} m at t", "0.16", eq45_x.largest},
      {"m at t = {} s, is", "0.28", eq45_x.at},
      {"settled, its peaks are {} m", "0.0995", eq45_x.settled},
      {"against eq. (44)'s {} m.", "0.325", eq44_x.settled},
      {"({}x the exact law's RMS error in x, the same in z)", "0.93", rms("eq45", "pid", "x") / rms("eq45", "hofa", "x")},
  };
  const std::string prose = flattened(page);
  for (const auto& q : quoted) {
    const std::string text = quoted_text(q.text, q.figure);
    EXPECT_NE(prose.find(text), std::string::npos) << "docs/paper_figures.md no longer says: " << text;
    EXPECT_EQ(printed_like(q.value, q.figure), q.figure) << text << ": hofa sim gives " << q.value;
  }
  // "the well-tuned z_h is eq. (44)'s z to the digits printed", and the PID of eq. (45) tracks z
  // as its exact law does ("the same in z"): the same altitude law, eq. (41), with the same gains.
  for (const char* name : {"eq44", "eq45"}) {
    const Figures &hofa = of(name, "hofa", "z"), &pid = of(name, "pid", "z");
    EXPECT_EQ(printed_like(pid.rms, kTableFigure), printed_like(hofa.rms, kTableFigure)) << name;
    EXPECT_EQ(printed_like(pid.steady, kTableFigure), printed_like(hofa.steady, kTableFigure)) << name;
    EXPECT_EQ(printed_like(pid.max, kTableFigure), printed_like(hofa.max, kTableFigure)) << name;
  }
}
