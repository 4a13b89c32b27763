// Receive-side rules: every rejection with its own reason and counter, nothing delivered twice.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/reassembler.hpp"
#include "test_util.hpp"

namespace hil::dronecan {
namespace {

constexpr int64_t kMs = 1000;

// An EscStatus (3 frames) from node `src` with transfer ID `tid`.
std::vector<bus::CanFrame> esc_frames(uint8_t src, uint8_t tid, uint32_t error_count = 7) {
  EscStatus m{error_count, 16.0F, 2.5F, 300.0F, -1234, 50, 2};
  std::array<uint8_t, EscStatus::kMaxBytesFd> p{};
  const std::size_t n = encode(m, p);
  CanId id;
  id.priority = 16;
  id.data_type_id = EscStatus::kDefaultDtid;
  id.source_node_id = src;
  std::vector<bus::CanFrame> out(8);
  const auto r = encode_transfer({id, tid}, EscStatus::kSignature, std::span<const uint8_t>(p.data(), n),
                                 Transport::kClassic, out);
  out.resize(r.frames);
  return out;
}

// A GetNodeInfo response (8 frames, E6) from 42 to 1.
std::vector<bus::CanFrame> long_frames(uint8_t tid) {
  GetNodeInfoResponse m;
  m.set_name("org.test.node");
  std::array<uint8_t, GetNodeInfoResponse::kMaxBytesFd> p{};
  const std::size_t n = encode(m, p);
  CanId id{30, TransferKind::kResponse, 1, 42, 1, 0};
  std::vector<bus::CanFrame> out(60);
  const auto r = encode_transfer({id, tid}, GetNodeInfoResponse::kSignature,
                                 std::span<const uint8_t>(p.data(), n), Transport::kClassic, out);
  out.resize(r.frames);
  return out;
}

class ReassemblerTest : public ::testing::Test {
 protected:
  ReassemblerTest() : rx_({1, Transport::kClassic, 8, 400}) { register_catalog(rx_, DataTypeIds{}); }

  RxStatus feed(const bus::CanFrame& f, int64_t t_us) {
    const RxStatus s = rx_.accept(f, t_us, last_);
    if (s == RxStatus::kComplete) ++delivered_;
    return s;
  }
  std::vector<RxStatus> feed_all(const std::vector<bus::CanFrame>& fs, int64_t t_us) {
    std::vector<RxStatus> out;
    for (const auto& f : fs) out.push_back(feed(f, t_us++));
    return out;
  }

