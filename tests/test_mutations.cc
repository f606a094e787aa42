// 300 random mutations of the seed spec (characters and lines deleted, inserted, swapped)
// through the whole front end and derivation: each ends in success or a hofa::Error with a
// message, never another exception, a crash or a hang (ctest's timeout).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "pipeline/pipeline.h"

namespace {

std::string mutate(std::string text, std::mt19937_64& random) {
  static const std::string alphabet = "abcdefghijklmnopqrstuvwxyzIEP0123456789 ()^*/+-'\":[]{},#\n\t.";
  const auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(random); };
  const int edits = 1 + static_cast<int>(pick(3));
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = pick(text.size());
    switch (pick(6)) {
      case 0: text.erase(at, 1); break;
      case 1: text.insert(at, 1, alphabet[pick(alphabet.size())]); break;
      case 2: text[at] = alphabet[pick(alphabet.size())]; break;
      case 3: {  // delete the line around `at`
        const std::size_t begin = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
        const std::size_t end = text.find('\n', at);
        text.erase(begin, end == std::string::npos ? std::string::npos : end - begin + 1);
        break;
      }
      case 4: {  // duplicate it
        const std::size_t begin = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
        const std::size_t end = text.find('\n', at);
        text.insert(begin, text.substr(begin, end == std::string::npos ? std::string::npos : end - begin + 1));
        break;
      }
      default: {  // a number or an exponent made large
        text.insert(at, pick(2) ? "9999" : "^70");
        break;
      }
    }
  }
  return text;
}

}  // namespace

TEST(Mutations, ThreeHundredMutantsOfTheSeedEndInResultsOrClearErrors) {
  std::ifstream in(std::string(HOFA_SOURCE_DIR) + "/models/planar_quadrotor.yaml");
  std::stringstream seed;
  seed << in.rdbuf();
  std::mt19937_64 random(20261213);
  int derived = 0, refused = 0;
  for (int i = 0; i < 300; ++i) {
    const std::string mutant = mutate(seed.str(), random);
    try {
      const hofa::Pipeline pipeline(hofa::parse_spec(mutant, "mutant.yaml"));
      ++derived;
      EXPECT_FALSE(pipeline.emission.files.empty());
    } catch (const hofa::Error& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).rfind("mutant.yaml", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutant " << i << " threw a non-hofa exception: " << e.what() << "\n" << mutant;
    }
  }
  RecordProperty("derived", derived);
  RecordProperty("refused", refused);
  EXPECT_EQ(derived + refused, 300);
  EXPECT_GT(refused, 100);  // most mutants are broken, and were said to be
  EXPECT_GT(derived, 10);   // some are still models, and derive
}

// Regressions found by fuzz/run.sh.
TEST(FuzzRegression, AKeyThatIsAMapIsAnErrorNotACrash) {
  // crash-6811d04c: a flow map used as a key inside `simulation`
  const std::string spec =
      "name: a\norder: 2\ncoordinates: [x]\ninputs: [u]\ndynamics: {x: u}\ncontrol: {x: {characteristic: (s+1)^2}}\n"
      "simulation: {duration: 10,&initial: {x: 0}}\n";
  // `&initial:` is an anchor of a map key: refused as every anchor is (docs/spec.md "YAML"); the
  // same key without one is refused as a key.
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {spec, "fuzz.yaml:7:27: error: a YAML anchor (&initial:): a spec writes each value out where it is used"},
           {spec.substr(0, spec.find("&initial:")) + " {initial: 1}: {x: 0}}\n",
            "fuzz.yaml:7:28: error: a key must be a plain name in simulation"}}) {
    try {
      (void)hofa::parse_spec(text, "fuzz.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const hofa::Error& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
}
