// The figures of the README and of the docs pages it links, reproduced: the seed experiment's
// table and the numbers its prose quotes (docs/seed_experiment.md, and the README's tour) come
// out of `hofa sim` now, to the digits printed (a change of a figure fails here until the page
// says the new one); the robustness table (docs/robustness.md) and the observer table's runs
// (docs/observer.md) within 10%; the benchmarks docs/performance.md names exist in hofa_bench;
// the operation counts it quotes are the emitted ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>

#include "cli_runner.h"
#include "test_util.h"

using hofa_test::printed_like;

namespace fs = std::filesystem;
using hofa_test::run_hofa;
using hofa_test::slurp;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

// The metrics table of one `hofa sim` run: (output, controller) -> the four figures.
using Table = std::map<std::pair<std::string, std::string>, std::vector<double>>;

Table sim_table(const fs::path& dir, const std::string& spec, const std::string& mode) {
  const hofa_test::Run run = run_hofa("sim '" + (kSource / "models" / spec).string() + "' " + mode +
                                          " --baseline pid --paper-form",
                                      dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  EXPECT_EQ(run.status, 0) << run.err;
  Table table;
  std::istringstream lines(run.out);
  std::string line;
  std::getline(lines, line);  // model: duration, mode
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::string output, controller;
    std::vector<double> figures(4);
    cells >> output >> controller >> figures[0] >> figures[1] >> figures[2] >> figures[3];
    table[{output, controller}] = figures;
  }
  return table;
}


std::string flattened(std::string text) {  // every run of white space as one space
  return std::regex_replace(text, std::regex("\\s+"), " ");
}

// `text` with its `{}` replaced by `figure`: the README's words around a figure.
std::string quoted_text(const char* text, const char* figure) {
  std::string quoted = text;
  quoted.replace(quoted.find("{}"), 2, figure);
  return quoted;
}

// The aggressive scenario written in raw thrust and torque: models/planar_quadrotor_forces.yaml
// with the aggressive model's x reference, as bench/robustness.py and bench/observer.py write
// it, its observer estimating `derivatives` derivatives of each disturbance, `more` appended.
std::string aggressive_in_raw_thrust(int derivatives, const std::string& more = "") {
  std::string spec = slurp(kSource / "models/planar_quadrotor_forces.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = spec.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) spec.replace(at, from.size(), to);
  };
  replace("  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}",
          "  x: {characteristic: (s+6)^4, reference: 2*sin(2*t)}");
  replace("derivatives: 2}", "derivatives: " + std::to_string(derivatives) + "}");
  return spec + more;
}

// The steady RMS of x of each controller of one `hofa sim` run (the law's as "hofa", and
// "pid", "paper" where --baseline pid and --paper-form ran them), from its JSON: INFINITY where
// the controller diverged, NaN (and a failure) where a figure is missing.
std::map<std::string, double> steady_x(const fs::path& dir, const fs::path& spec, const std::string& options) {
  const hofa_test::Run run = run_hofa("sim '" + spec.string() + "' --json out.json " + options, dir,
                                      "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  EXPECT_TRUE(run.status == 0 || run.status == 2) << spec << " " << options << ": " << run.err;
  const std::string json = slurp(dir / "out.json");
  const std::size_t baseline = json.find("\"baseline\": {"), paper = json.find("\"paper_form\": {");
  const auto figure = [&](std::size_t from, std::size_t to) -> double {
    const std::string section = json.substr(from, to == std::string::npos ? std::string::npos : to - from);
    if (section.find("\"diverged_at\": ") != std::string::npos) return INFINITY;
    const std::size_t x = section.find("\"x\": {");
    return hofa_test::number_after(x == std::string::npos ? "" : section.substr(x), "\"steady_rms_error\": ");
  };
  std::map<std::string, double> steady = {{"hofa", figure(0, std::min(baseline, paper))}};
  if (baseline != std::string::npos) steady["pid"] = figure(baseline, paper);
  if (paper != std::string::npos) steady["paper"] = figure(paper, std::string::npos);
  return steady;
}

// A table cell's figure against a run's: "diverges ..." for a run that diverged, else a number
// within 10%.
void expect_cell(const std::string& cell, double value, const std::string& where) {
  if (cell.rfind("diverges", 0) == 0) {
    EXPECT_EQ(value, INFINITY) << where << ": the page says " << cell;
  } else {
    EXPECT_NEAR_FIGURE(value, std::stod(cell), 0.1) << where;
  }
}

std::vector<std::string> split(const std::string& text, const std::string& separator) {
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const std::size_t at = text.find(separator, from);
    parts.push_back(text.substr(from, at == std::string::npos ? std::string::npos : at - from));
    if (at == std::string::npos) return parts;
    from = at + separator.size();
  }
}

