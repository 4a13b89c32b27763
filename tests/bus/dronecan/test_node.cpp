// The node runtime: publishers with their own transfer IDs, the receiver/dispatcher, NodeStatus
// timing, and a GetNodeInfo exchange (E6) between a client and a server.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "hil/dronecan/node.hpp"
#include "test_util.hpp"

namespace hil::dronecan {
namespace {

TEST(Node, PublisherToReceiver) {
  DataTypeIds ids;
  ids.imu_sample = 20650;  // a non-default DTID works end to end
  Publisher<ImuSample> pub(30, dtid_of<ImuSample>(ids), kPriorityHigh, Transport::kClassic);
  Receiver rx({10, Transport::kClassic, ids, 16});
  std::array<bus::CanFrame, Publisher<ImuSample>::kMaxFrames> frames;
  static_assert(Publisher<ImuSample>::kMaxFrames == 3);
  for (int k = 0; k < 40; ++k) {  // wraps the 5-bit transfer ID
    const ImuSample s{1000 * k, {0.5F, 0, 0}, {0, 0, -9.8125F}};
    EXPECT_EQ(pub.next_transfer_id(), k % 32);
    const EncodeResult r = pub.publish(s, frames);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.frames, 3U);
    EXPECT_EQ(parse_can_id(frames[0].id).data_type_id, 20650);
    int got = 0;
    for (std::size_t i = 0; i < r.frames; ++i) {
      const Receiver::Event& ev = rx.on_frame(frames[i], 1000 * k + static_cast<int64_t>(i));
      if (const auto* m = std::get_if<ImuSample>(&ev.message)) {
        ++got;
        EXPECT_EQ(*m, s);
        EXPECT_EQ(ev.transfer.can_id.source_node_id, 30);
        EXPECT_EQ(ev.transfer.can_id.priority, kPriorityHigh);
      }
    }
    EXPECT_EQ(got, 1) << k;
  }
  EXPECT_EQ(rx.decode_counters()[static_cast<std::size_t>(DecodeStatus::kOk)], 40U);
  EXPECT_EQ(rx.rx_counters()[RxStatus::kComplete], 40U);
}

TEST(Node, ReceiverReportsDecodeErrors) {
  // A RawCommand-ID frame with 7 data bytes of all ones except a valid tail: decodes (4 commands);
  // an InteractionCommand with mode 7 is kInvalidValue and counted.
  Receiver rx({10, Transport::kClassic, {}, 8});
  Publisher<InteractionCommand> pub(40, InteractionCommand::kDefaultDtid, kPriorityMedium,
                                    Transport::kClassic);
  std::array<bus::CanFrame, Publisher<InteractionCommand>::kMaxFrames> frames;
  InteractionCommand c;
  c.mode = static_cast<InteractionMode>(7);  // saturated into uint3 as 7: not a defined mode
  const EncodeResult r = pub.publish(c, frames);
  ASSERT_TRUE(r.ok());
  const Receiver::Event* ev = nullptr;
  for (std::size_t i = 0; i < r.frames; ++i) ev = &rx.on_frame(frames[i], static_cast<int64_t>(i));
  EXPECT_EQ(ev->rx, RxStatus::kComplete);
  EXPECT_EQ(ev->decode, DecodeStatus::kInvalidValue);
  EXPECT_FALSE(ev->has_message());
  EXPECT_EQ(rx.decode_counters()[static_cast<std::size_t>(DecodeStatus::kInvalidValue)], 1U);
}

TEST(Node, PublisherValidatesArguments) {
  EXPECT_THROW(Publisher<NodeStatus>(0, 341, 0, Transport::kClassic), std::invalid_argument);
  EXPECT_THROW(Publisher<NodeStatus>(128, 341, 0, Transport::kClassic), std::invalid_argument);
  EXPECT_THROW(Publisher<NodeStatus>(1, 341, 32, Transport::kClassic), std::invalid_argument);
  DataTypeIds bad;
  bad.wrench = bad.imu_sample;
  EXPECT_THROW(Receiver({10, Transport::kClassic, bad, 8}), std::invalid_argument);
}

TEST(Node, NodeStatusOncePerSecond) {
  NodeStatusPublisher ns(20, Transport::kClassic, 5'000'000);
  std::array<bus::CanFrame, 1> f;
  std::vector<int64_t> sent;
  for (int64_t t = 5'000'000; t < 8'600'000; t += 100'000)
    if (ns.poll(t, f) == 1) {
      sent.push_back(t);
      NodeStatus m;
      ASSERT_EQ(decode(f[0].payload().first(7), m), DecodeStatus::kOk);
      EXPECT_EQ(m.uptime_sec, static_cast<uint32_t>((t - 5'000'000) / 1'000'000));
      EXPECT_EQ(parse_tail_byte(f[0].data[7]).transfer_id, sent.size() - 1);
    }
  EXPECT_EQ(sent, (std::vector<int64_t>{5'000'000, 6'000'000, 7'000'000, 8'000'000}));
  // Late by 3.5 s: one status, then the period again from there (no burst).
  EXPECT_EQ(ns.poll(12'500'000, f), 1U);
  EXPECT_EQ(ns.poll(12'600'000, f), 0U);
  EXPECT_EQ(ns.poll(13'500'000, f), 1U);
  EXPECT_EQ(ns.poll(1'000, f), 0U);
}

TEST(Node, GetNodeInfoExchangeIsE6) {
  GetNodeInfoResponse info;
  info.software_version.major = 1;
  info.software_version.minor = 2;
  info.hardware_version.major = 3;
  info.hardware_version.minor = 4;
  info.set_name("org.test.node");
  GetNodeInfoServer server(42, Transport::kClassic, info);
  GetNodeInfoClient client(1, Transport::kClassic, 30);
  std::array<bus::CanFrame, GetNodeInfoServer::kMaxFrames> out;
  static_assert(GetNodeInfoServer::kMaxFrames == 54);

  for (int i = 0; i < 4; ++i) ASSERT_TRUE(client.request(42, out).ok());  // TIDs 0..3 to node 42
  ASSERT_TRUE(client.request(43, out).ok());                              // another server: own counter
  EXPECT_EQ(parse_tail_byte(out[0].data[0]).transfer_id, 0);
  const EncodeResult rq = client.request(42, out);  // TID 4
  ASSERT_EQ(rq.frames, 1U);
  EXPECT_EQ(out[0], test::frame("1E01AA81  C4"));

  Receiver server_rx({42, Transport::kClassic, {}, 8});
  const Receiver::Event& ev = server_rx.on_frame(out[0], 0);
  ASSERT_TRUE(std::holds_alternative<GetNodeInfoRequest>(ev.message));
  NodeStatus now;
  now.uptime_sec = 100;
  const EncodeResult rs = server.respond(ev, now, out);
  ASSERT_TRUE(rs.ok());
  const auto expected =
      test::frames({"1E0101AA  C9 B8 64 00 00 00 00 84", "1E0101AA  00 00 01 02 00 00 00 24",
                    "1E0101AA  00 00 00 00 00 00 00 04", "1E0101AA  00 00 00 03 04 00 00 24",
                    "1E0101AA  00 00 00 00 00 00 00 04", "1E0101AA  00 00 00 00 00 00 00 24",
                    "1E0101AA  00 6F 72 67 2E 74 65 04", "1E0101AA  73 74 2E 6E 6F 64 65 64"});
  EXPECT_EQ(std::vector<bus::CanFrame>(out.begin(), out.begin() + static_cast<long>(rs.frames)), expected);

  Receiver client_rx({1, Transport::kClassic, {}, 8});
  const GetNodeInfoResponse* got = nullptr;
  for (std::size_t i = 0; i < rs.frames; ++i) {
    const auto& e = client_rx.on_frame(out[i], static_cast<int64_t>(i));
    if (const auto* m = std::get_if<GetNodeInfoResponse>(&e.message)) got = m;
  }
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->name_view(), "org.test.node");
  EXPECT_EQ(got->status.uptime_sec, 100U);
  // Not a request for this server: nothing is sent.
  GetNodeInfoServer other(43, Transport::kClassic, info);
  EXPECT_EQ(other.respond(ev, now, out).frames, 0U);
}

}  // namespace
}  // namespace hil::dronecan
