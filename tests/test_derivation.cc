// The derivation itself, symbolically: the Leibniz expansion against direct
// differentiation, psi and zeta in closed form, the closed-loop design, the exact law's
// structure. Known answers (exam) and consistency checks (check), in GiNaC's sense.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "codegen/law_interface.h"
#include "codegen/wrap_lines.h"
#include "symbolic/code_block.h"
#include "symbolic/multiple_angles.h"
#include "pipeline/pipeline.h"
#include "pipeline_util.h"

namespace {

std::string seed_path() { return std::string(HOFA_SOURCE_DIR) + "/models/planar_quadrotor.yaml"; }

GiNaC::ex jet(const hofa::Model& model, const std::string& name, int k) {
  for (int i = 0; i < model.n(); ++i)
    if (model.coordinate_names[i] == name) return model.q[i][k];
  for (int j = 0; j < model.r(); ++j)
    if (model.input_names[j] == name) return model.u[j][k];
  ADD_FAILURE() << "no jet " << name;
  return 0;
}

class Seed : public ::testing::Test {
 protected:
  hofa::Pipeline pipeline{seed_path()};
  const hofa::Model& model = pipeline.model;
  const hofa::Derivation& d = pipeline.derivation;
  GiNaC::ex q(const std::string& name, int k = 0) { return jet(model, name, k); }
};

}  // namespace

TEST_F(Seed, TakesTheModifiedHofaPath) {
  EXPECT_EQ(d.method, hofa::Method::kModifiedHofa);
  EXPECT_EQ(d.partition.z1_count, 1);
  EXPECT_EQ(d.partition.uz1_count, 1);
  EXPECT_EQ(d.output_rows, (std::vector<int>{0, 1}));  // x (z1), then z (leftover y2)
}

// (26): the Leibniz expansion equals D^m applied to z1^(m) = f1 + G1 u_z1 directly.
TEST_F(Seed, LeibnizExpansionEqualsDirectDifferentiation) {
  const hofa::TotalDerivative D = model.free_derivative();
  const GiNaC::ex z1_m = d.Fz[0] + d.Gz[0][0] * q("u1");
  const GiNaC::ex direct = D.power(z1_m, model.order);
  EXPECT_TRUE((d.leibniz[0] - direct).expand().is_zero()) << d.leibniz[0] << " vs " << direct;
}

// eq. (38): psi = u1'' sin th + 2 u1' th' cos th - th'^2 u1 sin th, zeta = [0, u1 cos th].
TEST_F(Seed, PsiAndZetaAreEquation38) {
  const GiNaC::ex th = q("theta"), dth = q("theta", 1);
  const GiNaC::ex u1 = q("u1"), du1 = q("u1", 1), ddu1 = q("u1", 2);
  const GiNaC::ex psi = ddu1 * sin(th) + 2 * du1 * dth * cos(th) - pow(dth, 2) * u1 * sin(th);
  EXPECT_TRUE((d.psi[0] - psi).expand().is_zero()) << d.psi[0];
  EXPECT_TRUE(d.zeta[0][0].is_zero());
  EXPECT_TRUE((d.zeta[0][1] - u1 * cos(th)).expand().is_zero()) << d.zeta[0][1];
}

// psi + zeta z2^(m) with the model substituted equals z1^(2m) differentiated on the model.
TEST_F(Seed, PaperFormEqualsFourthDerivativeAlongTheModel) {
  const GiNaC::ex th = q("theta"), dth = q("theta", 1), u1 = q("u1"), u2 = q("u2");
  // x'''' with th'' = u2 and z'' = u1 cos th - g, by hand
  const GiNaC::ex x4 = q("u1", 2) * sin(th) + 2 * q("u1", 1) * dth * cos(th) - pow(dth, 2) * u1 * sin(th) +
                       u2 * u1 * cos(th);
  const GiNaC::ex paper = d.psi[0] + d.paper_gain[0][0] * u2 +
                          d.zeta[0][0] * (d.Fz[1] + d.Gz[1][0] * u1) + d.zeta[0][1] * (d.Fz[2] + d.Gz[2][0] * u1);
  EXPECT_TRUE((paper - x4).expand().is_zero()) << paper;
}

