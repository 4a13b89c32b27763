// Helpers shared by the message codecs (private to the library).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>

#include "hil/dronecan/bits.hpp"
#include "hil/dronecan/codec_status.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan::detail {

/// Checks the reader after the last field: truncated if it ran out; on classic CAN whole bytes left
/// over are an error (on FD the last frame's zero padding is part of the payload).
inline DecodeStatus finish_decode(const BitReader& r, Transport t) noexcept {
  if (r.error()) return DecodeStatus::kTruncated;
  if (t == Transport::kClassic && r.bits_left() >= 8) return DecodeStatus::kTrailingBytes;
  return DecodeStatus::kOk;
}

inline std::size_t finish_encode(const BitWriter& w) noexcept {
  return w.error() ? kEncodeFailed : w.size_bytes();
}

/// uint56 timestamp: negative -> 0, beyond 2^56-1 -> 2^56-1.
inline void write_timestamp(BitWriter& w, int64_t t_us) noexcept {
  w.write_uint(t_us < 0 ? 0 : static_cast<uint64_t>(t_us), 56);
}
inline int64_t read_timestamp(BitReader& r) noexcept {
  return static_cast<int64_t>(r.read(56));
}

template <std::size_t N>
void write_f16s(BitWriter& w, const std::array<float, N>& a) noexcept {
  for (float x : a) w.write_f16(x);
}
template <std::size_t N>
void read_f16s(BitReader& r, std::array<float, N>& a) noexcept {
  for (float& x : a) x = r.read_f16();
}
template <std::size_t N>
void write_f32s(BitWriter& w, const std::array<float, N>& a) noexcept {
  for (float x : a) w.write_f32(x);
}
template <std::size_t N>
void read_f32s(BitReader& r, std::array<float, N>& a) noexcept {
  for (float& x : a) x = r.read_f32();
}

}  // namespace hil::dronecan::detail
