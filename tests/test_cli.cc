// The hofa command line: derive and check on the seed, the freshness of the committed
// generated sources, and bad input: exact compiler-style messages, non-zero exit, nothing
// written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <set>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::seed_with;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

// Runs `hofa derive bad.yaml -o out` on `spec` and expects exactly `message` on stderr.
void expect_refused(const std::string& name, const std::string& spec, const std::string& message) {
  const fs::path dir = fresh_directory(name);
  write_file(dir / "bad.yaml", spec);
  const hofa_test::Run run = run_hofa("derive bad.yaml -o out", dir);
  EXPECT_EQ(run.status, 1) << name;
  EXPECT_EQ(run.err, message + "\n") << name;
  EXPECT_EQ(run.out, "") << name;
  EXPECT_FALSE(fs::exists(dir / "out" / "planar_quadrotor")) << name << ": partial output written";
  const hofa_test::Run check = run_hofa("check bad.yaml", dir);
  EXPECT_EQ(check.status, 1) << name;
  EXPECT_EQ(check.err, message + "\n") << name;
  fs::remove_all(dir);
}

}  // namespace

// The committed sources are what derive writes now, and nothing else: a file in generated/
// that no model produces (a stale model, a renamed function's leftovers) fails too. On a
// difference, say how to refresh.
TEST(Cli, CommittedGeneratedSourcesAreFresh) {
  const fs::path dir = fresh_directory("fresh");
  std::set<fs::path> produced;
  for (const auto& spec : fs::directory_iterator(kSource / "models")) {
    if (spec.path().extension() != ".yaml") continue;
    const std::string model = spec.path().stem().string();
    const hofa_test::Run run = run_hofa("derive '" + spec.path().string() + "' -o '" + dir.string() + "'", kSource);
    ASSERT_EQ(run.status, 0) << run.err;
    for (const auto& file : fs::directory_iterator(dir / model)) {
      const fs::path committed = kSource / "generated" / model / file.path().filename();
      produced.insert(committed);
      EXPECT_TRUE(fs::exists(committed) && slurp(committed) == slurp(file.path()))
          << committed << " is stale; regenerate with:\n  build/derive/hofa derive models/" << model
          << ".yaml -o generated";
    }
  }
  // The seed's C target, in double and in float (generated/c/, generated/c_float/).
  for (const auto& [options, folder] : {std::pair<std::string, std::string>{"--target c", "c"},
                                        {"--target c --precision float", "c_float"}}) {
    const hofa_test::Run run = run_hofa("derive models/planar_quadrotor.yaml " + options + " -o '" +
                                            (dir / folder).string() + "'", kSource);
    ASSERT_EQ(run.status, 0) << run.err;
    int files = 0;
    for (const auto& file : fs::directory_iterator(dir / folder / "planar_quadrotor")) {
      const fs::path committed = kSource / "generated" / folder / "planar_quadrotor" / file.path().filename();
      produced.insert(committed);
      ++files;
      EXPECT_TRUE(fs::exists(committed) && slurp(committed) == slurp(file.path()))
          << committed << " is stale; regenerate with:\n  build/derive/hofa derive models/planar_quadrotor.yaml "
          << options << " -o generated/" << folder;
    }
    EXPECT_EQ(files, 2) << folder << ": <model>.h and <model>.c";
  }
  for (const auto& entry : fs::recursive_directory_iterator(kSource / "generated")) {
    if (entry.is_directory()) continue;
    EXPECT_TRUE(produced.count(entry.path())) << entry.path() << " is produced by no model in models/; remove it";
  }
  EXPECT_GE(produced.size(), 2u);
  fs::remove_all(dir);
}

TEST(Cli, DeriveWritesTheModelDirectory) {
  const fs::path dir = fresh_directory("derive");
  const hofa_test::Run run = run_hofa("derive '" + (kSource / "models/planar_quadrotor.yaml").string() + "' -o out", dir);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, "wrote out/planar_quadrotor/ (modified HOFA (Sec. III, Assumption 2))\n");
  EXPECT_TRUE(fs::exists(dir / "out/planar_quadrotor/planar_quadrotor.h"));
  // Nothing but the model's directory: no staging leftovers.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator{}), 1);
  fs::remove_all(dir);
}

// --target c writes the two C files (named by --name if given) and nothing else; bad target
// options are refused before anything is derived or written.
TEST(Cli, DeriveTargetCWritesTheCSourcesAndRefusesBadOptions) {
  const fs::path dir = fresh_directory("target_c");
  const std::string spec = "'" + (kSource / "models/planar_quadrotor.yaml").string() + "'";
  const hofa_test::Run run = run_hofa("derive " + spec + " --target c --precision float --name pq_float -o out", dir);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, "wrote out/pq_float/ (modified HOFA (Sec. III, Assumption 2))\n");
  std::set<std::string> files;
  for (const auto& file : fs::directory_iterator(dir / "out/pq_float")) files.insert(file.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"pq_float.c", "pq_float.h"}));
  EXPECT_NE(slurp(dir / "out/pq_float/pq_float.h").find("int pq_float_exact_law(const float* state,"), std::string::npos);
  // The C files speak C: none of the C++ header's names in their comments either.
  for (const char* file : {"pq_float.h", "pq_float.c"}) {
    const std::string text = slurp(dir / "out/pq_float" / file);
    for (const char* cpp : {"Eigen", "std::", "kDisturbance", "kObserver", "kInputs", "rightCols", "double"}) {
      EXPECT_EQ(text.find(cpp), std::string::npos) << file << " mentions " << cpp;
    }
  }
  const hofa_test::Run fallback = run_hofa("derive " + spec + " --target c", dir);
  EXPECT_EQ(fallback.out, "wrote generated/c/planar_quadrotor/ (modified HOFA (Sec. III, Assumption 2))\n");
  const hofa_test::Run fallback_float = run_hofa("derive " + spec + " --target c --precision float", dir);
  EXPECT_EQ(fallback_float.out, "wrote generated/c_float/planar_quadrotor/ (modified HOFA (Sec. III, Assumption 2))\n");
  for (const auto& [options, message] : {
           std::pair<std::string, std::string>{"--precision float", "error: hofa derive: --precision float needs --target c"},
           {"--target c --name 9lives", "error: hofa derive: --name '9lives' is not an identifier"},
           {"--target c --name a-b", "error: hofa derive: --name 'a-b' is not an identifier"},
       }) {
    const hofa_test::Run refused = run_hofa("derive " + spec + " " + options + " -o refused", dir);
    EXPECT_EQ(refused.status, 1) << options;
    EXPECT_EQ(refused.err, message + "\n") << options;
    EXPECT_FALSE(fs::exists(dir / "refused")) << options;
  }
  const hofa_test::Run unknown = run_hofa("derive " + spec + " --target rust -o refused", dir);
  EXPECT_NE(unknown.status, 0);
  EXPECT_EQ(unknown.err.rfind("--target: rust not in {cpp,c}", 0), 0u) << unknown.err;
  fs::remove_all(dir);
}

