// Faults a spec or a command line can cause (SECURITY.md): each one is a compiler-style
// `error:` with its place, exit status 1 and nothing written; never an abort, a signal, an
// unbounded derivation or a silent loss.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"
#include "test_util.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::seed_with;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

// `message` starts with "...<file>:LINE:COL: error: " (std::regex trips -Werror under ASan's -O2).
bool positioned(const std::string& message, const std::string& file) {
  std::size_t at = message.find(file + ":");
  if (at == std::string::npos || message.find('\n') < at) return false;
  at += file.size() + 1;
  for (int field = 0; field < 2; ++field) {
    const std::size_t start = at;
    while (at < message.size() && std::isdigit(static_cast<unsigned char>(message[at]))) ++at;
    if (at == start || at >= message.size() || message[at] != ':') return false;
    ++at;
  }
  return message.compare(at, 8, " error: ") == 0;
}

class Faults : public ::testing::Test {
 protected:
  void SetUp() override { dir = fresh_directory(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir); }

  // `hofa derive` and `hofa check` of `spec` both end in exactly `message`, status 1, nothing written.
  void expect_refused(const std::string& spec, const std::string& message, const std::string& flags = "") {
    write_file(dir / "bad.yaml", spec);
    for (const std::string& command : {"derive bad.yaml -o out " + flags, "check bad.yaml " + flags}) {
      const hofa_test::Run run = run_hofa(command, dir);
      EXPECT_EQ(run.status, 1) << command;
      EXPECT_EQ(run.err, message + "\n") << command;
      EXPECT_EQ(run.out, "") << command;
    }
    EXPECT_FALSE(fs::exists(dir / "out")) << "output written";
  }
  // `hofa sim` with these arguments ends in exactly `message` and status 1, before any work.
  void expect_sim_refused(const std::string& arguments, const std::string& message) {
    const hofa_test::Run run = sim(arguments);
    EXPECT_EQ(run.status, 1) << arguments;
    EXPECT_EQ(run.err, message + "\n") << arguments;
    EXPECT_FALSE(fs::exists(dir / "cache")) << arguments << ": compiled before refusing";
  }
  hofa_test::Run sim(const std::string& arguments) {
    return run_hofa("sim " + arguments, dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  }
  std::string seed() const { return "'" + (kSource / "models/planar_quadrotor.yaml").string() + "'"; }
  fs::path dir;
};

}  // namespace

// The real conditions (--plant, --noise, --seed, --delay, --disturbance) are checked before any
// law is compiled, each refusal naming the option and what it expected.
TEST_F(Faults, ConditionValuesAreValidated) {
  expect_sim_refused(seed() + " --delay 0.0015", "error: --delay 0.0015 s is not a multiple of the sample period (0.001 s)");
  expect_sim_refused(seed() + " --delay 2000", "error: --delay 2000 s is more than 1e6 sample periods (0.001 s)");
  expect_sim_refused(seed() + " --delay -1", "error: --delay must be a non-negative finite number of seconds, got -1");
  expect_sim_refused(seed() + " --plant mass=2", "error: --plant: 'mass' is not a parameter (g)");
  expect_sim_refused(seed() + " --plant g=abc", "error: --plant: 'abc' is not a finite number");
  expect_sim_refused(seed() + " --plant g=inf", "error: --plant: 'inf' is not a finite number");
  expect_sim_refused(seed() + " --plant g", "error: --plant needs NAME=VALUE, got 'g'");
  expect_sim_refused(seed() + " --noise x=-1", "error: --noise: a standard deviation cannot be negative, got -1");
  expect_sim_refused(seed() + " --noise q=1", "error: --noise: 'q' is not a state entry (x, z, theta, x', z', theta')");
  expect_sim_refused(seed() + " --noise 1e-3 --continuous", "error: --noise acts at the samples of a sampled loop, not with --continuous");
  expect_sim_refused(seed() + " --delay 0.001 --continuous", "error: --delay acts at the samples of a sampled loop, not with --continuous");
  expect_sim_refused(seed() + " --disturbance q=t", "error: --disturbance: 'q' is not a coordinate (x, z, theta)");
  expect_sim_refused(seed() + " --disturbance z=y*t",
                     "--disturbance:1:3: error: unknown symbol 'y' in a disturbance (an expression in t and the state)");
  expect_sim_refused(seed() + " --disturbance 'z=sin(t'", "--disturbance:1:8: error: expected ')' at end of expression");
  expect_sim_refused("'" + (kSource / "models/flexible_joint.yaml").string() + "' --observer",
                     "error: --observer: the spec has no observer (add observer: {bandwidth: ...})");
  expect_sim_refused(seed() + " --observer --continuous", "error: --observer acts at the samples of a sampled loop, not with --continuous");
  expect_sim_refused(seed() + " --measure coordinates --continuous",
                     "error: --measure coordinates acts at the samples of a sampled loop, not with --continuous");
  expect_sim_refused(seed() + " --observer --measure state", "error: --observer reads the coordinates only: --measure state contradicts it");
  expect_sim_refused(seed() + " --observer --noise \"x'=1e-3\"",
                     "error: --noise: only the coordinates are measured (--observer, --measure coordinates), not 'x''");
}

