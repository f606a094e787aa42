// libFuzzer target for the spec reader and the derivation front end: any bytes must end in a
// derived model or a hofa::Error, never a crash, a sanitizer report or a hang.
#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // specs are small; keep each run fast
  try {
    const hofa::Pipeline pipeline(hofa::parse_spec(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml"));
  } catch (const hofa::Error&) {
  }
  return 0;
}
