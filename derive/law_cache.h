// Compiles a derived law into a shared object with the system C++ compiler, cached by the
// digest of the generated sources (which carry the spec's digest and the tool version), so
// that a second `hofa sim` of the same spec reuses it.
#pragma once

#include <string>

#include "pipeline.h"

namespace hofa {

struct CompiledLaw {
  std::string shared_object;
  std::string digest;
  bool from_cache = false;
  double compile_seconds = 0;
};

// The cache directory: $HOFA_CACHE_DIR, else $XDG_CACHE_HOME/hofa, else ~/.cache/hofa.
[[nodiscard]] std::string law_cache_directory();

// Throws hofa::Error with the compiler's output if compilation fails.
[[nodiscard]] CompiledLaw compile_law(const Pipeline& pipeline);

}  // namespace hofa
