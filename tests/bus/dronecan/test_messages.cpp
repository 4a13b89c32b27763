// Round trips of every catalog type at its field limits: saturation, NaN/inf, empty and full arrays,
// both transports; and each decode error with its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hil/dronecan/bits.hpp"
#include "hil/dronecan/catalog.hpp"
#include "test_util.hpp"

namespace hil::dronecan {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

template <class T>
std::vector<uint8_t> enc(const T& m, Transport t = Transport::kClassic) {
  std::vector<uint8_t> buf(T::kMaxBytesFd + 8, 0xEE);
  const std::size_t n = encode(m, buf, t);
  EXPECT_NE(n, kEncodeFailed);
  EXPECT_LE(n, t == Transport::kFd ? T::kMaxBytesFd : T::kMaxBytesClassic);
  buf.resize(n == kEncodeFailed ? 0 : n);
  return buf;
}

template <class T>
T roundtrip(const T& m, Transport t = Transport::kClassic) {
  T out;
  const auto bytes = enc(m, t);
  EXPECT_EQ(decode(bytes, out, t), DecodeStatus::kOk);
  return out;
}

// Truncating any encoding by one byte is reported as truncated (types without a tail array).
template <class T>
void expect_truncation_detected(const T& m) {
  auto bytes = enc(m);
  T out;
  bytes.pop_back();
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kTruncated) << T::kFullName;
  bytes.push_back(0);
  bytes.push_back(0);
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kTrailingBytes) << T::kFullName;
  EXPECT_EQ(decode(bytes, out, Transport::kFd), DecodeStatus::kOk) << T::kFullName;  // FD padding is fine
}

TEST(Messages, NodeStatusLimits) {
  NodeStatus m{0xFFFFFFFF, 3, 7, 7, 0xFFFF};
  EXPECT_EQ(roundtrip(m), m);
  NodeStatus over{1, 200, 200, 200, 1};  // saturated to the field widths
  const NodeStatus back = roundtrip(over);
  EXPECT_EQ(back.health, 3);
  EXPECT_EQ(back.mode, 7);
  EXPECT_EQ(back.sub_mode, 7);
  expect_truncation_detected(m);
  uint8_t small[6];
  EXPECT_EQ(encode(m, small), kEncodeFailed);
}

TEST(Messages, RawCommandArrays) {
  for (Transport t : {Transport::kClassic, Transport::kFd}) {
    RawCommand empty;
    EXPECT_EQ(enc(empty, t).size(), t == Transport::kFd ? 1U : 0U);
    EXPECT_EQ(roundtrip(empty, t), empty);
    RawCommand full;
    full.count = 20;
    for (std::size_t i = 0; i < 20; ++i) full.cmd[i] = (i % 2) ? RawCommand::kCmdMax : RawCommand::kCmdMin;
    EXPECT_EQ(enc(full, t).size(), t == Transport::kFd ? 36U : 35U);
    EXPECT_EQ(roundtrip(full, t), full);
    RawCommand over;
    over.count = 25;  // more than 20: clamped to 20
    for (auto& c : over.cmd) c = 1 << 20;
    const RawCommand back = roundtrip(over, t);
    EXPECT_EQ(back.count, 20);
    for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ(back.cmd[i], 8191);
  }
  // TAO: a 21st element's worth of bytes is too long; a prefix of 21 on FD too.
  std::vector<uint8_t> long_payload(37, 0);
  RawCommand m;
  EXPECT_EQ(decode(long_payload, m), DecodeStatus::kArrayTooLong);
  std::vector<uint8_t> fd_prefix = {static_cast<uint8_t>(21 << 3)};
  fd_prefix.resize(40, 0);
  EXPECT_EQ(decode(fd_prefix, m, Transport::kFd), DecodeStatus::kArrayTooLong);
  std::vector<uint8_t> fd_short = {static_cast<uint8_t>(4 << 3), 0};
  EXPECT_EQ(decode(fd_short, m, Transport::kFd), DecodeStatus::kTruncated);
}