// The design of eq. (43): (s+6)^4 with 36/(s+6)^2, and s^2+16s+64 with 8/(s+8).
TEST_F(Seed, DesignIsEquation43) {
  ASSERT_EQ(d.loops.size(), 2u);
  const auto& x = d.loops[0];
  const auto& z = d.loops[1];
  EXPECT_EQ(x.characteristic, (std::vector<GiNaC::numeric>{1296, 864, 216, 24}));
  EXPECT_EQ(x.numerator, (std::vector<GiNaC::numeric>{1296, 432, 36}));  // v1 = 36 r'' + 432 r' + 1296 r
  EXPECT_EQ(z.characteristic, (std::vector<GiNaC::numeric>{64, 16}));
  EXPECT_EQ(z.numerator, (std::vector<GiNaC::numeric>{64, 8}));  // v2 = 8 r' + 64 r
}

// The exact law's gain: Gamma = u1 / cos th with u1 = alpha, i.e. alpha / cos th.
TEST_F(Seed, ExactGainIsAlphaOverCosTheta) {
  ASSERT_EQ(d.singularities.size(), 2u);
  const hofa::Singularity& det_L = d.singularities[0];
  EXPECT_TRUE((det_L.measure - cos(q("theta"))).expand().is_zero());
  // alpha = inv_det_L * w; Gamma * cos(theta) * inv_det_L^-1 ... compare numerically exact:
  // substitute inv_det_L = 1/cos(theta) and check Gamma - alpha/cos(theta) normalizes to 0.
  GiNaC::exmap inverse{{det_L.inverse, 1 / cos(q("theta"))}};
  const GiNaC::ex alpha = d.alpha[0].subs(inverse);
  const GiNaC::ex gamma = d.in_state(d.Gamma[0][0]).subs(inverse);
  const GiNaC::ex difference =
      (gamma - alpha / cos(q("theta"))).expand().subs(pow(sin(q("theta")), 2) == 1 - pow(cos(q("theta")), 2));
  EXPECT_TRUE(GiNaC::normal(difference.expand()).is_zero()) << GiNaC::normal(difference.expand());
  // And it is emitted in that form: u1 (sin^2/cos + cos) reduced by sin^2 + cos^2 = 1 to
  // inv_det_L * u1, the u1 of the law's own intermediate.
  EXPECT_TRUE((d.Gamma[0][0] - det_L.inverse * d.alpha_jets[0][0]).expand().is_zero()) << d.Gamma[0][0];
}

TEST_F(Seed, RelativeDegreeIsTwoM) {
  // No closed-loop output jet z1^(k), k < 2m, sees u2.
  for (const auto& jet : d.output_jets[0]) EXPECT_FALSE(d.in_state(jet).expand().has(q("u2"))) << jet;
  // alpha'' does: that is the implicit loop of eq. (39).
  EXPECT_TRUE(d.alpha_jets[0][2].has(q("u2")));
  EXPECT_FALSE(d.alpha_jets[0][1].has(q("u2")));
}

TEST(Emission, IsByteIdenticalAcrossDerivations) {
  const hofa::Pipeline first(seed_path());
  const hofa::Pipeline second(seed_path());
  ASSERT_EQ(first.emission.files.size(), second.emission.files.size());
  for (std::size_t i = 0; i < first.emission.files.size(); ++i) {
    EXPECT_EQ(first.emission.files[i].content, second.emission.files[i].content);
  }
}

TEST(Emission, PrecedesEveryFunctionWithItsOperationCount) {
  const hofa::Pipeline pipeline(seed_path());
  const std::string& header = pipeline.emission.files.at(0).content;
  EXPECT_EQ(header.rfind("// Autogenerated by hofa", 0), 0u);
  for (const auto& f : pipeline.emission.functions) {
    const std::string expected = "// operations: " + std::to_string(f.operations) + "\ninline ";
    const std::size_t at = header.find(expected);
    ASSERT_NE(at, std::string::npos) << f.name;
    EXPECT_NE(header.find(" " + f.name + "(", at), std::string::npos) << f.name;
    if (f.name != "input_map_at") {  // the seed's P is the identity: no arithmetic
      EXPECT_GT(f.operations, 0) << f.name;
    }
  }
}

