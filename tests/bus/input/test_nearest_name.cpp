// The nearest known name of "did you mean": Levenshtein distance against hand-counted edits, the
// bound on edits, the prefix rule and ties.
#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "hil/input/nearest_name.hpp"

namespace {

using hil::input::edit_distance;
using hil::input::nearest_name;

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0U);
  EXPECT_EQ(edit_distance("", "abc"), 3U);
  EXPECT_EQ(edit_distance("abc", ""), 3U);
  EXPECT_EQ(edit_distance("seed", "seed"), 0U);
  EXPECT_EQ(edit_distance("sed", "seed"), 1U);        // one insertion
  EXPECT_EQ(edit_distance("seeed", "seed"), 1U);      // one deletion
  EXPECT_EQ(edit_distance("seex", "seed"), 1U);       // one substitution
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3U);  // k->s, e->i, +g
  EXPECT_EQ(edit_distance("rnu", "run"), 2U);         // a swap is two edits
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2U);       // -f, +n
}

TEST(NearestName, TheFewestEditsWithinTheBound) {
  const std::vector<std::string_view> c{"contact_force", "contact_losses", "position_error"};
  EXPECT_EQ(nearest_name("contact_forse", c, 4), "contact_force");
  EXPECT_EQ(nearest_name("postion_error", c, 4), "position_error");
  EXPECT_EQ(nearest_name("contact_forse", c, 0), "");  // one edit away, none allowed
  EXPECT_EQ(nearest_name("xyzzy", c, 4), "");
  EXPECT_EQ(nearest_name("anything", {}, 4), "");
}

TEST(NearestName, APrefixCountsAsOneEditOnlyWhenAskedAndLongEnough) {
  const std::vector<std::string_view> c{"bus-load", "bench"};
  EXPECT_EQ(nearest_name("bus", c, 2), "");  // five edits
  EXPECT_EQ(nearest_name("bus", c, 2, /*prefix_is_one_edit=*/true), "bus-load");
  EXPECT_EQ(nearest_name("bu", c, 2, /*prefix_is_one_edit=*/true), "");  // too short for a prefix
}

TEST(NearestName, TiesGoToTheFirstCandidate) {
  const std::vector<std::string_view> c{"cat", "car", "cap"};
  EXPECT_EQ(nearest_name("caz", c, 1), "cat");
  const std::vector<std::string_view> d{"car", "cat"};
  EXPECT_EQ(nearest_name("caz", d, 1), "car");
}

}  // namespace
