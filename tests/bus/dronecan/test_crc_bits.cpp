// CRC check values, float16 vectors, the spec's bit-packing example and libcanard's scalar vectors
// (the rules are summarised in docs/dronecan.md, "The wire format").
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string_view>

#include "hil/dronecan/bits.hpp"
#include "hil/dronecan/crc.hpp"
#include "test_util.hpp"

namespace hil::dronecan {
namespace {

std::span<const uint8_t> as_bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST(Crc16, CheckValues) {
  EXPECT_EQ(crc16_add(kCrc16Init, as_bytes("123456789")), 0x29B1);
  EXPECT_EQ(crc16_add(kCrc16Init, as_bytes("123")), 0x5BCE);
  // Continuing from the intermediate state gives the same result as one pass.
  EXPECT_EQ(crc16_add(0x5BCE, as_bytes("456789")), 0x29B1);
}

TEST(Crc16, SignatureSeeds) {
  // The CRC seeds of the standard types' published signatures (NodeStatus, RawCommand, esc.Status,
  // GetNodeInfo).
  EXPECT_EQ(signature_crc_seed(0x0F0868D0C1A7C6F1ULL), 0xBE5F);
  EXPECT_EQ(signature_crc_seed(0x217F5C87D7EC951DULL), 0xE4B8);
  EXPECT_EQ(signature_crc_seed(0xA9AF28AEA2FBB254ULL), 0x1591);
  EXPECT_EQ(signature_crc_seed(0xEE468A8121C46A9EULL), 0xD9A7);
}

TEST(Crc64We, CheckValueAndExtension) {
  Crc64We c;
  c.add(std::string_view("123456789"));
  EXPECT_EQ(c.value(), 0x62EC59E3F1A4F00AULL);
  // Resuming from a value and adding more equals one pass over everything.
  Crc64We a;
  a.add(std::string_view("1234"));
  Crc64We b = Crc64We::resume(a.value());
  b.add(std::string_view("56789"));
  EXPECT_EQ(b.value(), 0x62EC59E3F1A4F00AULL);
}

TEST(Float16, LibcanardVectors) {
  EXPECT_EQ(float16_from_float(0.0F), 0x0000);
  EXPECT_EQ(float16_from_float(1.0F), 0x3C00);
  EXPECT_EQ(float16_from_float(-2.0F), 0xC000);
  EXPECT_EQ(float16_from_float(999999.0F), 0x7C00);
  EXPECT_EQ(float16_from_float(-65519.0F), 0xFBFF);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::quiet_NaN()), 0x7FFF);
  EXPECT_EQ(float16_to_float(0xFBFF), -65504.0F);
  EXPECT_TRUE(std::isinf(float16_to_float(0x7C00)) && float16_to_float(0x7C00) > 0);
  EXPECT_TRUE(std::isnan(float16_to_float(0x7FFF)));
}

TEST(Float16, MoreVectorsAndRounding) {
  EXPECT_EQ(float16_from_float(0.5F), 0x3800);
  EXPECT_EQ(float16_from_float(2.5F), 0x4100);
  EXPECT_EQ(float16_from_float(16.0F), 0x4C00);
  EXPECT_EQ(float16_from_float(300.0F), 0x5CB0);
  EXPECT_EQ(float16_from_float(-9.81F), 0xC8E8);
  EXPECT_EQ(float16_to_float(0xC8E8), -9.8125F);
  EXPECT_EQ(float16_from_float(-1.0F), 0xBC00);
  EXPECT_EQ(float16_from_float(-0.0F), 0x8000);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::infinity()), 0x7C00);
  EXPECT_EQ(float16_from_float(-std::numeric_limits<float>::infinity()), 0xFC00);
  // Ties go away from zero (not IEEE ties-to-even): 1 + 2^-11 -> 0x3C01.
  EXPECT_EQ(float16_from_float(1.0F + std::ldexp(1.0F, -11)), 0x3C01);
  // 65519 rounds to 65504, 65520 overflows to inf.
  EXPECT_EQ(float16_from_float(65519.0F), 0x7BFF);
  EXPECT_EQ(float16_from_float(65520.0F), 0x7C00);
  // Subnormals: smallest positive binary16 is 2^-24.
  EXPECT_EQ(float16_from_float(std::ldexp(1.0F, -24)), 0x0001);
  EXPECT_EQ(float16_to_float(0x0001), std::ldexp(1.0F, -24));
  EXPECT_EQ(float16_to_float(0x03FF), std::ldexp(1023.0F, -24));
}