// The C target emits the spec's limits, so a limit hofa sim would refuse is refused there, at
// its place, with nothing written.
TEST(Cli, DeriveTargetCRefusesTheLimitsHofaSimRefuses) {
  const fs::path dir = fresh_directory("target_c_limits");
  const std::string seed = slurp(kSource / "models/planar_quadrotor.yaml");
  for (const auto& [limits, message] : {
           std::pair<std::string, std::string>{"limits: {u1: [3*g, 0.1*g]}",
                                               "bad.yaml:33:15: error: the lower limit of 'u1' (29.4) lies above its upper one "
                                               "(0.98)"},
           {"limits: {u1: [0, k]}", "bad.yaml:33:18: error: unknown symbol 'k' in a limit (limits may use the parameters)"},
       }) {
    write_file(dir / "bad.yaml", seed + limits + "\n");
    const hofa_test::Run run = run_hofa("derive bad.yaml --target c -o out", dir);
    EXPECT_EQ(run.status, 1) << limits;
    EXPECT_EQ(run.err, message + "\n") << limits;
    EXPECT_FALSE(fs::exists(dir / "out")) << limits;
  }
  fs::remove_all(dir);
}

TEST(Cli, CheckPrintsMethodPsiZetaAndLaws) {
  const hofa_test::Run run = run_hofa("check models/planar_quadrotor.yaml", kSource);
  EXPECT_EQ(run.status, 0) << run.err;
  for (const char* line : {
           "method: modified HOFA (Sec. III, Assumption 2)\n",
           "partition: z1 = [x], z2 = [z, theta], u_z1 = [u1], u_z2 = [u2]\n",
           "  ok  (23) block form: the z1 rows of Q B P have zeros in every u_z2 column\n",
           "psi[0]  (30) = -sin(theta)*theta'^2*u1 + sin(theta)*u1'' + 2*cos(theta)*theta'*u1'\n",
           "zeta[0] (30) = [0, cos(theta)*u1]\n",
           "det_L = cos(theta)",
           "  x^(4) + 24 x''' + 216 x'' + 864 x' + 1296 x = v,  v = 1296 x_ref + 432 x_ref' + 36 x_ref''",
           "  z^(2) + 16 z' + 64 z = v,  v = 64 z_ref + 8 z_ref'",
       }) {
    EXPECT_NE(run.out.find(line), std::string::npos) << "missing: " << line << "\nin:\n" << run.out;
  }
}

// A design from a bandwidth: its roots in the summary, and each way to get it wrong at its place.
TEST(Cli, CheckPrintsTheRootsOfADesignFromABandwidth) {
  const fs::path dir = fresh_directory("bandwidth");
  write_file(dir / "spec.yaml", seed_with("characteristic: (s+6)^4, transfer: 36/(s+6)^2", "bandwidth: 6, shape: butterworth"));
  const hofa_test::Run run = run_hofa("check spec.yaml", dir);
  EXPECT_EQ(run.status, 0) << run.err;
  for (const char* line : {"  x^(4) + 15.678755578516519", "\n    roots -2.2961+-5.54328i, -5.54328+-2.2961i  (butterworth, bandwidth 6 rad/s)\n",
                           "\n    roots -8 (2 times)\n"}) {
    EXPECT_NE(run.out.find(line), std::string::npos) << "missing: " << line << "\nin:\n" << run.out;
  }
  fs::remove_all(dir);
}

TEST(Cli, RefusesABandwidthDesignGivenWrong) {
  const std::string x = "characteristic: (s+6)^4, transfer: 36/(s+6)^2";
  expect_refused("shape", seed_with(x, "bandwidth: 6, shape: bessell"),
                 "bad.yaml:18:28: error: unknown shape 'bessell' (binomial, butterworth, bessel, itae)");
  expect_refused("negative", seed_with(x, "bandwidth: -6"), "bad.yaml:18:18: error: bandwidth must be a positive number (rad/s), got '-6'");
  expect_refused("nan", seed_with(x, "bandwidth: nan"), "bad.yaml:18:18: error: bandwidth must be a positive number (rad/s), got 'nan'");
  expect_refused("both", seed_with(x, "characteristic: (s+6)^4, bandwidth: 6"),
                 "bad.yaml:18:43: error: the design of 'x' gives a characteristic and a bandwidth; give one");
  expect_refused("shapeonly", seed_with(x, "shape: itae"), "bad.yaml:18:14: error: a shape needs a bandwidth beside it");
  expect_refused("neither", seed_with(x, "transfer: 1"), "bad.yaml:18:3: error: missing key 'characteristic' (or 'bandwidth')");
  // order 4: x, a z1 output, asks for degree 8, past the ITAE table; z at m = 4 has it
  std::string order4 = seed_with("order: 2", "order: 4");
  order4.replace(order4.find(x), x.size(), "bandwidth: 6, shape: itae");
  order4.replace(order4.find("characteristic: s^2+16*s+64, transfer: 8/(s+8)"),
                 std::string("characteristic: s^2+16*s+64, transfer: 8/(s+8)").size(), "bandwidth: 3, shape: itae");
  expect_refused("itae", order4, "bad.yaml:18:28: error: the ITAE table goes to degree 6; the loop of 'x' has degree 8: choose another shape");
}