using hofa_test::function_text;
using hofa_test::without_partition;

// Found without a `hofa` section: the same partition and the same emitted laws.
TEST(PartitionSearch, FindsTheSeedAndSixDofPartitionsWithTheSameLaw) {
  for (const std::string model : {"planar_quadrotor", "quadrotor_6dof"}) {
    const hofa::Pipeline given(std::string(HOFA_SOURCE_DIR) + "/models/" + model + ".yaml");
    const hofa::Pipeline searched(without_partition(model));
    EXPECT_FALSE(searched.spec.partition.has_value());
    EXPECT_EQ(searched.derivation.partition.z_names, given.derivation.partition.z_names) << model;
    EXPECT_EQ(searched.derivation.partition.uz_names, given.derivation.partition.uz_names) << model;
    for (const char* f : {"exact_law", "paper_law", "leftover_law", "psi", "zeta"}) {
      EXPECT_EQ(function_text(searched, f), function_text(given, f)) << model << " " << f;
    }
  }
}

// A user's `I` is the user's inertia, not GiNaC's imaginary unit; `Pi` is the constant.
TEST(ExpressionParser, KeepsUserNamesApartFromGinacConstants) {
  const std::string spec =
      "name: spinner\norder: 2\ncoordinates: [th]\ninputs: [u]\nparameters: {I: 2, E: 3}\n"
      "dynamics:\n  th: u/I + E*Pi\ncontrol:\n  th: {characteristic: (s+1)^2}\n";
  const hofa::Pipeline p(hofa::parse_spec(spec, "spinner.yaml"));
  GiNaC::exmap values;
  for (const auto& par : p.model.parameters) values[par.symbol] = par.value;
  EXPECT_EQ(GiNaC::ex_to<GiNaC::numeric>(p.model.B[0][0].subs(values)), GiNaC::numeric(1, 2));
  const GiNaC::ex f = GiNaC::evalf(p.model.f[0].subs(values));
  EXPECT_NEAR(GiNaC::ex_to<GiNaC::numeric>(f).to_double(), 3 * M_PI, 1e-12);
}

// sin(k x), cos(k x) through sin(x), cos(x), k = 2..8: equal at random x, and free of the
// multiple-angle calls; without sin(x) or cos(x) among the expressions nothing changes.
TEST(MultipleAngles, RewritesHarmonicsThroughTheFundamental) {
  const GiNaC::symbol t("t");
  for (int k = 2; k <= 8; ++k) {
    const std::vector<GiNaC::ex> original{GiNaC::sin(t), 0.5 * GiNaC::sin(k * t) + GiNaC::cos(k * t)};
    const std::vector<GiNaC::ex> rewritten = hofa::multiple_angles(original);
    ASSERT_EQ(rewritten.size(), 2u);
    EXPECT_FALSE(rewritten[1].has(GiNaC::sin(k * t)) || rewritten[1].has(GiNaC::cos(k * t))) << rewritten[1];
    for (double x : {-2.3, 0.1, 0.7, 1.9, 9.2}) {
      const double expected = GiNaC::ex_to<GiNaC::numeric>(original[1].subs(t == x).evalf()).to_double();
      const double got = GiNaC::ex_to<GiNaC::numeric>(rewritten[1].subs(t == x).evalf()).to_double();
      EXPECT_NEAR(got, expected, 1e-13) << "k = " << k << ", t = " << x;
    }
  }
  const std::vector<GiNaC::ex> alone{GiNaC::sin(3 * t)}, beyond{GiNaC::cos(t), GiNaC::sin(9 * t)};
  EXPECT_TRUE(hofa::multiple_angles(alone)[0].is_equal(alone[0]));
  EXPECT_TRUE(hofa::multiple_angles(beyond)[1].is_equal(beyond[1]));
}

