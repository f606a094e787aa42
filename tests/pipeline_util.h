// Helpers of the tests that run the derivation in process (hofa::Pipeline): a shipped model's
// spec without its partition, and an emitted function's text.
#pragma once

#include <fstream>
#include <string>

#include "pipeline/pipeline.h"

namespace hofa_test {

// The shipped model's spec without its `hofa` section, so that the partition is searched.
inline hofa::Spec without_partition(const std::string& model) {
  std::ifstream in(std::string(HOFA_SOURCE_DIR) + "/models/" + model + ".yaml");
  std::string text, line;
  while (std::getline(in, line)) {
    if (line.rfind("hofa:", 0) == 0 || line.rfind("  z1:", 0) == 0 || line.rfind("  z2:", 0) == 0 ||
        line.rfind("  uz1:", 0) == 0 || line.rfind("  uz2:", 0) == 0) {
      continue;
    }
    text += line + "\n";
  }
  return hofa::parse_spec(text, model + ".yaml");
}

// The emitted function `name` of the pipeline's C++ header, from its name to its closing brace.
inline std::string function_text(const hofa::Pipeline& p, const std::string& name) {
  const std::string& h = p.emission.files.at(0).content;
  const std::size_t start = h.find(" " + name + "(");
  return h.substr(start, h.find("\n}\n", start) - start);
}

}  // namespace hofa_test
