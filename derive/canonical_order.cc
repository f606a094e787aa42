#include "canonical_order.h"

#include <algorithm>
#include <sstream>

namespace hofa {

using GiNaC::ex;

const std::string& CanonicalOrder::key(const ex& e) {
  if (const auto found = keys_.find(e); found != keys_.end()) return found->second;
  std::string key;
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    key = "s" + GiNaC::ex_to<GiNaC::symbol>(e).get_name();
  } else if (GiNaC::is_a<GiNaC::numeric>(e) || GiNaC::is_a<GiNaC::constant>(e)) {
    std::ostringstream out;
    out << e;
    key = (GiNaC::is_a<GiNaC::numeric>(e) ? "n" : "c") + out.str();
  } else {
    const std::string head = GiNaC::is_a<GiNaC::add>(e)     ? "a"
                             : GiNaC::is_a<GiNaC::mul>(e)   ? "m"
                             : GiNaC::is_a<GiNaC::power>(e) ? "p"
                             : GiNaC::is_a<GiNaC::function>(e)
                                 ? "f" + GiNaC::ex_to<GiNaC::function>(e).get_name()
                                 : "?";
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < e.nops(); ++i) parts.push_back(this->key(e.op(i)));
    if (head == "a" || head == "m") std::sort(parts.begin(), parts.end());
    key = head + "(";
    for (const auto& part : parts) key += part + ",";
    key += ")";
  }
  return keys_.emplace(e, std::move(key)).first->second;
}

std::vector<ex> CanonicalOrder::operands(const ex& e) {
  std::vector<ex> result;
  for (std::size_t i = 0; i < e.nops(); ++i) result.push_back(e.op(i));
  if (GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e)) {
    std::stable_sort(result.begin(), result.end(), [this](const ex& a, const ex& b) { return key(a) < key(b); });
  }
  return result;
}

namespace {

// Precedence: 0 sum, 1 product, 2 power, 3 atom.
struct Printer {
  CanonicalOrder order;

  std::string print(const ex& e, int context) {
    int level = 3;
    std::string text;
    if (GiNaC::is_a<GiNaC::add>(e)) {
      level = 0;
      const std::vector<ex> terms = order.operands(e);
      for (std::size_t i = 0; i < terms.size(); ++i) {
        std::string t = print(terms[i], 0);
        if (i > 0) text += (t[0] == '-') ? " - " + t.substr(1) : " + " + t;
        else text = t;
      }
    } else if (GiNaC::is_a<GiNaC::mul>(e)) {
      level = 1;
      std::string numerator, denominator;
      int below = 0;
      bool negative = false;
      GiNaC::numeric coefficient = 1;
      for (const ex& f : order.operands(e)) {
        if (GiNaC::is_a<GiNaC::numeric>(f)) {
          coefficient *= GiNaC::ex_to<GiNaC::numeric>(f);
        } else if (GiNaC::is_a<GiNaC::power>(f) && GiNaC::is_a<GiNaC::numeric>(f.op(1)) &&
                   GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_negative()) {
          denominator += (denominator.empty() ? "" : "*") + print(GiNaC::pow(f.op(0), -f.op(1)), 2);
          ++below;
        } else {
          numerator += (numerator.empty() ? "" : "*") + print(f, 1);
        }
      }
      if (coefficient.is_negative()) {
        negative = true;
        coefficient = -coefficient;
      }
      if (coefficient.numer() != 1) numerator = print(coefficient.numer(), 1) + (numerator.empty() ? "" : "*") + numerator;
      if (coefficient.denom() != 1) {
        denominator = print(coefficient.denom(), 1) + (denominator.empty() ? "" : "*") + denominator;
        ++below;
      }
      if (numerator.empty()) numerator = "1";
      text = numerator;
      if (below > 0) text += "/" + (below > 1 ? "(" + denominator + ")" : denominator);
      if (negative) text = "-" + text;
    } else if (GiNaC::is_a<GiNaC::power>(e)) {
      level = 2;
      text = print(e.op(0), 3) + "^" + print(e.op(1), 3);
    } else if (GiNaC::is_a<GiNaC::function>(e)) {
      text = GiNaC::ex_to<GiNaC::function>(e).get_name() + "(";
      for (std::size_t i = 0; i < e.nops(); ++i) text += (i ? ", " : "") + print(e.op(i), 0);
      text += ")";
    } else {
      std::ostringstream out;
      out << e;
      text = out.str();
      if (GiNaC::is_a<GiNaC::numeric>(e) && !GiNaC::ex_to<GiNaC::numeric>(e).is_integer()) level = 1;
      if (GiNaC::is_a<GiNaC::numeric>(e) && GiNaC::ex_to<GiNaC::numeric>(e).is_negative()) level = 0;
    }
    return level < context ? "(" + text + ")" : text;
  }
};

}  // namespace

std::string to_text(const ex& e) {
  Printer printer;
  return printer.print(e, 0);
}

}  // namespace hofa