namespace {

struct Printed {
  std::string text;  // the temporaries, then the expression's own text
  int operations;
};

// One expression printed by a CodeBlock of its own, with each symbol bound to its name.
Printed printed(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& symbols) {
  hofa::CodeBlock block;
  for (const GiNaC::symbol& s : symbols) block.bind(s, s.get_name());
  const std::vector<std::string> texts = block.compute({e});
  return {block.text() + texts.at(0), block.operations()};
}

}  // namespace

// A negated sum written out in place has its terms' signs flipped, in the sum's own order:
// -(-b + c d + a) is written b - c d - a (the same double, one negation fewer), as a whole
// expression, as the first factor of a leading product and as a function's argument. Inside a
// sum the product's minus is the sum's ` - `; a shared sum is a temporary, cse_N.
TEST(CodeBlock, WritesANegatedSumWithItsTermsFlipped) {
  const GiNaC::symbol a("a"), b("b"), c("c"), d("d"), x("x");
  const std::vector<GiNaC::symbol> all{a, b, c, d, x};
  const GiNaC::ex s = a - b + c * d;  // canonically signed: printed -b + c * d + a
  const auto expect = [&](const GiNaC::ex& e, const std::string& text, int operations) {
    const Printed p = printed(e, all);
    EXPECT_EQ(p.text, text) << e;
    EXPECT_EQ(p.operations, operations) << e;
  };
  expect(s, "-b + c * d + a", 4);
  expect(-s, "b - c * d - a", 3);                     // was -(-b + c * d + a), 5
  expect(-s * x, "(b - c * d - a) * x", 4);           // was -(-b + c * d + a) * x, 6
  expect(-s * x / d, "(b - c * d - a) * x / d", 5);   // was -(-b + c * d + a) * x / d, 7
  expect(sin(-s), "detail::sin((b - c * d - a))", 4);  // was detail::sin((-(-b + c * d + a))), 6
  expect(a - s * x, "a - (-b + c * d + a) * x", 6);  // not leading: the sum's own minus
  expect(exp(-s) * (-s) * x, "  const double cse_0 = -b + c * d + a;\n-cse_0 * std::exp((-cse_0)) * x", 9);
}

// CSE temporaries are cse_0, cse_1, ...: no name to read as the time t. Every other local of a
// generated function starts with a prefix of its own (s_, p_, r_, k_, w_, u_, alpha_, det_, ...),
// so that no name from a spec can be one.
TEST(CodeBlock, NamesTemporariesCse) {
  const GiNaC::symbol a("a"), b("b"), c("c"), d("d");
  hofa::CodeBlock block;
  for (const GiNaC::symbol& s : {a, b, c, d}) block.bind(s, s.get_name());
  const std::vector<std::string> texts = block.compute({sin(a + b) * c, sin(a + b) * d, cos(a) * c, cos(a) * d});
  EXPECT_EQ(block.text(), "  const double cse_0 = detail::sin((a + b));\n  const double cse_1 = detail::cos(a);\n");
  EXPECT_EQ(texts, (std::vector<std::string>{"cse_0 * c", "cse_0 * d", "cse_1 * c", "cse_1 * d"}));
}

// No name from a spec can be a temporary's: a spec's names reach the code with a prefix
// (s_, u_, p_, r_, k_, w_, alpha_, det_, inv_), a temporary is cse_N. A spec that names
// everything cse_N gets each local declared once per function all the same.
TEST(Emission, NoSpecNameCanBecomeATemporary) {
  const std::string spec =
      "name: clash\norder: 2\ncoordinates: [cse_0, cse_1]\ninputs: [cse_2, cse_3]\nparameters: {cse_4: 2}\n"
      "dynamics:\n  cse_0: cse_2/cse_4 + sin(cse_1)*cos(cse_1)*cse_0'\n  cse_1: cse_3 + sin(cse_1)*cos(cse_1)\n"
      "control:\n  cse_0: {characteristic: (s+1)^2}\n  cse_1: {characteristic: (s+2)^2}\n";
  const hofa::Pipeline p(hofa::parse_spec(spec, "clash.yaml"));
  const std::string& header = p.emission.files.at(0).content;
  int temporaries = 0;
  for (std::size_t start = 0, end; (end = header.find("\n}\n", start)) != std::string::npos; start = end + 3) {
    std::istringstream function(header.substr(start, end - start));
    std::set<std::string> declared;
    for (std::string line; std::getline(function, line);) {
      const std::size_t at = line.rfind("  const double ", 0) == 0 ? 15 : std::string::npos;
      if (at == std::string::npos) continue;
      const std::string name = line.substr(at, line.find(' ', at) - at);
      EXPECT_TRUE(declared.insert(name).second) << name << " declared twice:\n" << header;
      temporaries += name.rfind("cse_", 0) == 0;
    }
  }
  EXPECT_GT(temporaries, 0);
  for (const char* local : {"s_cse_0 = state[0]", "s_cse_1_d1 = state[3]", "u_cse_2 = input[0]", "p_cse_4 = parameters[0]"}) {
    EXPECT_NE(header.find(std::string("const double ") + local + ";"), std::string::npos) << local;
  }
}