// integral: true (docs/spec.md "control"): a flag, its characteristic one degree above the loop's
// order, its steady gain 1; check prints the augmented loop. true and false are booleans to every
// YAML reader, and text nowhere else.
TEST(Cli, ReadsIntegralActionAndRefusesItGivenWrong) {
  const std::string x = "characteristic: (s+6)^4, transfer: 36/(s+6)^2";
  expect_refused("degree", seed_with(x, "characteristic: (s+6)^4, integral: true"),
                 "bad.yaml:18:23: error: the characteristic polynomial of 'x' has degree 4; expected 5 (2m for a z1 "
                 "output, plus one for the integrator)");
  expect_refused("gain", seed_with(x, "characteristic: (s+6)^5, transfer: 6/(s+6)*6/7, integral: true"),
                 "bad.yaml:18:42: error: with integral action the steady gain of 'x' is 1, but its transfer is 6/7 "
                 "at s = 0; give a transfer that is 1 there");
  expect_refused("flag", seed_with(x, "characteristic: (s+6)^5, integral: 1"),
                 "bad.yaml:18:42: error: integral must be true or false");
  expect_refused("yes", seed_with(x, "characteristic: (s+6)^5, integral: yes"),
                 "bad.yaml:18:42: error: 'yes' is a boolean to YAML 1.1 readers such as PyYAML; quote it (\"yes\") "
                 "to mean the text");
  // order 3: x's loop asks for degree 7 with its integrator, past the ITAE table (z's 4 has it)
  std::string order3 = seed_with("order: 2", "order: 3");
  order3.replace(order3.find(x), x.size(), "bandwidth: 6, shape: itae, integral: true");
  expect_refused("itae", order3,
                 "bad.yaml:18:28: error: the ITAE table goes to degree 6; the loop of 'x' has degree 7: choose another shape");
  expect_refused("text", seed_with("reference: sin(t)", "reference: true"),
                 "bad.yaml:18:65: error: 'true' is a boolean to YAML readers; quote it (\"true\") to mean the text");
  const fs::path dir = fresh_directory("integral");
  write_file(dir / "spec.yaml", seed_with(x, "characteristic: (s+6)^5, integral: true, transfer: 6/(s+6)"));
  const hofa_test::Run run = run_hofa("check spec.yaml", dir);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("roots -6 (5 times)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("integral"), std::string::npos) << run.out;
  fs::remove_all(dir);
}

TEST(Cli, RefusesAMissingFile) {
  const fs::path dir = fresh_directory("missing");
  const hofa_test::Run run = run_hofa("derive nothing.yaml -o out", dir);
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err, "nothing.yaml: error: cannot open spec file\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(Cli, RefusesAnUnknownSymbolSuggestingTheClosest) {
  expect_refused("unknown", seed_with("x: u1*sin(theta)", "x: u1*sin(thta)"),
                 "bad.yaml:9:13: error: unknown symbol 'thta' in the dynamics; did you mean 'theta'?");
}

// x_dot, xdot, x_ddot: a rate is written with primes, and the message says how.
TEST(Cli, RefusesARateNotWrittenWithPrimesSayingHowToWriteIt) {
  expect_refused("xdot", seed_with("x: u1*sin(theta)", "x: u1*sin(theta) - x_dot/10"),
                 "bad.yaml:9:22: error: unknown symbol 'x_dot' in the dynamics; a time derivative is written with "
                 "primes: x'");
  expect_refused("thetadot", seed_with("x: u1*sin(theta)", "x: u1*sin(theta) - thetadot"),
                 "bad.yaml:9:22: error: unknown symbol 'thetadot' in the dynamics; a time derivative is written with "
                 "primes: theta'");
}

// In a flow map {...} a comma ends the entry: an unquoted pow(t, 2) once came back as
// "unknown key '2)' in the design of 'x'".
TEST(Cli, RefusesAnExpressionCutAtACommaSayingToQuoteIt) {
  expect_refused("flowmap", seed_with("reference: sin(t)", "reference: pow(t, 2)"),
                 "bad.yaml:18:65: error: 'pow(t' is cut at a comma: inside a flow map {...} a comma ends the entry, "
                 "so an expression with a comma must be quoted: \"pow(t, 2)\"");
  expect_refused("flowlist", seed_with("z2: [z, theta]", "z2: [z, atan2(theta, 1)]"),
                 "bad.yaml:14:11: error: 'atan2(theta' is cut at a comma: inside a flow list [...] a comma ends the "
                 "entry, so an expression with a comma must be quoted: \"atan2(theta, 1)\"");
  const fs::path dir = fresh_directory("flowquoted");
  write_file(dir / "spec.yaml", seed_with("reference: sin(t)", "reference: \"pow(sin(t), 2)\""));
  EXPECT_EQ(run_hofa("check spec.yaml", dir).status, 0);
  fs::remove_all(dir);
}

TEST(Cli, RefusesASyntaxErrorAtItsColumn) {
  expect_refused("syntax", seed_with("x: u1*sin(theta)", "x: u1*sin(theta"),
                 "bad.yaml:9:18: error: expected ')' at end of expression");
  expect_refused("operator", seed_with("x: u1*sin(theta)", "x: u1*/sin(theta)"),
                 "bad.yaml:9:9: error: unexpected '/'");
}

TEST(Cli, RefusesDynamicsNotAffineInAnInput) {
  expect_refused("affine", seed_with("x: u1*sin(theta)", "x: u1^2*sin(theta)"),
                 "bad.yaml:9:6: error: the dynamics of 'x' are not affine in input 'u1'");
}

TEST(Cli, RefusesADerivativeBeyondTheState) {
  expect_refused("jet", seed_with("theta: u2", "theta: u2 + x''"),
                 "bad.yaml:11:15: error: 'x''' is not available in the dynamics (at most x')");
}

TEST(Cli, RefusesAWronglyTypedOrder) {
  expect_refused("order", seed_with("order: 2", "order: two"), "bad.yaml:4:8: error: order must be an integer, got 'two'");
  expect_refused("order0", seed_with("order: 2", "order: 0"), "bad.yaml:4:8: error: order must be between 1 and 4, got 0");
}

TEST(Cli, RefusesACoordinateWithoutDynamics) {
  expect_refused("nodyn", seed_with("  theta: u2\n", ""), "bad.yaml:5:21: error: coordinate 'theta' has no dynamics");
}

TEST(Cli, RefusesDynamicsForAnUnknownCoordinate) {
  expect_refused("unknowncoord", seed_with("  theta: u2\n", "  theta: u2\n  phi: u2\n"),
                 "bad.yaml:12:3: error: dynamics for unknown coordinate 'phi'");
}

TEST(Cli, RefusesADuplicateName) {
  expect_refused("duplicate", seed_with("inputs: [u1, u2]", "inputs: [u1, x]"),
                 "bad.yaml:6:14: error: duplicate name 'x'");
}

TEST(Cli, RefusesInvalidYaml) {
  expect_refused("yaml", seed_with("coordinates: [x, z, theta]", "coordinates: [x, z, theta"),
                 "bad.yaml:6:7: error: invalid YAML: end of sequence flow not found");
}

TEST(Cli, RefusesAnEmptyFile) { expect_refused("empty", "", "bad.yaml: error: empty spec"); }

TEST(Cli, RefusesBinaryInput) { expect_refused("binary", std::string("\x7f" "ELF\0\x01", 6), "bad.yaml: error: not a text file"); }

TEST(Cli, RefusesTheBlockFormViolatedByPvtolCoupling) {
  const std::string pvtol = seed_with("x: u1*sin(theta)", "x: -u1*sin(theta) + eps*u2*cos(theta)");
  expect_refused("pvtol", pvtol.substr(0, pvtol.find("parameters: {g: 9.8}")) + "parameters: {g: 9.8, eps: 0.1}" +
                              pvtol.substr(pvtol.find("parameters: {g: 9.8}") + 20),
                 "bad.yaml:9:6: error: (23) block form violated: z1 row 'x' is actuated by u_z2 input 'u2' through "
                 "cos(theta)*eps; no partition with this z1 gives a HOFA subsystem");
}

TEST(Cli, RefusesAnUnstableCharacteristicNamingTheRoot) {
  expect_refused("unstable", seed_with("s^2+16*s+64", "s^2-s+64"),
                 "bad.yaml:19:23: error: the characteristic polynomial of 'z' has the root 0.5+7.98436i with "
                 "non-negative real part; the closed loop would not be stable");
}

// Stability is decided exactly (Routh-Hurwitz on the rational coefficients), at any scale of
// the roots: a fixed tolerance once refused (s+1e8)^4 as "the root 0" and (s+1e-30)^4 as
// unstable. The message names the root of largest real part, found on the squarefree part.
TEST(Cli, JudgesStabilityAtEveryScaleOfTheRoots) {
  const std::string design = "(s+6)^4, transfer: 36/(s+6)^2";
  for (const char* stable : {"(s+1e8)^4", "(s+1e-30)^4", "(s+1e-100)*(s+1e100)^3", "-(s+6)^4"}) {
    const fs::path dir = fresh_directory("stable");
    write_file(dir / "spec.yaml", seed_with(design, stable));
    const hofa_test::Run run = run_hofa("check spec.yaml", dir);
    EXPECT_EQ(run.status, 0) << stable << ": " << run.err;
    fs::remove_all(dir);
  }
  const std::string unstable = "bad.yaml:18:23: error: the characteristic polynomial of 'x' has the root ";
  const std::string rest = " with non-negative real part; the closed loop would not be stable";
  expect_refused("tiny", seed_with(design, "(s-1e-30)*(s+1)^3"), unstable + "1e-30" + rest);
  expect_refused("zero", seed_with(design, "s*(s+1)^3"), unstable + "0" + rest);
  expect_refused("repeated", seed_with(design, "(s-1)^4"), unstable + "1" + rest);
  expect_refused("axis", seed_with(design, "(s^2+1)^2"), unstable + "0+1i" + rest);
  expect_refused("largest", seed_with(design, "s*(s-2)*(s+1)^2"), unstable + "2" + rest);
}

TEST(Cli, RefusesACharacteristicOfTheWrongDegree) {
  expect_refused("degree", seed_with("(s+6)^4", "(s+6)^3"),
                 "bad.yaml:18:23: error: the characteristic polynomial of 'x' has degree 3; expected 4 (2m for a z1 "
                 "output)");
}

TEST(Cli, RefusesATransferWhoseNumeratorIsNotAPolynomial) {
  expect_refused("transfer", seed_with("36/(s+6)^2", "36/(s+5)^2"),
                 "bad.yaml:18:42: error: the transfer of 'x' times its characteristic polynomial is not a polynomial "
                 "(n(s) = 36*(6 + s)^4/(5 + s)^2)");
}

TEST(Cli, RefusesAReferenceThatDependsOnTheState) {
  expect_refused("reference", seed_with("reference: sin(t)", "reference: sin(t)*x"),
                 "bad.yaml:18:72: error: unknown symbol 'x' in a reference (only t may appear)");
}

// A problem of the spec is reported once, at its line, before any partition is tried: without
// the `hofa:` section an unstable characteristic once came back as "no HOFA partition found".
TEST(Cli, ASpecProblemIsReportedBeforeThePartitionSearch) {
  std::string spec = seed_with("s^2+16*s+64", "s^2-s+64");
  spec.erase(spec.find("hofa:"), spec.find("control:") - spec.find("hofa:"));
  expect_refused("unstable_search", spec,
                 "bad.yaml:14:23: error: the characteristic polynomial of 'z' has the root 0.5+7.98436i with "
                 "non-negative real part; the closed loop would not be stable");
}

// Refusals of the method, each naming the condition, the entry and the expression.
TEST(Cli, RefusesAssumption2WhenZ1SeesADerivativeOfZ2) {
  expect_refused("assumption2", seed_with("x: u1*sin(theta)", "x: u1*sin(theta) + theta'/10"),
                 "bad.yaml:9:6: error: Assumption 2 violated: z1 row 'x' depends on theta' (a derivative of z2) "
                 "through theta'/10; (25) lets the z1 rows read z2 but none of its derivatives: the model fits "
                 "without this term, where it may be neglected");
}

// The full ball on a beam (ball r, beam theta, the beam's torque): the search's one candidate of
// the right form is refused by Assumption 2, naming the term that breaks it, the ball's
// centripetal 5/7 r theta'^2, out of its row; without that term (the approximate model of
// Hauser, Sastry and Kokotovic) it derives.
const std::string kBallOnBeam =
    "name: ball_on_beam\norder: 2\ncoordinates: [r, theta]\ninputs: [tau]\nparameters: {g: 9.8, m: 0.1, Jb: 0.5}\n"
    "manipulator:\n  mass_matrix: [[7/5*m, 0], [0, Jb + m*r^2]]\n"
    "  bias: [m*g*sin(theta) - m*r*theta'^2, m*g*r*cos(theta) + 2*m*r*r'*theta']\n  input_matrix: [[0], [1]]\n"
    "control:\n  r: {characteristic: (s+2)^4}\n";

TEST(Cli, RefusesTheFullBallOnABeamNamingTheTermThatBreaksAssumption2) {
  expect_refused("ball_on_beam", kBallOnBeam,
                 "bad.yaml:11:3: error: no HOFA partition found; tried 2:\n"
                 "  z1 = [r], uz2 = [tau]: Assumption 2 violated: z1 row 'r' depends on theta' (a derivative of z2) "
                 "through 5*theta'^2*r/7 (of -5*sin(theta)*g/7 + 5*theta'^2*r/7); (25) lets the z1 rows read z2 but "
                 "none of its derivatives: the model fits without this term, where it may be neglected\n"
                 "  z1 = [theta], uz2 = [tau]: (23) block form violated: z1 row 'theta' is actuated by u_z2 input "
                 "'tau' through m/(m^2*r^2 + Jb*m)");
  const fs::path dir = fresh_directory("ball_on_beam_approximate");
  std::string approximate = kBallOnBeam;
  approximate.erase(approximate.find(" - m*r*theta'^2"), std::string(" - m*r*theta'^2").size());
  write_file(dir / "approximate.yaml", approximate);
  const hofa_test::Run run = run_hofa("check approximate.yaml", dir);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("\npartition: z1 = [r], z2 = [theta], u_z1 = [], u_z2 = [tau]\n"), std::string::npos) << run.out;
  fs::remove_all(dir);
}