// A name given twice is refused, as the spec refuses a repeat (the last once won silently), and
// so is a plain --noise SIGMA beside another --noise.
TEST_F(Faults, AConditionNamesEachEntryOnce) {
  expect_sim_refused(seed() + " --noise \"theta'=1e-2\" --noise \"theta'=2e-2\"",
                     "error: --noise: 'theta'' is given twice; give each name once");
  expect_sim_refused(seed() + " --noise 1e-3 --noise x=2e-3",
                     "error: --noise 1e-3 sets every state entry: give it alone, or each entry as --noise NAME=SIGMA");
  expect_sim_refused(seed() + " --noise x=2e-3 --noise 1e-3",
                     "error: --noise 1e-3 sets every state entry: give it alone, or each entry as --noise NAME=SIGMA");
  expect_sim_refused(seed() + " --plant g=9 --plant g=10", "error: --plant: 'g' is given twice; give each name once");
  expect_sim_refused(seed() + " --disturbance x=1 --disturbance 'x=sin(t)'",
                     "error: --disturbance: 'x' is given twice; give each name once");
}

// A condition that would make the run meaningless is refused before the compile, not flown into
// a divergence at the first sample with an irrelevant cause: a plant parameter only the limits
// read (it would change nothing), one at which the dynamics divide by zero, a disturbance with
// a pole or no real value inside the run (as a reference's is at t = 0).
TEST_F(Faults, AConditionTheRunCannotHonourIsRefused) {
  write_file(dir / "limited.yaml", seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, fmax: 30}") + "limits: {u1: [0, fmax]}\n");
  expect_sim_refused("limited.yaml --plant fmax=7",
                     "error: --plant: the dynamics do not read 'fmax' (only the law does: its limits, observer or "
                     "partition), so the plant would not change; a plant parameter is one of g");
  const std::string forces = "'" + (kSource / "models/planar_quadrotor_forces.yaml").string() + "'";
  expect_sim_refused(forces + " --plant m=0",
                     "error: --plant m=0: the dynamics of 'x' divide by zero at these values; give values at which the plant is defined");
  expect_sim_refused(forces + " --plant m=2 --plant I=-0.0",
                     "error: --plant m=2, I=-0.0: the dynamics of 'theta' divide by zero at these values; give values at which the "
                     "plant is defined");
  expect_sim_refused(seed() + " --disturbance x=1/t",
                     "--disturbance:1:3: error: the disturbance x=1/t has no finite real value at t = 0, where the loop starts; a "
                     "disturbance must be finite at every sample and half-step of the run");
  expect_sim_refused(seed() + " --disturbance 'z=sqrt(t-0.7)' --duration 2",
                     "--disturbance:1:3: error: the disturbance z=sqrt(t-0.7) has no finite real value at t = 0, where the loop "
                     "starts; a disturbance must be finite at every sample and half-step of the run");
  expect_sim_refused(seed() + " --disturbance 'x=1/(t-1.5)' --duration 2 --rate 500",
                     "--disturbance:1:3: error: the disturbance x=1/(t-1.5) has no finite real value at t = 1.5; a disturbance must "
                     "be finite at every sample and half-step of the run");
  // Beyond the run it may do as it likes.
  EXPECT_EQ(sim(seed() + " --disturbance 'x=1/(t-1.5)' --duration 1").status, 0);
}

// The spec's limits name inputs, hold two bounds, and the lower is not above the upper.
TEST_F(Faults, LimitsAreCheckedAtTheirPlace) {
  const auto limited = [](const std::string& limits) {
    return seed_with("units: {x: m,", limits + "\nunits: {x: m,");
  };
  write_file(dir / "bad.yaml", limited("limits: {u3: [0, 1]}"));
  expect_sim_refused("bad.yaml", "bad.yaml:21:10: error: 'u3' is not an input (u1, u2)");
  write_file(dir / "bad.yaml", limited("limits: {u1: [0]}"));
  expect_sim_refused("bad.yaml", "bad.yaml:21:14: error: the limits of 'u1' must be [lower, upper]");
  write_file(dir / "bad.yaml", limited("limits: {u1: [3*g, g]}"));
  expect_sim_refused("bad.yaml", "bad.yaml:21:15: error: the lower limit of 'u1' (29.4) lies above its upper one (9.8)");
  write_file(dir / "bad.yaml", limited("limits: {u1: [0, m*g]}"));
  expect_sim_refused("bad.yaml",
                     "bad.yaml:21:18: error: unknown symbol 'm' in a limit (limits may use the parameters)");
}

// The spec's envelope names state entries (a coordinate with fewer primes than the order) and
// holds two bounds, finite constants of the parameters, the lower not above the upper; hofa
// check refuses what hofa sim refuses.
TEST_F(Faults, TheEnvelopeIsCheckedAtItsPlace) {
  const auto enveloped = [](const std::string& envelope) {
    return seed_with("units: {x: m,", envelope + "\nunits: {x: m,");
  };
  for (const auto& [envelope, message] : std::vector<std::pair<std::string, std::string>>{
           {"envelope: {w: [0, 1]}", "bad.yaml:21:12: error: 'w' is not a state entry (x, z, theta, x', z', theta')"},
           {"envelope: {\"theta''\": [0, 1]}",
            "bad.yaml:21:13: error: 'theta''' is not a state entry (x, z, theta, x', z', theta')"},
           {"envelope: {theta: [1]}", "bad.yaml:21:19: error: the envelope of 'theta' must be [lower, upper]"},
           {"envelope: {theta: [2, 1]}",
            "bad.yaml:21:20: error: the envelope's lower bound of 'theta' (2) lies above its upper one (1)"},
           {"envelope: {\"x'\": [-g, k]}",
            "bad.yaml:21:23: error: unknown symbol 'k' in an envelope (bounds may use the parameters)"},
           {"envelope: {z: [0, 1e300*1e300]}", "bad.yaml:21:19: error: an envelope bound must be a real number that fits a double"},
           {"envelope: [theta]", "bad.yaml:21:11: error: envelope must be a map of state entry: [lower, upper]"},
       }) {
    write_file(dir / "bad.yaml", enveloped(envelope));
    expect_sim_refused("bad.yaml", message);
    const hofa_test::Run check = run_hofa("check bad.yaml", dir);
    EXPECT_EQ(check.status, 1) << envelope;
    EXPECT_EQ(check.err, message + "\n") << envelope;
  }
}