// wrap_lines: what a reader of a generated header sees at 100 columns, shown here at 40.
TEST(WrapLines, BreaksALongSumBeforeItsLoosestOuterOperator) {
  EXPECT_EQ(hofa::wrap_lines("  const double x = alpha * beta + gamma * delta - epsilon * zeta;\n", 40),
            "  const double x = alpha * beta\n"
            "      + gamma * delta - epsilon * zeta;\n");
  // The outermost level first: inside the parentheses only where nothing outside fits.
  EXPECT_EQ(hofa::wrap_lines("  const double rhs = (alpha * beta + gamma) * delta - (epsilon + eta) * zeta;\n", 40),
            "  const double rhs = (alpha * beta\n"
            "      + gamma) * delta\n"
            "      - (epsilon + eta) * zeta;\n");
}

TEST(WrapLines, BreaksALongArgumentListAfterCommas) {
  EXPECT_EQ(hofa::wrap_lines("inline double f(const State& state, const Gains& gains, double margin) noexcept {\n", 40),
            "inline double f(const State& state,\n"
            "    const Gains& gains,\n"
            "    double margin) noexcept {\n");
  EXPECT_EQ(hofa::wrap_lines("f(a, b, c, d, e, f, g, h, i, j, k, l, m);", 20),
            "f(a, b, c, d, e, f,\n"
            "    g, h, i, j, k,\n"
            "    l, m);");  // no final newline added
}

// A comment paragraph re-flowed by words with its own indentation and `// `; a label line
// (`operations: N`) and the line after a sentence's end begin paragraphs of their own.
TEST(WrapLines, ReflowsALongComment) {
  EXPECT_EQ(hofa::wrap_lines("  // The leftover law makes each leftover output follow its reference (eq. 22), with\n"
                             "  // its own gains.\n"
                             "  // operations: 13\n",
                             40),
            "  // The leftover law makes each\n"
            "  // leftover output follow its\n"
            "  // reference (eq. 22), with its own\n"
            "  // gains.\n"
            "  // operations: 13\n");
  EXPECT_EQ(hofa::wrap_lines("// One sentence that is too long to fit the line.\n// Another that fits.\n", 40),
            "// One sentence that is too long to fit\n"
            "// the line.\n"
            "// Another that fits.\n");
  // A trailing comment that does not fit goes on its own line above the code.
  EXPECT_EQ(hofa::wrap_lines("  x = alpha_beta_gamma;  // a trailing comment that is long\n", 40),
            "  // a trailing comment that is long\n"
            "  x = alpha_beta_gamma;\n");
}

TEST(WrapLines, NeverBreaksInsideAStringLiteral) {
  EXPECT_EQ(hofa::wrap_lines("const char* k[] = {\"a, b, c\", \"d, e, f\", \"g, h\"};\n", 40),
            "const char* k[] = {\"a, b, c\", \"d, e, f\",\n"
            "    \"g, h\"};\n");
  EXPECT_EQ(hofa::wrap_lines("const char* k = \"one, two, three + four - five, six, seven\";\n", 30),
            "const char* k = \"one, two, three + four - five, six, seven\";\n");
  // No place inside a character literal (',') or a string with an escaped quote ("\", ").
  EXPECT_EQ(hofa::wrap_lines("x = f('a', ',', \"\\\", \", b, c, d, e);\n", 20),
            "x = f('a', ',',\n"
            "    \"\\\", \", b, c, d,\n"
            "    e);\n");
}