class Readme : public ::testing::Test {
 protected:
  void SetUp() override { dir = hofa_test::fresh_directory("readme"); }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
  const std::string readme = slurp(kSource / "README.md");
  const std::string seed_experiment = slurp(kSource / "docs/seed_experiment.md");
  const std::string performance = slurp(kSource / "docs/performance.md");
  const std::string robustness = slurp(kSource / "docs/robustness.md");
  const std::string observer = slurp(kSource / "docs/observer.md");
};

}  // namespace

TEST_F(Readme, TheSeedExperimentTableIsWhatHofaSimPrintsNow) {
  const std::map<std::pair<std::string, std::string>, Table> runs = {
      {{"seed", "1 kHz"}, sim_table(dir, "planar_quadrotor.yaml", "--rate 1000")},
      {{"seed", "continuous"}, sim_table(dir, "planar_quadrotor.yaml", "--continuous")},
      {{"aggressive", "1 kHz"}, sim_table(dir, "planar_quadrotor_aggressive.yaml", "--rate 1000")},
      {{"aggressive", "continuous"}, sim_table(dir, "planar_quadrotor_aggressive.yaml", "--continuous")},
  };
  const std::regex row(R"(\| (seed|aggressive) \| (1 kHz|continuous) \| (hofa|paper|pid) \|(.*)\|)");
  int rows = 0;
  for (auto it = std::sregex_iterator(seed_experiment.begin(), seed_experiment.end(), row); it != std::sregex_iterator();
       ++it) {
    ++rows;
    const std::vector<double>& figures = runs.at({(*it)[1], (*it)[2]}).at({"x", (*it)[3]});
    std::istringstream cells((*it)[4].str());
    std::string cell;
    for (int column = 0; std::getline(cells, cell, '|'); ++column) {
      cell = std::regex_replace(cell, std::regex(R"([ *])"), "");
      ASSERT_LT(column, 4) << it->str();
      EXPECT_EQ(printed_like(figures[column], cell), cell)
          << (*it)[1] << " " << (*it)[2] << " " << (*it)[3] << ", column " << column << ": hofa sim gives "
          << figures[column];
    }
  }
  EXPECT_EQ(rows, 12);
}