// The observer's bandwidths are positive constants of the parameters, one for every coordinate
// or one per coordinate; its disturbances name coordinates once. Each refusal at its place.
TEST_F(Faults, ObserverIsCheckedAtItsPlace) {
  const auto observer = [](const std::string& text) {
    return seed_with("observer: {bandwidth: 30, disturbances: [x, z, theta]}", text);
  };
  expect_refused(observer("observer: {bandwidth: 30, disturbances: [x, w]}"),
                 "bad.yaml:24:45: error: 'w' is not a coordinate (x, z, theta)");
  expect_refused(observer("observer: {bandwidth: 30, disturbances: [x, x]}"), "bad.yaml:24:45: error: duplicate disturbance 'x'");
  expect_refused(observer("observer: {bandwidth: {x: 30, z: 30}}"),
                 "bad.yaml:24:23: error: the observer's bandwidth of 'theta' is missing");
  expect_refused(observer("observer: {bandwidth: {x: 30, x: 30, z: 30, theta: 30}}"),
                 "bad.yaml:24:31: error: key 'x' given twice (first at line 24, column 24)");
  expect_refused(observer("observer: {bandwidth: -30}"), "bad.yaml:24:23: error: a bandwidth must be a positive number (rad/s)");
  expect_refused(observer("observer: {bandwidth: 30/(g - g)}"), "bad.yaml:24:26: error: division by zero");
  expect_refused(observer("observer: {bandwidth: 3*k}"),
                 "bad.yaml:24:25: error: unknown symbol 'k' in a bandwidth (bandwidths may use the parameters)");
  expect_refused(observer("observer: {bandwidth: 30, gain: 2}"), "bad.yaml:24:27: error: unknown key 'gain' in observer");
  expect_refused(observer("observer: {disturbances: [x]}"), "bad.yaml:24:11: error: missing key 'bandwidth'");
  expect_refused(observer("observer: [30]"), "bad.yaml:24:11: error: observer must be a map with bandwidth and disturbances");
  expect_refused(observer("observer: {bandwidth: 30, disturbances: x}"),
                 "bad.yaml:24:41: error: disturbances must be a list of coordinates");
  expect_refused(observer("observer: {bandwidth: 30, disturbances: [x], derivatives: 3}"),
                 "bad.yaml:24:59: error: derivatives must lie between 0 and 2 (4 - order: one RK4 step is then exact for "
                 "the chains)");
  expect_refused(observer("observer: {bandwidth: 30, disturbances: [x], derivatives: two}"),
                 "bad.yaml:24:59: error: derivatives must be an integer, got 'two'");
  expect_refused(observer("observer: {bandwidth: 30, derivatives: 1}"),
                 "bad.yaml:24:40: error: derivatives need disturbances to differentiate");
  expect_refused(seed_with("g: 9.8", "g: 9.8, d_z: 1"),
                 "bad.yaml:24:45: error: the parameter 'd_z' has the name of this disturbance's jet; rename it");
}

// GiNaC evaluates as it builds and throws for poles; each is the spec's error at its column.
TEST_F(Faults, PolesInTheSpecArePositionedErrors) {
  expect_refused(seed_with("g: 9.8", "g: log(0)"), "bad.yaml:7:17: error: 'log' is undefined here (log_eval(): log(0))");
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*sin(theta) + tan(Pi/2)"),
                 "bad.yaml:9:22: error: 'tan' is undefined here (tan_eval(): simple pole)");
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*sin(theta) + pow(0,-1)"),
                 "bad.yaml:9:22: error: zero to a power that is not a positive number");
  expect_refused(seed_with("0.5*sin(2*t)", "0.^sin(2*t)"),
                 "bad.yaml:19:69: error: zero to a power that is not a positive number");
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*sin(theta)/(theta - theta)"),
                 "bad.yaml:9:20: error: division by zero");
}

// The nesting limit counts function calls as well as parentheses: 10,000 nested sin( once
// overflowed the stack.
TEST_F(Faults, DeeplyNestedCallsAreRefusedNotOverflowed) {
  std::string nested = "theta";
  for (int i = 0; i < 10000; ++i) nested = "sin(" + nested + ")";
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*" + nested),
                 "bad.yaml:9:412: error: expression nested too deeply (more than 100 levels)");
}

// What the generated code writes as a double must be one.
TEST_F(Faults, NumbersThatDoNotFitADoubleAreRefused) {
  expect_refused(seed_with("g: 9.8", "g: 1e400"), "bad.yaml:7:17: error: number out of range (a double holds 1e-300 to 1e300)");
  expect_refused(seed_with("g: 9.8", "g: 1e-400"), "bad.yaml:7:17: error: number out of range (a double holds 1e-300 to 1e300)");
  expect_refused(seed_with("g: 9.8", "g: (10^64)^5"), "bad.yaml:7:17: error: the value of parameter 'g' does not fit a double");
}

