// The margins of the sampled loop (hofa/numerics/loop_margins.h, docs/design.md §2): the
// continuous loop's against the documented figures; the sampled loop's delay margin against the
// onset of instability of the same linear loop simulated on its own (RK4 through each hold, the
// delayed input switching inside it); against the onset of the nonlinear loop that `hofa sim
// --delay` flies; and what `hofa check --rate` prints and writes, its refusals word for word.
#include <gtest/gtest.h>

#include <hofa/loop_margins.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <complex>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "test_util.h"

namespace fs = std::filesystem;
using hofa_test::printed_like;
using hofa_test::run_hofa;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

// A JSON value, read strictly enough for what hofa writes (objects, arrays, numbers, strings
// without escapes but \" and \\, true, false, null); a malformed text fails the test.
struct Json {
  enum Kind { null, boolean, number, string, array, object } kind = null;
  double value = 0;
  std::string text;
  std::vector<Json> items;
  std::map<std::string, Json> fields;
  const Json& operator[](const std::string& key) const {
    static const Json missing;
    const auto found = fields.find(key);
    EXPECT_TRUE(kind == object && found != fields.end()) << "no field " << key;
    return found == fields.end() ? missing : found->second;
  }
};

class JsonReader {
 public:
  explicit JsonReader(const std::string& text) : text_(text) {}
  Json document() {
    Json value = read();
    space();
    if (at_ != text_.size()) fail("text after the document");
    return value;
  }
  bool failed = false;

 private:
  void fail(const std::string& what) {
    if (!failed) ADD_FAILURE() << "JSON: " << what << " at " << at_ << " of\n" << text_;
    failed = true;
    at_ = text_.size();
  }
  void space() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
  }
  bool eat(char c) {
    space();
    if (at_ < text_.size() && text_[at_] == c) return ++at_, true;
    return false;
  }
  std::string quoted() {
    std::string s;
    if (!eat('"')) return fail("a string"), s;
    while (at_ < text_.size() && text_[at_] != '"') {
      if (text_[at_] == '\\') ++at_;
      if (at_ < text_.size()) s += text_[at_++];
    }
    if (!eat('"')) fail("the end of a string");
    return s;
  }
  Json read() {
    Json v;
    space();
    if (at_ >= text_.size()) return fail("a value"), v;
    const char c = text_[at_];
    if (c == '{') {
      ++at_;
      v.kind = Json::object;
      if (eat('}')) return v;
      do {
        const std::string key = quoted();
        if (!eat(':')) return fail("':'"), v;
        if (!v.fields.emplace(key, read()).second) fail("the key " + key + " twice");
      } while (eat(','));
      if (!eat('}')) fail("'}'");
    } else if (c == '[') {
      ++at_;
      v.kind = Json::array;
      if (eat(']')) return v;
      do v.items.push_back(read());
      while (eat(','));
      if (!eat(']')) fail("']'");
    } else if (c == '"') {
      v.kind = Json::string, v.text = quoted();
    } else if (text_.compare(at_, 4, "true") == 0 || text_.compare(at_, 5, "false") == 0) {
      v.kind = Json::boolean, v.value = c == 't';
      at_ += c == 't' ? 4 : 5;
    } else if (text_.compare(at_, 4, "null") == 0) {
      at_ += 4;
    } else {
      std::size_t used = 0;
      try {
        v.value = std::stod(text_.substr(at_), &used);
      } catch (const std::exception&) {
        return fail("a number"), v;
      }
      v.kind = Json::number, at_ += used;
    }
    return v;
  }
  const std::string& text_;
  std::size_t at_ = 0;
};

Json parsed(const std::string& text) {
  JsonReader reader(text);
  return reader.document();
}

// --- the continuous loop

