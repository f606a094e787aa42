#include "symbolic/canonical_order.h"

#include "symbolic/budget.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace hofa {

using GiNaC::ex;

namespace {

bool is_integer_power_of_sum(const ex& e) {
  return GiNaC::is_exactly_a<GiNaC::power>(e) && GiNaC::is_exactly_a<GiNaC::add>(e.op(0)) && GiNaC::is_exactly_a<GiNaC::numeric>(e.op(1)) &&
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
  if (GiNaC::is_exactly_a<GiNaC::add>(f)) {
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
  if (GiNaC::is_exactly_a<GiNaC::numeric>(e)) {
    f.coefficient = GiNaC::ex_to<GiNaC::numeric>(e);
  } else if (GiNaC::is_exactly_a<GiNaC::mul>(e)) {
    for (std::size_t i = 0; i < e.nops(); ++i) {
      if (GiNaC::is_exactly_a<GiNaC::numeric>(e.op(i))) {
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
  if (!GiNaC::is_exactly_a<GiNaC::add>(e)) return 1;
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
  Budget::tick();
  if (const auto found = keys_.find(e); found != keys_.end()) return found->second;
  std::string key;
  if (GiNaC::is_exactly_a<GiNaC::symbol>(e)) {
    key = "s" + GiNaC::ex_to<GiNaC::symbol>(e).get_name();
  } else if (GiNaC::is_exactly_a<GiNaC::numeric>(e)) {
    key = "n" + numeric_text(GiNaC::ex_to<GiNaC::numeric>(e));
  } else if (GiNaC::is_a<GiNaC::constant>(e)) {
    std::ostringstream out;
    out << e;
    key = "c" + out.str();
  } else if (GiNaC::is_exactly_a<GiNaC::add>(e)) {
    key = sum_key(e, 1);
  } else if (GiNaC::is_exactly_a<GiNaC::mul>(e) || is_integer_power_of_sum(e)) {
    key = product_key(factored(e));
  } else {
    const std::string head = GiNaC::is_exactly_a<GiNaC::power>(e)      ? "p"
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
  if (GiNaC::is_exactly_a<GiNaC::add>(e)) {
    std::vector<std::pair<std::string, ex>> keyed;
    for (const ex& term : result) {
      Factored f = factored(term);
      f.coefficient *= sign;
      keyed.emplace_back(product_key(std::move(f)), term);
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < keyed.size(); ++i) result[i] = keyed[i].second;
  } else if (GiNaC::is_exactly_a<GiNaC::mul>(e)) {
    std::vector<std::pair<std::string, ex>> keyed;
    for (const ex& f : result) {
      GiNaC::numeric unused = 1;
      keyed.emplace_back(GiNaC::is_exactly_a<GiNaC::numeric>(f) ? std::string() : factor_key(f, &unused), f);
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < keyed.size(); ++i) result[i] = keyed[i].second;
  }
  return result;
}

namespace {

const char* const kGreek[] = {"alpha", "beta",  "gamma", "delta", "epsilon", "zeta", "eta",   "theta",
                              "iota",  "kappa", "lambda", "mu",   "nu",      "xi",   "pi",    "rho",
                              "sigma", "tau",   "upsilon", "phi", "chi",     "psi",  "omega", "Gamma",
                              "Delta", "Theta", "Lambda", "Xi",   "Pi",      "Sigma", "Phi",  "Psi", "Omega"};

std::string latex_word(const std::string& word) {
  for (const char* g : kGreek)
    if (word == g) return std::string("\\") + g;
  if (word.size() > 1 && !std::all_of(word.begin(), word.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return "\\mathrm{" + word + "}";
  }
  return word;
}

// theta'' -> \ddot{\theta}, a_z_0 -> a_{z,0}, u1 -> u_{1}.
std::string latex_name(const std::string& name) {
  std::size_t primes = 0;
  while (primes < name.size() && name[name.size() - 1 - primes] == '\'') ++primes;
  std::string base = name.substr(0, name.size() - primes);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t underscore = base.find('_', start);
    parts.push_back(base.substr(start, underscore - start));
    if (underscore == std::string::npos) break;
    start = underscore + 1;
  }
  // u1 -> u_{1}: a trailing number is a subscript.
  if (parts.size() == 1) {
    const std::size_t digits = parts[0].find_first_of("0123456789");
    if (digits != std::string::npos && digits > 0 &&
        parts[0].find_first_not_of("0123456789", digits) == std::string::npos) {
      parts = {parts[0].substr(0, digits), parts[0].substr(digits)};
    }
  }
  std::string text = latex_word(parts[0]);
  if (primes == 1) text = "\\dot{" + text + "}";
  if (primes == 2) text = "\\ddot{" + text + "}";
  if (primes == 3) text = "\\dddot{" + text + "}";
  if (parts.size() > 1) {
    std::string sub;
    for (std::size_t i = 1; i < parts.size(); ++i) sub += (i > 1 ? "," : "") + latex_word(parts[i]);
    text += "_{" + sub + "}";
  }
  if (primes > 3) text += "^{(" + std::to_string(primes) + ")}";
  return text;
}

// Precedence: 0 sum, 1 product, 2 power, 3 atom.
struct Printer {
  CanonicalOrder order;
  bool latex = false;
  const LatexNames* names = nullptr;  // symbols whose names do not say their LaTeX

  std::string parenthesized(const std::string& text) const {
    return latex ? "\\left(" + text + "\\right)" : "(" + text + ")";
  }
  std::string number(const GiNaC::numeric& x) const {
    std::ostringstream out;
    if (latex && !x.is_integer()) {
      out << (x.is_negative() ? "-" : "") << "\\frac{" << GiNaC::abs(x.numer()) << "}{" << x.denom() << "}";
    } else {
      out << x;
    }
    return out.str();
  }

  // `sign` * e; only a sum takes -1 (the canonical sign of a factor sum). Parenthesized where its
  // level (0 sum, 1 product, 2 power, 3 atom) is below the context's.
  std::string print(const ex& e, int context, int sign = 1) {
    const Printed p = printed(e, sign);
    return p.level < context ? parenthesized(p.text) : p.text;
  }

 private:
  struct Printed {
    std::string text;
    int level;
  };

  Printed printed(const ex& e, int sign) {
    if (GiNaC::is_exactly_a<GiNaC::add>(e)) return {sum(e, sign), 0};
    if (GiNaC::is_exactly_a<GiNaC::mul>(e)) return {product(e), 1};
    if (is_integer_power_of_sum(e)) return power_of_sum(e);
    if (GiNaC::is_exactly_a<GiNaC::power>(e)) return power(e);
    if (GiNaC::is_a<GiNaC::function>(e)) return {function(e), 3};
    if (GiNaC::is_exactly_a<GiNaC::symbol>(e)) {
      const std::string& name = GiNaC::ex_to<GiNaC::symbol>(e).get_name();
      if (!latex) return {name, 3};
      const auto given = names ? names->find(e) : LatexNames::const_iterator();
      return {names && given != names->end() ? given->second : latex_name(name), 3};
    }
    if (GiNaC::is_exactly_a<GiNaC::numeric>(e)) {
      const GiNaC::numeric& x = GiNaC::ex_to<GiNaC::numeric>(e);
      return {number(x), x.is_negative() ? 0 : (x.is_integer() ? 3 : 1)};
    }
    std::ostringstream out;
    out << e;
    return {latex && out.str() == "Pi" ? "\\pi" : out.str(), 3};
  }

  std::string sum(const ex& e, int sign) {
    std::string text;
    const std::vector<ex> terms = order.operands(e, sign);
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const std::string t = print(sign < 0 ? ex(-terms[i]) : terms[i], 0);
      if (i > 0) text += (t[0] == '-') ? " - " + t.substr(1) : " + " + t;
      else text = t;
    }
    return text;
  }

  // One factor of a product: into the numerator (`above`) or the denominator (`below`), its
  // number and any sign carried out of a sum into `coefficient`.
  void factor(const ex& f, GiNaC::numeric& coefficient, std::vector<std::string>& above,
              std::vector<std::string>& below) {
    if (GiNaC::is_exactly_a<GiNaC::numeric>(f)) {
      coefficient *= GiNaC::ex_to<GiNaC::numeric>(f);
    } else if (GiNaC::is_exactly_a<GiNaC::add>(f)) {
      const int s = order.sign(f);
      if (s < 0) coefficient = -coefficient;
      above.push_back(print(f, 1, s));
    } else if (is_integer_power_of_sum(f)) {
      // (sum)^k with the sum in its canonical sign; an odd k carries the sign out.
      const int s = order.sign(f.op(0));
      const long k = GiNaC::ex_to<GiNaC::numeric>(f.op(1)).to_long();
      if (s < 0 && k % 2 != 0) coefficient = -coefficient;
      const std::string base = parenthesized(print(f.op(0), 0, s));
      const long power = k < 0 ? -k : k;
      const std::string text = power == 1 ? base
                               : latex    ? "{" + base + "}^{" + std::to_string(power) + "}"
                                          : base + "^" + std::to_string(power);
      (k < 0 ? below : above).push_back(text);
    } else if (GiNaC::is_exactly_a<GiNaC::power>(f) && GiNaC::is_exactly_a<GiNaC::numeric>(f.op(1)) &&
               GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_negative()) {
      below.push_back(print(GiNaC::pow(f.op(0), -f.op(1)), latex ? 1 : 2));
    } else {
      above.push_back(print(f, 1));
    }
  }

  std::string product(const ex& e) {
    const std::string times = latex ? " " : "*";
    std::vector<std::string> above, below;
    GiNaC::numeric coefficient = 1;
    for (const ex& f : order.operands(e)) factor(f, coefficient, above, below);
    const bool negative = coefficient.is_negative();
    coefficient = GiNaC::abs(coefficient);
    if (coefficient.numer() != 1) above.insert(above.begin(), number(coefficient.numer()));
    if (coefficient.denom() != 1) below.insert(below.begin(), number(coefficient.denom()));
    std::string num, den;
    for (std::size_t i = 0; i < above.size(); ++i) num += (i ? times : "") + above[i];
    for (std::size_t i = 0; i < below.size(); ++i) den += (i ? times : "") + below[i];
    if (num.empty()) num = "1";
    std::string text = num;
    if (!below.empty()) {
      text = latex ? "\\frac{" + num + "}{" + den + "}" : num + "/" + (below.size() > 1 ? "(" + den + ")" : den);
    }
    return negative ? "-" + text : text;
  }

  Printed power_of_sum(const ex& e) {
    const int s = order.sign(e.op(0));
    const long k = GiNaC::ex_to<GiNaC::numeric>(e.op(1)).to_long();
    const bool negative = s < 0 && k % 2 != 0;
    const std::string base = parenthesized(print(e.op(0), 0, s));
    return {(negative ? "-" : "") +
                (latex ? "{" + base + "}^{" + print(e.op(1), 0) + "}" : base + "^" + print(e.op(1), 3)),
            negative ? 1 : 2};
  }

  Printed power(const ex& e) {
    if (latex && e.op(1) == GiNaC::numeric(1, 2)) return {"\\sqrt{" + print(e.op(0), 0) + "}", 3};
    return {latex ? "{" + print(e.op(0), 3) + "}^{" + print(e.op(1), 0) + "}" : print(e.op(0), 3) + "^" + print(e.op(1), 3),
            2};
  }

  std::string function(const ex& e) {
    const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
    std::string arguments;
    for (std::size_t i = 0; i < e.nops(); ++i) arguments += (i ? ", " : "") + print(e.op(i), 0);
    if (!latex) return name + "(" + arguments + ")";
    const bool known = name == "sin" || name == "cos" || name == "tan" || name == "exp" || name == "log" ||
                       name == "sinh" || name == "cosh" || name == "tanh";
    return (known ? "\\" + name : "\\operatorname{" + name + "}") + parenthesized(arguments);
  }
};

}  // namespace

std::string to_text(const GiNaC::matrix& M) {
  std::string text = "[";
  for (unsigned i = 0; i < M.rows(); ++i) {
    text += i ? ",[" : "[";
    for (unsigned j = 0; j < M.cols(); ++j) text += (j ? "," : "") + to_text(M(i, j));
    text += "]";
  }
  return text + "]";
}

std::string to_text(const ex& e) {
  Printer printer;
  return printer.print(e, 0);
}

std::string to_latex(const ex& e, const LatexNames& names) {
  Printer printer;
  printer.latex = true;
  printer.names = &names;
  return printer.print(e, 0);
}

}  // namespace hofa


namespace hofa {
namespace {

// Greedy factoring of sums: the factor shared by most terms is taken out, recursively.
class Factorer {
 public:
  ex run(const ex& e) {
    if (const auto found = memo_.find(e); found != memo_.end()) return found->second;
    ex result = e;
    if (GiNaC::is_exactly_a<GiNaC::add>(e)) {
      result = factor_sum(e);
    } else if (GiNaC::is_exactly_a<GiNaC::mul>(e) || GiNaC::is_exactly_a<GiNaC::power>(e) || GiNaC::is_a<GiNaC::function>(e)) {
      result = e.map(mapper_);
    }
    memo_.emplace(e, result);
    return result;
  }

  // For map(): GiNaC calls this on each operand.
  struct Mapper : GiNaC::map_function {
    explicit Mapper(Factorer& f) : factorer(f) {}
    ex operator()(const ex& e) override { return factorer.run(e); }
    Factorer& factorer;
  };

 private:
  static std::vector<ex> factors_of(const ex& term) {
    std::vector<ex> factors;
    const auto take = [&](const ex& f) {
      if (GiNaC::is_exactly_a<GiNaC::numeric>(f)) return;
      if (GiNaC::is_exactly_a<GiNaC::power>(f) && GiNaC::is_exactly_a<GiNaC::numeric>(f.op(1)) &&
          GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_pos_integer()) {
        factors.push_back(f.op(0));  // x^k shares x
      } else {
        factors.push_back(f);
      }
    };
    if (GiNaC::is_exactly_a<GiNaC::mul>(term)) {
      for (std::size_t i = 0; i < term.nops(); ++i) take(term.op(i));
    } else {
      take(term);
    }
    return factors;
  }

  ex factor_sum(const ex& sum) {
    std::vector<ex> terms;
    for (std::size_t i = 0; i < sum.nops(); ++i) terms.push_back(sum.op(i));
    // The factor in most terms (at least two), ties broken by canonical key.
    std::map<std::string, std::pair<int, ex>> counts;
    for (const ex& t : terms) {
      std::set<std::string> seen;
      for (const ex& f : factors_of(t)) {
        GiNaC::numeric unused = 1;
        const std::string key = GiNaC::is_exactly_a<GiNaC::add>(f) ? order_.key(order_.sign(f) < 0 ? ex(-f) : f) : order_.key(f);
        if (!seen.insert(key).second) continue;
        auto& entry = counts[key];
        if (entry.first == 0) entry.second = f;
        ++entry.first;
      }
    }
    const std::pair<int, ex>* best = nullptr;
    for (const auto& [key, entry] : counts)
      if (entry.first >= 2 && (!best || entry.first > best->first)) best = &entry;
    if (!best) {
      ex result = 0;
      for (const ex& t : terms) result += t.map(mapper_);
      return result;
    }
    const ex f = best->second;
    ex inside = 0, outside = 0;
    for (const ex& t : terms) {
      bool has = false;
      for (const ex& g : factors_of(t)) has = has || g.is_equal(f) || (GiNaC::is_exactly_a<GiNaC::add>(f) && (g + f).is_zero());
      if (has) {
        inside += t / f;
      } else {
        outside += t;
      }
    }
    return run(f) * run(inside) + run(outside);
  }

  CanonicalOrder order_;
  Mapper mapper_{*this};
  std::map<ex, ex, GiNaC::ex_is_less> memo_;
};

}  // namespace

GiNaC::ex factor_common(const GiNaC::ex& e) {
  Factorer factorer;
  return factorer.run(e);
}

}  // namespace hofa
