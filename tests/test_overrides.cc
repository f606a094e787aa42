// Designs given at run time (cli/gain_overrides.h): `hofa sim` and `hofa sweep` with
// --characteristic and --bandwidth fly the spec edited to those designs, to the byte, from the
// law already compiled; each way to give one wrong is refused with its message.
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

class Overrides : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fresh_directory("overrides");
    // The seed without its transfers (a transfer ties the numerator to the characteristic), and
    // the same spec with x at (s+3)^4 and z at (s+5)^2 written out.
    std::string a = slurp(kSource / "models/planar_quadrotor.yaml");
    for (const std::string cut : {", transfer: 36/(s+6)^2", ", transfer: 8/(s+8)"}) a.erase(a.find(cut), cut.size());
    std::string b = a;
    b.replace(b.find("(s+6)^4"), 7, "(s+3)^4");
    b.replace(b.find("s^2+16*s+64"), 11, "(s+5)^2");
    write_file(dir / "a.yaml", a);
    write_file(dir / "b.yaml", b);
  }
  void TearDown() override { fs::remove_all(dir); }
  hofa_test::Run hofa(const std::string& arguments) {
    return run_hofa(arguments, dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  }
  fs::path dir;
};

const char* const kDesigns = " --characteristic 'x=(s+3)^4' --bandwidth z=5";

}  // namespace

TEST_F(Overrides, ADesignGivenAtRunTimeIsTheSpecEditedAndCompilesNothing) {
  const hofa_test::Run spec = hofa("sim a.yaml --csv spec.csv");
  ASSERT_EQ(spec.status, 0) << spec.err;
  const hofa_test::Run overridden = hofa(std::string("sim a.yaml --csv overridden.csv") + kDesigns);
  ASSERT_EQ(overridden.status, 0) << overridden.err;
  EXPECT_NE(overridden.err.find("hofa: law from cache"), std::string::npos) << overridden.err;  // nothing compiled
  const hofa_test::Run edited = hofa("sim b.yaml --csv edited.csv");
  ASSERT_EQ(edited.status, 0) << edited.err;
  EXPECT_EQ(slurp(dir / "overridden.csv"), slurp(dir / "edited.csv"));
  EXPECT_NE(slurp(dir / "overridden.csv"), slurp(dir / "spec.csv"));
  EXPECT_EQ(overridden.out, edited.out);
  // A sweep likewise: the same summary.
  const hofa_test::Run sweep = hofa(std::string("sweep a.yaml --trials 8 --noise 1e-4 --json overridden.json") + kDesigns);
  ASSERT_EQ(sweep.status, 0) << sweep.err;
  // its head names the designs by their polynomials, so that shards of sweeps of other designs
  // are not merged and those of one design however written are
  EXPECT_NE(sweep.out.find(", designs x: s^4 + 12*s^3 + 54*s^2 + 108*s + 81, z: s^2 + 10*s + 25)"), std::string::npos)
      << sweep.out;
  const hofa_test::Run respelled =
      hofa("sweep a.yaml --trials 2 --characteristic 'x=s^4+12*s^3+54*s^2+108*s+81' --characteristic 'z=(s+5)^2'");
  EXPECT_NE(respelled.out.find(", designs x: s^4 + 12*s^3 + 54*s^2 + 108*s + 81, z: s^2 + 10*s + 25)"), std::string::npos)
      << respelled.out;
  ASSERT_EQ(hofa("sweep b.yaml --trials 8 --noise 1e-4 --json edited.json").status, 0);
  EXPECT_EQ(slurp(dir / "overridden.json"), slurp(dir / "edited.json"));
}

TEST_F(Overrides, AreRefusedWithWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--bandwidth y=3", "--bandwidth:1:1: error: 'y' is not a controlled output (x, z)"},
      {"--bandwidth x=6 --characteristic 'x=(s+6)^4'", "--characteristic:1:1: error: the design of 'x' is given twice; give each output once"},
      {"--bandwidth x=-2", "--bandwidth:1:3: error: the bandwidth of 'x' must be a positive number (rad/s), got '-2'"},
      {"--bandwidth x=fast", "--bandwidth:1:3: error: the bandwidth of 'x' must be a positive number (rad/s), got 'fast'"},
      {"--bandwidth x=0x10", "--bandwidth:1:3: error: the bandwidth of 'x' must be a positive number (rad/s), got '0x10'"},
      {"--characteristic 'x=(s+6)^3'", "--characteristic:1:3: error: the characteristic polynomial of 'x' has degree 3; the law's loop has degree 4"},
      {"--characteristic 'x=(s-1)*(s+6)^3'",
       "--characteristic:1:3: error: the characteristic polynomial of 'x' has the root 1 with non-negative real part; the closed loop would not be stable"},
      {"--characteristic 'x=(s+6)^4+q'", "--characteristic:1:11: error: unknown symbol 'q' in a polynomial in s"},
      {"--characteristic x", "--characteristic:1:1: error: --characteristic needs OUTPUT=VALUE, got 'x'"},
  };
  for (const auto& [options, message] : cases) {
    for (const char* command : {"sim", "sweep"}) {
      const hofa_test::Run run = hofa(std::string(command) + " a.yaml " + options);
      EXPECT_EQ(run.status, 1) << options;
      EXPECT_EQ(run.err, message + "\n") << command << " " << options;
      EXPECT_FALSE(fs::exists(dir / "cache")) << options << ": refused after a compile";
    }
  }
  // The seed's transfer 36/(s+6)^2 holds only with a characteristic that (s+6)^2 divides.
  const hofa_test::Run seed = run_hofa("sim models/planar_quadrotor.yaml --bandwidth x=3", kSource);
  EXPECT_EQ(seed.status, 1);
  EXPECT_EQ(seed.err, "--bandwidth:1:3: error: the transfer of 'x' times its characteristic polynomial is not a polynomial "
                      "(n(s) = 36*(108*s + 12*s^3 + 54*s^2 + 81 + s^4)/(6 + s)^2) (models/planar_quadrotor.yaml:18:42)\n");
}