// A float build (--target c --precision float) holds its parameters as normal floats: one that
// would be inf, 0 or a subnormal there is refused at its value, and so is a derived constant.
TEST_F(Faults, NumbersThatDoNotFitAFloatAreRefusedInAFloatBuild) {
  const std::string flags = "--target c --precision float";
  const std::string range = "(a float holds 1.17549e-38 to 3.40282e+38)";
  for (const char* value : {"1e-50", "1e-39", "-1e-39", "1e39"}) {
    write_file(dir / "bad.yaml", seed_with("g: 9.8", std::string("g: ") + value));
    const hofa_test::Run run = run_hofa("derive bad.yaml -o out " + flags, dir);
    EXPECT_EQ(run.status, 1) << value;
    EXPECT_EQ(run.err, "bad.yaml:7:17: error: the value of parameter 'g' does not fit a float " + range + "\n") << value;
    EXPECT_FALSE(fs::exists(dir / "out")) << value;
    EXPECT_EQ(run_hofa("derive bad.yaml -o out --target c", dir).status, 0) << value << ": a double holds it";
    fs::remove_all(dir / "out");
  }
  write_file(dir / "bad.yaml", seed_with("x: u1*sin(theta)", "x: 1e-50*u1*sin(theta)"));
  const hofa_test::Run derived = run_hofa("derive bad.yaml -o out " + flags, dir);
  EXPECT_EQ(derived.status, 1);
  EXPECT_EQ(derived.err, "bad.yaml: error: a constant of the derived law does not fit a float\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  write_file(dir / "small.yaml", seed_with("g: 9.8", "g: 1.2e-38"));  // the smallest normal float is 1.17549e-38
  EXPECT_EQ(run_hofa("derive small.yaml -o out " + flags, dir).status, 0);
}

// A C++ keyword is a valid model name (docs/design.md §4: names may be anything YAML and the parser accept):
// the namespace becomes `class_`, and the header compiles with the strictest warnings.
TEST_F(Faults, AKeywordAsModelNameStillCompiles) {
  write_file(dir / "class.yaml", seed_with("name: planar_quadrotor", "name: class"));
  const hofa_test::Run run = run_hofa("derive class.yaml -o out", dir);
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string header = slurp(dir / "out/class/class.h");
  EXPECT_NE(header.find("\nnamespace class_ {\n"), std::string::npos);
  EXPECT_NE(header.find("inline constexpr const char* kModel = \"class\";"), std::string::npos);
  write_file(dir / "use.cc", "#include <hofa/law_abi.h>\n#include \"out/class/class.h\"\n"
                             "int main() { return class_::law_v1().coordinates == 3 ? 0 : 1; }\n");
  const std::string compile = "cd '" + dir.string() + "' && c++ -std=c++17 -Wall -Wextra -Wpedantic -Werror -isystem " +
                              HOFA_EIGEN_INCLUDE + " -I '" + (kSource / "runtime/include").string() + "' use.cc -o use && ./use";
  EXPECT_EQ(std::system(compile.c_str()), 0) << compile;
}

// A model's files lie beside hofa's own where its law is compiled (law_abi.h, plugin.c,
// plugin.cc), and the law cache names files after it 51 characters longer: law_abi and plugin
// are refused, and so is a name longer than 64 (225 characters once derived but could not be
// simulated), in the spec and as --name.
TEST_F(Faults, AModelNameMustNotNameHofasOwnFiles) {
  const std::string reserved = "' is reserved (hofa's own law_abi.h, plugin.c and plugin.cc lie beside the model's files "
                               "where its law is compiled); choose another name";
  for (const std::string name : {"law_abi", "plugin"}) {
    expect_refused(seed_with("name: planar_quadrotor", "name: " + name),
                   "bad.yaml:3:7: error: the model name '" + name + reserved);
    const hofa_test::Run run = run_hofa("derive " + seed() + " -o out --name " + name, dir);
    EXPECT_EQ(run.status, 1) << name;
    EXPECT_EQ(run.err, "error: hofa derive: --name '" + name + reserved + "\n") << name;
    EXPECT_FALSE(fs::exists(dir / "out")) << name;
  }
  expect_refused(seed_with("name: planar_quadrotor", "name: " + std::string(225, 'q')),
                 "bad.yaml:3:7: error: the model name has 225 characters, more than 64 (the files named after it must "
                 "fit a file name's 255)");
  write_file(dir / "long.yaml", seed_with("name: planar_quadrotor", "name: " + std::string(64, 'q')));
  EXPECT_EQ(run_hofa("derive long.yaml -o out", dir).status, 0) << "64 characters are allowed";
}

// Units reach the gnuplot script: one printable line, quoted there (the injection test of the
// security suite runs it).
TEST_F(Faults, AUnitWithALineBreakIsRefused) {
  expect_refused(seed_with("units: {x: m,", "units: {x: \"m\\nsystem 'id'\","),
                 "bad.yaml:21:13: error: a unit must be printable text of at most 32 characters on one line, without '");
}

// Every option value is checked before any work: NaN, infinities, zero and negatives.
TEST_F(Faults, OptionValuesAreValidated) {
  expect_sim_refused(seed() + " --rate nan", "error: --rate must be a positive finite number, got nan");
  expect_sim_refused(seed() + " --rate -5", "error: --rate must be a positive finite number, got -5");
  expect_sim_refused(seed() + " --duration 0", "error: --duration must be a positive finite number, got 0");
  expect_sim_refused(seed() + " --duration nan", "error: --duration must be a positive finite number, got nan");
  expect_sim_refused(seed() + " --duration inf", "error: --duration must be a positive finite number, got inf");
  expect_sim_refused(seed() + " --guard-margin nan", "error: --guard-margin must be a positive finite number, got nan");
  expect_sim_refused(seed() + " --guard-margin -1", "error: --guard-margin must be a positive finite number, got -1");
  expect_sim_refused(seed() + " --guard-margin inf", "error: --guard-margin must be a positive finite number, got inf");
  expect_sim_refused(seed() + " --rate 1e-9", "error: --rate 1e-09 Hz takes fewer than 2 samples in 10 s");
  expect_sim_refused(seed() + " --rate 0", "error: --rate must be a positive finite number, got 0");
  expect_sim_refused(seed() + " --rate 3 --duration 1.5", "error: the sample period 1/3 s does not divide the duration 1.5 s");
  expect_sim_refused(seed() + " --plot -", "error: --plot needs a file name (a PNG is not written to the terminal)");
  expect_sim_refused(seed() + " --json nodir/out.json", "nodir/out.json: error: cannot write: no directory nodir");
}

// `-` is stdout for --csv as for --json, not a file named `-`.
TEST_F(Faults, CsvDashIsStandardOutput) {
  const hofa_test::Run run = sim(seed() + " --duration 0.01 --csv -");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out.rfind("t,x,z,theta,x',z',theta',u1,u2,x_ref,z_ref,x_linear,z_linear\n0,", 0), 0u) << run.out;  // the CSV alone
  EXPECT_NE(run.err.find("output   controller"), std::string::npos) << run.err;  // the table on stderr
  EXPECT_FALSE(fs::exists(dir / "-"));
}