TEST(WrapLines, LeavesWhatCannotBeBroken) {
  const std::string unbreakable = "  const double x = a_very_long_identifier_that_cannot_be_split;\n";
  EXPECT_EQ(hofa::wrap_lines(unbreakable, 40), unbreakable);
  const std::string preprocessor = "#define LONG_MACRO(a, b) ((a) + (b) + (a) * (b))\n";
  EXPECT_EQ(hofa::wrap_lines(preprocessor, 20), preprocessor);
  const std::string raw = "auto s = R\"(a, b, c,\nd, e, f, g, h, i)\" + x;\n";
  EXPECT_EQ(hofa::wrap_lines(raw, 10), raw);
  const std::string splice = "  // a comment that goes on \\\n  x = alpha_beta, gamma;  // and on \\\n  y = alpha, beta;\n";
  EXPECT_EQ(hofa::wrap_lines(splice, 20), splice);
  const std::string fits = "short, line;\r\n\n  // short\n";
  EXPECT_EQ(hofa::wrap_lines(fits, 40), fits);
  EXPECT_EQ(hofa::wrap_lines("f(alpha, beta);\r\n", 10), "f(alpha,\r\n    beta);\r\n");
}

// Every committed header is wrapped: no line over 100 columns but one that cannot be broken.
TEST(WrapLines, TheGeneratedHeadersFitOneHundredColumns) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(HOFA_SOURCE_DIR) + "/generated")) {
    if (entry.path().extension() != ".h") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(hofa::wrap_lines(text.str(), 100), text.str()) << entry.path();
  }
}

