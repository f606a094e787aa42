// A run-independent order for GiNaC expressions.
//
// GiNaC orders the terms of sums and products by hash values that depend on the address-
// space layout, so the same expression prints differently from one run to the next
// (measured here: five runs, five different files). Everything hofa prints (code, messages,
// reports) orders operands by canonical_key(), built from names and numbers alone.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

namespace hofa {

class CanonicalOrder {
 public:
  // A string that identifies e up to GiNaC's internal operand order.
  const std::string& key(const GiNaC::ex& e);
  // e's operands, sums and products sorted by key(); other operands as they are.
  std::vector<GiNaC::ex> operands(const GiNaC::ex& e);

 private:
  std::map<GiNaC::ex, std::string, GiNaC::ex_is_less> keys_;
};

// e in spec syntax (`^` for powers, primes for derivatives), deterministic across runs.
[[nodiscard]] std::string to_text(const GiNaC::ex& e);

}  // namespace hofa
