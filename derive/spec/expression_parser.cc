// Recursive-descent parser for spec expressions (see expression_parser.h). Grammar:
//   sum     := product (('+' | '-') product)*
//   product := unary (('*' | '/') unary)*
//   unary   := ('-' | '+') unary | power
//   power   := primary (('^' | '**') unary)?          right-associative, -x^2 = -(x^2)
//   primary := number | name '\''* | function '(' sum (',' sum)* ')' | '(' sum ')'
#include "spec/expression_parser.h"

#include "spec/smoothstep.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>

namespace hofa {
namespace {

using GiNaC::ex;

using Function1 = ex (*)(const ex&);

const std::map<std::string, Function1>& unary_functions() {
  static const std::map<std::string, Function1> table = {
      {"sin", [](const ex& a) -> ex { return GiNaC::sin(a); }},
      {"cos", [](const ex& a) -> ex { return GiNaC::cos(a); }},
      {"tan", [](const ex& a) -> ex { return GiNaC::tan(a); }},
      {"asin", [](const ex& a) -> ex { return GiNaC::asin(a); }},
      {"acos", [](const ex& a) -> ex { return GiNaC::acos(a); }},
      {"atan", [](const ex& a) -> ex { return GiNaC::atan(a); }},
      {"sinh", [](const ex& a) -> ex { return GiNaC::sinh(a); }},
      {"cosh", [](const ex& a) -> ex { return GiNaC::cosh(a); }},
      {"tanh", [](const ex& a) -> ex { return GiNaC::tanh(a); }},
      {"exp", [](const ex& a) -> ex { return GiNaC::exp(a); }},
      {"log", [](const ex& a) -> ex { return GiNaC::log(a); }},
      {"sqrt", [](const ex& a) -> ex { return GiNaC::sqrt(a); }},
  };
  return table;
}

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

class Parser {
 public:
  Parser(const std::string& text, const SourceLocation& where, const Vocabulary& vocabulary)
      : text_(text), where_(where), vocabulary_(vocabulary) {}

  ex parse() {
    skip_space();
    if (at_end()) fail(pos_, "empty expression");
    ex result = sum();
    skip_space();
    if (!at_end()) fail(pos_, std::string("unexpected '") + text_[pos_] + "'");
    return result;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& message) const {
    throw Error(where_.shifted(static_cast<int>(at)), message);
  }

  bool at_end() const { return pos_ >= text_.size(); }
  void skip_space() {
    while (!at_end() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool accept(const char* token) {
    skip_space();
    const std::size_t n = std::char_traits<char>::length(token);
    if (text_.compare(pos_, n, token) != 0) return false;
    pos_ += n;
    return true;
  }
  void expect(char c) {
    skip_space();
    if (at_end()) fail(pos_, std::string("expected '") + c + "' at end of expression");
    if (text_[pos_] != c) fail(pos_, std::string("expected '") + c + "', found '" + text_[pos_] + "'");
    ++pos_;
  }

  ex sum() {
    ex result = product();
    for (;;) {
      if (accept("+")) {
        result += product();
      } else if (accept("-")) {
        result -= product();
      } else {
        return result;
      }
    }
  }

  ex product() {
    ex result = unary();
    for (;;) {
      skip_space();
      if (text_.compare(pos_, 2, "**") == 0) return result;  // handled in power()
      if (accept("*")) {
        result *= unary();
      } else if (accept("/")) {
        const std::size_t at = pos_;
        const ex divisor = unary();
        if (divisor.is_zero()) fail(at, "division by zero");
        result = evaluated(at, "division", [&] { return result / divisor; });
      } else {
        return result;
      }
    }
  }

  ex unary() {
    if (++signs_ > 1000) fail(pos_, "too many signs in a row");
    if (accept("-")) return -unary();
    if (accept("+")) return unary();
    signs_ = 0;
    return power();
  }

  ex power() {
    skip_space();
    const std::size_t base_at = pos_;
    const ex base = primary();
    if (accept("^") || accept("**")) {
      skip_space();
      const std::size_t at = pos_;
      enter(at);  // x^x^x^... nests like parentheses (it once overflowed the stack)
      const ex exponent = unary();
      --depth_;
      return raised(base_at, base, exponent, at);
    }
    return base;
  }

  ex primary() {
    skip_space();
    if (at_end()) fail(pos_, "expected an operand at end of expression");
    const char c = text_[pos_];
    if (c == '(') {
      enter(pos_);
      ++pos_;
      const ex inner = sum();
      expect(')');
      --depth_;
      return inner;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return number();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') return name();
    fail(pos_, std::string("unexpected '") + c + "'");
  }

  // A decimal literal, read exactly: 9.8 is 49/5, 1e-3 is 1/1000.
  ex number() {
    const std::size_t start = pos_;
    std::string digits;
    int exponent = 0;
    bool seen_digit = false;
    while (!at_end() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      digits += text_[pos_++];
      seen_digit = true;
    }
    if (!at_end() && text_[pos_] == '.') {
      ++pos_;
      while (!at_end() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
        digits += text_[pos_++];
        --exponent;
        seen_digit = true;
      }
    }
    if (!seen_digit) fail(start, "malformed number");
    if (!at_end() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      std::size_t p = pos_ + 1;
      int sign = 1;
      if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) sign = text_[p++] == '-' ? -1 : 1;
      if (p < text_.size() && std::isdigit(static_cast<unsigned char>(text_[p]))) {
        int e = 0;
        while (p < text_.size() && std::isdigit(static_cast<unsigned char>(text_[p]))) {
          e = e * 10 + (text_[p++] - '0');
          if (e > 400) fail(start, "number out of range (a double holds 1e-300 to 1e300)");
        }
        exponent += sign * e;
        pos_ = p;
      }
    }
    digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - 1));
    const GiNaC::numeric value = GiNaC::numeric(digits.c_str()) * GiNaC::numeric(10).power(exponent);
    // Exact here, a double in the generated code: it must stay a finite, normal one there.
    if (!value.is_zero() && (GiNaC::abs(value) > GiNaC::numeric(10).power(300) ||
                             GiNaC::abs(value) < GiNaC::numeric(10).power(-300))) {
      fail(start, "number out of range (a double holds 1e-300 to 1e300)");
    }
    return value;
  }

