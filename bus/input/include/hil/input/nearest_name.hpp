// "Did you mean": the known name nearest to a mistyped one, for every message that suggests one (a
// verb, an option, a scenario or world key, a metric or signal).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace hil::input {

/// Levenshtein distance: the fewest insertions, deletions and substitutions that turn a into b.
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate nearest to `word`: the fewest edits, at most `max_edits`; with `prefix_is_one_edit`
/// a candidate that `word` (3 characters or more) is the start of counts as one edit away. Ties: the
/// first. "" when none is that near.
[[nodiscard]] std::string nearest_name(std::string_view word, std::span<const std::string_view> candidates,
                                       std::size_t max_edits, bool prefix_is_one_edit = false);

}  // namespace hil::input