TEST(Cli, RefusesAnIdenticallySingularDecouplingBlock) {
  expect_refused("singular", seed_with("z: u1*cos(theta) - g", "z: -g + 0*u1"),
                 "bad.yaml:10:6: error: the decoupling block L of the leftover law (21), the gain of u_z1 [u1] on the "
                 "leftover rows [z], is identically singular");
}

// The cause is z's dynamics (a leftover row, whose law alpha reads theta'), so the refusal
// stands there; it once stood at x's row and read "so z1 does before z1^(2m)".
TEST(Cli, RefusesARelativeDegreeBelowTwoM) {
  expect_refused("degree2m", seed_with("z: u1*cos(theta) - g", "z: u1*cos(theta) - g + theta'"),
                 "bad.yaml:10:6: error: relative degree below 2m: the dynamics of 'z', a leftover row that u_z1 = "
                 "alpha controls, read theta', and u_z2 input 'u2' drives theta''; so alpha' = u1' depends on 'u2', "
                 "and x''' meets it before x'''' (z1^(2m)); choose a partition whose leftover rows do not read the "
                 "rates of the rows u_z2 drives");
}

// Why a model with 2r = n and no constant combination of the coordinates free of the inputs
// has no partition.
constexpr const char* kNoLinearZ1 =
    "(23) needs a constant combination c q of the coordinates free of the inputs (c B = 0) when every input is in "
    "u_z2 (2r = n), and this model has none: hofa's z = Q q is linear with constant Q (Sec. III), so an output "
    "nonlinear in q, such as an overhead crane's x + l sin(phi), cannot be its z1; the model is outside the method";

