// Designs from a bandwidth (model/shapes.h, docs/design.md §2 "Designs from a bandwidth"): each
// shape against its textbook polynomial, a bandwidth design against the same characteristic
// written out, the roots hofa check prints, and the refusals at their place.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "cli_runner.h"
#include "model/design.h"
#include "model/shapes.h"
#include "pipeline/pipeline.h"
#include "pipeline_util.h"
#include "spec/spec.h"

namespace {

using hofa_test::function_text;
using hofa_test::seed_with;

std::vector<double> normalized(const std::string& shape, int degree) {
  std::vector<double> p;
  const std::optional<std::vector<GiNaC::numeric>> exact = hofa::normalized_shape(shape, degree);
  EXPECT_TRUE(exact.has_value()) << shape << " " << degree;
  for (std::size_t j = 0; exact && j < exact->size(); ++j) p.push_back((*exact)[j].to_double());
  return p;
}

void expect_coefficients(const std::vector<double>& got, const std::vector<double>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t j = 0; j < want.size(); ++j) EXPECT_NEAR(got[j], want[j], 1e-12 * want[j]) << what << " s^" << j;
}

// The seed with x and z designed as `x` and `z` (each a design's keys, without the reference).
hofa::Spec seed_designed(const std::string& x, const std::string& z) {
  std::string spec = seed_with("x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2,", "x: {" + x + ",");
  const std::size_t at = spec.find("z: {characteristic: s^2+16*s+64, transfer: 8/(s+8),");
  spec.replace(at, std::string("z: {characteristic: s^2+16*s+64, transfer: 8/(s+8),").size(), "z: {" + z + ",");
  return hofa::parse_spec(spec, "designed.yaml");
}


}  // namespace

// Butterworth: a_k = prod cos((j-1) g) / sin(j g), against the closed forms of the tables.
TEST(Shapes, ButterworthIsTheTextbookPolynomial) {
  const double r2 = std::sqrt(2.0), r3 = std::sqrt(3.0), r5 = std::sqrt(5.0), r6 = std::sqrt(6.0);
  expect_coefficients(normalized("butterworth", 1), {1, 1}, "d 1");
  expect_coefficients(normalized("butterworth", 2), {1, r2, 1}, "d 2");
  expect_coefficients(normalized("butterworth", 3), {1, 2, 2, 1}, "d 3");
  const double a1 = std::sqrt(4 + 2 * r2);
  expect_coefficients(normalized("butterworth", 4), {1, a1, 2 + r2, a1, 1}, "d 4");
  expect_coefficients(normalized("butterworth", 5), {1, 1 + r5, 3 + r5, 3 + r5, 1 + r5, 1}, "d 5");
  expect_coefficients(normalized("butterworth", 6), {1, r6 + r2, 4 + 2 * r3, 2 * r6 + 3 * r2, 4 + 2 * r3, r6 + r2, 1},
                      "d 6");
}

// Bessel: p(s) = theta_d(alpha s) / theta_d(0), alpha^d = theta_d(0): scaled back, the integer
// coefficients of the reverse Bessel polynomials; at degree 2 and 3 in closed form.
TEST(Shapes, BesselIsTheReverseBesselPolynomialWithTheButterworthAsymptote) {
  const std::vector<std::vector<double>> theta = {{1, 1},
                                                  {3, 3, 1},
                                                  {15, 15, 6, 1},
                                                  {105, 105, 45, 10, 1},
                                                  {945, 945, 420, 105, 15, 1},
                                                  {10395, 10395, 4725, 1260, 210, 21, 1}};
  for (int d = 1; d <= 6; ++d) {
    const std::vector<double> p = normalized("bessel", d);
    const std::vector<double>& c = theta[static_cast<std::size_t>(d - 1)];
    const double alpha = std::pow(c[0], 1.0 / d);
    std::vector<double> back;
    for (int j = 0; j <= d; ++j) back.push_back(p[static_cast<std::size_t>(j)] * std::pow(alpha, d - j));
    expect_coefficients(back, c, "d " + std::to_string(d));
  }
  expect_coefficients(normalized("bessel", 2), {1, std::sqrt(3.0), 1}, "d 2");
  expect_coefficients(normalized("bessel", 3), {1, std::cbrt(15.0), 6 / std::cbrt(15.0), 1}, "d 3");
  // SciPy's bessel(d, 1, analog=True, norm='phase') (scipy 1.10, Debian 12), its denominator
  // over its constant term, s^0 first: the normalization by its roots, independently.
  expect_coefficients(normalized("bessel", 4), {1, 3.2010858729436764, 4.391550328268396, 3.1239399369202547, 1}, "scipy 4");
  expect_coefficients(normalized("bessel", 5),
                      {1, 3.9362834270353497, 6.88636765242363, 6.7766737156768695, 3.8107012053492775, 1}, "scipy 5");
  expect_coefficients(normalized("bessel", 6), {1, 4.671654850946755, 9.920163202897434, 12.358287613066487,
                                                9.622275712829548, 4.495195101098733, 1},
                      "scipy 6");
}

