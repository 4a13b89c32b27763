// DSDL bit-level serialisation (spec 3 "Data serialization").
//
// - The stream is filled MSB-first: stream bit 0 is bit 7 of byte 0; there is no alignment and the
//   stream is zero-padded to a whole byte at the end.
// - An N-bit value is split into little-endian bytes: each full byte is written as 8 bits, then the top
//   N % 8 bits of the value (the low N % 8 bits of its last byte) as a final chunk, MSB first. Byte-aligned
//   uint8/16/32/64 and float32/64 therefore come out as ordinary little-endian bytes.
// - intN is two's complement in N bits; decoders sign-extend.
// - Saturated cast mode (the default): encoders clamp integers to the N-bit range, and finite floats to
//   the target's ±max; ±inf and NaN are kept (spec semantics). pydronecan deviates for float16: it also
//   clamps ±inf to ±65504. We follow the spec (inf -> 0x7C00/0xFC00); a decoder sees inf either way as
//   "out of range", so the two agree on everything finite.
// - float16 uses the libcanard/pydronecan rounding: clear the low 12 mantissa bits, scale
//   by 2^-112, add 0x1000 to the bit pattern, take bits >> 13 (round to nearest, ties away from zero);
//   NaN encodes as 0x7FFF (sign kept). Every binary16 decodes exactly.
//
// BitWriter and BitReader never allocate or throw: a write past the buffer or a read past the data sets
// a sticky error flag, and the codec reports it.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace hil::dronecan {

/// float -> IEEE binary16 bits, libcanard/pydronecan rounding; no saturation (|x| >= 65520 -> ±inf).
[[nodiscard]] inline uint16_t float16_from_float(float value) noexcept {
  constexpr uint32_t kF32Inf = 255U << 23;
  constexpr uint32_t kF16InfAsF32 = 31U << 23;
  constexpr float kMagic = std::bit_cast<float>(uint32_t{15U << 23});  // 2^-112
  constexpr uint32_t kRoundMask = ~uint32_t{0xFFF};
  uint32_t u = std::bit_cast<uint32_t>(value);
  const uint32_t sign = u & 0x80000000U;
  u ^= sign;
  uint16_t out = 0;
  if (u >= kF32Inf) {
    out = u > kF32Inf ? 0x7FFFU : 0x7C00U;
  } else {
    u &= kRoundMask;
    float f = std::bit_cast<float>(u) * kMagic;
    u = std::bit_cast<uint32_t>(f) + 0x1000U;
    if (u > kF16InfAsF32) u = kF16InfAsF32;
    out = static_cast<uint16_t>(u >> 13);
  }
  return static_cast<uint16_t>(out | (sign >> 16));
}

/// IEEE binary16 bits -> float, exact (subnormals, inf and NaN preserved).
[[nodiscard]] inline float float16_to_float(uint16_t h) noexcept {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000U) << 16;
  const uint32_t exp = (h >> 10) & 0x1FU;
  const uint32_t mant = h & 0x3FFU;
  if (exp == 0) {
    const float mag = static_cast<float>(mant) * 5.9604644775390625e-8F;  // mant * 2^-24
    return sign ? -mag : mag;
  }
  if (exp == 31) return std::bit_cast<float>(sign | 0x7F800000U | (mant << 13));
  return std::bit_cast<float>(sign | ((exp + 112U) << 23) | (mant << 13));
}

inline constexpr float kFloat16Max = 65504.0F;

/// Spec saturation for a float16 field: finite values clamped to ±65504, inf and NaN kept.
[[nodiscard]] inline float saturate_f16(float x) noexcept {
  if (!std::isfinite(x)) return x;
  return std::clamp(x, -kFloat16Max, kFloat16Max);
}

/// Spec saturation of a double into a float32 field (finite values clamped to ±FLT_MAX).
[[nodiscard]] inline float saturate_f32(double x) noexcept {
  if (std::isnan(x)) return std::numeric_limits<float>::quiet_NaN();
  if (std::isinf(x))
    return x > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
  constexpr double kMax = std::numeric_limits<float>::max();
  return static_cast<float>(std::clamp(x, -kMax, kMax));
}

[[nodiscard]] constexpr uint64_t saturate_uint(uint64_t v, unsigned bits) noexcept {
  const uint64_t max = bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1;
  return v > max ? max : v;
}
[[nodiscard]] constexpr int64_t saturate_int(int64_t v, unsigned bits) noexcept {
  if (bits >= 64) return v;
  const int64_t max = (int64_t{1} << (bits - 1)) - 1;
  const int64_t min = -max - 1;
  return v > max ? max : (v < min ? min : v);
}

class BitWriter {
 public:
  explicit BitWriter(std::span<uint8_t> buf) noexcept : buf_(buf) {}