// No symbolic link is followed on write: a link where the output goes is refused, its target untouched.
TEST_F(Faults, OutputsAreNeverWrittenThroughALink) {
  write_file(dir / "precious", "keep");
  fs::create_symlink(dir / "precious", dir / "out.json");
  expect_sim_refused(seed() + " --json out.json",
                     "out.json: error: cannot write: it is a symbolic link (hofa does not write through links)");
  EXPECT_EQ(slurp(dir / "precious"), "keep");
  fs::create_directory(dir / "generated");
  fs::create_symlink(dir / "precious", dir / "generated/planar_quadrotor");
  EXPECT_EQ(run_hofa("derive " + seed() + " -o generated", dir).status, 1);
  EXPECT_TRUE(fs::is_symlink(dir / "generated/planar_quadrotor"));  // neither followed nor replaced
  EXPECT_EQ(slurp(dir / "precious"), "keep");
}

// A cache directory others can write is refused, naming it; so is one that is a link.
TEST_F(Faults, ASharedCacheDirectoryIsRefused) {
  fs::create_directory(dir / "cache");
  fs::permissions(dir / "cache", fs::perms::all);
  const hofa_test::Run shared = sim(seed() + " --duration 0.01");
  EXPECT_EQ(shared.status, 1);
  EXPECT_EQ(shared.err, (dir / "cache").string() +
                            ": error: the law cache directory is writable by others (mode 0777); use a private one "
                            "(set HOFA_CACHE_DIR)\n");
  fs::remove(dir / "cache");
  fs::create_directory(dir / "elsewhere");
  fs::create_directory_symlink(dir / "elsewhere", dir / "cache");
  const hofa_test::Run linked = sim(seed() + " --duration 0.01");
  EXPECT_EQ(linked.status, 1);
  EXPECT_EQ(linked.err, (dir / "cache").string() +
                            ": error: the law cache directory is a symbolic link; hofa follows none (set HOFA_CACHE_DIR)\n");
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
}

// A cached object that is truncated, replaced or a link is rebuilt, never loaded (a truncated
// one once crashed hofa sim with SIGBUS).
TEST_F(Faults, ABadCachedObjectIsRebuilt) {
  ASSERT_EQ(sim(seed() + " --duration 0.01").status, 0);
  fs::path object;
  for (const auto& e : fs::recursive_directory_iterator(dir / "cache"))
    if (e.path().filename() == "law.so") object = e.path();
  ASSERT_FALSE(object.empty());
  const std::string good = slurp(object);
  const std::pair<std::string, std::string> damages[] = {
      {good.substr(0, 1000), "the object does not match its recorded SHA-256"},
      {"garbage", "the object does not match its recorded SHA-256"},
      {"", "the object is empty"},
  };
  for (const auto& [bytes, why] : damages) {
    fs::remove(object);
    write_file(object, bytes);
    fs::permissions(object, fs::perms::owner_all);
    const hofa_test::Run run = sim(seed() + " --duration 0.01");
    EXPECT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err.rfind("hofa: rebuilding the cached law (" + why + ")\nhofa: compiled law ", 0), 0u) << run.err;
  }
  fs::rename(object, dir / "real.so");
  fs::create_symlink(dir / "real.so", object);
  const hofa_test::Run linked = sim(seed() + " --duration 0.01");
  EXPECT_EQ(linked.status, 0) << linked.err;
  EXPECT_EQ(linked.err.rfind("hofa: rebuilding the cached law (law.so is a symbolic link)\n", 0), 0u) << linked.err;
  EXPECT_FALSE(fs::is_symlink(object));
  const hofa_test::Run again = sim(seed() + " --duration 0.01");
  EXPECT_EQ(again.err.rfind("hofa: law from cache ", 0), 0u) << again.err;
}

// $CXX is split into words and run without a shell: a compiler with flags works, a quote is
// just a character (it once gave "Unterminated quoted string").
TEST_F(Faults, TheCompilerRunsWithoutAShell) {
  const hofa_test::Run flags = run_hofa("sim " + seed() + " --duration 0.01", dir,
                                        "HOFA_CACHE_DIR='" + (dir / "cache").string() + "' CXX='c++ -g'");
  EXPECT_EQ(flags.status, 0) << flags.err;
  fs::remove_all(dir / "cache");
  const hofa_test::Run quote = run_hofa("sim " + seed() + " --duration 0.01", dir,
                                        "HOFA_CACHE_DIR='" + (dir / "cache").string() + "' CXX=\"c++ '-DX=1\"");
  EXPECT_EQ(quote.status, 1);
  EXPECT_EQ(quote.err.find("Unterminated"), std::string::npos) << quote.err;
  EXPECT_NE(quote.err.find("error: compiling the law failed (c++ '-DX=1 -x c -std=c99"), std::string::npos) << quote.err;
}

