// The one error policy of hofa.
//
// Bad user input (a spec that does not parse, a model the method refuses) throws
// hofa::Error, whose what() is a compiler-style diagnostic: "SPEC:LINE:COL: error: ..."
// when a place in the spec is to blame, "SPEC: error: ..." otherwise. The CLI prints it
// and exits non-zero; nothing is written. Broken internal invariants are assert()s.
#pragma once

#include <stdexcept>
#include <string>

namespace hofa {

// A place in a spec file. Line and column are 1-based; line 0 means "the whole file".
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;

  // The same file, `offset` characters to the right (inside an expression).
  [[nodiscard]] SourceLocation shifted(int offset) const {
    return {file, line, line == 0 ? 0 : column + offset};
  }
};

class Error : public std::runtime_error {
 public:
  Error(const SourceLocation& where, const std::string& message)
      : std::runtime_error(format(where, message)), where_(where), message_(message) {}

  [[nodiscard]] const SourceLocation& where() const { return where_; }
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  static std::string format(const SourceLocation& where, const std::string& message) {
    std::string prefix = printable(where.file, false);
    if (where.line > 0) prefix += ":" + std::to_string(where.line) + ":" + std::to_string(where.column);
    return (prefix.empty() ? "" : prefix + ": ") + "error: " + printable(message, true);
  }

  // Text from a spec or a path shown on a terminal: control characters (escape sequences that
  // retitle or clear it) become '?'; line breaks stay only where a message lists lines.
  static std::string printable(std::string text, bool keep_line_breaks) {
    for (char& c : text) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && !(keep_line_breaks && c == '\n')) || u == 0x7f) c = '?';
    }
    return text;
  }

  SourceLocation where_;
  std::string message_;
};

}  // namespace hofa
