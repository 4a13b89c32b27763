// Seven hand-worked transfers E1-E7 (the frames written out in each test), byte for byte, in both directions:
// typed message -> payload -> frames, and frames -> reassembler -> typed message.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "hil/dronecan/can_id.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/reassembler.hpp"
#include "hil/dronecan/transfer.hpp"
#include "test_util.hpp"

namespace hil::dronecan {
namespace {

using test::frame;
using test::frames;

template <class T>
std::vector<bus::CanFrame> encode_frames(const T& msg, const CanId& id, uint8_t tid,
                                         Transport t = Transport::kClassic) {
  std::array<uint8_t, T::kMaxBytesFd> payload{};
  const std::size_t n = encode(msg, payload, t);
  EXPECT_NE(n, kEncodeFailed);
  std::vector<bus::CanFrame> out(64);
  const EncodeResult r =
      encode_transfer({id, tid}, T::kSignature, std::span<const uint8_t>(payload.data(), n), t, out);
  EXPECT_TRUE(r.ok()) << to_string(r.status);
  out.resize(r.frames);
  return out;
}

CanId msg_id(uint8_t prio, uint16_t dtid, uint8_t src) {
  CanId id;
  id.priority = prio;
  id.data_type_id = dtid;
  id.source_node_id = src;
  return id;
}

// Feeds frames to a reassembler that knows the catalog; returns the decoded message of the last one.
Message receive(const std::vector<bus::CanFrame>& fs, uint8_t local = 0) {
  Reassembler r({local, Transport::kClassic, 8, 400});
  register_catalog(r, DataTypeIds{});
  RxTransfer t;
  Message m;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    const RxStatus s = r.accept(fs[i], 1000 + static_cast<int64_t>(i), t);
    if (i + 1 < fs.size()) {
      EXPECT_EQ(s, RxStatus::kAccepted) << "frame " << i;
    } else {
      EXPECT_EQ(s, RxStatus::kComplete) << to_string(s);
      EXPECT_EQ(decode_message(t, DataTypeIds{}, m), DecodeStatus::kOk);
    }
  }
  return m;
}

TEST(Frames, CanIdLayouts) {
  EXPECT_EQ(compose_can_id(msg_id(24, 341, 10)), 0x1801550AU);
  EXPECT_EQ(compose_can_id(msg_id(31, 341, 10)), 0x1F01550AU);
  EXPECT_EQ(compose_can_id(msg_id(16, 1030, 1)), 0x10040601U);
  CanId rq{30, TransferKind::kRequest, 1, 1, 42, 0};
  EXPECT_EQ(compose_can_id(rq), 0x1E01AA81U);
  CanId rs{30, TransferKind::kResponse, 1, 42, 1, 0};
  EXPECT_EQ(compose_can_id(rs), 0x1E0101AAU);
  EXPECT_EQ(parse_can_id(0x1E01AA81U), rq);
  EXPECT_EQ(parse_can_id(0x1E0101AAU), rs);
  EXPECT_EQ(parse_can_id(0x10040601U), msg_id(16, 1030, 1));
  const CanId anon = parse_can_id(0x1E214500U);
  EXPECT_TRUE(anon.anonymous());
  EXPECT_EQ(anon.priority, 30);
  EXPECT_EQ(anon.data_type_id, 1);
  EXPECT_EQ(anon.discriminator, 0x0851);
}

TEST(Frames, TailByte) {
  EXPECT_EQ(make_tail_byte(true, true, false, 5), 0xC5);
  EXPECT_EQ(make_tail_byte(true, false, false, 7), 0x87);
  EXPECT_EQ(make_tail_byte(false, true, true, 7), 0x67);
  const TailByte t = parse_tail_byte(0x29);
  EXPECT_FALSE(t.start_of_transfer);
  EXPECT_FALSE(t.end_of_transfer);
  EXPECT_TRUE(t.toggle);
  EXPECT_EQ(t.transfer_id, 9);
  EXPECT_EQ(tid_forward_distance(0, 5), 5);
  EXPECT_EQ(tid_forward_distance(31, 30), 31);
  EXPECT_EQ(tid_forward_distance(31, 0), 1);
}

TEST(Frames, E1NodeStatus) {
  NodeStatus m;
  m.uptime_sec = 12345;
  EXPECT_EQ(encode_frames(m, msg_id(24, 341, 10), 0), frames({"1801550A  39 30 00 00 00 00 00 C0"}));
  EXPECT_EQ(std::get<NodeStatus>(receive(frames({"1801550A  39 30 00 00 00 00 00 C0"}))), m);
}

TEST(Frames, E1bNodeStatusPackedByte) {
  NodeStatus m{0x01020304, NodeStatus::kHealthWarning, NodeStatus::kModeMaintenance, 3, 0xABCD};
  const auto expected = frames({"1801550A  04 03 02 01 53 CD AB C5"});
  EXPECT_EQ(encode_frames(m, msg_id(24, 341, 10), 5), expected);
  EXPECT_EQ(std::get<NodeStatus>(receive(expected)), m);
}

TEST(Frames, E2RawCommandFourEscs) {
  RawCommand m;
  m.count = 4;
  m.cmd = {0, 2000, -1, 8191};
  const auto expected = frames({"10040601  00 03 40 7F FF FF DF C3"});
  EXPECT_EQ(encode_frames(m, msg_id(16, 1030, 1), 3), expected);
  EXPECT_EQ(std::get<RawCommand>(receive(expected)), m);
  RawCommand b;
  b.count = 4;
  b.cmd = {1000, 2000, 3000, 4000};
  EXPECT_EQ(encode_frames(b, msg_id(16, 1030, 1), 0), frames({"10040601  E8 0F 40 7B 82 E8 0F C0"}));
}

TEST(Frames, E2cRawCommandSaturation) {
  RawCommand m;
  m.count = 2;
  m.cmd = {10000, -10000};
  const auto expected = frames({"10040601  FF 7C 02 00 C0"});
  EXPECT_EQ(encode_frames(m, msg_id(16, 1030, 1), 0), expected);
  const auto back = std::get<RawCommand>(receive(expected));
  EXPECT_EQ(back.count, 2);
  EXPECT_EQ(back.cmd[0], 8191);
  EXPECT_EQ(back.cmd[1], -8192);
}

TEST(Frames, E3RawCommandMultiFrame) {
  RawCommand m;
  m.count = 6;
  m.cmd = {100, 200, 300, 400, 500, 600};
  const auto expected = frames({"10040601  22 07 64 03 20 02 C0 87", "10040601  64 01 F4 05 60 20 67"});
  EXPECT_EQ(encode_frames(m, msg_id(16, 1030, 1), 7), expected);
  EXPECT_EQ(std::get<RawCommand>(receive(expected)), m);
}

TEST(Frames, E4EscStatus) {
  EscStatus m{7, 16.0F, 2.5F, 300.0F, -1234, 50, 2};
  const auto expected = frames(
      {"10040A14  B3 94 07 00 00 00 00 89", "10040A14  4C 00 41 B0 5C 2E FB 29", "10040A14  D9 08 49"});
  EXPECT_EQ(encode_frames(m, msg_id(16, 1034, 20), 9), expected);
  EXPECT_EQ(std::get<EscStatus>(receive(expected)), m);
}

TEST(Frames, E5ArrayCommandTransferLayer) {
  // actuator.ArrayCommand is not in the catalog; its payloads test the transfer layer alone.
  constexpr uint64_t kSig = 0xD8A7486238EC3AF3ULL;
  std::array<bus::CanFrame, 4> out;
  const auto one = test::hex_bytes("00 00 00 38");
  auto r = encode_transfer({msg_id(16, 1010, 1), 0}, kSig, one, Transport::kClassic, out);
  ASSERT_EQ(r.frames, 1U);
  EXPECT_EQ(out[0], frame("1003F201  00 00 00 38 C0"));
  const auto two = test::hex_bytes("00 00 00 38 01 01 00 BC");
  r = encode_transfer({msg_id(16, 1010, 1), 1}, kSig, two, Transport::kClassic, out);
  ASSERT_EQ(r.frames, 2U);
  EXPECT_EQ(out[0], frame("1003F201  AC 3C 00 00 00 38 01 81"));
  EXPECT_EQ(out[1], frame("1003F201  01 00 BC 61"));
  // And back through a reassembler that knows the type.
  Reassembler rx({0, Transport::kClassic, 4, 64});
  rx.add_type(TransferKind::kMessage, 1010, kSig, 60);
  RxTransfer t;
  EXPECT_EQ(rx.accept(out[0], 0, t), RxStatus::kAccepted);
  ASSERT_EQ(rx.accept(out[1], 1, t), RxStatus::kComplete);
  EXPECT_EQ(std::vector<uint8_t>(t.payload.begin(), t.payload.end()), two);
}

GetNodeInfoResponse e6_response() {
  GetNodeInfoResponse m;
  m.status.uptime_sec = 100;
  m.software_version.major = 1;
  m.software_version.minor = 2;
  m.hardware_version.major = 3;
  m.hardware_version.minor = 4;
  m.set_name("org.test.node");
  return m;
}

const std::vector<std::string> kE6Response = {
    "1E0101AA  C9 B8 64 00 00 00 00 84", "1E0101AA  00 00 01 02 00 00 00 24",
    "1E0101AA  00 00 00 00 00 00 00 04", "1E0101AA  00 00 00 03 04 00 00 24",
    "1E0101AA  00 00 00 00 00 00 00 04", "1E0101AA  00 00 00 00 00 00 00 24",
    "1E0101AA  00 6F 72 67 2E 74 65 04", "1E0101AA  73 74 2E 6E 6F 64 65 64"};

TEST(Frames, E6GetNodeInfo) {
  const CanId rq{30, TransferKind::kRequest, 1, 1, 42, 0};
  EXPECT_EQ(encode_frames(GetNodeInfoRequest{}, rq, 4), frames({"1E01AA81  C4"}));
  const CanId rs{30, TransferKind::kResponse, 1, 42, 1, 0};
  EXPECT_EQ(encode_frames(e6_response(), rs, 4), frames(kE6Response));
  const Message back = receive(frames(kE6Response), 1);
  EXPECT_EQ(std::get<GetNodeInfoResponse>(back), e6_response());
  EXPECT_EQ(std::get<GetNodeInfoResponse>(back).name_view(), "org.test.node");
  EXPECT_TRUE(std::holds_alternative<GetNodeInfoRequest>(receive(frames({"1E01AA81  C4"}), 42)));
}

TEST(Frames, E7AnonymousFrame) {
  const auto payload = test::hex_bytes("01 01 02 03 04 05 06");
  EXPECT_EQ(anonymous_discriminator(payload.data(), payload.size()), 0x0851);
  CanId id;
  id.priority = 30;
  id.data_type_id = 1;  // dynamic_node_id.Allocation
  id.source_node_id = 0;
  std::array<bus::CanFrame, 2> out;
  constexpr uint64_t kAllocationSig = 0x0B2A812620A11D40ULL;
  auto r = encode_transfer({id, 0}, kAllocationSig, payload, Transport::kClassic, out);
  ASSERT_EQ(r.frames, 1U);
  EXPECT_EQ(out[0], frame("1E214500  01 01 02 03 04 05 06 C0"));
  // An anonymous transfer may not be multi-frame.
  const auto eight = test::hex_bytes("01 02 03 04 05 06 07 08");
  r = encode_transfer({id, 0}, kAllocationSig, eight, Transport::kClassic, out);
  EXPECT_EQ(r.status, EncodeStatus::kAnonymousTooLong);
  // Received statelessly.
  Reassembler rx({10, Transport::kClassic, 4, 64});
  rx.add_type(TransferKind::kMessage, 1, kAllocationSig, 7);
  RxTransfer t;
  ASSERT_EQ(rx.accept(out[0], 5, t), RxStatus::kComplete);
  EXPECT_TRUE(t.can_id.anonymous());
  EXPECT_EQ(std::vector<uint8_t>(t.payload.begin(), t.payload.end()), payload);
}

TEST(Frames, FrameCounts) {
  EXPECT_EQ(frames_for_payload(0, Transport::kClassic), 1U);
  EXPECT_EQ(frames_for_payload(7, Transport::kClassic), 1U);
  EXPECT_EQ(frames_for_payload(8, Transport::kClassic), 2U);
  EXPECT_EQ(frames_for_payload(12, Transport::kClassic), 2U);
  EXPECT_EQ(frames_for_payload(13, Transport::kClassic), 3U);
  EXPECT_EQ(frames_for_payload(54, Transport::kClassic), 8U);
  EXPECT_EQ(frames_for_payload(376, Transport::kClassic), 54U);
  EXPECT_EQ(frames_for_payload(63, Transport::kFd), 1U);
  EXPECT_EQ(frames_for_payload(64, Transport::kFd), 2U);
}

TEST(Frames, EncodeRejectsBadArguments) {
  std::array<bus::CanFrame, 1> one;
  const auto eight = test::hex_bytes("01 02 03 04 05 06 07 08");
  EXPECT_EQ(encode_transfer({msg_id(16, 1030, 1), 0}, 0, eight, Transport::kClassic, one).status,
            EncodeStatus::kBufferTooSmall);
  EXPECT_EQ(encode_transfer({msg_id(32, 1030, 1), 0}, 0, {}, Transport::kClassic, one).status,
            EncodeStatus::kBadPriority);
  EXPECT_EQ(encode_transfer({msg_id(16, 1030, 128), 0}, 0, {}, Transport::kClassic, one).status,
            EncodeStatus::kBadNodeId);
  CanId svc{16, TransferKind::kRequest, 300, 1, 2, 0};
  EXPECT_EQ(encode_transfer({svc, 0}, 0, {}, Transport::kClassic, one).status, EncodeStatus::kBadDataTypeId);
  svc.data_type_id = 1;
  svc.destination_node_id = 0;
  EXPECT_EQ(encode_transfer({svc, 0}, 0, {}, Transport::kClassic, one).status, EncodeStatus::kBadNodeId);
}

TEST(Frames, CanFdLayer) {
  // RawCommand with 20 ESCs on FD: 5-bit prefix + 280 bits = 36 bytes -> one 48-byte frame (padded), no CRC.
  RawCommand m;
  m.count = 20;
  for (int i = 0; i < 20; ++i) m.cmd[static_cast<std::size_t>(i)] = i * 100 - 1000;
  const auto fs = encode_frames(m, msg_id(16, 1030, 10), 3, Transport::kFd);
  ASSERT_EQ(fs.size(), 1U);
  EXPECT_TRUE(fs[0].fd());
  EXPECT_EQ(fs[0].len, 48U);
  EXPECT_EQ(fs[0].data[47], 0xC3);
  for (int i = 36; i < 47; ++i) EXPECT_EQ(fs[0].data[static_cast<std::size_t>(i)], 0) << i;
  // GetNodeInfo response on FD: multi-frame with 63-byte chunks; padding enters the CRC.
  GetNodeInfoResponse big = e6_response();
  big.hardware_version.coa_len = 100;
  for (int i = 0; i < 100; ++i)
    big.hardware_version.coa[static_cast<std::size_t>(i)] = static_cast<uint8_t>(i);
  const CanId rs{30, TransferKind::kResponse, 1, 42, 1, 0};
  const auto ffs = encode_frames(big, rs, 4, Transport::kFd);
  // payload = 41 + 100 + 1 (7-bit prefix + 13*8 bits = 111 bits -> 14 bytes) = 41+100+14 = 155 bytes; +2 CRC
  // = 157.
  ASSERT_EQ(ffs.size(), 3U);
  EXPECT_EQ(ffs[0].len, 64U);
  EXPECT_EQ(ffs[1].len, 64U);
  EXPECT_EQ(ffs[2].len, 32U);  // 157 - 126 = 31 bytes + tail = 32, no padding
  Reassembler rx({1, Transport::kFd, 4, 400});
  register_catalog(rx, DataTypeIds{});
  RxTransfer t;
  EXPECT_EQ(rx.accept(ffs[0], 0, t), RxStatus::kAccepted);
  EXPECT_EQ(rx.accept(ffs[1], 1, t), RxStatus::kAccepted);
  ASSERT_EQ(rx.accept(ffs[2], 2, t), RxStatus::kComplete);
  EXPECT_EQ(t.transport, Transport::kFd);
  Message back;
  ASSERT_EQ(decode_message(t, DataTypeIds{}, back), DecodeStatus::kOk);
  EXPECT_EQ(std::get<GetNodeInfoResponse>(back), big);
  // 20-byte COA: payload 41+20+14 = 75, +2 = 77 -> 63 + 14; the last frame is 14+1=15 -> padded to 16.
  big.hardware_version.coa_len = 20;
  const auto pfs = encode_frames(big, rs, 5, Transport::kFd);
  ASSERT_EQ(pfs.size(), 2U);
  EXPECT_EQ(pfs[1].len, 16U);
  EXPECT_EQ(rx.accept(pfs[0], 3, t), RxStatus::kAccepted);
  ASSERT_EQ(rx.accept(pfs[1], 4, t), RxStatus::kComplete);  // CRC over payload + padding matches
  EXPECT_EQ(t.payload.size(), 76U);                         // 75 + one padding byte
  ASSERT_EQ(decode_message(t, DataTypeIds{}, back), DecodeStatus::kOk);
  EXPECT_EQ(std::get<GetNodeInfoResponse>(back), big);
}

}  // namespace
}  // namespace hil::dronecan