TEST(Messages, EscStatusLimitsAndFloats) {
  EscStatus m{0xFFFFFFFF, kNaN, -kInf, kInf, -131072, 127, 31};
  const EscStatus back = roundtrip(m);
  EXPECT_TRUE(std::isnan(back.voltage));
  EXPECT_EQ(back.current, -kInf);  // spec saturation keeps inf (pydronecan would send -65504)
  EXPECT_EQ(back.temperature, kInf);
  EXPECT_EQ(back.rpm, -131072);
  EXPECT_EQ(back.power_rating_pct, 127);
  EXPECT_EQ(back.esc_index, 31);
  EscStatus over{0, 1e6F, -1e6F, 65519.0F, 200000, 255, 255};
  const EscStatus sat = roundtrip(over);
  EXPECT_EQ(sat.voltage, 65504.0F);
  EXPECT_EQ(sat.current, -65504.0F);
  EXPECT_EQ(sat.temperature, 65504.0F);
  EXPECT_EQ(sat.rpm, 131071);
  EXPECT_EQ(sat.power_rating_pct, 127);
  EXPECT_EQ(sat.esc_index, 31);
  expect_truncation_detected(m);
}

TEST(Messages, GetNodeInfoLimits) {
  GetNodeInfoResponse m;
  m.status = {1, 1, 1, 1, 1};
  m.software_version = {255, 255, 3, 0xDEADBEEF, 0x0123456789ABCDEFULL};
  m.hardware_version.major = 9;
  for (std::size_t i = 0; i < 16; ++i) m.hardware_version.unique_id[i] = static_cast<uint8_t>(i + 1);
  m.hardware_version.coa_len = 255;
  for (std::size_t i = 0; i < 255; ++i) m.hardware_version.coa[i] = static_cast<uint8_t>(255 - i);
  m.set_name(std::string(100, 'x'));  // cut to 80
  EXPECT_EQ(m.name_len, 80);
  for (Transport t : {Transport::kClassic, Transport::kFd}) {
    EXPECT_EQ(enc(m, t).size(), t == Transport::kFd ? 377U : 376U);
    EXPECT_EQ(roundtrip(m, t), m);
  }
  GetNodeInfoResponse minimal;
  EXPECT_EQ(enc(minimal).size(), 41U);
  EXPECT_EQ(roundtrip(minimal), minimal);
  // An 81-character name (TAO) is too long; a COA cut short is truncated.
  auto bytes = enc(minimal);
  bytes.resize(41 + 81, 'a');
  GetNodeInfoResponse out;
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kArrayTooLong);
  auto coa = enc(m);
  coa.resize(100);
  EXPECT_EQ(decode(coa, out), DecodeStatus::kTruncated);
  GetNodeInfoRequest rq;
  EXPECT_EQ(decode(std::span<const uint8_t>{}, rq), DecodeStatus::kOk);
  const uint8_t one[1] = {0};
  EXPECT_EQ(decode(one, rq), DecodeStatus::kTrailingBytes);
}

TEST(Messages, ImuSampleLimits) {
  ImuSample m{static_cast<int64_t>(kMaxTimestampUs), {kNaN, kInf, -kInf}, {65504.0F, -65504.0F, 0.0F}};
  const ImuSample back = roundtrip(m);
  EXPECT_EQ(back.timestamp_us, static_cast<int64_t>(kMaxTimestampUs));
  EXPECT_TRUE(std::isnan(back.angular_velocity_B[0]));
  EXPECT_EQ(back.angular_velocity_B[1], kInf);
  EXPECT_EQ(back.angular_velocity_B[2], -kInf);
  EXPECT_EQ(back.specific_force_B, m.specific_force_B);
  // Timestamps saturate: negative -> 0, beyond 56 bits -> 2^56-1.
  m.timestamp_us = -5;
  EXPECT_EQ(roundtrip(m).timestamp_us, 0);
  m.timestamp_us = std::numeric_limits<int64_t>::max();
  EXPECT_EQ(roundtrip(m).timestamp_us, static_cast<int64_t>(kMaxTimestampUs));
  // A realistic sample: float16 error bounded by half an ulp (2^-11 relative).
  ImuSample s{1'234'567, {0.1F, -0.25F, 3.0F}, {0.05F, -0.2F, -9.81F}};
  const ImuSample q = roundtrip(s);
  EXPECT_EQ(q.timestamp_us, 1'234'567);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(q.angular_velocity_B[i], s.angular_velocity_B[i], std::fabs(s.angular_velocity_B[i]) / 2048);
    EXPECT_NEAR(q.specific_force_B[i], s.specific_force_B[i], std::fabs(s.specific_force_B[i]) / 2048);
  }
  EXPECT_EQ(enc(s).size(), 19U);
  expect_truncation_detected(s);
}