  ex name() {
    const std::size_t start = pos_;
    while (!at_end() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) ++pos_;
    const std::string identifier = text_.substr(start, pos_ - start);
    std::size_t primes = 0;
    while (!at_end() && text_[pos_] == '\'') {
      ++primes;
      ++pos_;
    }
    const auto known = vocabulary_.names.find(identifier);
    if (known != vocabulary_.names.end()) {
      const auto& jets = known->second;
      if (primes >= jets.size()) {
        if (jets.size() == 1) fail(start, "'" + identifier + "' has no time derivative " + vocabulary_.context);
        fail(start, "'" + text_.substr(start, pos_ - start) + "' is not available " + vocabulary_.context +
                        " (at most " + identifier + std::string(jets.size() - 1, '\'') + ")");
      }
      return jets[primes];
    }
    skip_space();
    const bool call = !at_end() && text_[pos_] == '(';
    if (call && primes == 0) return function_call(start, identifier);
    if (identifier == "Pi" && primes == 0) return GiNaC::Pi;
    std::string message = "unknown symbol '" + identifier + "' " + vocabulary_.context;
    if (const std::string rate = primed_spelling(identifier); !rate.empty()) {
      message += "; a time derivative is written with primes: " + rate;
    } else if (const std::string closest = suggestion(identifier); !closest.empty()) {
      message += "; did you mean '" + closest + "'?";
    }
    fail(start, message);
  }

  // A known name's derivative in another notation (x_dot, xdot, x_ddot, xddot) as the spec
  // writes it, with primes (x', x''), or empty.
  std::string primed_spelling(const std::string& identifier) const {
    static const std::pair<const char*, int> suffixes[] = {{"_ddot", 2}, {"ddot", 2}, {"_dot", 1}, {"dot", 1}};
    for (const auto& [suffix, primes] : suffixes) {
      const std::size_t length = std::char_traits<char>::length(suffix);
      if (identifier.size() <= length || identifier.compare(identifier.size() - length, length, suffix) != 0) continue;
      const std::string stem = identifier.substr(0, identifier.size() - length);
      const auto known = vocabulary_.names.find(stem);
      if (known != vocabulary_.names.end() && known->second.size() > 1) return stem + std::string(primes, '\'');
    }
    return "";
  }

  ex function_call(std::size_t start, const std::string& function) {
    enter(pos_);
    expect('(');
    std::vector<ex> arguments{sum()};
    while (accept(",")) arguments.push_back(sum());
    expect(')');
    --depth_;
    const auto one = unary_functions().find(function);
    if (one != unary_functions().end() && arguments.size() == 1) {
      check_constant_argument(start, function, arguments[0]);
      return evaluated(start, function, [&] { return one->second(arguments[0]); });
    }
    if (function == "smoothstep" && arguments.size() == 1) {
      if (!vocabulary_.steps) fail(start, "smoothstep is a step for references; it is not available " + vocabulary_.context);
      return evaluated(start, function, [&] { return hofa_smoothstep(0, arguments[0]); });
    }
    if (function == "abs" && arguments.size() == 1 && vocabulary_.flown) {
      return evaluated(start, function, [&] { return GiNaC::abs(arguments[0]); });
    }
    if (function == "abs" && vocabulary_.flown == false) {
      fail(start, "abs is not available " + vocabulary_.context +
                      ": it has no derivative at 0, which the derivation would take; a plant: section and a disturbance may use it");
    }
    if (function == "atan2" && arguments.size() == 2) {
      return evaluated(start, function, [&] { return GiNaC::atan2(arguments[0], arguments[1]); });
    }
    if (function == "pow" && arguments.size() == 2) return raised(start, arguments[0], arguments[1], start);
    if (one != unary_functions().end() || function == "atan2" || function == "pow" || function == "smoothstep" ||
        function == "abs") {
      fail(start, "wrong number of arguments to '" + function + "'");
    }
    fail(start, "unknown function '" + function + "'");
  }

