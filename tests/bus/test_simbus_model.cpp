// The simbus medium model (simbus_set_bitrate) and injected bus-off (simbus_set_bus_off): stamps
// against the bus-load model's frame times, a flood delaying the frames behind it, and a bus-off
// endpoint that can neither send nor receive while the others are told by error frames.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <string>

#include "hil/bus/error_event.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/dronecan/bus_load.hpp"

namespace hil::bus {
namespace {

class SimbusModel : public ::testing::Test {
 protected:
  void SetUp() override {
    static int n = 0;
    const std::string scope = "model-" + std::to_string(::getpid()) + "-" + std::to_string(n++);
    setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
    owner_ = std::make_unique<SimbusOwner>("m");
  }
  std::unique_ptr<Transport> open(bool error_frames = false, bool fd = false) {
    BusOptions o;
    o.error_frames = error_frames;
    o.fd = fd;
    return open_bus("simbus:m", o);
  }
  static CanFrame frame(uint32_t id, uint8_t len) {
    CanFrame f;
    f.id = id;
    f.flags = CanFrame::kExtended;
    f.len = len;
    for (uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<uint8_t>(0xA5 ^ i);
    return f;
  }
  std::unique_ptr<SimbusOwner> owner_;
};

TEST_F(SimbusModel, OffByDefaultStampsAreTheBusTime) {
  auto a = open(), b = open();
  ASSERT_EQ(a->set_bus_time_us(1000), Status::kOk);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(a->send(frame(0x100, 8)), Status::kOk);
  CanFrame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(b->receive(f, 0), Status::kOk);
    EXPECT_EQ(f.timestamp_us, 1000);
  }
}

TEST_F(SimbusModel, FramesQueueOnAFifoWireAtTheBitRate) {
  simbus_set_bitrate("m", 1'000'000);
  auto a = open(), b = open();
  const dronecan::BusTiming timing{1'000'000, 0};
  const double t8 = dronecan::frame_time_us(frame(0x100, 8), timing);  // 160 µs: 8 bytes, 29-bit ID
  const double t3 = dronecan::frame_time_us(frame(0x100, 3), timing);
  ASSERT_DOUBLE_EQ(t8, 160.0);
  ASSERT_EQ(a->set_bus_time_us(1000), Status::kOk);
  ASSERT_EQ(a->send(frame(0x100, 8)), Status::kOk);
  ASSERT_EQ(b->send(frame(0x200, 3)), Status::kOk);  // another sender queues behind it
  ASSERT_EQ(a->send(frame(0x100, 8)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.timestamp_us, 1000 + 160);
  ASSERT_EQ(a->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(std::ceil(1000 + 160 + t3)));
  ASSERT_EQ(b->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.timestamp_us, static_cast<int64_t>(std::ceil(1000 + 160 + t3 + 160)));
  // An idle wire: a frame sent after the medium is free starts when it is sent.
  ASSERT_EQ(a->set_bus_time_us(5000), Status::kOk);
  ASSERT_EQ(a->send(frame(0x100, 8)), Status::kOk);
  ASSERT_EQ(b->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.timestamp_us, 5160);
  EXPECT_EQ(simbus_frames_delayed(*a), 2u);
}

TEST_F(SimbusModel, AFloodDelaysTheFramesBehindIt) {
  simbus_set_bitrate("m", 1'000'000);
  auto flood = open(), victim = open(), rx = open();
  ASSERT_EQ(flood->set_bus_time_us(0), Status::kOk);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(flood->send(frame(0x10, 8)), Status::kOk);
  ASSERT_EQ(victim->send(frame(0x20, 8)), Status::kOk);
  CanFrame f;
  int64_t last = 0;
  while (rx->receive(f, 0) == Status::kOk) last = f.timestamp_us;
  EXPECT_EQ(last, 101 * 160);  // 100 frames of 160 µs ahead of it
}

TEST_F(SimbusModel, FdFramesUseTheDataBitRateForTheirDataPhase) {
  simbus_set_bitrate("m", 1'000'000, 4'000'000);
  auto a = open(false, true), b = open(false, true);
  CanFrame f = frame(0x100, 64);
  f.flags = CanFrame::kExtended | CanFrame::kFd | CanFrame::kBrs;
  ASSERT_EQ(a->set_bus_time_us(0), Status::kOk);
  ASSERT_EQ(a->send(f), Status::kOk);
  CanFrame g;
  ASSERT_EQ(b->receive(g, 0), Status::kOk);
  EXPECT_EQ(g.timestamp_us,
            static_cast<int64_t>(std::ceil(dronecan::frame_time_us(f, {1'000'000, 4'000'000}))));
  EXPECT_LT(g.timestamp_us, static_cast<int64_t>(dronecan::frame_time_us(f, {1'000'000, 0})));
}

TEST_F(SimbusModel, BadRatesAreRefused) {
  EXPECT_THROW(simbus_set_bitrate("m", 5), std::invalid_argument);
  EXPECT_THROW(simbus_set_bitrate("m", 1'000'000, 500'000), std::invalid_argument);
}

TEST_F(SimbusModel, BusOffEndpointNeitherSendsNorReceivesAndOthersAreTold) {
  auto off = open(), other = open(true);
  ASSERT_EQ(simbus_set_bus_off(*off, true), Status::kOk);
  CanFrame f;
  ASSERT_EQ(other->receive(f, 0), Status::kErrorFrame);
  EXPECT_TRUE(to_error_event(f).bus_off());
  EXPECT_EQ(off->send(frame(0x100, 8)), Status::kNetworkDown);
  std::size_t sent = 0;
  const CanFrame two[2] = {frame(0x100, 8), frame(0x101, 8)};
  EXPECT_EQ(off->send_burst(two, sent), Status::kNetworkDown);
  EXPECT_EQ(sent, 0u);
  EXPECT_EQ(off->stats()[Counter::kTxNetworkDown], 2u);
  EXPECT_EQ(other->receive(f, 0), Status::kTimeout);  // nothing of it reached the bus
  ASSERT_EQ(other->send(frame(0x200, 8)), Status::kOk);
  EXPECT_EQ(off->receive(f, 0), Status::kTimeout);  // and it hears nothing
  ASSERT_EQ(simbus_set_bus_off(*off, false), Status::kOk);
  ASSERT_EQ(other->receive(f, 0), Status::kErrorFrame);
  EXPECT_TRUE(to_error_event(f).has(kErrClassRestarted));
  ASSERT_EQ(other->send(frame(0x201, 8)), Status::kOk);
  ASSERT_EQ(off->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.id, 0x201u);
  EXPECT_EQ(off->send(frame(0x100, 8)), Status::kOk);
}

}  // namespace
}  // namespace hil::bus