// Operation counts after CSE, pinned. They measure what docs/performance.md's figures rest
// on (the seed's 58-operation exact law, the 6-DOF's 532), so they may only go down: a rise is a
// regression of the derivation, the factoring or the CSE, and fails here; a fall is progress,
// and fails here too until the pin (and docs/performance.md's figure) says the new count.
TEST(Emission, OperationCountsArePinnedAndMayOnlyGoDown) {
  const std::map<std::string, std::map<std::string, int>> pinned = {
      {"bicopter_mission", {{"plant", 26}, {"leftover_law", 17}, {"exact_law", 120}, {"psi", 29}, {"zeta", 2},
                            {"plant_parts", 14}, {"paper_law", 63}, {"closed_loop_uz1_jets", 58}, {"output_jets", 48},
                            {"singularity_measures", 21}, {"reference_jets", 0}, {"sampled_run", 467},
                            {"sampled_lanes", 467}, {"input_map_at", 9}, {"saturated_law", 139},
       {"allocated_law", 237}}},
      {"flexible_joint", {{"plant", 17}, {"exact_law", 57}, {"psi", 21}, {"zeta", 1}, {"paper_law", 57},
                          {"plant_parts", 16}, {"output_jets", 14}, {"singularity_measures", 2},
                          {"reference_jets", 8}, {"sampled_run", 302}, {"sampled_lanes", 302}}},
      {"planar_quadrotor", {{"plant", 6}, {"leftover_law", 11}, {"exact_law", 58}, {"psi", 11}, {"zeta", 2},
                            {"plant_parts", 3}, {"paper_law", 31}, {"closed_loop_uz1_jets", 42}, {"output_jets", 30},
                            {"singularity_measures", 12}, {"reference_jets", 14}, {"sampled_run", 342}, {"sampled_lanes", 342},
                            {"input_map_at", 0}, {"saturated_law", 71},
       {"allocated_law", 122}, {"observer_step", 236}, {"rejecting_law", 68}}},
      {"planar_quadrotor_aggressive", {{"plant", 6}, {"leftover_law", 11}, {"exact_law", 62}, {"psi", 11},
                                       {"zeta", 2}, {"plant_parts", 3}, {"paper_law", 35},
                                       {"closed_loop_uz1_jets", 42}, {"output_jets", 30},
                                       {"singularity_measures", 12}, {"reference_jets", 16}, {"sampled_run", 352}, {"sampled_lanes", 352},
                                       {"input_map_at", 0}, {"saturated_law", 75},
       {"allocated_law", 130}, {"observer_step", 204},
                                       {"rejecting_law", 68}}},
      {"planar_quadrotor_forces", {{"plant", 9}, {"leftover_law", 12}, {"exact_law", 68}, {"psi", 12}, {"zeta", 3},
                                   {"plant_parts", 6}, {"paper_law", 35}, {"closed_loop_uz1_jets", 46},
                                   {"output_jets", 35}, {"singularity_measures", 16}, {"reference_jets", 14},
                                   {"sampled_run", 364}, {"sampled_lanes", 364}, {"input_map_at", 0}, {"saturated_law", 82},
       {"allocated_law", 138},
                                   {"observer_step", 467}, {"rejecting_law", 89}}},
      {"planar_quadrotor_integral", {{"plant", 9}, {"leftover_law", 16}, {"exact_law", 90}, {"psi", 12}, {"zeta", 3},
                                     {"plant_parts", 6}, {"paper_law", 41}, {"closed_loop_uz1_jets", 62},
                                     {"output_jets", 78}, {"singularity_measures", 20}, {"reference_jets", 41},
                                     {"sampled_run", 465}, {"sampled_lanes", 465}, {"input_map_at", 0}, {"saturated_law", 108},
       {"allocated_law", 174}}},
      {"planar_quadrotor_rotors", {{"plant", 19}, {"leftover_law", 11}, {"exact_law", 75}, {"psi", 11}, {"zeta", 2},
                                   {"plant_parts", 8}, {"paper_law", 31}, {"closed_loop_uz1_jets", 42},
                                   {"output_jets", 30}, {"singularity_measures", 15}, {"reference_jets", 14},
                                   {"sampled_run", 403}, {"sampled_lanes", 403}, {"input_map_at", 9}, {"saturated_law", 88},
       {"allocated_law", 148}}},
      {"quadrotor_6dof", {{"plant", 67}, {"leftover_law", 43}, {"exact_law", 532}, {"psi", 137}, {"zeta", 40},
                          {"plant_parts", 57}, {"paper_law", 354}, {"closed_loop_uz1_jets", 159},
                          {"output_jets", 122}, {"singularity_measures", 69}, {"reference_jets", 32},
                          {"sampled_run", 1371}, {"sampled_lanes", 1371}, {"input_map_at", 0}, {"saturated_law", 579},
       {"allocated_law", 1009},
                          {"observer_step", 690}, {"rejecting_law", 572}}},
      {"quadrotor_6dof_mission", {{"plant", 67}, {"leftover_law", 43}, {"exact_law", 532}, {"psi", 137}, {"zeta", 40},
                                  {"plant_parts", 57}, {"paper_law", 354}, {"closed_loop_uz1_jets", 159},
                                  {"output_jets", 122}, {"singularity_measures", 69}, {"reference_jets", 0},
                                  {"sampled_run", 1339}, {"sampled_lanes", 1339}, {"input_map_at", 0}, {"saturated_law", 579},
       {"allocated_law", 1009}}},
      {"quadrotor_6dof_rigid", {{"plant", 38}, {"leftover_law", 35}, {"exact_law", 428}, {"psi", 137}, {"zeta", 40},
                                {"plant_parts", 31}, {"paper_law", 299}, {"closed_loop_uz1_jets", 113},
                                {"output_jets", 114}, {"singularity_measures", 59}, {"reference_jets", 32},
                                {"sampled_run", 1154}, {"sampled_lanes", 1154}, {"input_map_at", 0}, {"saturated_law", 467},
       {"allocated_law", 834}}},
      {"two_link_arm", {{"plant", 83}, {"leftover_law", 76}, {"exact_law", 76}, {"output_jets", 0},
                        {"plant_parts", 257}, {"singularity_measures", 0}, {"reference_jets", 21},
                        {"sampled_run", 766}, {"sampled_lanes", 766}}},
  };

  std::size_t models = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(HOFA_SOURCE_DIR) + "/models")) {
    if (entry.path().extension() != ".yaml") continue;
    ++models;
    const std::string model = entry.path().stem().string();
    const auto pins = pinned.find(model);
    ASSERT_NE(pins, pinned.end()) << "a new model: pin its operation counts here (" << model << ")";
    const hofa::Pipeline pipeline(entry.path().string());
    std::map<std::string, int> counted;
    for (const auto& f : pipeline.emission.functions) counted[f.name] = f.operations;
    EXPECT_EQ(counted.size(), pins->second.size()) << model << ": the emitted functions changed";
    for (const auto& [function, pin] : pins->second) {
      const auto found = counted.find(function);
      ASSERT_NE(found, counted.end()) << model << "::" << function << " is no longer emitted";
      EXPECT_LE(found->second, pin) << model << "::" << function << " grew from " << pin << " to " << found->second
                                    << " operations: a regression";
      EXPECT_GE(found->second, pin) << model << "::" << function << " fell from " << pin << " to " << found->second
                                    << " operations: progress; lower the pin (and docs/performance.md's figure if it is quoted)";
    }
  }
  EXPECT_EQ(models, pinned.size()) << "a model was removed: unpin it";
}