TEST(Float16, EveryFiniteHalfRoundTrips) {
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const auto bits = static_cast<uint16_t>(h);
    if (((bits >> 10) & 0x1F) == 0x1F) continue;  // inf/NaN
    EXPECT_EQ(float16_from_float(float16_to_float(bits)), bits) << std::hex << h;
  }
}

TEST(Saturation, SpecSemantics) {
  EXPECT_EQ(saturate_f16(65536.0F), 65504.0F);
  EXPECT_EQ(saturate_f16(-1e9F), -65504.0F);
  EXPECT_TRUE(std::isinf(saturate_f16(std::numeric_limits<float>::infinity())));
  EXPECT_TRUE(std::isnan(saturate_f16(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(saturate_uint(0x44, 4), 0xFU);
  EXPECT_EQ(saturate_int(10000, 14), 8191);
  EXPECT_EQ(saturate_int(-10000, 14), -8192);
  EXPECT_EQ(saturate_f32(1e300), std::numeric_limits<float>::max());
  EXPECT_EQ(saturate_f32(-1e300), -std::numeric_limits<float>::max());
}

TEST(BitWriter, SpecExample) {
  // 0xBEDA as 12 bits, -1 as 3 bits, -5 as 4 bits, -1 as 2 bits, 0x88 as 4 bits (truncating writes).
  uint8_t buf[4] = {0xAA, 0xAA, 0xAA, 0xAA};  // the writer must not depend on a zeroed buffer
  BitWriter w(buf);
  w.write(0xBEDA, 12);
  w.write(static_cast<uint64_t>(-1), 3);
  w.write(static_cast<uint64_t>(-5), 4);
  w.write(static_cast<uint64_t>(-1), 2);
  w.write(0x88, 4);
  EXPECT_FALSE(w.error());
  EXPECT_EQ(w.bit_offset(), 25U);
  ASSERT_EQ(w.size_bytes(), 4U);
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + 4), test::hex_bytes("DA EF 7C 00"));
}

TEST(BitWriter, NibblesAndOverflow) {
  uint8_t buf[1] = {};
  BitWriter w(buf);
  w.write(0x5, 4);
  EXPECT_EQ(buf[0], 0x50);
  w.write(0x5, 4);
  EXPECT_EQ(buf[0], 0x55);
  EXPECT_FALSE(w.error());
  w.write(1, 1);
  EXPECT_TRUE(w.error());
}

TEST(BitReader, LibcanardScalarVectors) {
  const auto buf = test::hex_bytes("A5 C3 E7 7E 55 AA E8");
  auto read_at = [&](unsigned off, unsigned len) {
    BitReader r(buf);
    r.skip(off);
    return r.read(len);
  };
  auto read_signed_at = [&](unsigned off, unsigned len) {
    BitReader r(buf);
    r.skip(off);
    return r.read_int(len);
  };
  EXPECT_EQ(read_at(4, 8), 0x5CU);
  EXPECT_EQ(read_at(4, 4), 0x5U);
  EXPECT_EQ(read_at(24, 32), 0xE8AA557EU);
  EXPECT_EQ(read_at(21, 32), 0x5DB5CAEFU);
  EXPECT_EQ(read_signed_at(16, 3), -1);
  EXPECT_EQ(read_signed_at(2, 3), -4);
  EXPECT_EQ(read_signed_at(0, 16), -15451);
  EXPECT_EQ(read_signed_at(0, 15), -7771);
}

TEST(BitReader, PastTheEndIsAnError) {
  const uint8_t buf[2] = {0xFF, 0xFF};
  BitReader r(buf);
  EXPECT_EQ(r.read(12), 0xFFFU);
  EXPECT_FALSE(r.error());
  EXPECT_EQ(r.read(5), 0U);
  EXPECT_TRUE(r.error());
}

TEST(BitWriterReader, RandomFieldsRoundTrip) {
  // Deterministic pseudo-random widths and values at every bit offset.
  uint64_t x = 0x9E3779B97F4A7C15ULL;
  auto next = [&] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  for (int round = 0; round < 200; ++round) {
    uint8_t buf[64] = {};
    unsigned widths[40];
    uint64_t values[40];
    BitWriter w(buf);
    for (int i = 0; i < 40; ++i) {
      widths[i] = 1 + static_cast<unsigned>(next() % 12);
      values[i] = next() & ((uint64_t{1} << widths[i]) - 1);
      w.write(values[i], widths[i]);
    }
    ASSERT_FALSE(w.error());
    BitReader r(std::span<const uint8_t>(buf, w.size_bytes()));
    for (int i = 0; i < 40; ++i)
      ASSERT_EQ(r.read(widths[i]), values[i]) << "round " << round << " field " << i;
  }
}

}  // namespace
}  // namespace hil::dronecan
