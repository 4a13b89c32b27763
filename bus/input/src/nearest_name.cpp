#include "hil/input/nearest_name.hpp"

#include <algorithm>
#include <vector>

namespace hil::input {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // One row of the distance matrix at a time.
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest_name(std::string_view word, std::span<const std::string_view> candidates,
                         std::size_t max_edits, bool prefix_is_one_edit) {
  std::string_view best;
  std::size_t best_d = max_edits + 1;
  for (std::string_view c : candidates) {
    std::size_t d = edit_distance(word, c);
    if (prefix_is_one_edit && word.size() >= 3 && c.starts_with(word)) d = std::min<std::size_t>(d, 1);
    if (d < best_d) {
      best = c;
      best_d = d;
    }
  }
  return std::string(best);
}

}  // namespace hil::input