// The bicopter in its rotor forces, with a partition of input combinations: a refusal names
// them as the spec writes them, never as hofa's uz1 and uz2.
const std::string kBicopter =
    "name: bicopter\norder: 2\ncoordinates: [x, z, theta]\ninputs: [f1, f2]\n"
    "parameters: {g: 9.8, m: 1.5, L: 0.25, J: 0.02}\n"
    "dynamics:\n  x: -(f1 + f2)*sin(theta)/m\n  z: (f1 + f2)*cos(theta)/m - g\n  theta: L*(f2 - f1)/J\n"
    "hofa: {z1: [x], z2: [z, theta], uz1: [(f1 + f2)/m], uz2: [f2 - f1]}\n"
    "control:\n  x: {characteristic: (s+6)^4}\n  z: {characteristic: (s+8)^2}\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(Cli, ARefusalNamesTheInputCombinationsAsTheSpecWritesThem) {
  expect_refused("combinations_degree", replaced(kBicopter, "/m - g", "/m - g + theta'"),
                 "bad.yaml:8:6: error: relative degree below 2m: the dynamics of 'z', a leftover row that u_z1 = "
                 "alpha controls, read theta', and u_z2 input 'f2 - f1' drives theta''; so alpha' = ((f1 + f2)/m)' "
                 "depends on 'f2 - f1', and x''' meets it before x'''' (z1^(2m)); choose a partition whose leftover "
                 "rows do not read the rates of the rows u_z2 drives");
}

// r = n = 3 with B of rank 2: the refusal says so, and which combination no input drives, not
// the leftover law's "decoupling block L ... is identically singular".
TEST(Cli, RefusesAFullyActuatedModelWhoseBIsSingularNamingTheUndrivenCombination) {
  expect_refused("rank2",
                 "name: rank2\norder: 2\ncoordinates: [x, y, z]\ninputs: [u1, u2, u3]\n"
                 "dynamics:\n  x: u1 + u2\n  y: u2 + u3\n  z: u1 + 2*u2 + u3\n"
                 "control:\n  x: {characteristic: (s+2)^2}\n  y: {characteristic: (s+2)^2}\n"
                 "  z: {characteristic: (s+2)^2}\n",
                 "bad.yaml:8:6: error: fully actuated (r = n = 3) needs B invertible (Prop. 1), but it has rank 2: the "
                 "inputs drive z'' exactly as they drive x'' + y'' (z'' - (x'' + y'') is free of them); the model is "
                 "underactuated, with 2 independent input combinations: write it with 2 inputs, and hofa searches a "
                 "HOFA partition");
}

// A ball on a beam (in the manipulator form) beside a cart y, with u_z2 the cart's force:
// zeta G22 vanishes, and the refusal shows zeta simplified, -5/7 g cos(theta), where the
// manipulator form's M^-1 leaves it two fractions over m^2 r^2 + Jb m.
TEST(Cli, RefusesASingularZetaG22ShowingZetaSimplified) {
  expect_refused("zetaG22",
                 "name: ball_and_beam\norder: 2\ncoordinates: [r, theta, y]\ninputs: [tau, u]\n"
                 "parameters: {g: 9.8, m: 0.1, Jb: 0.5}\nmanipulator:\n"
                 "  mass_matrix: [[7/5*m, 0, 0], [0, Jb + m*r^2, 0], [0, 0, 1]]\n"
                 "  bias: [m*g*sin(theta), m*g*r*cos(theta), 0]\n  input_matrix: [[0, 0], [1, 0], [0, 1]]\n"
                 "hofa: {z1: [r], z2: [theta, y], uz1: [tau], uz2: [u]}\n"
                 "control:\n  r: {characteristic: (s+2)^4}\n  theta: {characteristic: (s+2)^2}\n",
                 "bad.yaml:7:3: error: the decoupling block zeta G22 of (33) is identically singular: zeta = "
                 "[[-5*cos(theta)*g/7, 0]] (the gain of z2^(m) in z1^(2m)), G22 = [[0], [1]] (the gain of u_z2 in "
                 "z2^(m)); choose u_z2 among the inputs that drive the z2 rows zeta sees");
}