// Largest component-wise difference after choosing the sign of b that matches a (q and -q are one rotation).
double quat_diff(const std::array<float, 4>& a, const std::array<float, 4>& b) {
  double dot = 0;
  for (std::size_t i = 0; i < 4; ++i) dot += static_cast<double>(a[i]) * b[i];
  const double sign = dot < 0 ? -1.0 : 1.0;
  double m = 0;
  for (std::size_t i = 0; i < 4; ++i) m = std::max(m, std::fabs(a[i] - sign * b[i]));
  return m;
}

TEST(Messages, MocapPoseQuaternionCompression) {
  const std::array<std::array<float, 4>, 7> qs = {{{1, 0, 0, 0},
                                                   {0, 1, 0, 0},
                                                   {0, 0, 0, -1},
                                                   {0.70710678F, 0.70710678F, 0, 0},
                                                   {-0.5F, 0.5F, -0.5F, 0.5F},
                                                   {0.9F, 0.1F, -0.3F, 0.2F},  // not unit: normalised
                                                   {-0.1F, 0.2F, 0.3F, -0.927F}}};
  for (const auto& q : qs) {
    MocapPose m{42, {1.5F, -2.25F, -0.75F}, q};
    const MocapPose back = roundtrip(m);
    EXPECT_EQ(back.timestamp_us, 42);
    EXPECT_EQ(back.p_WB_W, m.p_WB_W);
    double n = 0, n_in = 0;
    std::array<float, 4> unit{};
    for (std::size_t i = 0; i < 4; ++i) n_in += static_cast<double>(q[i]) * q[i];
    for (std::size_t i = 0; i < 4; ++i) {
      n += static_cast<double>(back.q_WB[i]) * back.q_WB[i];
      unit[i] = static_cast<float>(q[i] / std::sqrt(n_in));
    }
    EXPECT_NEAR(n, 1.0, 1e-6);
    EXPECT_LT(quat_diff(back.q_WB, unit), 1e-4);  // steps of 4.3e-5 per component
  }
  MocapPose bad{0, {kNaN, 0, 0}, {0, 0, 0, 0}};
  const MocapPose back = roundtrip(bad);
  EXPECT_TRUE(std::isnan(back.p_WB_W[0]));
  for (float c : back.q_WB) EXPECT_TRUE(std::isnan(c));
  bad.q_WB = {kNaN, 0, 0, 1};
  for (float c : roundtrip(bad).q_WB) EXPECT_TRUE(std::isnan(c));
  EXPECT_EQ(enc(bad).size(), 25U);
  expect_truncation_detected(MocapPose{});
  // Smallest three whose squares sum above 1 cannot come from a unit quaternion.
  auto bytes = enc(MocapPose{});
  BitWriter w(std::span<uint8_t>(bytes).subspan(19));
  w.write(0, 2);
  for (int i = 0; i < 3; ++i) w.write_int(16383, 15);
  w.write(0, 1);
  MocapPose out;
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kInvalidValue);
}

TEST(Messages, WrenchLimits) {
  Wrench m{7, {1e9F, -1e9F, kNaN}, {0.001F, -0.5F, 12.0F}};
  const Wrench back = roundtrip(m);
  EXPECT_EQ(back.force_S[0], 65504.0F);
  EXPECT_EQ(back.force_S[1], -65504.0F);
  EXPECT_TRUE(std::isnan(back.force_S[2]));
  EXPECT_NEAR(back.torque_S[0], 0.001F, 1e-6F);
  EXPECT_EQ(back.torque_S[2], 12.0F);
  expect_truncation_detected(m);
}

