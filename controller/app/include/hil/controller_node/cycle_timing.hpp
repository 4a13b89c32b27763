// Where hil-controller's time goes, sampled so that the loop pays almost nothing for it: every
// kSampleEvery-th received frame is timed from the return of receive() to the moment its replies
// are out (decode, control step, encode, send). Sampled frames that completed an ImuSample (a
// control cycle) also go into a histogram of the cycle's own cost. busy_s() extrapolates the
// sampled time to every frame: the controller's busy time, as opposed to the time it waits on the
// bus. Fixed size; record() never allocates.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace hil::controller_node {

class CycleTiming {
 public:
  static constexpr uint64_t kSampleEvery = 8;
  static constexpr int64_t kBinNs = 50;
  static constexpr std::size_t kBins = 4000;  // 0..200 µs; longer goes to the last bin

  /// Call once per received frame; true when this frame is to be timed.
  bool sample() noexcept { return ++frames_ % kSampleEvery == 0; }

  void record(int64_t busy_ns, bool ran_cycle) noexcept {
    busy_ns = std::max<int64_t>(busy_ns, 0);
    ++sampled_;
    sampled_ns_ += busy_ns;
    if (!ran_cycle) return;
    ++bins_[std::min<std::size_t>(static_cast<std::size_t>(busy_ns / kBinNs), kBins - 1)];
    ++cycles_;
    cycle_ns_ += busy_ns;
    cycle_max_ns_ = std::max(cycle_max_ns_, busy_ns);
  }

  [[nodiscard]] uint64_t frames() const noexcept { return frames_; }
  [[nodiscard]] uint64_t sampled_frames() const noexcept { return sampled_; }
  /// Busy time extrapolated to every frame [s].
  [[nodiscard]] double busy_s() const noexcept {
    return sampled_ == 0 ? 0.0
                         : static_cast<double>(sampled_ns_) * 1e-9 * static_cast<double>(frames_) /
                               static_cast<double>(sampled_);
  }
  [[nodiscard]] uint64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] double cycle_mean_us() const noexcept {
    return cycles_ == 0 ? 0.0 : static_cast<double>(cycle_ns_) * 1e-3 / static_cast<double>(cycles_);
  }
  [[nodiscard]] double cycle_max_us() const noexcept { return static_cast<double>(cycle_max_ns_) * 1e-3; }
  /// Upper edge of the bin holding the q-quantile of the sampled cycles [µs]; 0 when empty.
  [[nodiscard]] double cycle_percentile_us(double q) const noexcept {
    if (cycles_ == 0) return 0.0;
    const auto need =
        std::max<uint64_t>(1, static_cast<uint64_t>(q * static_cast<double>(cycles_) + 0.999999));
    uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen >= need) return i + 1 == kBins ? cycle_max_us() : static_cast<double>((i + 1) * kBinNs) * 1e-3;
    }
    return cycle_max_us();
  }

 private:
  uint64_t frames_ = 0, sampled_ = 0, cycles_ = 0;
  int64_t sampled_ns_ = 0, cycle_ns_ = 0, cycle_max_ns_ = 0;
  std::array<uint32_t, kBins> bins_{};
};

}  // namespace hil::controller_node
