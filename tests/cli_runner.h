// Runs the hofa executable and captures its exit status, stdout and stderr.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace hofa_test {

struct Run {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number that follows the first `key` in `text` (a JSON field, a line of a report); a key
// that is not there fails and reads as NaN, which every bound then fails too.
inline double number_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos) << key << " in\n" << text;
  return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size()));
}

// `value` printed as `like` is: the same number of significant digits, the same notation, and
// the exponent written as `like` writes it (2e-4 or 2.000e-04). A documented figure is tested as
// EXPECT_EQ(printed_like(value, cell), cell).
inline std::string printed_like(double value, const std::string& like) {
  char text[64];
  const std::size_t e = like.find('e');
  if (e == std::string::npos) {  // fixed: 0.14
    const std::size_t dot = like.find('.');
    std::snprintf(text, sizeof text, "%.*f", dot == std::string::npos ? 0 : static_cast<int>(like.size() - dot - 1), value);
    return text;
  }
  const std::size_t dot = like.find('.');
  const int decimals = dot == std::string::npos || dot > e ? 0 : static_cast<int>(e - dot - 1);
  std::snprintf(text, sizeof text, "%.*e", decimals, value);
  std::string result = text;
  const bool padded = like.size() - e >= 4 && like[e + 2] == '0';  // e-04 rather than e-4
  if (!padded) result = std::regex_replace(result, std::regex("e([+-])0*([0-9])"), "e$1$2");
  return result;
}

// `arguments` are passed to the shell as written; run in `directory`, with `environment`
// ("NAME=value ...") set for the command.
inline Run run_hofa(const std::string& arguments, const std::filesystem::path& directory,
                    const std::string& environment = "") {
  // Captures go to private files: tests running in parallel may share `directory`.
  static int runs = 0;
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(runs++);
  const std::filesystem::path temp = std::filesystem::temp_directory_path();
  const std::filesystem::path out = temp / ("hofa_stdout_" + tag), err = temp / ("hofa_stderr_" + tag);
  const std::string command = "cd '" + directory.string() + "' && " + environment + " '" + HOFA_BINARY + "' " +
                              arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "' </dev/null";
  Run run;
  const int raw = std::system(command.c_str());
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = slurp(out);
  run.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return run;
}

// A fresh, empty directory under the system temporary directory.
inline std::filesystem::path fresh_directory(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("hofa_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
  return path;
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A suite of hofa commands: each test in a fresh directory of its own, the suite's laws in one
// cache (compiled once for the tests one process runs). `Suite` is the fixture deriving from it,
// so that each suite has its own cache.
template <typename Suite>
class CliSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cache = fresh_directory("cli_cache"); }
  static void TearDownTestSuite() { std::filesystem::remove_all(cache); }
  void SetUp() override { dir = fresh_directory("cli"); }
  void TearDown() override { std::filesystem::remove_all(dir); }
  hofa_test::Run hofa(const std::string& arguments) {
    return run_hofa(arguments, dir, "HOFA_CACHE_DIR='" + cache.string() + "'");
  }
  inline static std::filesystem::path cache;
  std::filesystem::path dir;
};

#ifdef HOFA_SOURCE_DIR
// The seed spec with `from` replaced by `to` (each must occur once).
inline std::string seed_with(const std::string& from, const std::string& to) {
  std::string spec = slurp(std::filesystem::path(HOFA_SOURCE_DIR) / "models/planar_quadrotor.yaml");
  const std::size_t at = spec.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(spec.find(from, at + 1), std::string::npos) << from;
  return at == std::string::npos ? spec : spec.replace(at, from.size(), to);
}
#endif

}  // namespace hofa_test