// (s + p)^d less s^d: a_0 .. a_{d-1}.
std::vector<double> binomial(double p, int d) {
  std::vector<double> a(static_cast<std::size_t>(d));
  double c = 1;
  for (int k = 0; k <= d; ++k) {  // c = C(d, k)
    if (k < d) a[static_cast<std::size_t>(k)] = c * std::pow(p, d - k);
    c = c * (d - k) / (k + 1);
  }
  return a;
}

TEST(Margins, ContinuousBinomialLoopsOfDegreeFour) {
  const hofa::ContinuousMargins fast = hofa::continuous_margins(binomial(8, 4));
  const hofa::ContinuousMargins slow = hofa::continuous_margins(binomial(3, 4));
  EXPECT_EQ(printed_like(fast.delay_s * 1e3, "37"), "37");
  EXPECT_EQ(printed_like(slow.delay_s * 1e3, "99"), "99");
  EXPECT_EQ(printed_like(slow.phase_margin_deg, "68.6"), "68.6");
  // At the margin the delayed characteristic s^4 + K(s) e^(-s tau) has the root j w_c.
  for (const auto& [a, m] : {std::make_pair(binomial(8, 4), fast), std::make_pair(binomial(3, 4), slow)}) {
    const std::complex<double> s(0, m.crossover);
    std::complex<double> K = 0, power = 1;
    for (const double c : a) K += c * power, power *= s;
    EXPECT_LT(std::abs(power + K * std::exp(-s * m.delay_s)), 1e-9 * std::abs(power));
  }
}

// --- the sampled linear loop, simulated