// ITAE: Dorf and Bishop's Table 5.6 as printed, s^0 first, at every degree it gives.
TEST(Shapes, ItaeIsTheTableAtEveryDegree) {
  const std::vector<std::vector<double>> table = {{1, 1},
                                                  {1, 1.4, 1},
                                                  {1, 2.15, 1.75, 1},
                                                  {1, 2.7, 3.4, 2.1, 1},
                                                  {1, 3.4, 5.5, 5.0, 2.8, 1},
                                                  {1, 3.95, 7.45, 8.60, 6.60, 3.25, 1}};
  for (int d = 1; d <= hofa::kItaeDegrees; ++d) {
    expect_coefficients(normalized("itae", d), table[static_cast<std::size_t>(d - 1)], "d " + std::to_string(d));
  }
  EXPECT_FALSE(hofa::normalized_shape("itae", hofa::kItaeDegrees + 1).has_value());
}

// A design's characteristic is w^d p(s / w): through the spec, the seed's z (degree m = 2) and x
// (2m = 4) at 2.5 rad/s against the ITAE table and the Butterworth circle of radius w.
TEST(Shapes, ADesignIsTheShapeAtItsBandwidthAtTheDegreeThePartitionAsks) {
  const hofa::Pipeline itae(seed_designed("bandwidth: 2.5, shape: itae", "bandwidth: 2.5, shape: itae"));
  const double w = 2.5;
  const std::vector<double> x = {std::pow(w, 4), 2.7 * std::pow(w, 3), 3.4 * w * w, 2.1 * w};
  const std::vector<double> z = {w * w, 1.4 * w};
  for (const hofa::LoopDesign& loop : itae.derivation.loops) {
    std::vector<double> got;
    for (const GiNaC::numeric& c : loop.characteristic) got.push_back(c.to_double());
    expect_coefficients(got, loop.output == "x" ? x : z, loop.output);
    EXPECT_EQ(loop.formed, "itae, bandwidth 2.5 rad/s");
  }
  const hofa::Pipeline butterworth(seed_designed("bandwidth: 2.5, shape: butterworth", "bandwidth: 4, shape: butterworth"));
  for (const hofa::LoopDesign& loop : butterworth.derivation.loops) {
    const double radius = loop.output == "x" ? 2.5 : 4;
    const int d = loop.degree();
    std::vector<hofa::Root> roots = hofa::characteristic_roots(loop);
    ASSERT_EQ(static_cast<int>(roots.size()), d) << loop.output;
    for (const hofa::Root& root : roots) {
      EXPECT_EQ(root.multiplicity, 1);
      EXPECT_NEAR(std::abs(root.value), radius, 1e-12 * radius) << loop.output;
      // its angle from the negative real axis: an odd multiple of pi / (2d)
      const double steps = std::abs(std::arg(-root.value)) / (M_PI / (2 * d));
      EXPECT_NEAR(steps, std::round(steps), 1e-9) << loop.output;
      EXPECT_EQ(static_cast<int>(std::round(steps)) % 2, d % 2 ? 0 : 1) << loop.output;
    }
  }
}

// A transfer that holds at one degree only (1296/(s+6)^4 needs the fourth): the degree the
// partition asks (x, z1, 2m = 4) derives; the other (m = 2) is not refused for it.
TEST(Shapes, ATransferThatHoldsAtTheAskedDegreeOnlyDerives) {
  const hofa::Pipeline p(seed_designed("bandwidth: 6, transfer: 1296/(s+6)^4", "bandwidth: 8"));
  const hofa::LoopDesign& x = p.derivation.loops.at(0);
  ASSERT_EQ(x.output, "x");
  EXPECT_EQ(x.numerator, std::vector<GiNaC::numeric>{1296});
  EXPECT_EQ(hofa::roots_text(hofa::characteristic_roots(x)), "-6 (4 times)");
}

// The default shape is the binomial: bandwidth 6 with the seed's transfer is (s+6)^4 written out,
// the same loops and the same emitted laws to the character.
TEST(Shapes, ABinomialBandwidthIsTheCharacteristicWrittenOut) {
  const hofa::Pipeline written(std::string(HOFA_SOURCE_DIR) + "/models/planar_quadrotor.yaml");
  const hofa::Pipeline formed(seed_designed("bandwidth: 6, transfer: 36/(s+6)^2", "bandwidth: 8, transfer: 8/(s+8)"));
  ASSERT_EQ(formed.derivation.loops.size(), written.derivation.loops.size());
  for (std::size_t o = 0; o < written.derivation.loops.size(); ++o) {
    const hofa::LoopDesign &a = formed.derivation.loops[o], &b = written.derivation.loops[o];
    EXPECT_EQ(a.characteristic, b.characteristic) << a.output;
    EXPECT_EQ(a.numerator, b.numerator) << a.output;
    EXPECT_EQ(hofa::roots_text(hofa::characteristic_roots(a)), o == 0 ? "-6 (4 times)" : "-8 (2 times)");
  }
  for (const char* f : {"exact_law", "paper_law", "saturated_law", "reference_jets"}) {
    EXPECT_EQ(function_text(formed, f), function_text(written, f)) << f;
  }
  const auto gains = [](const hofa::Pipeline& p) {
    const std::string& h = p.emission.files.at(0).content;
    const std::size_t at = h.find("kDefaultGains[");
    return h.substr(at, h.find(';', at) - at);
  };
  EXPECT_EQ(gains(formed), gains(written));
  EXPECT_NE(gains(formed).find("1296"), std::string::npos) << gains(formed);
}