// The cart-pole: every z1 row sees the only input, and the search says so for each candidate,
// and why no partition can exist: with 2r = n, (23) asks for a constant combination of the
// coordinates that no input drives.
TEST(Cli, RefusesTheCartPoleListingEveryPartitionTried) {
  const fs::path dir = fresh_directory("cartpole");
  write_file(dir / "cart_pole.yaml",
             "name: cart_pole\norder: 2\ncoordinates: [x, theta]\ninputs: [u]\nparameters: {g: 9.8}\n"
             "dynamics:\n  x: u\n  theta: g*sin(theta) - u*cos(theta)\ncontrol:\n  x: {characteristic: (s+2)^4}\n");
  const hofa_test::Run run = run_hofa("derive cart_pole.yaml -o out", dir);
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err,
            "cart_pole.yaml:10:3: error: no HOFA partition found; tried 2:\n"
            "  z1 = [x], uz2 = [u]: (23) block form violated: z1 row 'x' is actuated by u_z2 input 'u' through 1\n"
            "  z1 = [theta], uz2 = [u]: (23) block form violated: z1 row 'theta' is actuated by u_z2 input 'u' "
            "through -cos(theta)\n" + std::string(kNoLinearZ1) + "\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// The overhead crane (cart x, rope angle phi, the cart's force): refused, saying why.
TEST(Cli, RefusesTheCraneSayingItsOutputIsNotLinearInTheCoordinates) {
  expect_refused("crane",
                 "name: crane\norder: 2\ncoordinates: [x, phi]\ninputs: [u]\nparameters: {g: 9.8, l: 1}\n"
                 "dynamics:\n  x: u\n  phi: -(g*sin(phi) + u*cos(phi))/l\ncontrol:\n  x: {characteristic: (s+2)^4}\n",
                 "bad.yaml:10:3: error: no HOFA partition found; tried 2:\n"
                 "  z1 = [x], uz2 = [u]: (23) block form violated: z1 row 'x' is actuated by u_z2 input 'u' through 1\n"
                 "  z1 = [phi], uz2 = [u]: (23) block form violated: z1 row 'phi' is actuated by u_z2 input 'u' "
                 "through -cos(phi)/l\n" + std::string(kNoLinearZ1));
}

// The bicopter in rotor forces without hofa:: no single input is u_z2, and the search goes on
// among input combinations and derives (hofa check names them); a spec's partition whose u_z2
// the z1 rows see is told the directions that work.
TEST(Cli, TheSearchFindsAPartitionOfInputCombinationsWhereNoSingleInputFits) {
  std::string searched = kBicopter;
  searched.erase(searched.find("hofa:"), searched.find("control:") - searched.find("hofa:"));
  const fs::path dir = fresh_directory("combinations_search");
  write_file(dir / "spec.yaml", searched);
  const hofa_test::Run found = run_hofa("check spec.yaml", dir);
  EXPECT_EQ(found.status, 0) << found.err;
  EXPECT_NE(found.out.find("\npartition: z1 = [x], z2 = [z, theta], u_z1 = [uz1], u_z2 = [uz2]  (uz1 = f1 + f2, uz2 = -f1 + f2)\n"),
            std::string::npos) << found.out;
  fs::remove_all(dir);
  expect_refused("combinations_block", replaced(kBicopter, "uz1: [(f1 + f2)/m]", "uz1: [f1]"),
                 "bad.yaml:7:6: error: (23) block form violated: z1 row 'x' is actuated by u_z2 input 'f2 - f1' "
                 "through -sin(theta)/m; u_z2 must act along input directions that the z1 rows do not see, as with "
                 "uz1: [f1 + f2], uz2: [-f1 + f2]");
}

TEST(Cli, CheckSaysWhichMethodEachModelTakes) {
  const std::pair<const char*, const char*> expected[] = {
      {"planar_quadrotor", "modified HOFA (Sec. III, Assumption 2)"},
      {"quadrotor_6dof", "modified HOFA (Sec. III, Assumption 2)"},
      {"flexible_joint", "original HOFA (Sec. II-B, Assumption 1)"},
      {"two_link_arm", "fully actuated (Prop. 1)"},
  };
  for (const auto& [model, method] : expected) {
    const hofa_test::Run run = run_hofa(std::string("check models/") + model + ".yaml", kSource);
    EXPECT_EQ(run.status, 0) << run.err;
    EXPECT_NE(run.out.find(std::string("method: ") + method + "\n"), std::string::npos) << model << "\n" << run.out;
  }
}

// Derivation is byte-identical from process to process (GiNaC's term order is not).
TEST(Cli, DeriveIsByteIdenticalAcrossRuns) {
  const fs::path dir = fresh_directory("determinism");
  std::string first;
  for (int run = 0; run < 5; ++run) {
    ASSERT_EQ(run_hofa("derive '" + (kSource / "models/quadrotor_6dof.yaml").string() + "' -o out" +
                           std::to_string(run), dir).status, 0);
    const std::string text = slurp(dir / ("out" + std::to_string(run)) / "quadrotor_6dof/quadrotor_6dof.h");
    if (run == 0) first = text;
    EXPECT_EQ(text, first) << "run " << run;
  }
  fs::remove_all(dir);
}

TEST(Cli, PrintsItsVersion) {
  const hofa_test::Run run = run_hofa("--version", kSource);
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.out, std::string("hofa ") + HOFA_VERSION + "\n");
}

// The snippets of docs/cpp.md ("In a C++ project") and docs/c_target.md ("In a C flight
// controller") are the consumer projects the ctest builds.
TEST(Readme, UseInYourProjectShowsTheConsumerTestVerbatim) {
  const struct {
    const char* page;
    const char* file;
  } shown[] = {{"docs/cpp.md", "tests/consumer/CMakeLists.txt"},
               {"docs/cpp.md", "tests/consumer/main.cpp"},
               {"docs/c_target.md", "tests/consumer_c/CMakeLists.txt"},
               {"docs/c_target.md", "tests/consumer_c/main.c"}};
  for (const auto& s : shown) {
    ASSERT_FALSE(slurp(kSource / s.file).empty()) << s.file;
    EXPECT_NE(slurp(kSource / s.page).find(slurp(kSource / s.file)), std::string::npos)
        << s.file << " is not in " << s.page << " verbatim";
  }
}

// Order that carries no meaning changes nothing: dynamics entries, control entries and
// top-level keys permuted, comments and layout changed (the parameters' order is their layout).
TEST(Cli, DeriveIgnoresTheOrderOfKeysAndEntries) {
  const fs::path dir = fresh_directory("order");
  fs::create_directories(dir / "permuted");
  write_file(dir / "permuted" / "quadrotor_6dof.yaml", R"(# the same model, written in another order
observer: {disturbances: [psi, theta, phi, z, y, x], bandwidth: 30}
control:
  psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}
  z: {characteristic: (s+4)^2, reference: 0.3*sin(t)}
  y: {characteristic: (s+3)^4, reference: 1 - cos(0.5*t)}
  x: {characteristic: (s+3)^4, reference: sin(0.5*t)}
units: {psi: rad, theta: rad, phi: rad, z: m, y: m, x: m}
parameters: {m: 1.2, g: 9.81, kx: 0.1, ky: 0.1, kz: 0.15, Ix: 0.0213, Iy: 0.0213, Iz: 0.0412}
dynamics:
  psi: ((Ix - Iy)/Iz)*phi'*theta' + tau_psi/Iz
  theta: ((Iz - Ix)/Iy)*phi'*psi' + tau_theta/Iy
  phi: ((Iy - Iz)/Ix)*theta'*psi' + tau_phi/Ix
  z: -(kz/m)*z' + cos(phi)*cos(theta)*F/m - g
  y: -(ky/m)*y' + (cos(phi)*sin(theta)*sin(psi) - sin(phi)*cos(psi))*F/m
  x: -(kx/m)*x' + (cos(phi)*sin(theta)*cos(psi) + sin(phi)*sin(psi))*F/m
simulation: {duration: 10}
hofa:
  uz2: [tau_phi, tau_theta]
  uz1: [F, tau_psi]
  z2: [z, phi, theta, psi]
  z1: [x, y]
inputs: [F, tau_phi, tau_theta, tau_psi]
coordinates: [x, y, z, phi, theta, psi]
order: 2
name: quadrotor_6dof
)");
  ASSERT_EQ(run_hofa("derive permuted/quadrotor_6dof.yaml -o out_permuted", dir).status, 0);
  ASSERT_EQ(run_hofa("derive '" + (kSource / "models/quadrotor_6dof.yaml").string() + "' -o out_original", dir).status,
            0);
  for (const char* file : {"quadrotor_6dof.h", "quadrotor_6dof.md"}) {
    EXPECT_EQ(slurp(dir / "out_permuted/quadrotor_6dof" / file), slurp(dir / "out_original/quadrotor_6dof" / file))
        << file;
  }
  fs::remove_all(dir);
}

