#include "canonical_order.h"

#include <algorithm>
#include <sstream>

namespace hofa {

using GiNaC::ex;

namespace {

bool is_integer_power_of_sum(const ex& e) {
  return GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::add>(e.op(0)) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
         GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_integer();
}

std::string numeric_text(const GiNaC::numeric& x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace

std::string CanonicalOrder::product_key(Factored f) {
  std::sort(f.factors.begin(), f.factors.end());
  if (f.factors.size() == 1 && f.coefficient == 1) return f.factors[0];
  if (f.factors.empty()) return "n" + numeric_text(f.coefficient);
  std::string key = "m(" + numeric_text(f.coefficient) + ";";
  for (const auto& part : f.factors) key += part + ",";
  return key + ")";
}

// The canonical key of a factor; its sign (for a sum) goes into *coefficient.
std::string CanonicalOrder::factor_key(const ex& f, GiNaC::numeric* coefficient) {
  if (GiNaC::is_a<GiNaC::add>(f)) {
    const int s = sign(f);
    *coefficient *= s;
    return sum_key(f, s);
  }
  if (is_integer_power_of_sum(f)) {
    const int s = sign(f.op(0));
    const long k = GiNaC::ex_to<GiNaC::numeric>(f.op(1)).to_long();
    if (s < 0 && k % 2 != 0) *coefficient *= -1;
    return "p(" + sum_key(f.op(0), s) + "," + std::to_string(k) + ")";
  }
  return key(f);
}

CanonicalOrder::Factored CanonicalOrder::factored(const ex& e) {
  Factored f;
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    f.coefficient = GiNaC::ex_to<GiNaC::numeric>(e);
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    for (std::size_t i = 0; i < e.nops(); ++i) {
      if (GiNaC::is_a<GiNaC::numeric>(e.op(i))) {
        f.coefficient *= GiNaC::ex_to<GiNaC::numeric>(e.op(i));
      } else {
        f.factors.push_back(factor_key(e.op(i), &f.coefficient));
      }
    }
  } else if (is_integer_power_of_sum(e)) {
    f.factors.push_back(factor_key(e, &f.coefficient));
  } else {
    f.factors.push_back(key(e));
  }
  return f;
}

std::string CanonicalOrder::sum_key(const ex& sum, int s) {
  std::vector<std::string> terms;
  for (std::size_t i = 0; i < sum.nops(); ++i) {
    Factored f = factored(sum.op(i));
    f.coefficient *= s;
    terms.push_back(product_key(std::move(f)));
  }
  std::sort(terms.begin(), terms.end());
  std::string key = "a(";
  for (const auto& t : terms) key += t + ",";
  return key + ")";
}

int CanonicalOrder::sign(const ex& e) {
  if (!GiNaC::is_a<GiNaC::add>(e)) return 1;
  if (const auto found = signs_.find(e); found != signs_.end()) return found->second;
  std::string first;
  int result = 1;
  for (std::size_t i = 0; i < e.nops(); ++i) {
    Factored f = factored(e.op(i));
    const bool negative = f.coefficient.is_negative();
    f.coefficient = 1;
    const std::string rest = product_key(std::move(f));
    if (i == 0 || rest < first) {
      first = rest;
      result = negative ? -1 : 1;
    }
  }
  signs_.emplace(e, result);
  return result;
}

const std::string& CanonicalOrder::key(const ex& e) {
  if (const auto found = keys_.find(e); found != keys_.end()) return found->second;
  std::string key;
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    key = "s" + GiNaC::ex_to<GiNaC::symbol>(e).get_name();
  } else if (GiNaC::is_a<GiNaC::numeric>(e)) {
    key = "n" + numeric_text(GiNaC::ex_to<GiNaC::numeric>(e));
  } else if (GiNaC::is_a<GiNaC::constant>(e)) {
    std::ostringstream out;
    out << e;
    key = "c" + out.str();
  } else if (GiNaC::is_a<GiNaC::add>(e)) {
    key = sum_key(e, 1);
  } else if (GiNaC::is_a<GiNaC::mul>(e) || is_integer_power_of_sum(e)) {
    key = product_key(factored(e));
  } else {
    const std::string head = GiNaC::is_a<GiNaC::power>(e)      ? "p"
                             : GiNaC::is_a<GiNaC::function>(e) ? "f" + GiNaC::ex_to<GiNaC::function>(e).get_name()
                                                               : "?";
    key = head + "(";
    for (std::size_t i = 0; i < e.nops(); ++i) key += this->key(e.op(i)) + ",";
    key += ")";
  }
  return keys_.emplace(e, std::move(key)).first->second;
}

std::vector<ex> CanonicalOrder::operands(const ex& e, int sign) {
  std::vector<ex> result;
  for (std::size_t i = 0; i < e.nops(); ++i) result.push_back(e.op(i));
  if (GiNaC::is_a<GiNaC::add>(e)) {
    std::vector<std::pair<std::string, ex>> keyed;
    for (const ex& term : result) {
      Factored f = factored(term);
      f.coefficient *= sign;
      keyed.emplace_back(product_key(std::move(f)), term);
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < keyed.size(); ++i) result[i] = keyed[i].second;
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    std::vector<std::pair<std::string, ex>> keyed;
    for (const ex& f : result) {
      GiNaC::numeric unused = 1;
      keyed.emplace_back(GiNaC::is_a<GiNaC::numeric>(f) ? std::string() : factor_key(f, &unused), f);
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < keyed.size(); ++i) result[i] = keyed[i].second;
  }
  return result;
}

namespace {

// Precedence: 0 sum, 1 product, 2 power, 3 atom.
struct Printer {
  CanonicalOrder order;

  // `sign` * e; only a sum takes -1 (the canonical sign of a factor sum).
  std::string print(const ex& e, int context, int sign = 1) {
    int level = 3;
    std::string text;
    if (GiNaC::is_a<GiNaC::add>(e)) {
      level = 0;
      const std::vector<ex> terms = order.operands(e, sign);
      for (std::size_t i = 0; i < terms.size(); ++i) {
        std::string t = print(sign < 0 ? ex(-terms[i]) : terms[i], 0);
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
        } else if (GiNaC::is_a<GiNaC::add>(f)) {
          const int s = order.sign(f);
          if (s < 0) coefficient = -coefficient;
          numerator += (numerator.empty() ? "" : "*") + print(f, 1, s);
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

