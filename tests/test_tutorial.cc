// The documents' command blocks run as they are shown: docs/tutorial.md's commands, in order, in a
// scratch directory holding docs/tutorial/'s files, and the README's tour of the seed. Each
// ```sh block is run (a command ending in `# exit status N` must exit N, every other 0), and the
// ```text block after it, if any, is what those commands print: each of its lines, but for the
// `...` that stand for lines left out, is a line of their output, in the order shown. The files
// a page shows (```yaml, ```c) are the files the commands use, verbatim.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

struct Block {
  std::string language, text;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The fenced blocks of a Markdown page, in order: from a line "```language" to a line "```".
std::vector<Block> fenced_blocks(const std::string& page) {
  std::vector<Block> blocks;
  bool inside = false;
  for (const std::string& line : lines_of(page)) {
    if (!inside && line.rfind("```", 0) == 0) {
      blocks.push_back({line.substr(3), ""});
      inside = true;
    } else if (inside && line == "```") {
      inside = false;
    } else if (inside) {
      blocks.back().text += line + "\n";
    }
  }
  EXPECT_FALSE(inside) << "a fenced block is not closed";
  return blocks;
}

std::string quoted(const std::string& text) {  // for the shell, in single quotes
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// "COMMAND  # exit status N" as (COMMAND, N); (line, 0) for a line without the mark. (No
// std::regex: GCC 12 warns inside it under the sanitizers' flags.)
std::pair<std::string, std::string> command_and_status(const std::string& line) {
  const std::string mark = "# exit status ";
  const std::size_t at = line.rfind(mark);
  const std::string digits = at == std::string::npos ? "" : line.substr(at + mark.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return {line, "0"};
  std::string command = line.substr(0, at);
  while (!command.empty() && std::isspace(static_cast<unsigned char>(command.back()))) command.pop_back();
  return {command, digits};
}

// A script that runs the block's commands in turn, each checked for its documented exit status.
std::string checked_script(const std::string& commands) {
  std::string script;
  for (const std::string& line : lines_of(commands)) {
    if (line.empty() || line[0] == '#') continue;
    const auto [command, status] = command_and_status(line);
    script += command + "\nstatus=$?\nif [ $status -ne " + status + " ]; then echo " + quoted("documented: " + command) +
              "; echo \"exited $status, not " + status + "\"; exit 99; fi\n";
  }
  return script;
}

// Runs the page's ```sh blocks in `dir` with the build's hofa first on the PATH, and checks each
// against the ```text block after it.
void expect_command_blocks_as_shown(const std::string& page, const fs::path& dir, int expected_command_blocks) {
  const std::vector<Block> blocks = fenced_blocks(page);
  const std::string path = fs::path(HOFA_BINARY).parent_path().string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
  int command_blocks = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (blocks[b].language != "sh") continue;
    ++command_blocks;
    const fs::path script = dir / ("block_" + std::to_string(command_blocks) + ".sh"),
                   output = dir / ("block_" + std::to_string(command_blocks) + ".out");
    write_file(script, checked_script(blocks[b].text));
    const std::string command = "cd " + quoted(dir.string()) + " && PATH=" + quoted(path) + " HOFA_CACHE_DIR=" +
                                quoted((dir / "cache").string()) + " bash " + quoted(script.string()) + " >" +
                                quoted(output.string()) + " 2>&1 </dev/null";
    const int raw = std::system(command.c_str());
    const std::string printed = slurp(output);
    ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << blocks[b].text << "printed:\n" << printed;
    if (b + 1 == blocks.size() || blocks[b + 1].language != "text") continue;
    const std::vector<std::string> out = lines_of(printed);
    std::size_t at = 0;
    for (const std::string& shown : lines_of(blocks[b + 1].text)) {
      if (shown == "...") continue;
      while (at < out.size() && out[at] != shown) ++at;
      EXPECT_LT(at, out.size()) << "after\n" << blocks[b].text << "the page shows a line not printed (in this order):\n"
                                << shown << "\nprinted:\n" << printed;
      if (at == out.size()) break;
      ++at;
    }
  }
  EXPECT_EQ(command_blocks, expected_command_blocks);
}

// The page's only block in `language`.
std::string only_block(const std::string& page, const std::string& language) {
  std::vector<std::string> found;
  for (const Block& block : fenced_blocks(page)) {
    if (block.language == language) found.push_back(block.text);
  }
  EXPECT_EQ(found.size(), 1u) << language;
  return found.empty() ? "" : found[0];
}

class Documented : public ::testing::Test {
 protected:
  void SetUp() override { dir = hofa_test::fresh_directory("documented"); }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

}  // namespace

using Tutorial = Documented;

TEST_F(Tutorial, ShowsItsFilesVerbatim) {
  const std::string page = slurp(kSource / "docs/tutorial.md");
  EXPECT_EQ(only_block(page, "yaml"), slurp(kSource / "docs/tutorial/bicopter.yaml"));
  EXPECT_EQ(only_block(page, "c"), slurp(kSource / "docs/tutorial/main.c"));
}

// From the spec to a C controller in float: check (the search's hint too), derive, sim, sweep,
// derive --target c, and main.c compiled by gcc -std=c99 -Wall -Wextra -Werror and flown.
TEST_F(Tutorial, EveryCommandRunsAndPrintsWhatItShows) {
  for (const char* file : {"bicopter.yaml", "main.c"}) fs::copy_file(kSource / "docs/tutorial" / file, dir / file);
  expect_command_blocks_as_shown(slurp(kSource / "docs/tutorial.md"), dir, 6);
  EXPECT_TRUE(fs::exists(dir / "generated/bicopter/bicopter.h"));
  EXPECT_TRUE(fs::exists(dir / "bicopter.png"));
  EXPECT_TRUE(fs::exists(dir / "controller"));
}

using ReadmeTour = Documented;

// The README's tour: its spec excerpt is the seed's, and its commands print the table it shows
// (the Quick start's block, scripts to set the machine up, is the suite's own way in: not run).
TEST_F(ReadmeTour, RunsAndPrintsWhatItShows) {
  const std::string readme = slurp(kSource / "README.md");
  ASSERT_NE(readme.find("## A tour of the seed"), std::string::npos);
  const std::string tour = readme.substr(readme.find("## A tour of the seed"));
  const std::string spec = only_block(tour, "yaml");
  EXPECT_FALSE(spec.empty());
  EXPECT_NE(slurp(kSource / "models/planar_quadrotor.yaml").find(spec), std::string::npos)
      << "the tour's spec is not models/planar_quadrotor.yaml's text";
  fs::create_directory_symlink(kSource / "models", dir / "models");
  expect_command_blocks_as_shown(tour, dir, 1);
  EXPECT_TRUE(fs::exists(dir / "tour/planar_quadrotor/planar_quadrotor.h"));
  EXPECT_TRUE(fs::exists(dir / "seed.png"));
}
