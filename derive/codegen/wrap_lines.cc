#include "codegen/wrap_lines.h"

#include <cctype>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <vector>

namespace hofa {
namespace {

constexpr std::size_t npos = std::string::npos;

// The columns of s[from, to): UTF-8 code points, so that `§` or `≥` in a comment counts once.
std::size_t width(std::string_view s, std::size_t from = 0, std::size_t to = npos) {
  if (to > s.size()) to = s.size();
  std::size_t n = 0;
  for (std::size_t i = from; i < to; ++i) n += (static_cast<unsigned char>(s[i]) & 0xC0) != 0x80;
  return n;
}

bool is_word(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// Whether the line ends in a line splice, `\` (or the trigraph `??/` of C++ before 17): it
// continues on the next line, so it is neither broken nor moved.
bool spliced(std::string_view line) {
  return (!line.empty() && line.back() == '\\') || (line.size() >= 3 && line.compare(line.size() - 3, 3, "?\?/") == 0);
}

// The start of the identifier or number that ends just before `end`.
std::size_t word_start(const std::string& line, std::size_t end) {
  while (end > 0 && is_word(line[end - 1])) --end;
  return end;
}

// What a line begins inside of, carried over from the lines before it.
struct Carry {
  bool block_comment = false;
  bool raw_string = false;
  std::string raw_end;  // `)delim"`, which ends the raw string
};

// A place a code line may break: the piece before ends at `cut`, the next one starts at
// `resume` (the space between them dropped). `depth` brackets are open there; `rank` is 0 after
// a comma, 1 before ` + ` or ` - `, 2 before ` * ` or ` / ` (the lower, the looser it binds).
struct Break {
  std::size_t cut;
  std::size_t resume;
  std::size_t depth;
  int rank;
};

// A code line's places to break, left to right, and where its trailing `//` comment starts.
struct Scan {
  std::vector<Break> breaks;
  std::size_t comment = npos;
};

// After the string literal that starts at line[i] (`"`): the index past it, or, for a raw string
// that goes on past the line, past its opening with `carry` saying so.
std::size_t after_string(const std::string& line, std::size_t i, Carry& carry) {
  const std::size_t w = word_start(line, i);
  const std::string prefix = line.substr(w, i - w);
  if (prefix == "R" || prefix == "u8R" || prefix == "uR" || prefix == "UR" || prefix == "LR") {
    const std::size_t paren = line.find('(', i + 1);
    if (paren != npos) {
      carry.raw_string = true;
      carry.raw_end = ")" + line.substr(i + 1, paren - i - 1) + "\"";
      return paren + 1;
    }
  }
  for (++i; i < line.size() && line[i] != '"'; i += line[i] == '\\' ? 2 : 1) {
  }
  return i + 1;
}

// After the `'` at line[i]: past a character literal, or past a digit separator (1'000).
std::size_t after_quote(const std::string& line, std::size_t i) {
  const std::size_t w = word_start(line, i);
  if (w < i && std::isdigit(static_cast<unsigned char>(line[w]))) return i + 1;
  for (++i; i < line.size() && line[i] != '\''; i += line[i] == '\\' ? 2 : 1) {
  }
  return i + 1;
}

// Whether line[i] opens or closes a bracket (a template's <> too), kept in `open`.
bool track_bracket(const std::string& line, std::size_t i, std::vector<char>& open) {
  const char c = line[i];
  const char next = i + 1 < line.size() ? line[i + 1] : '\0';
  if (c == '(' || c == '[' || c == '{') {
    open.push_back(c);
  } else if (c == '<' && i > 0 && is_word(line[i - 1]) && next != '\0' && next != ' ' && next != '<' && next != '=') {
    open.push_back('<');  // a template's argument list: Matrix<double, 3, 1>
  } else if (c == '>' && !open.empty() && open.back() == '<' && line[i - 1] != '-') {
    open.pop_back();
  } else if (c == ')' || c == ']' || c == '}') {
    const char opener = c == ')' ? '(' : c == ']' ? '[' : '{';
    while (!open.empty() && open.back() == '<') open.pop_back();
    if (!open.empty() && open.back() == opener) open.pop_back();
  } else {
    return false;
  }
  return true;
}

// Scans `line`, leaving in `carry` what the next line begins inside of.
Scan scan(const std::string& line, Carry& carry) {
  Scan result;
  std::vector<Break>& breaks = result.breaks;
  std::vector<char> open;  // the brackets open at this point, innermost last
  const std::size_t n = line.size();
  std::size_t i = 0;
  while (i < n) {
    if (carry.block_comment) {
      const std::size_t end = line.find("*/", i);
      if (end == npos) break;
      carry.block_comment = false;
      i = end + 2;
      continue;
    }
    if (carry.raw_string) {
      const std::size_t end = line.find(carry.raw_end, i);
      if (end == npos) break;
      carry.raw_string = false;
      i = end + carry.raw_end.size();
      continue;
    }
    const char c = line[i];
    const char next = i + 1 < n ? line[i + 1] : '\0';
    if (c == '/' && next == '/') {  // the rest is a comment, whole
      result.comment = i;
      break;
    }
    if (c == '/' && next == '*') {
      carry.block_comment = true;
      i += 2;
      continue;
    }
    if (c == '"') {
      i = after_string(line, i, carry);
      continue;
    }
    if (c == '\'') {
      i = after_quote(line, i);
      continue;
    }
    if (track_bracket(line, i, open)) {
    } else if (c == ',' && next == ' ') {
      breaks.push_back({i + 1, i + 2, open.size(), 0});
    } else if (c == ' ' && i > 0 && next != '\0' && std::strchr("+-*/", next) != nullptr && i + 2 < n &&
               line[i + 2] == ' ') {
      // a binary operator: after an operand, with a space on each side
      const char before = line[i - 1];
      if (is_word(before) || before == ')' || before == ']' || before == '.' || before == '"' || before == '\'') {
        breaks.push_back({i, i + 1, open.size(), next == '+' || next == '-' ? 1 : 2});
      }
    }
    ++i;
  }
  return result;
}

// `line` broken at `breaks` into pieces that fit where they can; the pieces after the first
// are indented 4 spaces more than the line.
std::vector<std::string> split(const std::string& line, const std::vector<Break>& breaks, std::size_t columns) {
  const std::string continuation = line.substr(0, line.find_first_not_of(" \t")) + "    ";
  std::vector<std::string> pieces;
  std::string lead;  // what the current piece is written after: nothing, then the continuation indent
  std::size_t start = 0;
  while (width(lead) + width(line, start) > columns) {
    // Of the places that fit, the outermost, the loosest, the rightmost; else the first place.
    // The breaks are in order, so the width up to each grows: one pass, stopping at the first
    // that does not fit.
    const std::size_t used = width(lead);
    const Break* best = nullptr;
    std::size_t piece = 0, at = start;
    for (const Break& b : breaks) {
      if (b.cut <= start) continue;
      piece += width(line, at, b.cut);
      at = b.cut;
      if (used + piece > columns) break;
      if (best == nullptr || b.depth < best->depth || (b.depth == best->depth && b.rank <= best->rank)) best = &b;
    }
    if (best == nullptr) {
      for (const Break& b : breaks) {
        if (b.cut > start) {
          best = &b;
          break;
        }
      }
    }
    if (best == nullptr) break;
    pieces.push_back(lead + line.substr(start, best->cut - start));
    start = best->resume;
    lead = continuation;
  }
  pieces.push_back(lead + line.substr(start));
  return pieces;
}

// The prefix of a `//` comment line up to its first word (indentation, slashes, the spaces
// after them); empty if `line` is no comment line or has no word.
std::string comment_prefix(const std::string& line) {
  const std::size_t slashes = line.find_first_not_of(" \t");
  if (slashes == npos || line.compare(slashes, 2, "//") != 0) return {};
  const std::size_t body = line.find_first_not_of(' ', line.find_first_not_of('/', slashes));
  return body == npos ? std::string() : line.substr(0, body);
}

// Whether comment line `line` continues the paragraph of `before`: the same prefix, `before`
// does not end a sentence (. ! ? :), and `line` is no label (`operations: 12`, `Note: ...`)
// or list item (`- `, `* `, `+ `).
bool continues(const std::string& before, const std::string& line, const std::string& prefix) {
  if (comment_prefix(line) != prefix || spliced(before) || spliced(line)) return false;
  const std::size_t last = before.find_last_not_of(' ');
  if (std::strchr(".!?:", before[last]) != nullptr) return false;
  std::size_t end = line.find(' ', prefix.size());
  if (end == npos) end = line.size();
  const std::string word = line.substr(prefix.size(), end - prefix.size());
  return word.back() != ':' && word != "-" && word != "*" && word != "+";
}

// The comment lines of one paragraph (one prefix) re-flowed by words, greedily: each piece
// keeps the prefix; spaces within a line are kept, lines join with one space.
std::vector<std::string> reflow(const std::vector<std::string>& lines, const std::string& prefix,
                                std::size_t columns) {
  std::vector<std::string> pieces;
  std::string current;
  for (const std::string& line : lines) {
    for (std::size_t i = prefix.size(); i < line.size();) {
      const std::size_t word = line.find_first_not_of(' ', i);
      if (word == npos) break;  // trailing spaces: dropped
      std::size_t end = line.find(' ', word);
      if (end == npos) end = line.size();
      const std::string space = i == prefix.size() ? " " : line.substr(i, word - i);
      const std::string text = line.substr(word, end - word);
      if (current.empty()) {
        current = prefix + text;
      } else if (width(current) + width(space) + width(text) <= columns) {
        current += space + text;
      } else {
        pieces.push_back(current);
        current = prefix + text;
      }
      i = end;
    }
  }
  pieces.push_back(current);
  return pieces;
}

// A code line broken to fit; if its trailing comment still does not fit, the comment goes on
// a line (or a paragraph) of its own above the code.
std::vector<std::string> wrap_code(const std::string& line, const Scan& scanned, std::size_t columns) {
  std::vector<std::string> pieces = split(line, scanned.breaks, columns);
  if (width(pieces.back()) <= columns || scanned.comment == npos) return pieces;
  const std::string indent = line.substr(0, line.find_first_not_of(" \t"));
  const std::string comment = indent + line.substr(scanned.comment);
  const std::string prefix = comment_prefix(comment);
  if (prefix.empty()) return pieces;
  const std::string code = line.substr(0, line.find_last_not_of(' ', scanned.comment - 1) + 1);
  pieces = width(comment) <= columns ? std::vector<std::string>{comment} : reflow({comment}, prefix, columns);
  for (const std::string& piece : split(code, scanned.breaks, columns)) pieces.push_back(piece);
  return pieces;
}

}  // namespace

std::string wrap_lines(const std::string& text, int columns) {
  if (columns < 1) return text;
  const auto limit = static_cast<std::size_t>(columns);
  // The lines without their endings, as views of `text`; a CRLF ending stays CRLF, a last line
  // without one stays so.
  std::vector<std::string_view> lines;
  std::vector<bool> carriage;
  const std::string_view all(text);
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == npos) end = text.size();
    const bool cr = end > pos && text[end - 1] == '\r';
    lines.push_back(all.substr(pos, end - pos - (cr ? 1 : 0)));
    carriage.push_back(cr);
    pos = end + 1;
  }
  const bool final_newline = !text.empty() && text.back() == '\n';
  std::string out;
  out.reserve(text.size() + text.size() / 16);
  Carry carry;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t at = i;
    const bool inside = carry.block_comment || carry.raw_string;  // within a comment or a string
    const bool fits = lines[i].size() <= limit || width(lines[i]) <= limit;  // bytes >= columns
    // A line that fits and cannot open a comment or a raw string leaves the carry as it is: most
    // lines, copied as they are.
    const bool plain = !inside && lines[i].find("/*") == npos && lines[i].find("R\"") == npos;
    const char* ending = carriage[at] ? "\r\n" : "\n";
    if (fits && plain) {
      out += lines[i];
      if (i + 1 < lines.size() || final_newline) out += ending;
      continue;
    }
    std::vector<std::string> pieces;
    const std::string line(lines[i]);
    const bool continued = i > 0 && spliced(lines[i - 1]);  // the rest of the line before
    const Scan scanned = scan(line, carry);
    const std::size_t first = line.find_first_not_of(" \t");
    const std::string prefix = inside ? std::string() : comment_prefix(line);
    if (inside || continued || first == npos || fits || line[first] == '#' || spliced(line)) {
      pieces = {line};  // fits, or may not be broken (a preprocessor line, a splice, a raw string)
    } else if (!prefix.empty()) {
      std::vector<std::string> paragraph = {line};
      while (i + 1 < lines.size() && continues(paragraph.back(), std::string(lines[i + 1]), prefix)) {
        paragraph.emplace_back(lines[++i]);
      }
      pieces = reflow(paragraph, prefix, limit);
    } else if (line.compare(first, 2, "//") == 0) {
      pieces = {line};  // a comment of slashes alone
    } else {
      pieces = wrap_code(line, scanned, limit);
    }
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      out += pieces[k];
      if (k + 1 < pieces.size() || i + 1 < lines.size() || final_newline) out += ending;
    }
  }
  return out;
}

}  // namespace hofa
