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

// The gnuplot script of a stacked figure: one pair of margins for every panel (aligned time axes),
// x tick labels and the x label on the bottom panel only, plain-text labels, the mask and reference
// styles, and untitled series left out of the key.
TEST(PlotScript, StackedPanelsShareTheTimeAxis) {
  using namespace hil::harness::plot;
  Figure f;
  f.png_path = "out.png";
  f.title = "t";
  f.x_range = std::make_pair(0.0, 17.0);
  Panel a{"top", "t [s]", "x [m]", {}};
  a.series.push_back({"d.bin", 1, 2, 1.0, "vehicle", false, 1, 3, false, 0});
  a.series.push_back({"d.bin", 1, 3, 1.0, "", true, 2, 3, false, 4});
  Panel b{"bottom", "t [s]", "f [N]", {}};
  b.series.push_back({"d.bin", 1, 5, 1.0, "closed form", false, 0, 3, true, 0});
  b.y_range = std::make_pair(-0.2, 3.2);
  b.key = false;
  f.panels = {a, b};
  const std::string s = script(f, "pngcairo", "out.png.tmp");
  EXPECT_NE(s.find("noenhanced"), std::string::npos);
  EXPECT_NE(s.find("set multiplot layout 2,1 margins "), std::string::npos);
  EXPECT_NE(s.find("set xrange [0:17]"), std::string::npos);
  // The top panel hides its x tick labels; only the bottom one has an x label.
  const auto top = s.find("'top'"), bottom = s.find("'bottom'");
  ASSERT_NE(top, std::string::npos);
  ASSERT_NE(bottom, std::string::npos);
  ASSERT_LT(top, bottom);
  const std::string first = s.substr(top, bottom - top), second = s.substr(bottom);
  EXPECT_NE(first.find("set format x ''"), std::string::npos);
  EXPECT_NE(first.find("unset xlabel"), std::string::npos);
  EXPECT_EQ(first.find("\nset xlabel"), std::string::npos);
  EXPECT_NE(second.find("set xlabel 't [s]'"), std::string::npos);
  // The masked series draws nothing where column 4 is not above 0.5; the untitled one has no key entry.
  EXPECT_NE(first.find("($4>0.5?$3*1:NaN)"), std::string::npos);
  EXPECT_NE(first.find("notitle"), std::string::npos);
  EXPECT_NE(first.find("set key\n"), std::string::npos);
  // The reference is black and dotted; the zoomed panel has its fixed range and no key.
  EXPECT_NE(second.find("lc black dt 3"), std::string::npos);
  EXPECT_NE(second.find("set yrange [-0.20000000000000001:3.2000000000000002]"), std::string::npos);
  EXPECT_NE(second.find("unset key"), std::string::npos);
}
