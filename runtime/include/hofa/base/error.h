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

// Text from a spec, an MJCF file, a shard or a path, as shown on a terminal: every control
// character becomes '?', so no escape sequence can retitle, clear or rewrite it. That covers the
// C0 controls and DEL, the C1 controls in either form (U+0080..U+009F in UTF-8, e.g. U+009B, a
// CSI, or the raw bytes 0x80..0x9F) and any byte that is not part of well-formed UTF-8. Line
// breaks stay only where a message lists lines.
inline std::string printable(const std::string& text, bool keep_line_breaks = false) {
  std::string shown;
  shown.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u < 0x80) {
      shown += (u < 0x20 && !(keep_line_breaks && u == '\n')) || u == 0x7f ? '?' : text[i];
      ++i;
      continue;
    }
    // A UTF-8 sequence: its length from the lead byte, its continuation bytes 10xxxxxx, the
    // shortest form only (no overlong encodings, no surrogates, nothing past U+10FFFF).
    const std::size_t length = u >= 0xc2 && u <= 0xdf ? 2 : u >= 0xe0 && u <= 0xef ? 3 : u >= 0xf0 && u <= 0xf4 ? 4 : 0;
    bool well_formed = length > 0 && i + length <= text.size();
    unsigned code = length == 2 ? u & 0x1fu : length == 3 ? u & 0x0fu : u & 0x07u;
    for (std::size_t k = 1; well_formed && k < length; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      well_formed = (c & 0xc0) == 0x80;
      code = (code << 6) | (c & 0x3fu);
    }
    well_formed = well_formed && !(length == 3 && (code < 0x800 || (code >= 0xd800 && code <= 0xdfff))) &&
                  !(length == 4 && (code < 0x10000 || code > 0x10ffff));
    if (!well_formed || code <= 0x9f) {  // a stray byte, or a C1 control
      shown += '?';
      i += well_formed ? length : 1;
      continue;
    }
    shown.append(text, i, length);
    i += length;
  }
  return shown;
}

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

  SourceLocation where_;
  std::string message_;
};

}  // namespace hofa