// The parameter arrays are in the order of the spec's `parameters:` map, in the C++ header and
// the C target alike; another order is another layout (and digest), with the same arithmetic.
TEST(Cli, ParametersKeepTheSpecsOrder) {
  const fs::path dir = fresh_directory("parameter_order");
  const std::string rotors = slurp(kSource / "models/planar_quadrotor_rotors.yaml");
  const std::string given = "parameters: {g: 9.8, m: 1.5, L: 0.25, J: 0.02}";
  ASSERT_NE(rotors.find(given), std::string::npos);
  std::string permuted = rotors;
  permuted.replace(permuted.find(given), given.size(), "parameters: {J: 0.02, m: 1.5, g: 9.8, L: 0.25}");
  fs::create_directories(dir / "given");
  fs::create_directories(dir / "permuted");
  write_file(dir / "given/planar_quadrotor_rotors.yaml", rotors);
  write_file(dir / "permuted/planar_quadrotor_rotors.yaml", permuted);
  for (const char* order : {"given", "permuted"}) {
    const std::string spec = std::string(order) + "/planar_quadrotor_rotors.yaml";
    ASSERT_EQ(run_hofa("derive " + spec + " -o " + order + "_cpp", dir).status, 0) << order;
    ASSERT_EQ(run_hofa("derive " + spec + " --target c -o " + order + "_c", dir).status, 0) << order;
  }
  const std::string cpp = slurp(dir / "given_cpp/planar_quadrotor_rotors/planar_quadrotor_rotors.h");
  const std::string c = slurp(dir / "given_c/planar_quadrotor_rotors/planar_quadrotor_rotors.h");
  EXPECT_NE(cpp.find("kParameterNames[] = {\"g\", \"m\", \"L\", \"J\"};"), std::string::npos);
  EXPECT_NE(cpp.find("kDefaultParameters[] = {9.8, 1.5, 0.25, 0.02};"), std::string::npos);
  EXPECT_NE(c.find("planar_quadrotor_rotors_parameter_names[4] = {\"g\", \"m\", \"L\", \"J\"};"), std::string::npos);
  EXPECT_NE(c.find("planar_quadrotor_rotors_default_parameters[4] = {9.8, 1.5, 0.25,\n    0.02};"), std::string::npos);
  const std::string other = slurp(dir / "permuted_cpp/planar_quadrotor_rotors/planar_quadrotor_rotors.h");
  EXPECT_NE(other.find("kDefaultParameters[] = {0.02, 1.5, 9.8, 0.25};"), std::string::npos);
  const auto digest = [](const std::string& header) { return header.substr(header.find("kSpecDigest"), 40); };
  EXPECT_NE(digest(other), digest(cpp));
  // The same operations, function by function: only the layout moved.
  const auto operations = [](const std::string& header) {
    std::string counts;
    for (std::size_t at = header.find("// operations: "); at != std::string::npos; at = header.find("// operations: ", at + 1)) {
      counts += header.substr(at, header.find('\n', at) - at) + "\n";
    }
    return counts;
  };
  EXPECT_EQ(operations(other), operations(cpp));
  fs::remove_all(dir);
}

// A failed derive leaves an existing output directory exactly as it was.
TEST(Cli, AFailedDeriveLeavesThePreviousOutputUntouched) {
  const fs::path dir = fresh_directory("atomic");
  ASSERT_EQ(run_hofa("derive '" + (kSource / "models/planar_quadrotor.yaml").string() + "' -o out", dir).status, 0);
  const std::string before = slurp(dir / "out/planar_quadrotor/planar_quadrotor.h");
  write_file(dir / "planar_quadrotor.yaml", seed_with("x: u1*sin(theta)", "x: u1*sin(theta"));
  EXPECT_EQ(run_hofa("derive planar_quadrotor.yaml -o out", dir).status, 1);
  EXPECT_EQ(slurp(dir / "out/planar_quadrotor/planar_quadrotor.h"), before);
  std::size_t entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "out")) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 2u);  // the header and the report, nothing staged left behind
  fs::remove_all(dir);
}

TEST(Cli, RefusesAMissingKey) {
  expect_refused("missingkey", seed_with("order: 2\n", ""), "bad.yaml:3:1: error: missing key 'order'");
}

TEST(Cli, RefusesAUserNameThatIsAFunction) {
  expect_refused("function", seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, sin: 1}"),
                 "bad.yaml:7:22: error: parameter 'sin' is the name of a function; choose another name");
}