// The derivation budget: 398 bytes that once derived for minutes stop at the size limit,
// naming the stage; the time limit names its stage too.
TEST_F(Faults, TheDerivationBudgetStopsAnExplodingSpec) {
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*sin(theta)*(1+theta+z+x)^16"),
                 "bad.yaml: error: an expression of stage 'Leibniz expansion (26)-(30)' grew past 200000 nodes "
                 "(raise it with --size-limit)");
  expect_refused(seed_with("x: u1*sin(theta)", "x: u1*sin(theta)*(1+theta+z+x)^16"),
                 "bad.yaml: error: an expression of stage 'reading the model' grew past 1000 nodes "
                 "(raise it with --size-limit)", "--size-limit 1000");
  write_file(dir / "big.yaml", slurp(kSource / "models/quadrotor_6dof.yaml"));
  const hofa_test::Run slow = run_hofa("check big.yaml --time-limit 0.000001", dir);
  EXPECT_EQ(slow.status, 1);
  EXPECT_EQ(slow.err.rfind("big.yaml: error: the derivation took more than 1e-06 s in stage '", 0), 0u) << slow.err;
  EXPECT_NE(slow.err.find("' (raise it with --time-limit)\n"), std::string::npos) << slow.err;
  // The shipped models stay far inside the defaults: hofa check reports what they used.
  for (const char* model : {"planar_quadrotor", "quadrotor_6dof", "flexible_joint", "two_link_arm"}) {
    const hofa_test::Run run = run_hofa(std::string("check models/") + model + ".yaml", kSource);
    const std::size_t at = run.out.find("budget: ");
    ASSERT_NE(at, std::string::npos) << run.out;
    const double seconds = std::stod(run.out.substr(at + 8));
    const std::size_t nodes = std::stoul(run.out.substr(run.out.find("largest expression ", at) + 19));
    RecordProperty(std::string(model) + "_seconds", hofa_test::figure(seconds));
    RecordProperty(std::string(model) + "_nodes", std::to_string(nodes));
    EXPECT_LT(seconds, 60.0 / 10) << model;  // 0.07 s for the 6-DOF; 0.6 s under ASan+UBSan
    EXPECT_LT(nodes, 200000u / 100) << model;
  }
}

// The budget's limits are finite: CLI11's PositiveNumber let --time-limit nan through, and NaN
// or inf seconds disabled the budget and its watchdog. Every command that derives refuses them.
TEST_F(Faults, BudgetLimitsMustBeFinite) {
  const std::string spec = slurp(kSource / "models/planar_quadrotor.yaml");
  const std::string seconds = "error: --time-limit must be a positive finite number of seconds, at most 1e+06, got ";
  const std::string nodes = "error: --size-limit must be a whole number from 1 to 1000000000, got ";
  for (const auto& [flags, message] : std::vector<std::pair<std::string, std::string>>{
           {"--time-limit nan", seconds + "nan"},
           {"--time-limit inf", seconds + "inf"},
           {"--time-limit -inf", seconds + "-inf"},
           {"--time-limit 0", seconds + "0"},
           {"--time-limit 1e300", seconds + "1e+300"},
           {"--size-limit nan", nodes + "nan"},
           {"--size-limit inf", nodes + "inf"},
           {"--size-limit 1.5", nodes + "1.5"},
           {"--size-limit 1e30", nodes + "1e+30"}}) {
    expect_refused(spec, message, flags);
    expect_sim_refused(seed() + " " + flags, message);
  }
}

// The partition search on 16 coordinates and 9 inputs (411,840 candidates) ends in seconds
// with a short message: the first four failures and a count.
TEST_F(Faults, ThePartitionSearchReportsConcisely) {
  std::string spec = "name: wide\norder: 2\ncoordinates: [";
  for (int i = 1; i <= 16; ++i) spec += (i > 1 ? ", q" : "q") + std::to_string(i);
  spec += "]\ninputs: [";
  for (int j = 1; j <= 9; ++j) spec += (j > 1 ? ", u" : "u") + std::to_string(j);
  spec += "]\ndynamics:\n";
  for (int i = 1; i <= 16; ++i) {
    spec += "  q" + std::to_string(i) + ": " +
            (i <= 9 ? "u" + std::to_string(i) + "*cos(q" + std::to_string(i % 16 + 1) + ")"
                    : "sin(q" + std::to_string(i - 9) + ")*q" + std::to_string(i - 1)) + "\n";
  }
  spec += "control:\n  q1: {characteristic: (s+2)^4}\n  q2: {characteristic: (s+2)^4}\n";
  write_file(dir / "wide.yaml", spec);
  const hofa_test::Run run = run_hofa("check wide.yaml --time-limit 600", dir);  // near 60 s under sanitizers
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err.rfind("wide.yaml:23:3: error: no HOFA partition found; tried 411840:\n"
                          "  z1 = [q1,q2,q3,q4,q5,q6,q7], uz2 = [u1,u2,u3,u4,u5,u6,u7]: (23) block form violated: z1 row "
                          "'q1' is actuated by u_z2 input 'u1' through cos(q2)\n", 0), 0u) << run.err;
  EXPECT_NE(run.err.find("\n  and 411836 more (410544 of all 411840 fail the (23) block form)\n"), std::string::npos) << run.err;
  EXPECT_LT(run.err.size(), 1000u);
}

