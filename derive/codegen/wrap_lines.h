// Line wrapping for the generated C++ header, so that it reads in an editor and a review tool.
#pragma once

#include <string>

namespace hofa {

// `text` (C++ source) with every line wider than `columns` (counted in UTF-8 code points)
// broken into lines that fit where it can be:
//  - a code line at a space after a comma or before a binary ` + `, ` - `, ` * `, ` / `: of the
//    places that fit, the outermost (in (), [], {} and template <>), then the loosest (a comma,
//    then + and -), then the rightmost. Continuation lines are indented 4 spaces more than the
//    line. Never inside a string or character literal, a raw string or a comment; a trailing
//    `// ...` stays on the last piece, or, if that still does not fit, goes above the code;
//  - a `//` comment line re-flowed by words with its own indentation and `// ` prefix, together
//    with the lines that continue its paragraph (the same prefix, not after a line that ends a
//    sentence, not a label such as `operations: 12` or a list item);
//  - never a preprocessor line or a line that ends in a splice (`\`).
// A line with no place to break (one long token) stays as it is. Deterministic; lines that
// fit, CRLF line endings and a missing final newline are kept byte for byte.
[[nodiscard]] std::string wrap_lines(const std::string& text, int columns);

}  // namespace hofa
