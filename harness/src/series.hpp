// Named time series of a run (plant truth, controller state, F/T readings) and window statistics
// over them. Times are int64 µs of simulated time; samples are kept in time order.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hil::harness {

struct Series {
  std::string unit;
  std::vector<int64_t> t_us;
  std::vector<double> v;

  void push(int64_t t, double value) {
    t_us.push_back(t);
    v.push_back(value);
  }
  [[nodiscard]] bool empty() const { return v.empty(); }
};

/// Statistics an expectation may take of a series over a window.
enum class Stat { kMean, kMax, kMin, kFinal, kStd, kRms, kMaxAbs };
[[nodiscard]] std::optional<Stat> parse_stat(std::string_view s);
[[nodiscard]] const char* to_string(Stat s);

/// The statistic of the samples with t0 <= t <= t1; nullopt when the window holds no sample.
[[nodiscard]] std::optional<double> window_stat(const Series& s, Stat stat, int64_t t0_us, int64_t t1_us);

/// The value of a series at time t (the last sample at or before t); nullopt before the first.
[[nodiscard]] std::optional<double> value_at(const Series& s, int64_t t_us);

using SeriesTable = std::map<std::string, Series, std::less<>>;

}  // namespace hil::harness
