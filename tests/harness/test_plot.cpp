// Unit tests of harness/src/plot: the min/max thinning of plot data (what gnuplot draws for long runs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "plot.hpp"

using hil::harness::plot::min_max_decimate;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rows t = 0..n-1 (x), column 1 = sin(t/50), column 2 = a spike of 7 at row `spike` and 0 elsewhere.
std::vector<double> table(std::size_t n, std::size_t spike) {
  std::vector<double> r;
  for (std::size_t i = 0; i < n; ++i) {
    r.push_back(static_cast<double>(i));
    r.push_back(std::sin(static_cast<double>(i) / 50.0));
    r.push_back(i == spike ? 7.0 : 0.0);
  }
  return r;
}

TEST(PlotDecimate, ShortTablesPassUnchanged) {
  const auto t = table(200, 3);
  EXPECT_EQ(min_max_decimate(t, 3, 100), t);  // 200 rows <= 2 x 100
  EXPECT_EQ(min_max_decimate(t, 3, 0), t);
}

TEST(PlotDecimate, KeepsEveryRunsRangeAndThePeaks) {
  const std::size_t n = 17000, buckets = 900, spike = 12345;
  const auto t = table(n, spike);
  const auto d = min_max_decimate(t, 3, buckets);
  ASSERT_EQ(d.size(), 2 * buckets * 3);
  for (std::size_t b = 0; b < buckets; ++b) {
    // Closed form of run b: rows [b n / B, (b+1) n / B).
    const std::size_t first = b * n / buckets, last = (b + 1) * n / buckets;
    double lo = 1e9, hi = -1e9, spike_hi = 0;
    for (std::size_t i = first; i < last; ++i) {
      lo = std::min(lo, std::sin(static_cast<double>(i) / 50.0));
      hi = std::max(hi, std::sin(static_cast<double>(i) / 50.0));
      if (i == spike) spike_hi = 7.0;
    }
    const double* mn = &d[(2 * b) * 3];
    const double* mx = &d[(2 * b + 1) * 3];
    EXPECT_EQ(mn[0], static_cast<double>(first));
    EXPECT_EQ(mx[0], static_cast<double>(last - 1));
    EXPECT_EQ(mn[1], lo);
    EXPECT_EQ(mx[1], hi);
    EXPECT_EQ(mn[2], 0.0);
    EXPECT_EQ(mx[2], spike_hi);
  }
  // The one-row spike survives, x stays ascending.
  EXPECT_EQ(*std::max_element(d.begin(), d.end()), 16999.0);
  double spike_seen = 0;
  for (std::size_t r = 0; r < d.size() / 3; ++r) {
    spike_seen = std::max(spike_seen, d[r * 3 + 2]);
    if (r > 0) {
      EXPECT_LE(d[(r - 1) * 3], d[r * 3]);
    }
  }
  EXPECT_EQ(spike_seen, 7.0);
}

TEST(PlotDecimate, NaNCellsAreSkippedAndAllNaNRunsStayNaN) {
  std::vector<double> t;
  for (int i = 0; i < 100; ++i) {
    t.push_back(i);
    t.push_back(i < 50 ? kNaN : static_cast<double>(i));  // no value in the first half
  }
  const auto d = min_max_decimate(t, 2, 10);  // runs of 10 rows
  ASSERT_EQ(d.size(), 40U);
  EXPECT_TRUE(std::isnan(d[1]));            // run 0 (rows 0..9): min
  EXPECT_TRUE(std::isnan(d[3]));            // and max
  EXPECT_EQ(d[2 * 5 * 2 + 1], 50.0);        // run 5 (rows 50..59): min 50
  EXPECT_EQ(d[(2 * 5 + 1) * 2 + 1], 59.0);  // max 59
}

}  // namespace