  /// Writes the low `bits` bits of v (1..64) with the DSDL bit and byte order.
  void write(uint64_t v, unsigned bits) noexcept {
    if (bits == 0 || bits > 64 || off_ + bits > buf_.size() * 8) {
      error_ = true;
      return;
    }
    while (bits >= 8) {
      put(static_cast<uint8_t>(v), 8);
      v >>= 8;
      bits -= 8;
    }
    if (bits > 0) put(static_cast<uint8_t>(v), bits);
  }
  void write_bool(bool b) noexcept { write(b ? 1 : 0, 1); }
  /// Saturated unsigned field.
  void write_uint(uint64_t v, unsigned bits) noexcept { write(saturate_uint(v, bits), bits); }
  /// Saturated signed field.
  void write_int(int64_t v, unsigned bits) noexcept {
    write(static_cast<uint64_t>(saturate_int(v, bits)), bits);
  }
  /// Saturated float16 field.
  void write_f16(float x) noexcept { write(float16_from_float(saturate_f16(x)), 16); }
  void write_f32(float x) noexcept { write(std::bit_cast<uint32_t>(x), 32); }
  void write_void(unsigned bits) noexcept {
    while (bits > 64) {
      write(0, 64);
      bits -= 64;
    }
    if (bits > 0) write(0, bits);
  }

  [[nodiscard]] std::size_t bit_offset() const noexcept { return off_; }
  /// Bytes used so far (the stream padded to a whole byte).
  [[nodiscard]] std::size_t size_bytes() const noexcept { return (off_ + 7) / 8; }
  [[nodiscard]] bool error() const noexcept { return error_; }

 private:
  void put(uint8_t chunk, unsigned w) noexcept {  // w in 1..8, writes chunk's low w bits MSB-first
    const std::size_t byte = off_ >> 3;
    const unsigned used = static_cast<unsigned>(off_ & 7U);
    const uint16_t window = static_cast<uint16_t>((chunk & ((1U << w) - 1U)) << (16U - w - used));
    const uint8_t hi = static_cast<uint8_t>(window >> 8);
    buf_[byte] = used == 0 ? hi : static_cast<uint8_t>(buf_[byte] | hi);  // a fresh byte is assigned
    if (used + w > 8) buf_[byte + 1] = static_cast<uint8_t>(window & 0xFFU);
    off_ += w;
  }

  std::span<uint8_t> buf_;
  std::size_t off_ = 0;
  bool error_ = false;
};

class BitReader {
 public:
  explicit BitReader(std::span<const uint8_t> buf) noexcept : buf_(buf) {}

  /// Reads `bits` bits (1..64) as an unsigned value; 0 and the error flag past the end.
  uint64_t read(unsigned bits) noexcept {
    if (bits == 0 || bits > 64 || off_ + bits > buf_.size() * 8) {
      error_ = true;
      off_ = buf_.size() * 8;
      return 0;
    }
    uint64_t v = 0;
    unsigned shift = 0;
    while (bits >= 8) {
      v |= static_cast<uint64_t>(get(8)) << shift;
      shift += 8;
      bits -= 8;
    }
    if (bits > 0) v |= static_cast<uint64_t>(get(bits)) << shift;
    return v;
  }
  bool read_bool() noexcept { return read(1) != 0; }
  /// Reads a two's complement intN, sign-extended.
  int64_t read_int(unsigned bits) noexcept {
    const uint64_t u = read(bits);
    if (bits >= 64) return static_cast<int64_t>(u);
    const uint64_t sign = uint64_t{1} << (bits - 1);
    return static_cast<int64_t>((u ^ sign) - sign);
  }
  float read_f16() noexcept { return float16_to_float(static_cast<uint16_t>(read(16))); }
  float read_f32() noexcept { return std::bit_cast<float>(static_cast<uint32_t>(read(32))); }
  void skip(unsigned bits) noexcept {
    if (off_ + bits > buf_.size() * 8) {
      error_ = true;
      off_ = buf_.size() * 8;
      return;
    }
    off_ += bits;
  }

  [[nodiscard]] std::size_t bit_offset() const noexcept { return off_; }
  [[nodiscard]] std::size_t bits_left() const noexcept { return buf_.size() * 8 - off_; }
  [[nodiscard]] bool error() const noexcept { return error_; }

 private:
  uint8_t get(unsigned w) noexcept {  // w in 1..8
    const std::size_t byte = off_ >> 3;
    const unsigned used = static_cast<unsigned>(off_ & 7U);
    uint16_t window = static_cast<uint16_t>(buf_[byte] << 8);
    if (used + w > 8) window = static_cast<uint16_t>(window | buf_[byte + 1]);
    off_ += w;
    return static_cast<uint8_t>((window >> (16U - w - used)) & ((1U << w) - 1U));
  }

  std::span<const uint8_t> buf_;
  std::size_t off_ = 0;
  bool error_ = false;
};

}  // namespace hil::dronecan