  // One nesting level more, parentheses and function calls alike (recursion depth is bounded).
  void enter(std::size_t at) {
    if (++depth_ > kMaxDepth) fail(at, "expression nested too deeply (more than " + std::to_string(kMaxDepth) + " levels)");
  }

  // GiNaC evaluates as it builds (log(0), tan(Pi/2) are poles it throws for): a spec error here.
  template <typename Build>
  ex evaluated(std::size_t at, const std::string& what, Build build) const {
    try {
      return build();
    } catch (const std::exception& e) {
      fail(at, "'" + what + "' is undefined here (" + e.what() + ")");
    }
  }

  // A constant argument that no double can take through this function is refused here: exp(1000)
  // overflows, and sin(1e30) has a phase no double holds (GiNaC's 17-digit evalf gives 0.4754
  // where the value is -0.0901), so the default it gives would be silently wrong.
  void check_constant_argument(std::size_t at, const std::string& function, const ex& argument) const {
    for (auto it = argument.preorder_begin(); it != argument.preorder_end(); ++it)
      if (GiNaC::is_a<GiNaC::symbol>(*it)) return;
    const double limit = function == "exp" || function == "sinh" || function == "cosh" ? 700
                         : function == "sin" || function == "cos" || function == "tan" ? 1e15
                                                                                        : INFINITY;
    const ex value = evaluated(at, function, [&] { return GiNaC::evalf(argument); });
    if (!GiNaC::is_a<GiNaC::numeric>(value)) return;
    const double magnitude = GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(value)).to_double();
    if (!(magnitude <= limit)) {
      char bound[32];
      std::snprintf(bound, sizeof bound, "%g", limit);
      fail(at, "the argument of '" + function + "' is out of range (at most " + bound + " in magnitude)");
    }
  }

  // base^exponent, with the exponent bounded: symbolic expansion of (a + b)^k grows with k, and
  // a number to a number is computed exactly, so it is bounded in bits too ((((2^64)^64)^64)^64
  // would be a number of 2^24 bits, and one more power a gigabyte).
  ex raised(std::size_t base_at, const ex& base, const ex& exponent, std::size_t exponent_at) const {
    if (GiNaC::is_a<GiNaC::numeric>(exponent) && GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(exponent)) > kMaxExponent) {
      fail(exponent_at, "exponent out of range (at most " + std::to_string(kMaxExponent) + " in magnitude)");
    }
    if (GiNaC::is_a<GiNaC::numeric>(base) && GiNaC::is_a<GiNaC::numeric>(exponent)) {
      const GiNaC::numeric& b = GiNaC::ex_to<GiNaC::numeric>(base);
      const GiNaC::numeric& k = GiNaC::ex_to<GiNaC::numeric>(exponent);
      if (b.is_rational() && k.is_integer()) {
        const long bits = std::max(b.numer().int_length(), b.denom().int_length()) * GiNaC::abs(k).to_long();
        if (bits > kMaxBits) fail(base_at, "number out of range (a double holds 1e-300 to 1e300)");
      }
    }
    if (base.is_zero() && !(GiNaC::is_a<GiNaC::numeric>(exponent) && GiNaC::ex_to<GiNaC::numeric>(exponent).is_positive())) {
      fail(exponent_at, "zero to a power that is not a positive number");
    }
    return evaluated(base_at, "power", [&] { return GiNaC::pow(base, exponent); });
  }

  std::string suggestion(const std::string& identifier) const {
    std::vector<std::string> known;
    for (const auto& entry : vocabulary_.names) known.push_back(entry.first);
    return closest_name(identifier, known);
  }

  static constexpr int kMaxDepth = 100;
  static constexpr int kMaxExponent = 64;
  static constexpr long kMaxBits = 4096;

  const std::string& text_;
  SourceLocation where_;
  const Vocabulary& vocabulary_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  int signs_ = 0;
};

}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& name : known) {
    const std::size_t d = edit_distance(word, name);
    if (d < best_distance && d < word.size()) {
      best_distance = d;
      best = name;
    }
  }
  return best;
}

bool is_reserved_function(const std::string& name) {
  return unary_functions().count(name) > 0 || name == "atan2" || name == "pow" || name == "smoothstep";
}

GiNaC::ex parse_expression(const std::string& text, const SourceLocation& where,
                           const Vocabulary& vocabulary) {
  try {
    return Parser(text, where, vocabulary).parse();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // whatever GiNaC throws that the parser did not place
    throw Error(where, std::string("cannot evaluate this expression (") + e.what() + ")");
  }
}

}  // namespace hofa