// yaml-cpp would read the first of two values and PyYAML the last: neither is guessed.
// A user's name that a generated name can take is refused at its place (docs/spec.md "Names"):
// coordinates x and x_d1 both gave the local s_x_d1 (C and C++ that did not compile), a
// coordinate z1 beside the partition's combination z1 took its output's labels, an input jets
// shadowed the argument uz1_jets, and in C a model s with a coordinate guard made a local s_guard
// beside the call s_guard().
TEST(Cli, RefusesANameTheGeneratedCodeForms) {
  const std::string jet = "' holds '_d1', which the generated code writes for a derivative (x_d1 is x'); choose another name";
  expect_refused("jetname", seed_with("coordinates: [x, z, theta]", "coordinates: [x, x_d1, theta]"), "bad.yaml:5:18: error: coordinate 'x_d1" + jet);
  expect_refused("jetinside", seed_with("[u1, u2]", "[u1, u_d1x]"),
                 "bad.yaml:6:14: error: input 'u_d1x' holds '_d1', which the generated code writes for a derivative "
                 "(x_d1 is x'); choose another name");
  const std::string combination = "' is the name of a combination the partition forms (z1, z2, ... of coordinates, uz1, "
                                  "uz2, ... of inputs); choose another name";
  expect_refused("z1", seed_with("coordinates: [x, z, theta]", "coordinates: [x, z1, theta]"), "bad.yaml:5:18: error: coordinate 'z1" + combination);
  expect_refused("uz1", seed_with("[u1, u2]", "[uz1, u2]"), "bad.yaml:6:10: error: input 'uz1" + combination);
  expect_refused("jets", seed_with("[u1, u2]", "[jets, u2]"),
                 "bad.yaml:6:10: error: input 'jets' would name its local uz1_jets, the generated code's argument of "
                 "u_z1's jets; choose another name");
  expect_refused("stem", seed_with("name: planar_quadrotor", "name: s"),
                 "bad.yaml:3:7: error: the model name 's' is reserved (generated C names its functions s_<function> and "
                 "its locals s_<name>); choose another name");
  // The C header's index macros spell the names in capitals (STATE_X_D1 is x'), beside its sizes.
  expect_refused("jetcapitals", seed_with("coordinates: [x, z, theta]", "coordinates: [x, x_D1, theta]"),
                 "bad.yaml:5:18: error: coordinate 'x_D1" + std::string(jet).replace(jet.find("'_d1'"), 5, "'_D1'"));
  expect_refused("combinationcapitals", seed_with("coordinates: [x, z, theta]", "coordinates: [x, Z1, theta]"),
                 "bad.yaml:5:18: error: coordinate 'Z1" + combination);
  expect_refused("case", seed_with("coordinates: [x, z, theta]", "coordinates: [x, X, theta]"),
                 "bad.yaml:5:18: error: coordinate 'X' differs from 'x' only in case, and the C header's index macros "
                 "spell both X; choose another name");
  expect_refused("parametercase", seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, G: 6.67e-11}"),
                 "bad.yaml:7:22: error: parameter 'G' differs from 'g' only in case, and the C header's index macros "
                 "spell both G; choose another name");
  expect_refused("size", seed_with("coordinates: [x, z, theta]", "coordinates: [x, Size, theta]"),
                 "bad.yaml:5:18: error: coordinate 'Size' would make the C header's index macros <MODEL>_STATE_SIZE or "
                 "<MODEL>_REFERENCE_SIZE one of its sizes; choose another name");
  expect_refused("mapsize", seed_with("[u1, u2]", "[u1, map_size]"),
                 "bad.yaml:6:14: error: input 'map_size' would make the C header's index macro <MODEL>_INPUT_MAP_SIZE one "
                 "of its sizes; choose another name");
  // Names that only look alike stay allowed: z, z1x, uz, x_d, x_dx, d1.
  const fs::path dir = fresh_directory("alike");
  write_file(dir / "spec.yaml", seed_with("parameters: {g: 9.8}", "parameters: {g: 9.8, z1x: 1, uz: 2, x_d: 3, x_dx: 4, d1: 5}"));
  EXPECT_EQ(run_hofa("check spec.yaml", dir).status, 0);
  fs::remove_all(dir);
}

TEST(Cli, RefusesAKeyGivenTwice) {
  expect_refused("twicetop", seed_with("order: 2\n", "order: 2\norder: 3\n"),
                 "bad.yaml:5:1: error: key 'order' given twice (first at line 4, column 1)");
  expect_refused("twicenested", seed_with("x: u1*sin(theta)", "x: u1*sin(theta)\n  x: 0"),
                 "bad.yaml:10:3: error: key 'x' given twice (first at line 9, column 3)");
}

TEST(Cli, RefusesAnUnknownKeyAtTheTopLevel) {
  expect_refused("unknownkey", seed_with("order: 2\n", "order: 2\ncolour: 3\n"),
                 "bad.yaml:5:1: error: unknown key 'colour' at the top level");
  expect_refused("misspelled", seed_with("simulation:", "simulaton:"),
                 "bad.yaml:20:1: error: unknown key 'simulaton' at the top level; did you mean 'simulation'?");
  expect_refused("misspelleddesign", seed_with("reference: sin(t)", "refrence: sin(t)"),
                 "bad.yaml:18:54: error: unknown key 'refrence' in the design of 'x'; did you mean 'reference'?");
}

// hofa sim's --seed (of the noise) is a whole number below 2^64 in decimal, as hofa sweep's: one
// past the largest is refused, not saturated to it.
TEST(Cli, SimRefusesASeedThatIsNotAWholeNumberBelowTwoToThe64) {
  const fs::path dir = fresh_directory("sim_seed");
  for (const char* bad : {"18446744073709551616", "-1", "1.5", "1e3", "0x10"}) {
    const hofa_test::Run run = run_hofa("sim '" + (kSource / "models/planar_quadrotor.yaml").string() + "' --seed " + bad, dir);
    EXPECT_NE(run.status, 0) << bad;
    EXPECT_EQ(run.err, std::string("--seed: '") + bad + "' is not a whole number from 0 to 18446744073709551615\n" +
                           "Run with --help for more information.\n");
    EXPECT_EQ(run.out, "") << bad;
  }
  fs::remove_all(dir);
}

// A spec reads the same to every YAML reader (docs/spec.md "YAML"): yaml-cpp reads the first
// document only and YAML 1.2's scalars, PyYAML every document and YAML 1.1's. What they read
// differently is refused at its place.
TEST(Cli, RefusesWhatYamlReadersReadDifferently) {
  const std::string seed = slurp(kSource / "models/planar_quadrotor.yaml");
  expect_refused("second", seed + "---\nname: other\n",
                 "bad.yaml:33:1: error: a second YAML document ('---', or text after '...'); a spec is one document");
  expect_refused("afterend", seed + "...\nname: other\n",
                 "bad.yaml:34:1: error: a second YAML document ('---', or text after '...'); a spec is one document");
  expect_refused("octal", seed_with("g: 9.8", "g: 010"),
                 "bad.yaml:7:17: error: '010' is an octal number to YAML 1.1 readers such as PyYAML; write it without the "
                 "leading zero (YAML 1.2's decimal), or quote it");
  expect_refused("booleanvalue", seed_with("g: 9.8", "g: no"),
                 "bad.yaml:7:17: error: 'no' is a boolean to YAML 1.1 readers such as PyYAML; quote it (\"no\") to mean "
                 "the text");
  expect_refused("booleankey", seed_with("order: 2\n", "order: 2\non: 1\n"),
                 "bad.yaml:5:1: error: 'on' is a boolean to YAML 1.1 readers such as PyYAML; quote it (\"on\") to mean "
                 "the text");
  expect_refused("tag", seed_with("g: 9.8", "g: !!int 010"),
                 "bad.yaml:7:17: error: a YAML tag (tag:yaml.org,2002:int): a spec writes its values untagged");
  expect_refused("merge", seed_with("g: 9.8}", "g: 9.8, <<: {L: 1}}"),
                 "bad.yaml:7:22: error: '<<' is a merge key to YAML 1.1 readers such as PyYAML; write the entries out");
}

// Billion laughs: ten levels of anchors, each a list of ten aliases of the one before, stand
// for 10^10 nodes in 570 bytes; the duplicate-key walk once visited them all. No anchor is read.
TEST(Cli, RefusesAYamlAliasBomb) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level) {
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(level - 1);
    bomb += "]\n";
  }
  expect_refused("bomb", bomb + slurp(kSource / "models/planar_quadrotor.yaml"),
                 "bad.yaml:1:5: error: a YAML anchor (&a0): a spec writes each value out where it is used");
  expect_refused("anchor", seed_with("parameters: {g: 9.8}", "parameters: &p {g: 9.8}"),
                 "bad.yaml:7:13: error: a YAML anchor (&p): a spec writes each value out where it is used");
}