// Each figure the prose of the seed experiment and of the README's tour quotes, with the run it
// comes from.
TEST_F(Readme, TheFiguresQuotedInTheProseAreWhatHofaSimPrintsNow) {
  const Table seed_1k = sim_table(dir, "planar_quadrotor.yaml", "--rate 1000");
  const Table seed_c = sim_table(dir, "planar_quadrotor.yaml", "--continuous");
  const Table aggressive_1k = sim_table(dir, "planar_quadrotor_aggressive.yaml", "--rate 1000");
  const Table aggressive_c = sim_table(dir, "planar_quadrotor_aggressive.yaml", "--continuous");
  const auto x = [](const Table& t, const char* controller, int column) { return t.at({"x", controller}).at(column); };
  enum { kRms, kSteady, kMax, kDeviation };

  // Pitch over the aggressive run at 1 kHz: the whole run and its second half (steady state).
  const hofa_test::Run csv_run = run_hofa("sim '" + (kSource / "models/planar_quadrotor_aggressive.yaml").string() +
                                              "' --csv -",
                                          dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  ASSERT_EQ(csv_run.status, 0) << csv_run.err;
  double peak = 0, steady_peak = 0;
  std::istringstream csv(csv_run.out);  // the CSV alone: the table goes to stderr
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    double t = 0, xv = 0, z = 0, theta = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &xv, &z, &theta) != 4) continue;
    peak = hofa_test::larger(peak, std::abs(theta));
    if (t >= 5) steady_peak = hofa_test::larger(steady_peak, std::abs(theta));
  }

  const struct {
    const char* text;  // the page's words, with the figure as {}
    const char* figure;
    double value;
  } quoted[] = {
      {"peak pitch {} rad in the start transient", "0.90", peak},
      {"transient, {} rad in steady state", "0.79", steady_peak},
      {"within {} (seed)", "4e-15", x(seed_c, "hofa", kDeviation)},
      {"and {} (aggressive) of the assigned linear loop", "6e-14", x(aggressive_c, "hofa", kDeviation)},
      {"accounts for the {} (seed)", "2e-4", x(seed_1k, "hofa", kDeviation)},
      {"(seed) and {} (aggressive) deviation", "2e-3", x(aggressive_1k, "hofa", kDeviation)},
      {"departs from the assigned loop by {},", "1.8e-2", x(seed_1k, "pid", kDeviation)},
      {"tracks with {} steady RMS error at 1 kHz", "2.4e-5", x(aggressive_1k, "hofa", kSteady)},
      {"1 kHz ({} continuous)", "1.2e-10", x(aggressive_c, "hofa", kSteady)},
      {"the PID with {}, a ratio", "0.14", x(aggressive_1k, "pid", kSteady)},
      {"a ratio of {}.", "1.7e-4", x(aggressive_1k, "hofa", kSteady) / x(aggressive_1k, "pid", kSteady)},
      {"is lower ({} vs", "0.69", x(aggressive_1k, "pid", kMax)},
      {"vs {}) because", "0.90", x(aggressive_1k, "hofa", kMax)},
      {"({} steady RMS at 1 kHz in the aggressive scenario", "1.2e-4", x(aggressive_1k, "paper", kSteady)},
      {"aggressive scenario, {}x the exact law's", "5", x(aggressive_1k, "paper", kSteady) / x(aggressive_1k, "hofa", kSteady)},
  };
  const std::string prose = flattened(seed_experiment);
  for (const auto& q : quoted) {
    const std::string text = quoted_text(q.text, q.figure);
    EXPECT_NE(prose.find(text), std::string::npos) << "docs/seed_experiment.md no longer says: " << text;
    EXPECT_EQ(printed_like(q.value, q.figure), q.figure) << text << ": hofa sim gives " << q.value;
  }
  const struct {
    const char* text;  // the tour's words, with the figure as {}
    const char* figure;
    double value;
  } toured[] = {
      {"keeps x within {} of the linear loop", "1.9e-4", x(seed_1k, "hofa", kDeviation)},
      {"doing; {} in continuous time", "4e-15", x(seed_c, "hofa", kDeviation)},
      {"departs from it by {}.", "1.8e-2", x(seed_1k, "pid", kDeviation)},
  };
  const std::string tour = flattened(readme);
  for (const auto& q : toured) {
    const std::string text = quoted_text(q.text, q.figure);
    EXPECT_NE(tour.find(text), std::string::npos) << "README.md no longer says: " << text;
    EXPECT_EQ(printed_like(q.value, q.figure), q.figure) << text << ": hofa sim gives " << q.value;
  }
  // The aggressive model's own comment quotes the pitch the same way.
  const std::string model =  // its comment lines as one text
      flattened(std::regex_replace(slurp(kSource / "models/planar_quadrotor_aggressive.yaml"), std::regex("\n# "), " "));
  for (const auto& q : {quoted[0], quoted[1]}) {
    const std::string text = quoted_text(q.text, q.figure);
    EXPECT_NE(model.find(text), std::string::npos)
        << "models/planar_quadrotor_aggressive.yaml no longer says: " << text;
  }
}

