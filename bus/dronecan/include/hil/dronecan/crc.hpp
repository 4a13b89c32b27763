// The two CRCs of DroneCAN (UAVCAN v0).
//
// - Transfer CRC: CRC-16-CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0), check value
//   crc16("123456789") = 0x29B1. A multi-frame transfer's CRC covers the data type signature as 8 bytes
//   little-endian, then the payload (spec 4.1 "Transfer CRC"); `signature_crc_seed` precomputes the first
//   part.
// - Data type signature hash: CRC-64-WE (poly 0x42F0E1EBA9EA3693, init and xorout all ones, no
//   reflection), check value crc64we("123456789") = 0x62EC59E3F1A4F00A (spec 3 "Signature").
// CRC-16 uses a 256-entry table built at compile time (it runs on every multi-frame transfer);
// CRC-64 is bitwise (signatures are computed at load/test time only).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace hil::dronecan {

inline constexpr uint16_t kCrc16Init = 0xFFFF;

namespace detail {
// table[i] = the CRC register after shifting the byte i through it (bytewise form:
// crc ^= byte << 8, then 8 times crc = (crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1).
constexpr std::array<uint16_t, 256> make_crc16_table() noexcept {
  std::array<uint16_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    auto crc = static_cast<uint16_t>(i << 8);
    for (int k = 0; k < 8; ++k)
      crc = static_cast<uint16_t>((crc & 0x8000U) ? ((crc << 1) ^ 0x1021U) : (crc << 1));
    t[i] = crc;
  }
  return t;
}
inline constexpr std::array<uint16_t, 256> kCrc16Table = make_crc16_table();
}  // namespace detail

/// Continues a CRC-16-CCITT-FALSE from `crc` over `bytes`.
[[nodiscard]] constexpr uint16_t crc16_add(uint16_t crc, std::span<const uint8_t> bytes) noexcept {
  for (uint8_t b : bytes)
    crc = static_cast<uint16_t>((crc << 8) ^ detail::kCrc16Table[((crc >> 8) ^ b) & 0xFFU]);
  return crc;
}

[[nodiscard]] constexpr uint16_t crc16_add_byte(uint16_t crc, uint8_t b) noexcept {
  const uint8_t one[1] = {b};
  return crc16_add(crc, one);
}

/// CRC-16 state after the 8 little-endian bytes of `signature`, starting from 0xFFFF.
[[nodiscard]] constexpr uint16_t signature_crc_seed(uint64_t signature) noexcept {
  uint8_t le[8] = {};
  for (int i = 0; i < 8; ++i) le[i] = static_cast<uint8_t>(signature >> (8 * i));
  return crc16_add(kCrc16Init, le);
}

/// Incremental CRC-64-WE, as the signature rule uses it (value() applies the final xor).
class Crc64We {
 public:
  constexpr Crc64We() = default;
  /// Resumes from a finished value (the spec's "extend": state = value ^ ~0).
  static constexpr Crc64We resume(uint64_t value) noexcept {
    Crc64We c;
    c.state_ = value ^ ~uint64_t{0};
    return c;
  }
  constexpr void add(std::span<const uint8_t> bytes) noexcept {
    for (uint8_t b : bytes) {
      state_ ^= static_cast<uint64_t>(b) << 56;
      for (int i = 0; i < 8; ++i)
        state_ = (state_ & (uint64_t{1} << 63)) ? ((state_ << 1) ^ kPoly) : (state_ << 1);
    }
  }
  constexpr void add(std::string_view s) noexcept {
    for (char ch : s) {
      const uint8_t b[1] = {static_cast<uint8_t>(ch)};
      add(b);
    }
  }
  /// Adds the 8 bytes of v, least significant first.
  constexpr void add_u64_le(uint64_t v) noexcept {
    uint8_t le[8] = {};
    for (int i = 0; i < 8; ++i) le[i] = static_cast<uint8_t>(v >> (8 * i));
    add(le);
  }
  [[nodiscard]] constexpr uint64_t value() const noexcept { return state_ ^ ~uint64_t{0}; }

 private:
  static constexpr uint64_t kPoly = 0x42F0E1EBA9EA3693ULL;
  uint64_t state_ = ~uint64_t{0};
};

/// The spec's signature extension: H' = CRC-64-WE continued from H over nested_signature (LE), then H (LE).
[[nodiscard]] constexpr uint64_t extend_signature(uint64_t h, uint64_t nested_signature) noexcept {
  Crc64We c = Crc64We::resume(h);
  c.add_u64_le(nested_signature);
  c.add_u64_le(h);
  return c.value();
}

}  // namespace hil::dronecan
