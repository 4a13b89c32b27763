// The scenario's own keys as data (the harness's keys; the world keys are the plant's,
// hil/plant/world_keys.hpp): type, unit, range, default and meaning of each. The scenario loader
// takes its ranges, defaults and allowed keys from this table, `hil check --explain KEY` prints an
// entry, and the reference tables (docs/reference.md) are generated from it.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hil::harness {

struct ScenarioKey {
  std::string_view key;   ///< "harness.stall_timeout_s"; an element of a list as "expect[].metric"
  std::string_view type;  ///< number, integer, bool, string, choice, list, mapping, ...
  std::string_view unit;
  double min = std::numeric_limits<double>::quiet_NaN();  ///< the interval the loader checks; NaN: none
  double max = std::numeric_limits<double>::quiet_NaN();
  double default_value = std::numeric_limits<double>::quiet_NaN();  ///< numbers: the default
  std::string_view rule;          ///< the choices, or a rule beyond the interval
  std::string_view default_text;  ///< when default_value is NaN
  std::string_view description;
};

/// Every key of the harness's part of a scenario, in the order the docs list them.
[[nodiscard]] std::span<const ScenarioKey> scenario_keys();
/// The key at this path ("expect[2].metric" finds expect[].metric); nullptr for none.
[[nodiscard]] const ScenarioKey* find_scenario_key(std::string_view key);
/// The names of the keys directly under `parent` ("" for the top level, "expect[]", "harness").
[[nodiscard]] std::vector<std::string_view> scenario_keys_under(std::string_view parent);
[[nodiscard]] std::string scenario_key_default(const ScenarioKey& k);
[[nodiscard]] std::string scenario_key_range(const ScenarioKey& k);

}  // namespace hil::harness