// The operation counts docs/performance.md quotes are the emitted ones.
TEST_F(Readme, TheQuotedOperationCountsAreTheEmittedOnes) {
  const auto count = [&](const char* model, const char* function) {
    const hofa_test::Run run = run_hofa(std::string("check models/") + model + ".yaml", kSource);
    const std::size_t at = run.out.find(std::string("  ") + function + ": ");
    EXPECT_NE(at, std::string::npos) << run.out;
    return at == std::string::npos ? -1 : std::stoi(run.out.substr(at + std::strlen(function) + 4));
  };
  const std::string prose = flattened(performance);
  EXPECT_NE(prose.find(std::to_string(count("planar_quadrotor", "exact_law")) + " operations in all"), std::string::npos);
  EXPECT_NE(prose.find(std::to_string(count("quadrotor_6dof", "exact_law")) + " vs 5289: **0.10x**"), std::string::npos);
  EXPECT_NE(prose.find("`sampled_run`'s " + std::to_string(count("planar_quadrotor", "sampled_run")) + " against the law's " +
                       std::to_string(count("planar_quadrotor", "exact_law"))),
            std::string::npos);
}

// Every benchmark docs/performance.md names (a `*` standing for any rest, a family name for its members)
// is one hofa_bench runs.
TEST_F(Readme, EveryBenchmarkItNamesExists) {
  const std::string command = std::string("'") + HOFA_BENCH + "' --benchmark_list_tests > '" + (dir / "list").string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string names = slurp(dir / "list");
  const std::regex named(R"(`(BM_[A-Za-z0-9_/*]+)`)");
  int checked = 0;
  for (auto it = std::sregex_iterator(performance.begin(), performance.end(), named); it != std::sregex_iterator();
       ++it, ++checked) {
    const std::string pattern = std::regex_replace((*it)[1].str(), std::regex(R"(\*)"), "[^\\n]*");
    EXPECT_TRUE(std::regex_search(names, std::regex("(^|\\n)" + pattern + "(/[^\\n]*)?(\\n|$)")))
        << (*it)[1] << " is not in hofa_bench";
  }
  EXPECT_GE(checked, 3);
}

// The robustness table (docs/robustness.md), each cell within 10% of the `hofa sim` run
// bench/robustness.py makes for it: the aggressive scenario in raw thrust at 1 kHz, noise with
// seed 1, the plant's mass m = 1.5 off by 30%, a delay, the thrust limited.
TEST_F(Readme, TheRobustnessTableIsWhatHofaSimGivesNow) {
  const auto spec = [&](const std::string& name, const std::string& limits) {
    hofa_test::write_file(dir / name, aggressive_in_raw_thrust(2, limits));
    return dir / name;
  };
  const fs::path plain = spec("aggressive.yaml", ""), at_most_1_5 = spec("limit_1.5.yaml", "limits: {F: [0.1*m*g, 1.5*m*g]}\n"),
                 at_most_1_2 = spec("limit_1.2.yaml", "limits: {F: [0.1*m*g, 1.2*m*g]}\n");
  const std::map<std::string, std::vector<std::pair<fs::path, std::string>>> runs = {
      {"ideal", {{plain, ""}}},
      {"noise sigma 1e-3 / 1e-2", {{plain, "--noise 1e-3 --seed 1"}, {plain, "--noise 1e-2 --seed 1"}}},
      {"mass -30% / +30%", {{plain, "--plant m=1.05"}, {plain, "--plant m=1.95"}}},
      {"delay 5 ms / 20 ms", {{plain, "--delay 0.005"}, {plain, "--delay 0.02"}}},
      {"thrust at most 1.5 m g / 1.2 m g", {{at_most_1_5, ""}, {at_most_1_2, ""}}},
  };
  const std::string header = "| aggressive scenario, steady RMS of x | hofa | paper | pid |\n| --- | --- | --- | --- |\n";
  const std::size_t at = robustness.find(header);
  ASSERT_NE(at, std::string::npos) << "docs/robustness.md no longer has the robustness table";
  std::istringstream lines(robustness.substr(at + header.size()));
  std::size_t rows = 0;
  for (std::string line; std::getline(lines, line) && line.rfind("| ", 0) == 0; ++rows) {
    const std::vector<std::string> cells = split(line.substr(2, line.size() - 4), " | ");  // label, hofa, paper, pid
    ASSERT_EQ(cells.size(), 4u) << line;
    ASSERT_EQ(runs.count(cells[0]), 1u) << "a row this test does not run: " << line;
    const auto& points = runs.at(cells[0]);
    std::vector<std::map<std::string, double>> figures;
    for (const auto& [path, options] : points) figures.push_back(steady_x(dir, path, options + " --baseline pid --paper-form"));
    const char* const controllers[] = {"hofa", "paper", "pid"};
    for (int c = 0; c < 3; ++c) {
      std::vector<std::string> parts = split(cells[static_cast<std::size_t>(c + 1)], " / ");
      if (parts.size() == 1) parts.resize(points.size(), parts[0]);  // one figure for both points
      ASSERT_EQ(parts.size(), points.size()) << line;
      for (std::size_t k = 0; k < points.size(); ++k) {
        expect_cell(parts[k], figures[k].at(controllers[c]), cells[0] + ", " + controllers[c] + ", point " + std::to_string(k));
      }
    }
  }
  EXPECT_EQ(rows, runs.size());
}

