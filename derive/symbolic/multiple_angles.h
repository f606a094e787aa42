// sin(k x) and cos(k x), k = 2..8, rewritten through sin(x) and cos(x) where an expression set
// computes those anyway: references are often harmonics of one frequency (sin t, sin 2t), and
// the rewrite leaves one libm call per frequency.
#pragma once

#include <ginac/ginac.h>

#include <vector>

namespace hofa {

// By the recurrence f(k x) = 2 cos(x) f((k-1) x) - f((k-2) x); arguments k x without x among
// the arguments, or k outside 2..8, stay as they are.
[[nodiscard]] std::vector<GiNaC::ex> multiple_angles(const std::vector<GiNaC::ex>& expressions);

}  // namespace hofa
