#include "spec/yaml_rules.h"

#include <yaml-cpp/eventhandler.h>

#include <hofa/error.h>

#include <algorithm>
#include <set>
#include <sstream>

namespace hofa {
namespace {

// A plain scalar that YAML 1.1 readers (PyYAML) read as a boolean and YAML 1.2 ones as text:
// yes/no/on/off in three cases. (y and n, booleans in the YAML 1.1 type repository, are text to
// PyYAML as to yaml-cpp: names such as a coordinate y stay allowed. true and false are booleans to
// every reader: the spec reader takes them where a key is a flag, and refuses them as text.)
bool is_yaml11_boolean(const std::string& s) {
  static const std::set<std::string> words = {"yes", "Yes", "YES", "no", "No", "NO",
                                              "on",  "On",  "ON",  "off", "Off", "OFF"};
  return words.count(s) > 0;
}

// A plain scalar that YAML 1.1 readers read as an octal number, [-+]?0[0-7_]+ (010 is 8 there,
// 10 to yaml-cpp and to hofa's expressions).
bool is_yaml11_octal(const std::string& s) {
  const std::size_t zero = !s.empty() && (s[0] == '-' || s[0] == '+') ? 1 : 0;
  if (s.size() < zero + 2 || s[zero] != '0') return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(zero) + 1, s.end(),
                     [](char c) { return (c >= '0' && c <= '7') || c == '_'; });
}

// One pass over the YAML events before the document is built (docs/spec.md "YAML"): a spec is
// one document, read the same by YAML 1.1 and 1.2 readers, so that yaml-cpp (which hofa reads it
// with) and PyYAML (which the tools around it may) see the same spec; each departure is refused
// at its place. No anchors or aliases: a document of aliases of aliases (570 bytes, ten levels)
// stands for 10^10 nodes, and every walk over the built document would visit them all.
class SameToEveryReader : public YAML::EventHandler {
 public:
  explicit SameToEveryReader(std::string path) : path_(std::move(path)) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      throw Error(at(mark), "a second YAML document ('---', or text after '...'); a spec is one document");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { refuse_anchor(mark, "alias (*)"); }
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    refuse_anchor(mark, "anchor (&" + name + ")");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, const std::string& value) override {
    refuse_tag(mark, tag);
    if (tag != "?") return;  // quoted ("!"): text to every reader
    if (is_yaml11_boolean(value)) {
      throw Error(at(mark), "'" + value + "' is a boolean to YAML 1.1 readers such as PyYAML; quote it (\"" +
                                        value + "\") to mean the text");
    }
    if (is_yaml11_octal(value)) {
      throw Error(at(mark), "'" + value + "' is an octal number to YAML 1.1 readers such as PyYAML; write it " +
                                        "without the leading zero (YAML 1.2's decimal), or quote it");
    }
    if (value == "<<") {
      throw Error(at(mark), "'<<' is a merge key to YAML 1.1 readers such as PyYAML; write the entries out");
    }
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    refuse_tag(mark, tag);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, YAML::EmitterStyle::value) override {
    refuse_tag(mark, tag);
  }
  void OnMapEnd() override {}

 private:
  [[noreturn]] void refuse_anchor(const YAML::Mark& mark, const std::string& what) const {
    throw Error(at(mark), "a YAML " + what + ": a spec writes each value out where it is used");
  }
  // "?": no tag; "!": a quoted scalar's. Any other (!!int 010, !!str, !custom) readers resolve
  // each their own way.
  void refuse_tag(const YAML::Mark& mark, const std::string& tag) const {
    if (tag != "?" && tag != "!") {
      throw Error(at(mark), "a YAML tag (" + tag + "): a spec writes its values untagged");
    }
  }

  SourceLocation at(const YAML::Mark& mark) const { return {path_, mark.line + 1, mark.column + 1}; }

  std::string path_;
  int documents_ = 0;
};

}  // namespace

bool is_text(const std::string& bytes) {
  for (unsigned char c : bytes) {
    if (c == 0 || (c < 0x20 && c != '\n' && c != '\r' && c != '\t')) return false;
  }
  return true;
}

void refuse_what_yaml_readers_read_apart(const std::string& source, const std::string& path) {
  std::istringstream events(source);
  YAML::Parser parser(events);
  SameToEveryReader same(path);
  while (parser.HandleNextDocument(same)) {
  }
}

namespace {

bool opens_more_than_it_closes(const std::string& text) {
  return std::count(text.begin(), text.end(), '(') > std::count(text.begin(), text.end(), ')');
}

// The text from `start` to where its parentheses balance (min(t, 2) from its 'm'), or to the
// end of the line where they do not.
std::string balanced_text_at(const std::string& source, std::size_t start) {
  int depth = 0;
  std::size_t end = start;
  while (end < source.size() && source[end] != '\n' && source[end] != '\r') {
    depth += source[end] == '(' ? 1 : source[end] == ')' ? -1 : 0;
    ++end;
    if (depth == 0 && source[end - 1] == ')') break;
  }
  return source.substr(start, end - start);
}

}  // namespace

// In a flow map or list ({...}, [...]) a comma ends the entry, so an unquoted `min(t, 2)`
// arrives as `min(t` and a key or entry `2)`: a plain scalar there that opens more
// parentheses than it closes is refused at its start, with the expression quoted as it
// should be written (docs/spec.md "YAML").
void refuse_expressions_cut_at_commas(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (!node.IsMap() && !node.IsSequence()) return;
  const bool flow = node.Style() == YAML::EmitterStyle::Flow;
  const auto visit = [&](const YAML::Node& child) {
    if (flow && child.IsScalar() && child.Tag() == "?" && opens_more_than_it_closes(child.Scalar())) {
      const char* collection = node.IsMap() ? "flow map {...}" : "flow list [...]";
      const YAML::Mark mark = child.Mark();  // its offset into the source, where it has one
      const bool placed = !mark.is_null() && mark.pos >= 0 && static_cast<std::size_t>(mark.pos) < source.size();
      const std::string whole = placed ? balanced_text_at(source, static_cast<std::size_t>(mark.pos)) : child.Scalar();
      throw Error(mark.is_null() ? SourceLocation{path, 0, 0} : SourceLocation{path, mark.line + 1, mark.column + 1},
                  "'" + child.Scalar() + "' is cut at a comma: inside a " + collection +
                      " a comma ends the entry, so an expression with a comma must be quoted: \"" + whole + "\"");
    }
    refuse_expressions_cut_at_commas(child, source, path);
  };
  if (node.IsMap()) {
    for (const auto& entry : node) {
      visit(entry.first);
      visit(entry.second);
    }
  } else {
    for (const YAML::Node& item : node) visit(item);
  }
}

}  // namespace hofa
