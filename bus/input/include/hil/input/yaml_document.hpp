// A YAML input file as YAML: one document, read with yaml-cpp, errors with file:line:column.
//
// Everything YAML allows in one document is accepted: block and flow style, a UTF-8 byte-order
// mark, comments, anchors and aliases (also from one top-level key into another), tags that the
// readers then refuse where a value must be plain. What is refused:
// - a syntax error (the message names its line and column);
// - a second document ("---" after content, or a second "---"): a file holds one scenario, world
//   or parameter set, and a document after it would otherwise be ignored silently;
// - text above kYamlFileMaxBytes (input_file.hpp) and nesting deeper than yaml-cpp's limit.
//
// Where an error about a value is reported (value_mark): at the value, except for an empty value
// (reported at its key: yaml-cpp marks an empty value at the next token, often a line below) and
// an alias (its node is the anchored one, marked where the anchor is: reported at the key that
// uses it).
#pragma once

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace hil::input {

/// A YAML file that is not one well-formed document. what() is "file:line:col: message".
class YamlDocumentError : public std::runtime_error {
 public:
  YamlDocumentError(const std::string& file, int line, int column, const std::string& message);
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] int column() const noexcept { return column_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  int line_;
  int column_;
  std::string message_;
};

/// Parses `text` (named `file` in messages) as exactly one YAML document. An empty text (or only
/// comments) is a Null node. Throws YamlDocumentError.
[[nodiscard]] YAML::Node load_yaml_document(const std::string& text, const std::string& file);

/// True when mark `a` comes before mark `b` in the text.
[[nodiscard]] bool mark_before(const YAML::Mark& a, const YAML::Mark& b) noexcept;

/// The mark an error about `value` (found under `key`) is reported at (see above).
[[nodiscard]] YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value);

/// The mark of an element of a sequence or mapping found under `context` (its key, or the
/// collection itself): the element's own mark unless it is an alias defined before `context`.
[[nodiscard]] YAML::Mark element_mark(const YAML::Mark& context, const YAML::Node& element);

}  // namespace hil::input