// y^(d) = v under zero-order hold at period h, v_k = -a x_k applied tau later: from y = 1 at rest,
// each hold integrated by RK4 in `substeps` steps on each side of the instant where the delayed
// input switches. Whether the response grows: the largest |y| over the last quarter of `samples`
// against the largest over the second quarter.
bool linear_loop_grows(const std::vector<double>& a, double h, double tau, long samples, bool integral = false) {
  using State = std::array<double, 8>;  // a model's degrees are at most 8 here
  // With integral action a_0 weighs xi, the trapezoidal integral of y over the samples, and the
  // chain has one integrator less (hofa/law/error_integrals.h).
  const int d = static_cast<int>(a.size()) - (integral ? 1 : 0), substeps = 2, shift = integral ? 1 : 0;
  double xi = 0, y_before = 0;
  EXPECT_LE(d, 8);
  const long D = static_cast<long>(std::floor(tau / h));
  const double theta = tau - static_cast<double>(D) * h;
  State x{};
  x[0] = 1;
  std::vector<double> inputs;  // inputs[k] = v_k
  const auto v_at = [&](long k) { return k < 0 ? 0.0 : inputs[static_cast<std::size_t>(k)]; };
  const auto integrate = [&](double span, double v) {
    const double dt = span / substeps;
    const auto f = [&](const State& s, double c, const State& k) {  // dy/dt at s + c k
      State ds{};
      for (int i = 0; i + 1 < d; ++i) ds[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i) + 1] + c * k[static_cast<std::size_t>(i) + 1];
      ds[static_cast<std::size_t>(d) - 1] = v;
      return ds;
    };
    for (int i = 0; i < substeps && span > 0; ++i) {
      const State k1 = f(x, 0, x), k2 = f(x, dt / 2, k1), k3 = f(x, dt / 2, k2), k4 = f(x, dt, k3);
      for (std::size_t j = 0; j < x.size(); ++j) x[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
  };
  double second = 0, last = 0;
  for (long k = 0; k < samples; ++k) {
    double v = 0;
    for (int i = 0; i < d; ++i) v -= a[static_cast<std::size_t>(i + shift)] * x[static_cast<std::size_t>(i)];
    if (integral) {
      if (k > 0) xi += (y_before + x[0]) * (0.5 * h);
      y_before = x[0];
      v -= a[0] * xi;
    }
    inputs.push_back(v);
    integrate(theta, v_at(k - D - 1));  // [t_k, t_k + theta): the input of t_(k-D-1)
    integrate(h - theta, v_at(k - D));  // [t_k + theta, t_(k+1)): that of t_(k-D)
    if (!std::isfinite(x[0])) return true;
    if (4 * k >= samples && 2 * k < samples) second = std::max(second, std::abs(x[0]));
    if (4 * k >= 3 * samples) last = std::max(last, std::abs(x[0]));
  }
  return last > second;
}

// The smallest delay at which the simulated loop grows, bisected to 1e-4 relative.
double simulated_onset(const std::vector<double>& a, double h, double predicted, bool integral = false) {
  const long samples = std::lround(400 * predicted / h);  // ~ 60 periods of the crossover
  double stable = predicted / 2, growing = 2 * predicted;
  EXPECT_FALSE(linear_loop_grows(a, h, stable, samples, integral));
  EXPECT_TRUE(linear_loop_grows(a, h, growing, samples, integral));
  while (growing - stable > 1e-4 * growing) {
    const double middle = (stable + growing) / 2;
    (linear_loop_grows(a, h, middle, samples, integral) ? growing : stable) = middle;
  }
  return (stable + growing) / 2;
}

class Check : public ::testing::Test {
 protected:
  void SetUp() override { dir = hofa_test::fresh_directory("margins"); }
  void TearDown() override { fs::remove_all(dir); }
  hofa_test::Run hofa(const std::string& arguments) {
    return run_hofa(arguments, dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'");
  }
  // `hofa check SPEC --rate 1000 --json -`, read.
  Json margins_of(const fs::path& spec) {
    const hofa_test::Run run = hofa("check '" + spec.string() + "' --rate 1000 --json -");
    EXPECT_EQ(run.status, 0) << run.err;
    return parsed(run.out);
  }
  fs::path dir;
};

const char* const kModels[] = {"planar_quadrotor.yaml", "planar_quadrotor_aggressive.yaml", "bicopter_mission.yaml",
                                "planar_quadrotor_integral.yaml"};

TEST_F(Check, SampledDelayMarginIsTheSimulatedLinearLoopsOnset) {
  for (const char* model : kModels) {
    const Json margins = margins_of(kSource / "models" / model)["margins"];
    ASSERT_EQ(margins.kind, Json::object) << model;
    EXPECT_EQ(margins.fields.size(), 2u) << model;
    for (const auto& [output, m] : margins.fields) {
      std::vector<double> a;
      for (const Json& c : m["characteristic"].items) a.push_back(c.value);
      const bool integral = m.fields.count("integral") > 0;  // integral action: the controller's integrator in the loop
      const double predicted = m["delay_s"].value, onset = simulated_onset(a, 1e-3, predicted, integral);
      EXPECT_NEAR(onset / predicted, 1, 0.01) << model << " " << output << ": predicted " << predicted << " s, simulated "
                                              << onset << " s";
      char figures[96];
      std::snprintf(figures, sizeof figures, "predicted %.6f s, simulated %.6f s", predicted, onset);
      RecordProperty(std::string(model) + "." + output, figures);
    }
  }
}

}  // namespace

// --- the nonlinear loop, flown

// The smallest whole number of samples of delay at which the nonlinear loop, flown by `hofa sim
// MODEL --delay D/1000` (the spec's duration at 1 kHz), blows up: the run diverges (exit 2), or
// the steady RMS error e_D of `output` (the loop of the smallest margin) passes ten times what the
// delay alone explains in a stable loop, 10 (e_0 + D (e_1 - e_0)): to first order the tracking
// error grows with the delay in proportion. Bisected over whole samples from `stable` (where it
// must not blow up) to `unstable` (where it must).
class NonlinearOnset : public Check {
 protected:
  // -1 where the run diverged, else the steady RMS error of `output`.
  double steady_error(const std::string& spec, const std::string& output, long samples) {
    char delay[32];
    std::snprintf(delay, sizeof delay, "%.3f", static_cast<double>(samples) / 1000);
    const hofa_test::Run run = hofa("sim '" + spec + "' --delay " + delay + " --json -");
    EXPECT_TRUE(run.status == 0 || run.status == 2) << run.err;
    if (run.status == 2) return -1;
    return parsed(run.out)["outputs"][output]["steady_rms_error"].value;
  }
  long onset(const fs::path& path, std::string& output, double& predicted) {
    const std::string spec = path.string();
    predicted = std::numeric_limits<double>::infinity();
    const Json margins = margins_of(path)["margins"];
    for (const auto& [name, m] : margins.fields) {
      if (m["delay_s"].value < predicted) predicted = m["delay_s"].value, output = name;
    }
    const double e0 = steady_error(spec, output, 0), e1 = steady_error(spec, output, 1);
    const auto blows_up = [&](long samples) {
      const double e = steady_error(spec, output, samples);
      return e < 0 || e > 10 * (e0 + static_cast<double>(samples) * (e1 - e0));
    };
    long stable = std::lround(500 * predicted), unstable = std::lround(1500 * predicted);
    EXPECT_FALSE(blows_up(stable)) << spec << " at " << stable << " samples";
    EXPECT_TRUE(blows_up(unstable)) << spec << " at " << unstable << " samples";
    while (unstable - stable > 1) {
      const long middle = (stable + unstable) / 2;
      (blows_up(middle) ? unstable : stable) = middle;
    }
    return unstable;
  }
  void expect_onset_near_the_margin(const fs::path& spec) {
    const std::string model = spec.filename().string();
    std::string output;
    double predicted = 0;
    const long samples = onset(spec, output, predicted);
    const double flown = static_cast<double>(samples) / 1000;
    EXPECT_NEAR(flown / predicted, 1, 0.2) << model << ": " << output << "'s sampled loop's margin " << predicted
                                           << " s, the nonlinear loop's onset " << flown << " s";
    RecordProperty(model, output + ": predicted " + hofa_test::figure(predicted) + " s, flown " + hofa_test::figure(flown) + " s");
  }
};

TEST_F(NonlinearOnset, SeedNearTheSampledLoopsMargin) { expect_onset_near_the_margin(kSource / "models/planar_quadrotor.yaml"); }
TEST_F(NonlinearOnset, BicopterMissionNearTheSampledLoopsMargin) {
  expect_onset_near_the_margin(kSource / "models/bicopter_mission.yaml");
}
TEST_F(NonlinearOnset, IntegralActionNearTheSampledLoopsMargin) {
  expect_onset_near_the_margin(kSource / "models/planar_quadrotor_integral.yaml");
}
// A margin is the loop's about its reference: the aggressive seed flown from a start on its
// reference, x = 2 sin(2t) giving x' = 4 and x'' = 0 (theta = 0), and x''' = u1 theta' = -16
// with u1 = g + z'' = g + 8 r_z'(0) = g + 8 (z's loop 8/(s+8) at rest under r_z = 0.5 sin(2t),
// its zero-state response: z = z' = 0).
TEST_F(NonlinearOnset, TheAggressiveSeedOnItsReferenceNearTheSampledLoopsMargin) {
  std::string text = hofa_test::slurp(kSource / "models/planar_quadrotor_aggressive.yaml");
  const std::string start = "initial: {x: 0, \"x'\": 0}";
  ASSERT_NE(text.find(start), std::string::npos);
  char on_reference[96];
  std::snprintf(on_reference, sizeof on_reference, "initial: {x: 0, \"x'\": 4, \"theta'\": %.17g}", -16 / (9.8 + 8));
  text.replace(text.find(start), start.size(), on_reference);
  hofa_test::write_file(dir / "planar_quadrotor_aggressive_on_reference.yaml", text);
  expect_onset_near_the_margin(dir / "planar_quadrotor_aggressive_on_reference.yaml");
}
// From the spec's start, 4 m/s and 16 m/s^3 off its reference (its attitude rates past 50 rad/s
// in the first half second), it diverges from 37 samples (0.037 s), 24% short of x's sampled
// margin of 0.049 s, where the loop flown from its reference is stable: the start's transient
// leaves the delayed loop's region of attraction, which no margin of a linear loop bounds
// (docs/usage.md says so). Held here: it diverges before the margin, by more than 10%.
TEST_F(NonlinearOnset, TheAggressiveSeedFromItsSpecsStartDivergesBeforeTheMargin) {
  std::string output;
  double predicted = 0;
  const double flown = static_cast<double>(onset(kSource / "models/planar_quadrotor_aggressive.yaml", output, predicted)) / 1000;
  EXPECT_LT(flown, 0.9 * predicted) << output << ": predicted " << predicted << " s, flown " << flown << " s";
  EXPECT_GT(flown, 0.5 * predicted) << output << ": predicted " << predicted << " s, flown " << flown << " s";
}

// --- hofa check --rate

std::string seed() { return (kSource / "models/planar_quadrotor.yaml").string(); }

TEST_F(Check, RatePrintsEachLoopsMarginsAfterTheSummary) {
  hofa_test::Run plain = hofa("check '" + seed() + "'"), sampled = hofa("check '" + seed() + "' --rate 1000");
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(sampled.status, 0) << sampled.err;
  const auto without_budget = [](std::string text) {  // the derivation's time, which varies
    const std::size_t at = text.find("\nbudget: ");
    if (at != std::string::npos) text.erase(at + 9, text.find('\n', at + 1) - at - 9);
    return text;
  };
  plain.out = without_budget(plain.out);
  sampled.out = without_budget(sampled.out);
  EXPECT_EQ(plain.out.find("margins"), std::string::npos);  // without --rate, what it printed before
  ASSERT_EQ(sampled.out.compare(0, plain.out.size(), plain.out), 0) << sampled.out;
  const std::string block =
      "margins at 1000 Hz:\n"
      "  x  delay 0.049 s (48 samples), gain 0.201 .. 83.3, continuous: delay 0.0495 s, phase margin 68.6 deg\n"
      "  z  delay 0.0804 s (80 samples), gain 0 .. 125, continuous: delay 0.0809 s, phase margin 76.3 deg\n";
  EXPECT_EQ(sampled.out.substr(plain.out.size()), block);
  EXPECT_NE(hofa_test::slurp(kSource / "docs/usage.md").find(block), std::string::npos) << "docs/usage.md's example";
  const hofa_test::Run slow = hofa("check '" + seed() + "' --rate 10");
  ASSERT_EQ(slow.status, 0) << slow.err;
  EXPECT_NE(slow.out.find("\n  x  unstable at this rate, continuous: delay 0.0495 s, phase margin 68.6 deg\n"), std::string::npos)
      << slow.out;
}

TEST_F(Check, JsonWritesTheMarginsUnderTheirNames) {
  const hofa_test::Run run = hofa("check '" + seed() + "' --rate 1000 --json -");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("margins at 1000 Hz:\n  x  delay 0.049 s"), std::string::npos) << run.err;  // the rest to stderr
  const Json document = parsed(run.out);
  EXPECT_EQ(document["model"].text, "planar_quadrotor");
  EXPECT_EQ(document["rate"].value, 1000);
  const Json& margins = document["margins"];
  ASSERT_EQ(margins.fields.size(), 2u);
  for (const char* output : {"x", "z"}) {
    const Json& m = margins[output];
    for (const char* key : {"delay_s", "delay_samples", "gain_lower", "gain_upper", "continuous_delay_s", "phase_margin_deg"}) {
      EXPECT_EQ(m[key].kind, Json::number) << output << "." << key;
    }
    const double delay = m["delay_s"].value, samples = m["delay_samples"].value;
    EXPECT_EQ(samples, std::ceil(delay * 1000) - 1) << output;  // the last whole sample before it
    EXPECT_LT(delay, m["continuous_delay_s"].value) << output;  // the hold's half sample, about
    EXPECT_NEAR(m["continuous_delay_s"].value - delay, 0.5e-3, 0.01e-3) << output;
    EXPECT_LT(m["gain_lower"].value, 1) << output;
    EXPECT_GT(m["gain_upper"].value, 1) << output;
    EXPECT_TRUE(m["stable"].value) << output;
  }
  // The seed's x loop, (s+6)^4: the figures the table rounds.
  EXPECT_EQ(printed_like(margins["x"]["delay_s"].value, "0.04897"), "0.04897");
  EXPECT_EQ(margins["x"]["delay_samples"].value, 48);
  EXPECT_EQ(printed_like(margins["x"]["gain_lower"].value, "0.2006"), "0.2006");
  EXPECT_EQ(printed_like(margins["x"]["gain_upper"].value, "83.33"), "83.33");
  EXPECT_EQ(margins["z"]["gain_lower"].value, 0);  // degree 2: stable at any smaller gain
  // Into a file: the same document, the table on stdout.
  const hofa_test::Run to_file = hofa("check '" + seed() + "' --rate 1000 --json margins.json");
  ASSERT_EQ(to_file.status, 0) << to_file.err;
  EXPECT_EQ(hofa_test::slurp(dir / "margins.json"), run.out);
  EXPECT_NE(to_file.out.find("margins at 1000 Hz:"), std::string::npos);
  // A loop unstable at the rate: null margins.
  const Json slow = parsed(hofa("check '" + seed() + "' --rate 10 --json -").out)["margins"]["x"];
  EXPECT_FALSE(slow["stable"].value);
  for (const char* key : {"delay_s", "delay_samples", "gain_lower", "gain_upper"}) EXPECT_EQ(slow[key].kind, Json::null) << key;
}

