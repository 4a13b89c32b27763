// Strict reading of YAML documents: every error names the file, the line and column (1-based) and
// the key path, e.g.
//
//   scenarios/fig8.yaml:12:5: walls[0].stiffness: must be > 0 (got -3)
//
// Unknown keys are errors (they are almost always typos), and so are wrong types and values out of
// range. A MapReader reads one mapping: call required/optional for each known key, then finish(),
// which rejects any key that was not read and lists the keys that are allowed there.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hil::harness {

/// A bad input file. what() is the whole "file:line:col: path: message" text.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a YAML file: a regular file of at most input::kYamlFileMaxBytes holding one YAML document
/// (hil/input/yaml_document.hpp). Throws InputError naming file:line:col for a missing or refused
/// file, a syntax error or a second document.
YAML::Node load_yaml_file(const std::string& path);
/// Parses YAML text (one document); `file` is only used in messages.
YAML::Node load_yaml_text(const std::string& text, const std::string& file);
/// The text of an input file (a regular file within the YAML size limit); `what` names it in
/// messages ("scenario file"). Throws InputError.
std::string read_input_text(const std::string& path, const std::string& what);

/// "file:line:col" of a node (line and column 1-based); just "file" when the node has no mark.
std::string where(const std::string& file, const YAML::Node& node);
std::string where(const std::string& file, const YAML::Mark& mark);

class MapReader {
 public:
  /// Reads the mapping `node` found at key path `path` ("" for the document root) of `file`.
  /// Throws when `node` is not a mapping.
  MapReader(YAML::Node node, std::string file, std::string path);

  [[nodiscard]] bool has(std::string_view key) const;
  /// The raw node of a key (marks it as read). Undefined node when absent.
  [[nodiscard]] YAML::Node node(std::string_view key);
  /// A nested mapping (marks the key as read). Throws when absent or not a mapping.
  [[nodiscard]] MapReader map(std::string_view key);

  [[nodiscard]] std::string required_string(std::string_view key);
  [[nodiscard]] std::string optional_string(std::string_view key, std::string def);
  /// One of `choices`; the error lists them.
  [[nodiscard]] std::string required_enum(std::string_view key,
                                          std::initializer_list<std::string_view> choices);
  [[nodiscard]] std::string optional_enum(std::string_view key, std::string def,
                                          std::initializer_list<std::string_view> choices);
  /// A finite number in [lo, hi].
  [[nodiscard]] double required_number(std::string_view key, double lo, double hi);
  [[nodiscard]] double optional_number(std::string_view key, double def, double lo, double hi);
  [[nodiscard]] std::optional<double> maybe_number(std::string_view key, double lo, double hi);
  [[nodiscard]] int64_t required_int(std::string_view key, int64_t lo, int64_t hi);
  [[nodiscard]] int64_t optional_int(std::string_view key, int64_t def, int64_t lo, int64_t hi);
  [[nodiscard]] uint64_t optional_uint64(std::string_view key, uint64_t def);
  [[nodiscard]] bool optional_bool(std::string_view key, bool def);
  /// A sequence of exactly 3 finite numbers, each in [lo, hi].
  [[nodiscard]] std::array<double, 3> required_vec3(std::string_view key, double lo, double hi);
  [[nodiscard]] std::array<double, 3> optional_vec3(std::string_view key, std::array<double, 3> def,
                                                    double lo, double hi);

  /// Throws InputError naming the first key that was never read, the closest allowed key ("did you
  /// mean"), and the keys allowed here.
  void finish() const;
  /// Rejects at once any key outside `allowed` (so a typo is reported before rules that depend on it).
  void only(std::initializer_list<std::string_view> allowed) const;
  void only(const std::vector<std::string_view>& allowed) const;

  /// Throws InputError at `key` (or at the mapping itself when key is empty).
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  /// Throws InputError at a node found under this mapping, with an explicit key path.
  [[noreturn]] void fail_at(const YAML::Node& at, const std::string& path, const std::string& message) const;

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::string path_of(std::string_view key) const;
  [[nodiscard]] const YAML::Node& yaml() const { return node_; }
  /// The mark of a key (of the mapping itself when absent), and where an error about its value is
  /// reported (the value, or the key for an empty value or an alias; yaml_document.hpp).
  [[nodiscard]] YAML::Mark key_mark(std::string_view key) const;
  [[nodiscard]] YAML::Mark value_mark(std::string_view key) const;

 private:
  YAML::Node get(std::string_view key) const;
  double to_number(const YAML::Node& n, const std::string& path, double lo, double hi,
                   const YAML::Mark& context) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  mutable std::set<std::string, std::less<>> read_;   // keys present and read
  mutable std::set<std::string, std::less<>> known_;  // every key the caller asked about
};

/// Reads a finite decimal number (hil/input/numbers.hpp) from a scalar node; throws InputError naming
/// `path` otherwise. With `context` (the mark of the key the node was found under), an empty value
/// or an alias is reported there.
double read_number(const YAML::Node& n, const std::string& file, const std::string& path, double lo,
                   double hi, const YAML::Mark* context = nullptr);
/// A sequence node: each element handed to the caller with its key path "path[i]".
std::vector<std::pair<YAML::Node, std::string>> read_sequence(const YAML::Node& n, const std::string& file,
                                                              const std::string& path,
                                                              const YAML::Mark* context = nullptr);

}  // namespace hil::harness
