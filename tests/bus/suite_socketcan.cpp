// The transport suite on SocketCAN (vcan0/vcan1, or the real CAN controllers HIL_SOCKETCAN_BUSES
// names), plus what only SocketCAN has. Where the interfaces are not there, every case reports
// SKIPPED with the reason (with HIL_REQUIRE_VCAN set: FAILED); the VM tiers (tests/vm) run this
// binary inside a VM whose kernel has vcan and, for the realcan tier, emulated SJA1000 controllers.
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "hil/bus/can_link.hpp"
#include "transport_suite.hpp"

namespace hil::bus::test {

INSTANTIATE_TEST_SUITE_P(SocketCan, TransportSuite, ::testing::Values(Kind::kSocketcan), kind_name);

class SocketCanOnly : public TransportSuite {};

TEST_P(SocketCanOnly, BusTimeIsUnsupported) {
  auto a = open();
  EXPECT_EQ(a->set_bus_time_us(1000), Status::kUnsupported);
  EXPECT_EQ(a->clear_bus_time(), Status::kUnsupported);
}

TEST_P(SocketCanOnly, ErrorFramesOptionOpensAndDataStillFlows) {
  BusOptions o;
  o.error_frames = true;
  auto a = open(0, o), b = open();
  ASSERT_EQ(b->send(numbered(0x10, 1)), Status::kOk);
  CanFrame f;
  Status s;
  do s = a->receive(f, 5'000'000);  // a healthy bus makes no error frames; skip any all the same
  while (s == Status::kErrorFrame);
  ASSERT_EQ(s, Status::kOk);
  EXPECT_EQ(f, numbered(0x10, 1));
}

TEST_P(SocketCanOnly, FdNeedsAnFdInterfaceAndTheUriIsCanonical) {
  const std::string ifname = interfaces(0).front();
  auto a = open_bus(ifname);
  EXPECT_EQ(a->uri(), "socketcan:" + ifname);
  EXPECT_EQ(a->interface_name(), ifname);
  auto b = open_bus("socketcan:" + ifname);
  EXPECT_EQ(b->uri(), "socketcan:" + ifname);
  BusOptions fd;
  fd.fd = true;
  if (fd_capable()) {
    EXPECT_TRUE(open_bus(ifname, fd)->options().fd);
  } else {
    EXPECT_THROW((void)open_bus(ifname, fd), std::runtime_error);  // message: the transport suite's FD case
  }
}

// What the driver says about the interface (rtnetlink): a real controller has a state, error counters,
// a bit rate, restart-ms and the default queue of 10 frames; vcan has none of them.
TEST_P(SocketCanOnly, LinkReportsTheDriversFacts) {
  for (int bus = 0; bus < 2; ++bus)
    for (const std::string& ifname : interfaces(bus)) {
      auto t = open_bus(ifname);
      CanLinkInfo l;
      ASSERT_TRUE(t->link(l)) << ifname;
      EXPECT_EQ(l.name_view(), ifname);
      EXPECT_TRUE(l.up);
      if (l.controller()) {
        ASSERT_TRUE(l.has_state) << describe(l);
        EXPECT_EQ(l.state, CanState::kErrorActive) << describe(l);
        const char* br = std::getenv("HIL_EXPECT_BITRATE");
        EXPECT_EQ(l.bitrate, br != nullptr ? static_cast<uint32_t>(std::atol(br)) : 1000000U) << describe(l);
        EXPECT_GT(l.sample_point_permille, 0U);
        EXPECT_TRUE(l.has_berr);
        EXPECT_TRUE(l.has_restart_ms);
        EXPECT_EQ(l.mtu, fd_capable() ? 72U : 16U);
        EXPECT_EQ(l.txqueuelen, 10U) << "the driver's default queue (never raised to make tests pass)";
        EXPECT_TRUE(check_can_link(l, l.bitrate).empty() || !check_can_link(l, l.bitrate)[0].refuse);
      } else {
        EXPECT_EQ(l.kind_view(), "vcan") << describe(l);
        EXPECT_FALSE(l.has_state);
        EXPECT_EQ(l.bitrate, 0U);
      }
    }
}

// A burst larger than the interface's transmit queue (10 frames on a real controller) is waited out,
// not lost: every frame goes out in order (a socket on the same interface sees each one through the
// driver's echo, after it left the controller). Where the queue is made to fill
// (HIL_EXPECT_TX_QUEUE_FULL=1: a real controller whose interrupt thread ranks below the sender, the
// realcan tier's threadirqs boot) the waits are counted, and the same burst without a wait budget
// loses frames with kTxBufferFull — what the wait saves.
TEST_P(SocketCanOnly, FullTransmitQueueIsWaitedOutNotLost) {
  constexpr std::size_t kFrames = 300;
  const bool expect_full = std::getenv("HIL_EXPECT_TX_QUEUE_FULL") != nullptr;
  const std::string ifname = interfaces(0).front();
  BusOptions big;
  big.rx_buffer_bytes = 8 << 20;
  auto rx = open_bus(ifname, big);
  BusOptions wait;
  wait.tx_wait_us = 200'000;  // generous: the emulated controller is slow, the test checks no loss
  auto tx = open_bus(ifname, wait);
  std::vector<CanFrame> burst;
  for (uint32_t i = 0; i < kFrames; ++i) burst.push_back(numbered(0x300, i));
  // Back to back, each send() with its own budget (a cycle's burst shares one: send_burst).
  for (const CanFrame& f : burst) ASSERT_EQ(tx->send(f), Status::kOk) << to_string(f);
  EXPECT_EQ(tx->stats()[Counter::kTxFrames], kFrames);
  EXPECT_EQ(tx->stats()[Counter::kTxBufferFull], 0U);
  const auto got = receive_n(*rx, kFrames);
  ASSERT_EQ(got.size(), kFrames) << "rx_overrun " << rx->stats()[Counter::kRxOverrun];
  for (uint32_t i = 0; i < kFrames; ++i) ASSERT_EQ(got[i], numbered(0x300, i)) << "frame " << i;
  const uint64_t waits = tx->stats()[Counter::kTxQueueWaits];
  EXPECT_LE(waits, kFrames);
  if (waits > 0) {
    EXPECT_GT(tx->stats()[Counter::kTxQueueWaitUs], 0U);
  }
  std::printf("transmit queue full %llu times in %zu sends, %llu us waited\n",
              static_cast<unsigned long long>(waits), kFrames,
              static_cast<unsigned long long>(tx->stats()[Counter::kTxQueueWaitUs]));
  if (expect_full) {
    EXPECT_GT(waits, 0U) << "the queue was expected to fill";
    BusOptions none;
    none.tx_wait_us = 0;
    auto impatient = open_bus(ifname, none);
    std::size_t n = 0;
    const Status s = impatient->send_burst(burst, n);
    EXPECT_EQ(s, Status::kTxBufferFull) << "without a wait budget a full queue refuses at once";
    EXPECT_LT(n, kFrames);
    EXPECT_EQ(impatient->stats()[Counter::kTxBufferFull], 1U);
    EXPECT_EQ(impatient->stats()[Counter::kTxQueueWaits], 0U);
  }
}

// Bus-off, injected: the emulated SJA1000 never goes bus-off (its bus has no bit errors), so the
// controller's reports are injected as error frames on a vcan interface (HIL_VCAN, default vcan0,
// present in both VM tiers), where a raw socket may send them. An endpoint that did not ask for
// error frames still hears them: counted, and sends are refused while bus-off (a real driver would
// drop them silently), until the restart report; a missed restart report is found by the carrier.
TEST_P(SocketCanOnly, BusOffRefusesSendsUntilTheRestart) {
  const char* v = std::getenv("HIL_VCAN");
  const std::string ifname = v != nullptr ? v : "vcan0";
  auto t = open_bus(ifname);  // error_frames not asked for
  BusOptions errs;
  errs.error_frames = true;
  auto watcher = open_bus(ifname, errs);
  auto peer = open_bus(ifname);
  const int raw = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  ASSERT_GE(raw, 0);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname.c_str(), IFNAMSIZ - 1);
  ASSERT_EQ(::ioctl(raw, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ASSERT_EQ(::bind(raw, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  auto inject = [&](canid_t classes, uint8_t tec) {
    can_frame e{};
    e.can_id = CAN_ERR_FLAG | classes;
    e.len = CAN_ERR_DLC;
    e.data[6] = tec;
    ASSERT_EQ(::write(raw, &e, sizeof e), static_cast<ssize_t>(sizeof e));
  };
  auto drain = [&](Transport& x) {  // vcan delivers within write(): what was injected is there
    CanFrame f;
    while (x.receive(f, 0) != Status::kTimeout) {
    }
  };

  ASSERT_EQ(t->send(numbered(0x20, 0)), Status::kOk);
  inject(CAN_ERR_BUSOFF, 255);
  drain(*t);  // the report is read (and not returned: t did not ask for error frames)
  EXPECT_EQ(t->stats()[Counter::kErrBusOff], 1U);
  EXPECT_EQ(t->stats()[Counter::kRxErrorFrames], 0U);
  EXPECT_EQ(t->send(numbered(0x20, 1)), Status::kNetworkDown);
  EXPECT_EQ(t->stats()[Counter::kTxNetworkDown], 1U);
  CanFrame f;
  ASSERT_EQ(watcher->receive(f, 5'000'000), Status::kOk);  // frame 0
  ASSERT_EQ(watcher->receive(f, 5'000'000), Status::kErrorFrame);
  EXPECT_EQ(watcher->stats()[Counter::kErrBusOff], 1U);
  inject(CAN_ERR_RESTARTED, 0);
  drain(*t);
  EXPECT_EQ(t->stats()[Counter::kErrRestarted], 1U);
  ASSERT_EQ(t->send(numbered(0x20, 2)), Status::kOk);
  // Bus-off again, and its restart report lost: after the carrier check period the interface's
  // carrier (up: vcan, or a restarted controller) lets frames through again.
  inject(CAN_ERR_BUSOFF, 255);
  drain(*t);
  EXPECT_EQ(t->send(numbered(0x20, 3)), Status::kNetworkDown);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // past the 20 ms carrier check period
  ASSERT_EQ(t->send(numbered(0x20, 4)), Status::kOk);
  ::close(raw);
  // The peer got exactly the frames that were not refused.
  const auto got = receive_n(*peer, 3);
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got[0], numbered(0x20, 0));
  EXPECT_EQ(got[1], numbered(0x20, 2));
  EXPECT_EQ(got[2], numbered(0x20, 4));
  EXPECT_EQ(peer->stats()[Counter::kErrBusOff], 2U) << "every endpoint hears the controller's reports";
}

INSTANTIATE_TEST_SUITE_P(SocketCan, SocketCanOnly, ::testing::Values(Kind::kSocketcan), kind_name);

}  // namespace hil::bus::test
