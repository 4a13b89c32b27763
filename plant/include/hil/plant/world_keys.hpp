// The world file's keys as data: every key the loader (world_file.hpp) accepts, with its type, unit,
// range, default and meaning. The loader takes the keys it allows at each level from this table,
// validate_world checks every interval range given here, and the defaults are read from a
// default-constructed World, so the reference tables (docs/reference.md) cannot disagree with what
// a world file means.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hil/plant/world.hpp"

namespace hil::plant {

struct WorldKey {
  /// The key path: "vehicle.mass_kg"; an element of a list as "walls[].stiffness_N_per_m".
  std::string_view key;
  /// number, integer, bool, string, choice, vec3/vec4/vec6 (a list of 3/4/6 numbers), list, mapping.
  std::string_view type;
  std::string_view unit;  ///< "" for none
  /// The interval validate_world checks (each element of a vector); NaN: none.
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
  bool min_open = false;  ///< (min, max] rather than [min, max]
  /// A rule beyond the interval, in words ("" for none), or the range of a non-numeric key.
  std::string_view rule;
  std::string_view description;
  /// The default, read from a default-constructed World (world_key_example); nullptr: default_text.
  std::vector<double> (*value)(const World&) = nullptr;
  std::string_view default_text;
};

/// Every world key, in the order the docs list them.
[[nodiscard]] std::span<const WorldKey> world_keys();
/// The key with this path ("walls[].exponent"; "walls[2].exponent" is found too); nullptr if none.
[[nodiscard]] const WorldKey* find_world_key(std::string_view key);
/// The names of the keys directly under `parent` ("" for the top level, "walls[]" for a wall).
[[nodiscard]] std::vector<std::string_view> world_keys_under(std::string_view parent);
/// The default of a key as text ("1000", "[0, 0, 0]", "pelican", "none").
[[nodiscard]] std::string world_key_default(const WorldKey& k);
/// Its range as text ("(0, 10000]", "[1, 3]", or the rule).
[[nodiscard]] std::string world_key_range(const WorldKey& k);
/// The candidate closest to a mistyped `name` (edit distance at most a third of its length, at
/// least 1; ties: the first); "" when none is that close. Used for "did you mean" in messages.
[[nodiscard]] std::string closest_name(std::string_view name, std::span<const std::string_view> candidates);

/// A default World with one element in every list (a wall with an F/T sensor, a push, a ground
/// station command) and a hand F/T sensor: where the defaults of list elements are read.
[[nodiscard]] World world_key_example();

}  // namespace hil::plant