// The rotor-force partition (parameters in P) derives; a partition may not use the state.
TEST_F(Faults, APartitionMayUseParametersButNotTheState) {
  const hofa_test::Run run = run_hofa("check models/planar_quadrotor_rotors.yaml", kSource);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("  ok  P depends on parameters: det(P^-1) = 2*L/(J*m) is guarded at run time\n"), std::string::npos)
      << run.out;
  const std::string rotors = slurp(kSource / "models/planar_quadrotor_rotors.yaml");
  write_file(dir / "bad.yaml", rotors.substr(0, rotors.find("uz2: [L*(f2 - f1)/J]")) + "uz2: [theta*(f2 - f1)/J]" +
                                   rotors.substr(rotors.find("uz2: [L*(f2 - f1)/J]") + 20));
  const hofa_test::Run bad = run_hofa("check bad.yaml", dir);
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err, "bad.yaml:18:9: error: unknown symbol 'theta' in a partition (inputs and parameters only)\n");
  write_file(dir / "zero.yaml", rotors.substr(0, rotors.find("L: 0.25")) + "L: 0" + rotors.substr(rotors.find("L: 0.25") + 7));
  const hofa_test::Run singular = run_hofa("check zero.yaml", dir);
  EXPECT_EQ(singular.status, 1);
  EXPECT_EQ(singular.err, "zero.yaml:15:3: error: hofa: P (u_z = P^-1 u) is singular for the spec's parameter values\n");
}

// Cache paths that once threw std::filesystem_error: a link loop, a name longer than PATH_MAX.
TEST_F(Faults, UnusableCachePathsAreErrors) {
  fs::create_symlink(dir / "loop", dir / "loop");
  const hofa_test::Run loop =
      run_hofa("sim " + seed() + " --duration 0.01", dir, "HOFA_CACHE_DIR='" + (dir / "loop" / "cache").string() + "'");
  EXPECT_EQ(loop.status, 1);
  EXPECT_EQ(loop.err, (dir / "loop" / "cache").string() + ": error: cannot create the law cache directory: Too many "
                          "levels of symbolic links (" + (dir / "loop" / "cache").string() + ")\n");
  const std::string long_name = (dir / std::string(5000, 'c')).string();
  const hofa_test::Run too_long = run_hofa("sim " + seed() + " --duration 0.01", dir, "HOFA_CACHE_DIR='" + long_name + "'");
  EXPECT_EQ(too_long.status, 1);
  EXPECT_EQ(too_long.err, long_name + ": error: the law cache directory name is empty or too long\n");
}

// The plot needs no temporary directory: a missing TMPDIR once aborted `hofa sim --plot`.
TEST_F(Faults, APlotNeedsNoTemporaryDirectory) {
  const hofa_test::Run run = run_hofa("sim " + seed() + " --duration 0.5 --plot out.png", dir,
                                      "HOFA_CACHE_DIR='" + (dir / "cache").string() + "' TMPDIR=/nonexistent");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(slurp(dir / "out.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
}

// The fuzzer's findings (fuzz/corpus/regression-*.yaml): overflowing constants, huge arguments
// that a double cannot take (exp(10^19), sin(10^30), whose 17-digit value GiNaC got wrong),
// power towers of 2^24 bits, references with a pole at t = 0: each is a positioned error,
// for `hofa check` and `hofa sim` alike, never an internal one or a silently wrong default.
TEST_F(Faults, EveryFuzzFindingIsAPositionedError) {
  int findings = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "fuzz/corpus")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("regression-", 0) != 0) continue;
    ++findings;
    for (const std::string command : {"check", "sim --duration 0.01"}) {
      const hofa_test::Run run = run_hofa(command + " '" + entry.path().string() + "'", dir,
                                          "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
      EXPECT_EQ(run.status, 1) << name << " " << command;
      EXPECT_TRUE(positioned(run.err, name)) << name << " " << command << ": " << run.err;
      EXPECT_EQ(run.err.find("internal error"), std::string::npos) << run.err;
    }
  }
  EXPECT_GE(findings, 9);
}

// Constants are evaluated at 60 digits: at GiNaC's default 17, sin(10^14) loses its phase (the
// fuzzer found sin(10^30) given as 0.4754 where it is -0.0901); the default a header bakes in
// is the double nearest the value (-0.20940830749645230269... by 50-digit arithmetic).
TEST_F(Faults, ConstantsAreEvaluatedToADoublesPrecision) {
  write_file(dir / "phase.yaml", seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, p: sin(10^14)}"));
  ASSERT_EQ(run_hofa("derive phase.yaml -o out", dir).status, 0);
  const std::string header = slurp(dir / "out/planar_quadrotor/planar_quadrotor.h");
  EXPECT_NE(header.find("kDefaultParameters[] = {9.8, -0.2094083074964523};"), std::string::npos)
      << header.substr(header.find("kDefaultParameters"), 80);
}