  Reassembler rx_;
  RxTransfer last_;
  int delivered_ = 0;
};

using S = RxStatus;

TEST_F(ReassemblerTest, InOrderIsDelivered) {
  EXPECT_EQ(feed_all(esc_frames(20, 0), 0), (std::vector<S>{S::kAccepted, S::kAccepted, S::kComplete}));
  EXPECT_EQ(delivered_, 1);
  EXPECT_EQ(last_.can_id.source_node_id, 20);
  EXPECT_EQ(last_.transfer_id, 0);
  EXPECT_EQ(last_.timestamp_us, 0);  // time of the first frame
  EXPECT_EQ(rx_.counters()[S::kComplete], 1U);
  EXPECT_EQ(rx_.counters()[S::kAccepted], 2U);
}

TEST_F(ReassemblerTest, OutOfOrderIsRejected) {
  auto f = esc_frames(20, 0);
  EXPECT_EQ(feed(f[0], 0), S::kAccepted);
  EXPECT_EQ(feed(f[2], 1), S::kWrongToggle);  // frame 3 (toggle 0) where frame 2 (toggle 1) was expected
  EXPECT_EQ(feed(f[1], 2), S::kAccepted);
  EXPECT_EQ(delivered_, 0);
  // The transfer can still complete if the frame comes again in order; it is delivered once.
  EXPECT_EQ(feed(f[2], 3), S::kComplete);
  EXPECT_EQ(feed(f[2], 4), S::kMissedStart);
  EXPECT_EQ(delivered_, 1);
  EXPECT_EQ(rx_.counters()[S::kWrongToggle], 1U);
}

TEST_F(ReassemblerTest, LostMiddleFrameGivesToggleErrorThenCrcMismatch) {
  const auto f = long_frames(3);
  ASSERT_EQ(f.size(), 8U);
  EXPECT_EQ(feed(f[0], 0), S::kAccepted);
  EXPECT_EQ(feed(f[1], 1), S::kAccepted);
  // f[2] lost.
  EXPECT_EQ(feed(f[3], 2), S::kWrongToggle);  // toggle 1 where f[2]'s toggle 0 was expected
  EXPECT_EQ(feed(f[4], 3), S::kAccepted);     // toggle 0 fits: the gap is only seen by the CRC
  EXPECT_EQ(feed(f[5], 4), S::kAccepted);
  EXPECT_EQ(feed(f[6], 5), S::kAccepted);
  EXPECT_EQ(feed(f[7], 6), S::kCrcMismatch);
  EXPECT_EQ(delivered_, 0);
  // A 3-frame transfer with its middle frame lost: the last frame has the wrong toggle.
  const auto e = esc_frames(20, 0);
  EXPECT_EQ(feed(e[0], 10), S::kAccepted);
  EXPECT_EQ(feed(e[2], 11), S::kWrongToggle);
  EXPECT_EQ(delivered_, 0);
}

TEST_F(ReassemblerTest, FlippedBitIsCrcMismatch) {
  for (std::size_t frame_index = 0; frame_index < 3; ++frame_index) {
    auto f = esc_frames(20, static_cast<uint8_t>(frame_index));
    f[frame_index].data[frame_index == 0 ? 3 : 1] ^= 0x10;  // payload byte, not the tail
    const auto st = feed_all(f, static_cast<int64_t>(frame_index) * 10);
    EXPECT_EQ(st.back(), S::kCrcMismatch) << "frame " << frame_index;
  }
  // A flipped CRC byte too.
  auto f = esc_frames(20, 3);
  f[0].data[0] ^= 0x01;
  EXPECT_EQ(feed_all(f, 100).back(), S::kCrcMismatch);
  EXPECT_EQ(delivered_, 0);
  EXPECT_EQ(rx_.counters()[S::kCrcMismatch], 4U);
}

TEST_F(ReassemblerTest, InterleavedSourcesAreSeparated) {
  const auto a = esc_frames(20, 5, 111);
  const auto b = esc_frames(21, 9, 222);
  std::vector<uint32_t> got;
  const bus::CanFrame order[] = {a[0], b[0], a[1], b[1], b[2], a[2]};
  int64_t t = 0;
  for (const auto& f : order) {
    if (feed(f, t++) == S::kComplete) {
      EscStatus m;
      ASSERT_EQ(decode(last_.payload, m), DecodeStatus::kOk);
      got.push_back(m.error_count);
      EXPECT_EQ(last_.can_id.source_node_id, m.error_count == 111 ? 20 : 21);
    }
  }
  EXPECT_EQ(got, (std::vector<uint32_t>{222, 111}));
  EXPECT_EQ(rx_.slots_in_use(), 2U);
}

TEST_F(ReassemblerTest, DuplicatedTransferIsDeliveredOnce) {
  const auto f = esc_frames(20, 4);
  EXPECT_EQ(feed_all(f, 0).back(), S::kComplete);
  // The same three frames again (a retransmission or a duplicating link).
  EXPECT_EQ(feed_all(f, 10), (std::vector<S>{S::kDuplicate, S::kMissedStart, S::kMissedStart}));
  EXPECT_EQ(delivered_, 1);
  // Single-frame duplicate.
  NodeStatus ns;
  std::array<uint8_t, 7> p{};
  (void)encode(ns, p);
  CanId id;
  id.data_type_id = 341;
  id.source_node_id = 30;
  std::array<bus::CanFrame, 1> one;
  ASSERT_TRUE(encode_transfer({id, 0}, NodeStatus::kSignature, p, Transport::kClassic, one).ok());
  EXPECT_EQ(feed(one[0], 20), S::kComplete);
  EXPECT_EQ(feed(one[0], 21), S::kDuplicate);
  EXPECT_EQ(delivered_, 2);
  // A duplicated first frame in the middle of a transfer is a toggle error, not a restart.
  const auto g = esc_frames(22, 0);
  EXPECT_EQ(feed(g[0], 30), S::kAccepted);
  EXPECT_EQ(feed(g[0], 31), S::kWrongToggle);
  EXPECT_EQ(feed(g[1], 32), S::kAccepted);
  EXPECT_EQ(feed(g[2], 33), S::kComplete);
  EXPECT_EQ(delivered_, 3);
}

TEST_F(ReassemblerTest, TransferIdTimeout) {
  const auto f = esc_frames(20, 4);
  EXPECT_EQ(feed_all(f, 0).back(), S::kComplete);
  // Same transfer ID again within 2 s: a duplicate.
  EXPECT_EQ(feed(f[0], 1999 * kMs), S::kDuplicate);
  // After the 2 s transfer-ID timeout the receiver restarts: the same ID is a new transfer.
  EXPECT_EQ(feed_all(f, 2001 * kMs).back(), S::kComplete);
  EXPECT_EQ(delivered_, 2);
  // A transfer whose frames are more than 2 s apart is abandoned: the late frame is a missed start.
  const auto g = esc_frames(20, 6);
  EXPECT_EQ(feed(g[0], 5000 * kMs), S::kAccepted);
  EXPECT_EQ(feed(g[1], 7001 * kMs), S::kMissedStart);
  EXPECT_EQ(feed(g[2], 7002 * kMs), S::kMissedStart);
  EXPECT_EQ(rx_.counters().abandoned, 1U);
  EXPECT_EQ(delivered_, 2);
}

TEST_F(ReassemblerTest, NewTransferIdRestartsAndCountsAbandoned) {
  const auto a = esc_frames(20, 1);
  const auto b = esc_frames(20, 2);
  EXPECT_EQ(feed(a[0], 0), S::kAccepted);
  EXPECT_EQ(feed(a[1], 1), S::kAccepted);
  EXPECT_EQ(feed_all(b, 2).back(), S::kComplete);  // a is abandoned, b completes
  EXPECT_EQ(feed(a[2], 10), S::kMissedStart);      // no transfer in progress
  EXPECT_EQ(rx_.counters().abandoned, 1U);
  EXPECT_EQ(delivered_, 1);
}

TEST_F(ReassemblerTest, UnexpectedTransferId) {
  const auto a = esc_frames(20, 1);
  const auto b = esc_frames(20, 2);
  EXPECT_EQ(feed(a[0], 0), S::kAccepted);
  EXPECT_EQ(feed(b[1], 1), S::kUnexpectedTransferId);  // middle frame of another transfer
  EXPECT_EQ(feed(a[1], 2), S::kAccepted);
  EXPECT_EQ(feed(a[2], 3), S::kComplete);
}

TEST_F(ReassemblerTest, FrameLevelRejections) {
  auto f = esc_frames(20, 0)[0];
  bus::CanFrame std_frame = f;
  std_frame.flags = 0;
  std_frame.id = 0x123;
  EXPECT_EQ(feed(std_frame, 0), S::kIncompatibleFrame);
  bus::CanFrame rtr = f;
  rtr.flags |= bus::CanFrame::kRtr;
  EXPECT_EQ(feed(rtr, 0), S::kIncompatibleFrame);
  bus::CanFrame err = f;
  err.flags |= bus::CanFrame::kError;
  EXPECT_EQ(feed(err, 0), S::kIncompatibleFrame);
  bus::CanFrame empty = f;
  empty.len = 0;
  EXPECT_EQ(feed(empty, 0), S::kIncompatibleFrame);
  bus::CanFrame too_long = f;
  too_long.len = 9;
  EXPECT_EQ(feed(too_long, 0), S::kIncompatibleFrame);
  bus::CanFrame fd = f;
  fd.flags |= bus::CanFrame::kFd;
  EXPECT_EQ(feed(fd, 0), S::kFdNotEnabled);
  bus::CanFrame unknown = f;
  unknown.id = (unknown.id & ~0xFFFF00U) | (1234U << 8);
  EXPECT_EQ(feed(unknown, 0), S::kUnknownType);
  bus::CanFrame short_first = f;
  short_first.len = 3;  // CRC + tail only
  short_first.data[2] = f.data[7];
  EXPECT_EQ(feed(short_first, 0), S::kShortFirstFrame);
  for (S s : {S::kIncompatibleFrame, S::kFdNotEnabled, S::kUnknownType, S::kShortFirstFrame})
    EXPECT_GE(rx_.counters()[s], 1U) << to_string(s);
  EXPECT_EQ(rx_.counters()[S::kIncompatibleFrame], 5U);
}

TEST_F(ReassemblerTest, ServicesForOtherNodesAndMonitorMode) {
  const auto f = long_frames(0);  // addressed to node 1
  EXPECT_EQ(feed_all(f, 0).back(), S::kComplete);
  Reassembler other({2, Transport::kClassic, 4, 400});
  register_catalog(other, DataTypeIds{});
  RxTransfer t;
  EXPECT_EQ(other.accept(f[0], 0, t), S::kNotForThisNode);
  Reassembler monitor({0, Transport::kClassic, 4, 400});
  register_catalog(monitor, DataTypeIds{});
  RxStatus last = S::kAccepted;
  for (const auto& fr : f) last = monitor.accept(fr, 0, t);
  EXPECT_EQ(last, S::kComplete);
  EXPECT_EQ(t.can_id.destination_node_id, 1);
}

TEST_F(ReassemblerTest, AnonymousMultiFrameIsRejected) {
  auto f = esc_frames(20, 0)[0];
  CanId id = parse_can_id(f.id);
  id.source_node_id = 0;
  id.data_type_id = 1;
  Reassembler r({1, Transport::kClassic, 4, 64});
  r.add_type(TransferKind::kMessage, 1, 0x0B2A812620A11D40ULL, 7);
  f.id = compose_can_id(id);
  RxTransfer t;
  EXPECT_EQ(r.accept(f, 0, t), S::kAnonymousMultiFrame);
  EXPECT_EQ(r.counters()[S::kAnonymousMultiFrame], 1U);
}

TEST_F(ReassemblerTest, TooLongIsRejected) {
  // Claim that EscStatus may be at most 10 bytes: its 14-byte transfer is too long.
  Reassembler r({1, Transport::kClassic, 4, 64});
  r.add_type(TransferKind::kMessage, EscStatus::kDefaultDtid, EscStatus::kSignature, 10);
  RxTransfer t;
  const auto f = esc_frames(20, 0);
  EXPECT_EQ(r.accept(f[0], 0, t), S::kAccepted);
  EXPECT_EQ(r.accept(f[1], 1, t), S::kTooLong);
  EXPECT_EQ(r.accept(f[2], 2, t), S::kMissedStart);
  EXPECT_EQ(r.counters()[S::kTooLong], 1U);
}

TEST_F(ReassemblerTest, TableFullAndEviction) {
  Reassembler r({1, Transport::kClassic, 2, 400});
  register_catalog(r, DataTypeIds{});
  RxTransfer t;
  EXPECT_EQ(r.accept(esc_frames(20, 0)[0], 0, t), S::kAccepted);
  EXPECT_EQ(r.accept(esc_frames(21, 0)[0], 1, t), S::kAccepted);
  EXPECT_EQ(r.accept(esc_frames(22, 0)[0], 2, t), S::kTableFull);
  EXPECT_EQ(r.counters()[S::kTableFull], 1U);
  // Once a slot's transfer-ID timeout has expired it is reused for the new descriptor.
  const auto c = esc_frames(22, 0);
  EXPECT_EQ(r.accept(c[0], 3 * 1000 * kMs, t), S::kAccepted);
  EXPECT_EQ(r.accept(c[1], 3 * 1000 * kMs + 1, t), S::kAccepted);
  EXPECT_EQ(r.accept(c[2], 3 * 1000 * kMs + 2, t), S::kComplete);
  EXPECT_EQ(r.counters().evicted, 1U);
  EXPECT_EQ(r.counters().abandoned, 1U);
}

TEST_F(ReassemblerTest, TransportMismatchWithinTransfer) {
  Reassembler r({1, Transport::kFd, 4, 400});
  register_catalog(r, DataTypeIds{});
  RxTransfer t;
  const auto f = esc_frames(20, 0);
  EXPECT_EQ(r.accept(f[0], 0, t), S::kAccepted);
  bus::CanFrame fd = f[1];
  fd.flags |= bus::CanFrame::kFd;
  EXPECT_EQ(r.accept(fd, 1, t), S::kTransportMismatch);
}

TEST(ReassemblerConfig, RejectsBadConfigAndTypes) {
  EXPECT_THROW(Reassembler({128, Transport::kClassic, 4, 64}), std::invalid_argument);
  EXPECT_THROW(Reassembler({1, Transport::kClassic, 0, 64}), std::invalid_argument);
  Reassembler r({1, Transport::kClassic, 4, 64});
  EXPECT_THROW(r.add_type(TransferKind::kMessage, 1, 0, 65), std::invalid_argument);
  EXPECT_THROW(r.add_type(TransferKind::kRequest, 256, 0, 8), std::invalid_argument);
}

TEST(ReassemblerNames, EveryStatusHasAName) {
  for (std::size_t i = 0; i < kRxStatusCount; ++i)
    EXPECT_STRNE(to_string(static_cast<RxStatus>(i)), "unknown") << i;
}

}  // namespace
}  // namespace hil::dronecan
