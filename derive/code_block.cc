#include "code_block.h"

#include <cassert>
#include <charconv>
#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace hofa {
namespace {

using GiNaC::ex;

bool is_atom(const ex& e) {
  return GiNaC::is_a<GiNaC::symbol>(e) || GiNaC::is_a<GiNaC::numeric>(e) || GiNaC::is_a<GiNaC::constant>(e);
}

const std::map<std::string, std::string>& cpp_functions() {
  static const std::map<std::string, std::string> table = {
      {"sin", "std::sin"},   {"cos", "std::cos"},   {"tan", "std::tan"},     {"asin", "std::asin"},
      {"acos", "std::acos"}, {"atan", "std::atan"}, {"atan2", "std::atan2"}, {"sinh", "std::sinh"},
      {"cosh", "std::cosh"}, {"tanh", "std::tanh"}, {"exp", "std::exp"},     {"log", "std::log"},
      {"abs", "std::abs"},
  };
  return table;
}

}  // namespace

std::string double_literal(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

void CodeBlock::count(const ex& e) {
  if (available_.count(e) || is_atom(e)) return;
  if (++uses_[e] > 1) return;
  for (std::size_t i = 0; i < e.nops(); ++i) count(e.op(i));
}

std::vector<std::string> CodeBlock::compute(const std::vector<ex>& expressions) {
  uses_.clear();
  for (const ex& e : expressions) count(e);
  std::vector<std::string> texts;
  for (const ex& e : expressions) {
    if (available_.count(e) || is_atom(e)) {
      texts.push_back(use(e));
    } else if (uses_[e] >= 2) {  // also used inside another expression of this block
      const std::string name = "t" + std::to_string(next_temporary_++);
      define(name, e);
      texts.push_back(name);
    } else {
      const Printed p = print(e);
      operations_ += p.operations;
      texts.push_back(p.text);
    }
  }
  return texts;
}

void CodeBlock::define(const std::string& name, const ex& e) {
  std::string text;
  if (available_.count(e) || is_atom(e)) {
    text = use(e);
  } else {
    const Printed p = print(e);
    operations_ += p.operations;
    text = p.text;
  }
  text_ += "  const double " + name + " = " + text + ";\n";
  available_[e] = name;
}

void CodeBlock::line(const std::string& code, int operations) {
  text_ += "  " + code + "\n";
  operations_ += operations;
}

std::string CodeBlock::use(const ex& e) {
  if (const auto found = available_.find(e); found != available_.end()) return found->second;
  if (const auto found = declared_.find(e); found != declared_.end()) {
    const auto [name, source, operations] = found->second;
    text_ += "  const double " + name + " = " + source + ";\n";
    operations_ += operations;
    available_[e] = name;
    declared_.erase(found);
    return name;
  }
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    const GiNaC::numeric& x = GiNaC::ex_to<GiNaC::numeric>(e);
    if (!x.is_real()) throw std::logic_error("CodeBlock: complex constant " + std::to_string(x.real().to_double()));
    const std::string literal = double_literal(x.to_double());
    return x.is_negative() ? "(" + literal + ")" : literal;
  }
  if (GiNaC::is_a<GiNaC::constant>(e)) return double_literal(GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e)).to_double());
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    throw std::logic_error("CodeBlock: unbound symbol " + GiNaC::ex_to<GiNaC::symbol>(e).get_name());
  }
  const Printed p = print(e);
  if (uses_[e] >= 2) {
    const std::string name = "t" + std::to_string(next_temporary_++);
    text_ += "  const double " + name + " = " + p.text + ";\n";
    operations_ += p.operations;
    available_[e] = name;
    return name;
  }
  operations_ += p.operations;
  return p.is_sum ? "(" + p.text + ")" : p.text;
}

std::string CodeBlock::factor_text(const ex& e) {
  const std::string text = use(e);
  return (!text.empty() && text[0] == '-') ? "(" + text + ")" : text;
}

// base * base * ... (exponent factors); a compound base is computed once first.
std::string CodeBlock::repeated(const ex& base, long exponent, int* operations) {
  std::string b;
  if (exponent >= 2 && !is_atom(base) && !available_.count(base)) {
    const std::string name = "t" + std::to_string(next_temporary_++);
    define(name, base);
    b = name;
  } else {
    b = factor_text(base);
  }
  std::string text = b;
  for (long i = 1; i < exponent; ++i) text += " * " + b;
  *operations += static_cast<int>(exponent - 1);
  return text;
}