// An attacker's probe of this suite's promises found these; each holds now.
// A spec's file name reaches the generated files' comments: a line break there once ended the
// comment and became code that `hofa sim` compiled and ran.
TEST_F(Faults, ASpecFileNameNeverBecomesCode) {
  write_file(dir / "q.yaml\n#include <cstdlib>\nstatic int x = std::system(0);\n#define J ",
             slurp(kSource / "models/planar_quadrotor.yaml"));
  const hofa_test::Run run =
      run_hofa("derive \"$(printf 'q.yaml\\n#include <cstdlib>\\nstatic int x = std::system(0);\\n#define J ')\" -o out", dir);
  ASSERT_EQ(run.status, 0) << run.err;
  const std::string header = slurp(dir / "out/planar_quadrotor/planar_quadrotor.h");
  // The preamble, wrapped at 100 columns: every line of it a comment, the name whole in it.
  std::string preamble;
  for (std::size_t at = 0; header.compare(at, 12, "#pragma once") != 0; at = header.find('\n', at) + 1) {
    ASSERT_EQ(header.compare(at, 2, "//"), 0) << header.substr(at, header.find('\n', at) - at);
    preamble += header.substr(at + 2, header.find('\n', at) - at - 2);
  }
  EXPECT_EQ(preamble.rfind(" Autogenerated by hofa " HOFA_VERSION
                           " from q.yaml?#include <cstdlib>?static int x = std::system(0);?"
                           "#define J . Do NOT modify by hand: edit the spec",
                           0),
            0u)
      << preamble;
}

// x^x^x^... nests like parentheses (25,000 of them once overflowed the stack); a power of a
// sum that would expand past the size limit is refused before GiNaC starts (it once reached
// 8 GB); a spec larger than 1 MiB is refused unread (a link to /dev/zero once filled memory).
TEST_F(Faults, SmallInputsThatAskForUnboundedWorkAreRefused) {
  std::string chain = "x";
  for (int i = 0; i < 25000; ++i) chain += "^x";
  expect_refused(seed_with("theta: u2", "theta: u2 + " + chain),
                 "bad.yaml:11:217: error: expression nested too deeply (more than 100 levels)");
  expect_refused(seed_with("theta: u2", "theta: u2 + (x+z+theta+x'+z'+theta'+g)^64"),
                 "bad.yaml: error: an expression of stage 'reading the model' would expand to about 1.3e+08 terms, "
                 "past 200000 nodes (raise it with --size-limit)");
  fs::create_symlink("/dev/zero", dir / "zero.yaml");
  const hofa_test::Run zero = run_hofa("check zero.yaml", dir);
  EXPECT_EQ(zero.status, 1);
  EXPECT_EQ(zero.err, "zero.yaml: error: the spec is larger than 1 MiB\n");
}

// A reference that leaves the reals during the run (sqrt(1 - t) past t = 1) ends the run with an
// error at the reference, not NaN metrics and exit 0.
TEST_F(Faults, AReferenceThatIsNotFiniteDuringTheRunIsAnError) {
  write_file(dir / "root.yaml", seed_with("reference: sin(t)}", "reference: sqrt(1-t)}"));
  const hofa_test::Run run = sim("root.yaml --duration 2 --json out.json");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("root.yaml:18:65: error: the reference of 'x' is not finite at t = 1.001\n"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
}

// A FIFO nobody reads is an error, not a hang; lost standard output is an error, not exit 0; a
// replaced output keeps its mode (private results stay private).
TEST_F(Faults, OutputsThatCannotArriveAreErrors) {
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  const hofa_test::Run fifo = sim(seed() + " --duration 0.01 --json fifo");
  EXPECT_EQ(fifo.status, 1);
  EXPECT_EQ(fifo.err.substr(fifo.err.find("fifo: error")), "fifo: error: cannot write: no process reads this FIFO\n");
  const std::string full = "cd '" + kSource.string() + "' && '" HOFA_BINARY "' check models/planar_quadrotor.yaml "
                           ">/dev/full 2>'" + (dir / "err").string() + "'";
  EXPECT_NE(std::system(full.c_str()), 0);
  EXPECT_EQ(slurp(dir / "err"), "error: cannot write to standard output\n");
  write_file(dir / "private.json", "{}");
  fs::permissions(dir / "private.json", fs::perms::owner_read | fs::perms::owner_write);
  ASSERT_EQ(sim(seed() + " --duration 0.01 --json private.json").status, 0);
  EXPECT_EQ(fs::status(dir / "private.json").permissions() & fs::perms::mask,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_NE(slurp(dir / "private.json").find("\"model\": \"planar_quadrotor\""), std::string::npos);
}

// Only hofa's own staging directories of dead runs are cleaned: .<model>.staging-<pid>-XXXXXX.
TEST_F(Faults, DeriveRemovesOnlyItsOwnStaleStaging) {
  const fs::path out = dir / "out";
  for (const char* name : {".planar_quadrotor.staging-backup", ".planar_quadrotor.staging-0-notes",
                           ".planar_quadrotor.staging-999999999-abcdef", ".planar_quadrotor.staging-Over00",
                           ".planar_quadrotor.staging-Live00", ".planar_quadrotor.staging-NoLock"}) {
    fs::create_directories(out / name);
  }
  write_file(out / ".planar_quadrotor.staging-Over00.lock", "");  // a run that is over: nobody holds it
  write_file(out / ".planar_quadrotor.staging-Live00.lock", "");  // a live run (in any PID namespace) holds it
  const int held = ::open((out / ".planar_quadrotor.staging-Live00.lock").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX), 0);
  ASSERT_EQ(run_hofa("derive " + seed() + " -o out", dir).status, 0);
  ::close(held);
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-backup"));
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-0-notes"));
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-999999999-abcdef"));  // a PID says nothing of its run
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-NoLock"));
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-Live00"));
  EXPECT_TRUE(fs::exists(out / ".planar_quadrotor.staging-Live00.lock"));
  EXPECT_FALSE(fs::exists(out / ".planar_quadrotor.staging-Over00"));
  EXPECT_FALSE(fs::exists(out / ".planar_quadrotor.staging-Over00.lock"));
}