TEST(Messages, InteractionCommandLimitsAndEnums) {
  InteractionCommand m{255,
                       InteractionCommand::Action::kDisarm,
                       InteractionMode::kLand,
                       {1, -2, 3},
                       {1e30F, -1, 0.5F},
                       3.140625F,
                       20.0F};
  EXPECT_EQ(roundtrip(m), m);
  EXPECT_EQ(enc(m).size(), 24U);
  expect_truncation_detected(m);
  // Undefined codes are rejected: action 3, mode 4..7.
  auto bytes = enc(m);
  bytes[1] = static_cast<uint8_t>(3U << 6);
  InteractionCommand out;
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kInvalidValue);
  bytes[1] = static_cast<uint8_t>(4U << 3);
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kInvalidValue);
}

TEST(Messages, InteractionStateLimits) {
  InteractionState m;
  m.timestamp_us = 99;
  m.mode = InteractionMode::kInteraction;
  m.armed = true;
  m.failsafe_action = InteractionState::FailsafeAction::kDisarm;
  m.failsafe_reason = static_cast<InteractionState::FailsafeReason>(63);  // reserved codes pass through
  m.p_v_W = {1, 2, -3};
  m.v_v_W = {0.5F, kNaN, 0};
  m.f_ext_W = {-4, 5, 1e6F};
  const InteractionState back = roundtrip(m);
  EXPECT_EQ(back.timestamp_us, 99);
  EXPECT_EQ(back.mode, m.mode);
  EXPECT_TRUE(back.armed);
  EXPECT_EQ(back.failsafe_action, m.failsafe_action);
  EXPECT_EQ(static_cast<int>(back.failsafe_reason), 63);
  EXPECT_EQ(back.p_v_W, m.p_v_W);
  EXPECT_TRUE(std::isnan(back.v_v_W[1]));
  EXPECT_EQ(back.f_ext_W[2], 65504.0F);
  m.failsafe_reason = static_cast<InteractionState::FailsafeReason>(200);  // saturated to 63
  EXPECT_EQ(static_cast<int>(roundtrip(m).failsafe_reason), 63);
  EXPECT_EQ(enc(m).size(), 33U);
  expect_truncation_detected(m);
  auto bytes = enc(m);
  bytes[7] = static_cast<uint8_t>(5U << 5);  // mode 5
  InteractionState out;
  EXPECT_EQ(decode(bytes, out), DecodeStatus::kInvalidValue);
}

TEST(Messages, CatalogAndDataTypeIds) {
  DataTypeIds ids;
  EXPECT_NO_THROW(ids.validate());
  const auto cat = catalog(ids);
  EXPECT_EQ(find_entry(cat, TransferKind::kMessage, 20600)->full_name, "hil.sensors.ImuSample");
  EXPECT_EQ(type_name(TransferKind::kResponse, 1, ids), "uavcan.protocol.GetNodeInfo");
  EXPECT_EQ(type_name(TransferKind::kMessage, 1, ids), "");
  ids.imu_sample = 20700;  // moved at run time
  EXPECT_NO_THROW(ids.validate());
  EXPECT_EQ(type_name(TransferKind::kMessage, 20700, ids), "hil.sensors.ImuSample");
  EXPECT_EQ(dtid_of<ImuSample>(ids), 20700);
  EXPECT_EQ(dtid_of<RawCommand>(ids), 1030);
  ids.wrench = 20700;
  EXPECT_THROW(ids.validate(), std::invalid_argument);
  ids.wrench = 19999;
  EXPECT_THROW(ids.validate(), std::invalid_argument);
  for (std::size_t i = 0; i < kDecodeStatusCount; ++i)
    EXPECT_STRNE(to_string(static_cast<DecodeStatus>(i)), "unknown");
}

}  // namespace
}  // namespace hil::dronecan
