// Key paths into a scenario's YAML tree, and writing the tree back as text.
//
// A sweep names what it varies with a key path into the base scenario:
//
//   controller.vm.x.stiffness        map keys, separated by dots
//   walls[1].stiffness_N_per_m       [i]: the i-th entry (0-based) of a sequence
//   expect[metric=settling_time].max [field=value]: the one entry of a sequence whose `field` is
//                                    `value` (compared as numbers when both are numbers)
//
// set_node() writes a value at a path: missing map keys are created (a key the scenario does not
// name yet, e.g. controller.vm.x.mass), sequence entries must exist. The scenario loader then
// validates the result exactly like a file, so a created key that is not a scenario key is an
// error there.
//
// emit_yaml() writes a tree back as YAML text that reads back to the same tree: a scalar quoted in
// the source stays quoted (the loaders refuse a quoted number, and must keep doing so), flow
// collections stay flow. yaml-cpp's own emitter drops the quotes.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hil::harness::sweep {

struct PathStep {
  enum class Kind { kKey, kIndex, kSelect };
  Kind kind = Kind::kKey;
  std::string key;                         ///< kKey: the map key; kSelect: the field
  std::size_t index = 0;                   ///< kIndex
  std::string value;                       ///< kSelect: the value the field must have
  [[nodiscard]] std::string text() const;  ///< "key", "[3]", "[field=value]"
};

struct KeyPath {
  std::string text;
  std::vector<PathStep> steps;
  /// The text of the first n steps ("walls[1]" for n = 2 of "walls[1].stiffness_N_per_m").
  [[nodiscard]] std::string prefix(std::size_t n) const;
};

/// Parses a key path. Throws std::invalid_argument with the reason (the caller adds the location).
KeyPath parse_key_path(std::string_view text);

/// True if `a` equals `b` or one is a prefix of the other along steps (they address nested nodes).
bool overlaps(const KeyPath& a, const KeyPath& b);

/// The node at `path`, or an undefined node. Never modifies the tree.
YAML::Node find_node(const YAML::Node& root, const KeyPath& path);

/// The deepest node that exists along `path` and how many steps lead to it (0: the root).
std::pair<YAML::Node, std::size_t> deepest_existing(const YAML::Node& root, const KeyPath& path);

/// Writes `value` (a copy) at `path`, creating missing map keys. Throws std::invalid_argument naming
/// the step that cannot be followed (an index past the end, a selector matching none or several
/// entries, a key below a scalar).
void set_node(YAML::Node& root, const KeyPath& path, const YAML::Node& value);

/// YAML text of a tree (block style, flow where the source used flow, source quoting kept).
std::string emit_yaml(const YAML::Node& root);

/// A one-line text of a value for tables and JSON: "7.2", "[1, 0, 0]", "{at_s: 1, process: plant}".
std::string value_text(const YAML::Node& value);

/// True for a plain (unquoted) scalar that reads as a finite number; the number in `out`.
bool scalar_number(const YAML::Node& value, double& out);

/// Parses a whole string as a finite double (std::from_chars); false otherwise.
bool parse_double(std::string_view s, double& out);

/// The shortest text that reads back to the same double (std::to_chars).
std::string shortest(double v);

/// `v` rounded to `digits` significant digits (through its decimal text, so it is the same on every
/// platform), as a double.
double round_significant(double v, int digits);

}  // namespace hil::harness::sweep
