#include "series.hpp"

#include <algorithm>
#include <cmath>

namespace hil::harness {

std::optional<Stat> parse_stat(std::string_view s) {
  if (s == "mean") return Stat::kMean;
  if (s == "max") return Stat::kMax;
  if (s == "min") return Stat::kMin;
  if (s == "final") return Stat::kFinal;
  if (s == "std") return Stat::kStd;
  if (s == "rms") return Stat::kRms;
  if (s == "max_abs") return Stat::kMaxAbs;
  return std::nullopt;
}

const char* to_string(Stat s) {
  switch (s) {
    case Stat::kMean: return "mean";
    case Stat::kMax: return "max";
    case Stat::kMin: return "min";
    case Stat::kFinal: return "final";
    case Stat::kStd: return "std";
    case Stat::kRms: return "rms";
    case Stat::kMaxAbs: return "max_abs";
  }
  return "?";
}

std::optional<double> window_stat(const Series& s, Stat stat, int64_t t0_us, int64_t t1_us) {
  const auto b = std::lower_bound(s.t_us.begin(), s.t_us.end(), t0_us);
  const auto e = std::upper_bound(b, s.t_us.end(), t1_us);
  if (b == e) return std::nullopt;
  const auto i0 = static_cast<std::size_t>(b - s.t_us.begin());
  const auto i1 = static_cast<std::size_t>(e - s.t_us.begin());
  const double n = static_cast<double>(i1 - i0);
  double acc = 0.0;
  switch (stat) {
    case Stat::kFinal: return s.v[i1 - 1];
    case Stat::kMax: return *std::max_element(s.v.begin() + static_cast<long>(i0), s.v.begin() + static_cast<long>(i1));
    case Stat::kMin: return *std::min_element(s.v.begin() + static_cast<long>(i0), s.v.begin() + static_cast<long>(i1));
    case Stat::kMaxAbs:
      for (std::size_t i = i0; i < i1; ++i) acc = std::max(acc, std::abs(s.v[i]));
      return acc;
    case Stat::kMean:
      for (std::size_t i = i0; i < i1; ++i) acc += s.v[i];
      return acc / n;
    case Stat::kRms:
      for (std::size_t i = i0; i < i1; ++i) acc += s.v[i] * s.v[i];
      return std::sqrt(acc / n);
    case Stat::kStd: {
      double mean = 0.0;
      for (std::size_t i = i0; i < i1; ++i) mean += s.v[i];
      mean /= n;
      for (std::size_t i = i0; i < i1; ++i) acc += (s.v[i] - mean) * (s.v[i] - mean);
      return std::sqrt(acc / n);
    }
  }
  return std::nullopt;
}

std::optional<double> value_at(const Series& s, int64_t t_us) {
  const auto it = std::upper_bound(s.t_us.begin(), s.t_us.end(), t_us);
  if (it == s.t_us.begin()) return std::nullopt;
  return s.v[static_cast<std::size_t>(it - s.t_us.begin()) - 1];
}

}  // namespace hil::harness