// The observer table's (docs/observer.md) rows of wind, mass and the 6-DOF (bench/observer.py's runs), and the PID
// through the observer, each figure within 10%.
TEST_F(Readme, TheObserverTableIsWhatHofaSimGivesNow) {
  hofa_test::write_file(dir / "jets.yaml", aggressive_in_raw_thrust(2));  // d, d', d'' estimated
  hofa_test::write_file(dir / "value.yaml", aggressive_in_raw_thrust(0));  // d alone
  const fs::path jets = dir / "jets.yaml", value = dir / "value.yaml", six_dof = kSource / "models/quadrotor_6dof.yaml";
  const std::string wind = "--disturbance x=0.5", wind_and_mass = "--disturbance x=0.5 --plant m=1.65",
                    noisy = "--noise 1e-3 --seed 1", winds = "--disturbance x=0.5 --disturbance z=-0.3";
  const auto ignored = steady_x(dir, jets, wind_and_mass + " --baseline pid");
  const double cancelled = steady_x(dir, jets, wind_and_mass + " --observer").at("hofa");
  const struct {
    const char* text;  // the page's words, with the figure as {}
    const char* figure;
    double value;
  } quoted[] = {
      {"| wind 0.5 m/s^2 on x, 10% more mass (aggressive, raw thrust) | {} (PID", "8.3e-2", ignored.at("hofa")},
      {"(PID {}) | 1.5e-3", "0.19", ignored.at("pid")},
      {"| {} with d, d', d'' estimated", "1.5e-3", cancelled},
      {"estimated (1/{});", "57", ignored.at("hofa") / cancelled},
      {"; {} with d alone |", "3.5e-2", steady_x(dir, value, wind_and_mass + " --observer").at("hofa")},
      {"| wind alone | {} |", "8.3e-2", steady_x(dir, value, wind).at("hofa")},
      {"| wind alone | 8.3e-2 | {} |", "2.3e-5", steady_x(dir, value, wind + " --observer").at("hofa")},
      {"| 6-DOF, noise 1e-3 on q | backward differences: {} (", "11",
       steady_x(dir, six_dof, noisy + " --measure coordinates").at("hofa")},
      {"(the full noisy state: {}) | 1.4e-4 |", "1.8e-4", steady_x(dir, six_dof, noisy).at("hofa")},
      {"(the full noisy state: 1.8e-4) | {} |", "1.4e-4", steady_x(dir, six_dof, noisy + " --observer").at("hofa")},
      {"| 6-DOF, wind 0.5 on x and -0.3 on z | {} |", "0.32", steady_x(dir, six_dof, winds).at("hofa")},
      {"| 6-DOF, wind 0.5 on x and -0.3 on z | 0.32 | {} |", "4.2e-6", steady_x(dir, six_dof, winds + " --observer").at("hofa")},
      {"the PID through the same observer: {} |", "0.14",
       steady_x(dir, kSource / "models/planar_quadrotor_aggressive.yaml", noisy + " --observer --baseline pid").at("pid")},
  };
  const std::string prose = flattened(observer);
  for (const auto& q : quoted) {
    const std::string text = quoted_text(q.text, q.figure);
    EXPECT_NE(prose.find(text), std::string::npos) << "docs/observer.md no longer says: " << text;
    EXPECT_NEAR_FIGURE(q.value, std::stod(q.figure), 0.1) << text;
  }
}