TEST_F(Check, RefusesWordForWord) {
  for (const char* rate : {"0", "-5", "nan", "inf"}) {
    const hofa_test::Run run = hofa("check '" + seed() + "' --rate " + rate);
    EXPECT_EQ(run.status, 1) << rate;
    EXPECT_EQ(run.err, std::string("error: --rate must be a positive finite number, got ") + rate + "\n");
    EXPECT_EQ(run.out, "");
  }
  const hofa_test::Run json = hofa("check '" + seed() + "' --json -");
  EXPECT_EQ(json.status, 1);
  EXPECT_EQ(json.err, "error: hofa check: --json needs --rate (what it writes is the margins of the sampled loops)\n");
  EXPECT_EQ(json.out, "");
  const hofa_test::Run mujoco = hofa("check '" + seed() + "' --rate 1000 --plant mujoco");
  EXPECT_EQ(mujoco.status, 1);
  EXPECT_EQ(mujoco.err, "error: hofa check: --rate does not go with --plant mujoco (the margins are the assigned loops')\n");
  // Never onto an input.
  const std::string before = hofa_test::slurp(seed());
  const hofa_test::Run onto = hofa("check '" + seed() + "' --rate 1000 --json '" + seed() + "'");
  EXPECT_EQ(onto.status, 1);
  EXPECT_EQ(onto.err, seed() + ": error: --json names the spec, an input of the command\n");
  EXPECT_EQ(hofa_test::slurp(seed()), before);
  // A margin of more samples than the eigenvalues are computed for, before a word is printed.
  const hofa_test::Run fast = hofa("check '" + (kSource / "models/bicopter_mission.yaml").string() + "' --rate 10000");
  EXPECT_EQ(fast.status, 1);
  EXPECT_EQ(fast.err,
            "error: the sampled loop's delay margin passes 1000 samples of 0.0001 s, more than hofa computes: a lower "
            "rate gives it\n");
  EXPECT_EQ(fast.out, "");
}
