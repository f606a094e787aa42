// The tool version: part of every preamble and of the sim cache key.
#pragma once

namespace hofa {
inline constexpr const char* kVersion = "0.1.0";
}  // namespace hofa
