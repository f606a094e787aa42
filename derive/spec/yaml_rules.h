// What YAML readers read apart, refused at its place before a spec is read (docs/spec.md "YAML"):
// a spec is one document that yaml-cpp and YAML 1.1 readers (PyYAML) read alike.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace hofa {

// Text: no NUL and no control character but line breaks and tabs.
[[nodiscard]] bool is_text(const std::string& bytes);

// One pass over the YAML events: a second document, an anchor or alias, a tag, a plain scalar
// that YAML 1.1 reads as a boolean, an octal number or a merge key is refused (hofa::Error at it,
// in `path`); yaml-cpp's own parse errors pass through as YAML::ParserException.
void refuse_what_yaml_readers_read_apart(const std::string& source, const std::string& path);

// In a flow map or list a comma ends the entry: an unquoted `min(t, 2)` is refused at its start
// with the expression quoted as it should be written.
void refuse_expressions_cut_at_commas(const YAML::Node& node, const std::string& source, const std::string& path);

}  // namespace hofa
