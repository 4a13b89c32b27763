// A fixed-size histogram of durations in µs (1 µs bins up to kMaxUs, one overflow bin), for the
// real-time mode's command latencies and deadline lateness: record() never allocates, so it can run
// for any length of run; percentiles are exact to the bin (1 µs) below kMaxUs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace hil::plant_app {

class LatencyStats {
 public:
  static constexpr int64_t kMaxUs = 100'000;

  LatencyStats() : bins_(static_cast<std::size_t>(kMaxUs) + 1, 0) {}

  void record(int64_t us) noexcept {
    if (us < 0) us = 0;
    ++bins_[static_cast<std::size_t>(std::min(us, kMaxUs))];
    ++count_;
    sum_ += us;
    max_ = std::max(max_, us);
  }

  uint64_t count() const noexcept { return count_; }
  int64_t max() const noexcept { return max_; }
  double mean() const noexcept {
    return count_ == 0 ? 0.0 : static_cast<double>(sum_) / static_cast<double>(count_);
  }
  /// The smallest value v with at least q·count samples ≤ v (q in [0, 1]); the largest recorded
  /// value when that falls into the overflow bin. 0 when empty.
  int64_t percentile(double q) const noexcept {
    if (count_ == 0) return 0;
    uint64_t need = static_cast<uint64_t>(q * static_cast<double>(count_) + 0.999999999);
    if (need == 0) need = 1;
    uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= need)
        return i == static_cast<std::size_t>(kMaxUs) ? max_ : std::min(static_cast<int64_t>(i), max_);
    }
    return max_;
  }

 private:
  std::vector<uint32_t> bins_;
  uint64_t count_ = 0;
  int64_t sum_ = 0;
  int64_t max_ = 0;
};

}  // namespace hil::plant_app
