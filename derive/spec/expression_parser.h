// Parser for the expressions of a spec: GiNaC syntax (`^` or `**` for powers, the usual
// functions), a prime for a time derivative (`theta''`), numbers read as exact rationals.
//
// Hand-written rather than GiNaC's own parser because that one reports no position, maps
// `I` to the imaginary unit even when the symbol table has an `I`, and reads `Pi`, `Euler`,
// `Catalan` as constants (docs/design.md §2). Here every identifier is looked up in the caller's
// vocabulary first, so a user's `I` is the user's inertia; `Pi` is the constant only when
// no user name shadows it. Errors carry the column inside the expression.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

#include <hofa/error.h>

namespace hofa {

// What names an expression may use: each name maps to its jets, jets[k] being the k-th
// time derivative (so `x''` is jets[2]). A name with one jet takes no primes.
struct Vocabulary {
  std::map<std::string, std::vector<GiNaC::ex>> names;
  std::string context;  // "in the dynamics", for messages
  bool steps = false;   // smoothstep(x) may appear (a reference's)
  bool flown = false;   // abs(x) may appear (what is flown, never differentiated: a plant's, a disturbance's)

  void add(const std::string& name, std::vector<GiNaC::ex> jets) { names[name] = std::move(jets); }
};

// The name of `known` closest to `word` by edit distance (the first of equals, in the order
// given), for "did you mean"; empty where none is close: at most max(2, size / 3) edits, and
// fewer than the word's own length.
[[nodiscard]] std::string closest_name(const std::string& word, const std::vector<std::string>& known);

// The functions an expression may call; a user name may not be one of these.
[[nodiscard]] bool is_reserved_function(const std::string& name);

// Parses `text`, whose first character is at `where`. Throws hofa::Error at the offending
// column on a syntax error, an unknown name (suggesting the closest known one) or a
// derivative that is not available in this context.
[[nodiscard]] GiNaC::ex parse_expression(const std::string& text, const SourceLocation& where,
                                         const Vocabulary& vocabulary);

}  // namespace hofa