// The law's interface is described once (derive/codegen/law_interface.cc): law_abi.h is that
// description's text, and every generated header defines, and fills into its C view, exactly
// the described functions it emits, with the described signatures.
TEST(LawInterface, LawAbiHeaderIsTheDescription) {
  const std::string path = std::string(HOFA_SOURCE_DIR) + "/runtime/include/hofa/law/law_abi.h";
  std::ifstream in(path);
  std::stringstream committed;
  committed << in.rdbuf();
  const std::string described = hofa::law_abi_header();
  if (committed.str() != described) {
    std::ofstream("law_abi.h.described") << described;
    FAIL() << path << " is not the description's text; the described one is in law_abi.h.described "
           << "(the test's working directory): copy it there if the change is meant";
  }
  EXPECT_NE(described.find("#define HOFA_LAW_ABI_VERSION " + std::to_string(hofa::kLawAbiVersion) + "\n"),
            std::string::npos);
}

namespace {

std::string without_maybe_unused(std::string text) {
  const std::string unused = "[[maybe_unused]] ";
  for (std::size_t at; (at = text.find(unused)) != std::string::npos;) text.erase(at, unused.size());
  return text;
}

}  // namespace

TEST(LawInterface, EveryHeaderDefinesAndFillsTheDescribedFunctions) {
  for (const auto& entry : std::filesystem::directory_iterator(std::string(HOFA_SOURCE_DIR) + "/models")) {
    if (entry.path().extension() != ".yaml") continue;
    const hofa::Pipeline pipeline(entry.path().string());
    const std::string& header = pipeline.emission.files.front().content;
    std::size_t c_fields = 0;
    for (const auto& f : pipeline.emission.functions) {
      const hofa::LawFunction& described = hofa::law_function(f.name);  // throws if undescribed
      // The signature as described, [[maybe_unused]] aside.
      const std::string signature = without_maybe_unused(described.cpp_signature(""));
      std::string defined = header.substr(header.find("inline " + described.result + " " + f.name + "("));
      defined = without_maybe_unused(defined.substr(7, defined.find(" noexcept {") - 7));
      std::string flat;  // the header's line breaks and their indentation as single spaces
      for (std::size_t i = 0; i < defined.size(); ++i) {
        if (defined[i] != '\n') {
          flat += defined[i];
          continue;
        }
        while (i + 1 < defined.size() && defined[i + 1] == ' ') ++i;
        if (flat.back() != '(') flat += ' ';
      }
      EXPECT_EQ(flat, signature) << entry.path().stem() << "::" << f.name;
      const bool filled = header.find("    c." + f.name + " = [](") != std::string::npos;
      EXPECT_EQ(filled, described.in_c_view) << entry.path().stem() << "::" << f.name;
      c_fields += filled;
    }
    std::size_t fills = 0;
    for (std::size_t at = header.find(" = [](") ; at != std::string::npos; at = header.find(" = [](", at + 1)) ++fills;
    EXPECT_EQ(fills, c_fields) << entry.path().stem() << ": a C field filled for no emitted function";
  }
}
