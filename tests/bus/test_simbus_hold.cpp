// simbus's holding reader (BusOptions::hold_senders, the recorder of a lockstep run): a sender
// waits for it instead of overrunning it; the hold ends when it closes or after
// kSimbusHoldTimeoutUs; there is at most one per bus. Checked through the transport counters
// (rx_overrun, tx_held, tx_hold_timeouts) and the frames' contents.
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

class SimbusHold : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("HIL_SIMBUS_SCOPE", ("hold" + std::to_string(getpid())).c_str(), 1);
    owner_ = std::make_unique<SimbusOwner>("hold");
  }
  static std::unique_ptr<Transport> open(bool hold) {
    BusOptions o;
    o.spin_us = 0;
    o.hold_senders = hold;
    return open_bus("simbus:hold", o);
  }
  std::unique_ptr<SimbusOwner> owner_;
};

CanFrame numbered(uint32_t n) {
  CanFrame f;
  f.id = 0x123;
  f.len = 4;
  std::memcpy(f.data.data(), &n, 4);
  return f;
}

uint32_t number_of(const CanFrame& f) {
  uint32_t n = 0;
  std::memcpy(&n, f.data.data(), 4);
  return n;
}

int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// A reader far slower than the sender (about 2 µs of work per frame, the sender's frame costs a
// fraction of that) over four rings' worth of frames: without the hold it would lose most of them.
TEST_F(SimbusHold, AHoldingReaderLosesNoFrameToAFasterSender) {
  auto reader = open(true);
  auto sender = open(false);
  constexpr uint32_t kFrames = 4 * kSimbusSlots;
  std::thread tx([&] {
    for (uint32_t i = 0; i < kFrames; ++i) ASSERT_EQ(sender->send(numbered(i)), Status::kOk);
  });
  CanFrame f;
  uint32_t expected = 0;
  while (expected < kFrames) {
    const Status s = reader->receive(f, 5'000'000);
    if (s != Status::kOk) break;
    ASSERT_EQ(number_of(f), expected) << "frames lost or out of order";
    ++expected;
    const int64_t until = now_ns() + 2000;
    while (now_ns() < until) {
    }
  }
  tx.join();
  EXPECT_EQ(expected, kFrames);
  EXPECT_EQ(reader->stats()[Counter::kRxOverrun], 0U);
  EXPECT_GE(sender->stats()[Counter::kTxHeld], 1U) << "the sender never had to wait: the test proves nothing";
  EXPECT_EQ(sender->stats()[Counter::kTxHoldTimeouts], 0U);
}

// The same slow reader without the hold is overrun: the counterpart of the test above.
TEST_F(SimbusHold, WithoutTheHoldTheSameReaderIsOverrun) {
  auto reader = open(false);
  auto sender = open(false);
  constexpr uint32_t kFrames = 4 * kSimbusSlots;
  for (uint32_t i = 0; i < kFrames; ++i) ASSERT_EQ(sender->send(numbered(i)), Status::kOk);
  CanFrame f;
  while (reader->receive(f, 0) == Status::kOk) {
  }
  EXPECT_GT(reader->stats()[Counter::kRxOverrun], 0U);
  EXPECT_EQ(sender->stats()[Counter::kTxHeld], 0U);
}

// A holding reader that never reads holds a sender once, for kSimbusHoldTimeoutUs; the hold is
// then released for good (the next ring's worth of frames goes through without waiting).
TEST_F(SimbusHold, AReaderThatStopsReadingHoldsOnceThenTheHoldIsReleased) {
  auto reader = open(true);
  auto sender = open(false);
  const int64_t t0 = now_ns();
  for (uint32_t i = 0; i < 3 * kSimbusSlots; ++i) ASSERT_EQ(sender->send(numbered(i)), Status::kOk);
  const int64_t waited_us = (now_ns() - t0) / 1000;
  EXPECT_EQ(sender->stats()[Counter::kTxHeld], 1U);
  EXPECT_EQ(sender->stats()[Counter::kTxHoldTimeouts], 1U);
  EXPECT_GE(waited_us, kSimbusHoldTimeoutUs);
  // The released reader is overrun like any other.
  CanFrame f;
  while (reader->receive(f, 0) == Status::kOk) {
  }
  EXPECT_GT(reader->stats()[Counter::kRxOverrun], 0U);
}

TEST_F(SimbusHold, OneHoldingReaderPerBusAndClosingReleasesTheHold) {
  {
    auto first = open(true);
    EXPECT_THROW((void)open(true), std::invalid_argument);
    auto plain = open(false);  // other endpoints are unaffected
  }
  // The first one closed: its hold is gone (no wait), and the bus takes a new holder.
  auto sender = open(false);
  for (uint32_t i = 0; i < 2 * kSimbusSlots; ++i) ASSERT_EQ(sender->send(numbered(i)), Status::kOk);
  EXPECT_EQ(sender->stats()[Counter::kTxHeld], 0U);
  EXPECT_NO_THROW((void)open(true));
}

// A burst counts as all its frames: the sender waits before a burst that would not fit.
TEST_F(SimbusHold, ABurstWaitsForRoomForAllItsFrames) {
  auto reader = open(true);
  auto sender = open(false);
  std::array<CanFrame, 64> burst;
  constexpr uint32_t kBursts = 4 * kSimbusSlots / 64;
  std::thread tx([&] {
    for (uint32_t b = 0; b < kBursts; ++b) {
      for (uint32_t i = 0; i < burst.size(); ++i) burst[i] = numbered(b * 64 + i);
      std::size_t sent = 0;
      ASSERT_EQ(sender->send_burst(burst, sent), Status::kOk);
    }
  });
  CanFrame f;
  uint32_t expected = 0;
  while (expected < kBursts * 64 && reader->receive(f, 5'000'000) == Status::kOk) {
    ASSERT_EQ(number_of(f), expected);
    ++expected;
    const int64_t until = now_ns() + 2000;
    while (now_ns() < until) {
    }
  }
  tx.join();
  EXPECT_EQ(expected, kBursts * 64);
  EXPECT_EQ(reader->stats()[Counter::kRxOverrun], 0U);
  EXPECT_GE(sender->stats()[Counter::kTxHeld], 1U);
}

}  // namespace
}  // namespace hil::bus