CodeBlock::Printed CodeBlock::print_product(const ex& e, bool* negative) {
  GiNaC::numeric coefficient = 1;
  std::vector<ex> numerator, denominator;
  const auto take = [&](const ex& f) {
    if (GiNaC::is_a<GiNaC::numeric>(f)) {
      coefficient *= GiNaC::ex_to<GiNaC::numeric>(f);
    } else if (GiNaC::is_a<GiNaC::power>(f) && GiNaC::is_a<GiNaC::numeric>(f.op(1)) &&
               GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_integer() &&
               GiNaC::ex_to<GiNaC::numeric>(f.op(1)).is_negative()) {
      denominator.push_back(GiNaC::pow(f.op(0), -f.op(1)));
    } else {
      numerator.push_back(f);
    }
  };
  if (GiNaC::is_a<GiNaC::mul>(e)) {
    for (const ex& f : order_.operands(e)) take(f);
  } else {
    take(e);
  }
  *negative = coefficient.is_negative();
  coefficient = GiNaC::abs(coefficient);

  Printed p;
  std::vector<std::string> parts;
  if (coefficient != 1 || numerator.empty()) parts.push_back(double_literal(coefficient.to_double()));
  const int before = operations_;
  for (const ex& f : numerator) {
    parts.push_back(factor_text(f));
  }
  for (std::size_t i = 0; i < parts.size(); ++i) p.text += (i ? " * " : "") + parts[i];
  p.operations += static_cast<int>(parts.size()) - 1;
  if (!denominator.empty()) {
    std::string below;
    for (std::size_t i = 0; i < denominator.size(); ++i) {
      std::string f;
      const ex& d = denominator[i];
      if (GiNaC::is_a<GiNaC::power>(d) && GiNaC::ex_to<GiNaC::numeric>(d.op(1)).is_pos_integer()) {
        f = repeated(d.op(0), GiNaC::ex_to<GiNaC::numeric>(d.op(1)).to_long(), &p.operations);
      } else {
        f = factor_text(d);
      }
      below += (i ? " * " : "") + f;
    }
    const bool compound = below.find_first_of("*/ ") != std::string::npos;
    p.text += " / " + (compound ? "(" + below + ")" : below);
    p.operations += static_cast<int>(denominator.size());
  }
  // Operations of factors emitted inline were added to operations_ by use(); move them here.
  p.operations += operations_ - before;
  operations_ = before;
  return p;
}

CodeBlock::Printed CodeBlock::print(const ex& e) {
  Printed p;
  const int before = operations_;
  if (GiNaC::is_a<GiNaC::add>(e)) {
    p.is_sum = true;
    const std::vector<ex> terms = order_.operands(e);
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const ex& term = terms[i];
      bool negative = false;
      std::string text;
      if (GiNaC::is_a<GiNaC::mul>(term) || GiNaC::is_a<GiNaC::numeric>(term)) {
        const Printed t = print_product(term, &negative);
        text = t.text;
        p.operations += t.operations;
      } else {
        text = use(term);
      }
      if (i == 0) {
        p.text = negative ? "-" + text : text;
        if (negative) ++p.operations;
      } else {
        p.text += (negative ? " - " : " + ") + text;
        ++p.operations;
      }
    }
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    bool negative = false;
    const Printed t = print_product(e, &negative);
    p.text = negative ? "-" + t.text : t.text;
    p.operations += t.operations + (negative ? 1 : 0);
  } else if (GiNaC::is_a<GiNaC::power>(e)) {
    const ex& base = e.op(0);
    const ex& exponent = e.op(1);
    const GiNaC::numeric* k =
        GiNaC::is_a<GiNaC::numeric>(exponent) ? &GiNaC::ex_to<GiNaC::numeric>(exponent) : nullptr;
    if (k && k->is_integer() && k->is_positive()) {
      p.text = repeated(base, k->to_long(), &p.operations);
    } else if (k && k->is_integer()) {
      bool unused = false;
      const Printed t = print_product(e, &unused);
      p.text = t.text;
      p.operations += t.operations;
    } else if (k && *k == GiNaC::numeric(1, 2)) {
      p.text = "std::sqrt(" + use(base) + ")";
      p.operations += 1;
    } else if (k && *k == GiNaC::numeric(-1, 2)) {
      p.text = "1.0 / std::sqrt(" + use(base) + ")";
      p.operations += 2;
    } else {
      p.text = "std::pow(" + use(base) + ", " + use(exponent) + ")";
      p.operations += 1;
    }
  } else if (GiNaC::is_a<GiNaC::function>(e)) {
    const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
    const auto found = cpp_functions().find(name);
    if (found == cpp_functions().end()) throw std::logic_error("CodeBlock: no C++ for function " + name);
    p.text = found->second + "(";
    for (std::size_t i = 0; i < e.nops(); ++i) p.text += (i ? ", " : "") + use(e.op(i));
    p.text += ")";
    p.operations += 1;
  } else {
    p.text = use(e);
  }
  p.operations += operations_ - before;
  operations_ = before;
  return p;
}

}  // namespace hofa
