// Transport::send_burst: the same frames, order and counters as one send() per frame; stops at the
// first refused frame; on simbus a burst is one append under the lock (contiguous in the bus order)
// with one wake-up, and it wakes a sleeping reader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

CanFrame ext(uint32_t id, uint8_t len) {
  CanFrame f;
  f.id = id;
  f.flags = CanFrame::kExtended;
  f.len = len;
  for (uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<uint8_t>(id + i);
  return f;
}

struct Scope {
  Scope() { ::setenv("HIL_SIMBUS_SCOPE", ("burst" + std::to_string(::getpid())).c_str(), 1); }
};

TEST(SendBurst, SimbusDeliversInOrderAndCounts) {
  Scope scope;
  SimbusOwner owner("b1");
  auto tx = open_bus(owner.uri());
  auto rx = open_bus(owner.uri());
  std::vector<CanFrame> burst;
  for (uint32_t i = 0; i < 10; ++i) burst.push_back(ext(0x100 + i, static_cast<uint8_t>(i % 9)));
  std::size_t sent = 99;
  EXPECT_EQ(tx->send_burst(burst, sent), Status::kOk);
  EXPECT_EQ(sent, 10u);
  EXPECT_EQ(tx->stats()[Counter::kTxFrames], 10u);
  CanFrame f;
  for (const CanFrame& want : burst) {
    ASSERT_EQ(rx->receive(f, 0), Status::kOk);
    EXPECT_TRUE(f == want);
  }
  EXPECT_EQ(rx->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(tx->receive(f, 0), Status::kTimeout) << "not back to the sender";
  EXPECT_EQ(tx->send_burst({}, sent), Status::kOk);
  EXPECT_EQ(sent, 0u);
}

TEST(SendBurst, StopsAtTheFirstRefusedFrame) {
  Scope scope;
  SimbusOwner owner("b2");
  auto tx = open_bus(owner.uri());
  auto rx = open_bus(owner.uri());
  CanFrame bad = ext(0x200, 8);
  bad.len = 9;  // classic frame longer than 8
  CanFrame fd = ext(0x300, 12);
  fd.flags |= CanFrame::kFd;
  const std::vector<CanFrame> a{ext(0x1, 1), ext(0x2, 2), bad, ext(0x3, 3)};
  std::size_t sent = 0;
  EXPECT_EQ(tx->send_burst(a, sent), Status::kInvalidFrame);
  EXPECT_EQ(sent, 2u);
  EXPECT_EQ(tx->stats()[Counter::kTxInvalidFrame], 1u);
  const std::vector<CanFrame> b{ext(0x4, 4), fd};
  EXPECT_EQ(tx->send_burst(b, sent), Status::kFdNotEnabled);
  EXPECT_EQ(sent, 1u);
  EXPECT_EQ(tx->stats()[Counter::kTxFdNotEnabled], 1u);
  EXPECT_EQ(tx->stats()[Counter::kTxFrames], 3u);
  CanFrame f;
  for (uint32_t id : {0x1u, 0x2u, 0x4u}) {
    ASSERT_EQ(rx->receive(f, 0), Status::kOk);
    EXPECT_EQ(f.id, id);
  }
  EXPECT_EQ(rx->receive(f, 0), Status::kTimeout);
}

TEST(SendBurst, WakesASleepingReaderAndStaysContiguous) {
  Scope scope;
  SimbusOwner owner("b3");
  auto rx = open_bus(owner.uri());
  std::atomic<bool> go{false};
  std::vector<uint32_t> got;
  std::thread reader([&] {
    CanFrame f;
    go = true;
    while (got.size() < 2 * 50 * 8) {
      if (rx->receive(f, 5'000'000) != Status::kOk) return;  // 5 s: only a missing wake-up gets here
      got.push_back(f.id);
    }
  });
  while (!go) std::this_thread::yield();
  ::usleep(20'000);  // let the reader fall asleep on the futex (either way the test holds)
  auto sender = [&](uint32_t base) {
    auto tx = open_bus(owner.uri());
    std::vector<CanFrame> burst;
    for (uint32_t i = 0; i < 8; ++i) burst.push_back(ext(base + i, 8));
    std::size_t sent = 0;
    for (int k = 0; k < 50; ++k) ASSERT_EQ(tx->send_burst(burst, sent), Status::kOk);
  };
  std::thread s1(sender, 0x1000), s2(sender, 0x2000);
  s1.join();
  s2.join();
  reader.join();
  ASSERT_EQ(got.size(), 800u);
  // Each burst of 8 is contiguous: frames come in runs base+0 .. base+7.
  for (std::size_t i = 0; i < got.size(); i += 8)
    for (uint32_t j = 0; j < 8; ++j) ASSERT_EQ(got[i + j], (got[i] & ~0xFFFu) + j) << "at " << i + j;
}

// A sender that has read everything before its burst moves its cursor past it (it would only drop
// its own frames); one with frames of others still unread must read them all, in bus order.
TEST(SendBurst, ASenderSkipsOnlyItsOwnFrames) {
  Scope scope;
  SimbusOwner owner("b4");
  auto tx = open_bus(owner.uri());
  auto other = open_bus(owner.uri());
  auto rx = open_bus(owner.uri());
  BusOptions own;
  own.receive_own = true;
  auto echo = open_bus(owner.uri(), own);
  const std::vector<CanFrame> b1{ext(0x11, 1), ext(0x12, 2)};
  const std::vector<CanFrame> b2{ext(0x21, 3), ext(0x22, 4), ext(0x23, 5)};
  std::size_t sent = 0;
  ASSERT_EQ(other->send(ext(0x1, 8)), Status::kOk);  // tx has not read it yet
  ASSERT_EQ(tx->send_burst(b1, sent), Status::kOk);
  CanFrame f;
  ASSERT_EQ(tx->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.id, 0x1u) << "a frame of another sender before the burst";
  EXPECT_EQ(tx->receive(f, 0), Status::kTimeout);
  ASSERT_EQ(tx->send_burst(b2, sent), Status::kOk);  // now caught up: skipped at once
  ASSERT_EQ(tx->send(ext(0x31, 6)), Status::kOk);
  ASSERT_EQ(other->send(ext(0x2, 8)), Status::kOk);
  ASSERT_EQ(tx->receive(f, 0), Status::kOk);
  EXPECT_EQ(f.id, 0x2u) << "a frame of another sender after the bursts";
  EXPECT_EQ(tx->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(tx->stats()[Counter::kRxFrames], 2u);
  // Every other endpoint reads all of it, in order; the echoing one also gets its own burst.
  const std::vector<uint32_t> all{0x1, 0x11, 0x12, 0x21, 0x22, 0x23, 0x31, 0x2};
  for (auto* ep : {rx.get(), echo.get()}) {
    for (uint32_t id : all) {
      ASSERT_EQ(ep->receive(f, 0), Status::kOk);
      EXPECT_EQ(f.id, id);
    }
    EXPECT_EQ(ep->receive(f, 0), Status::kTimeout);
  }
  ASSERT_EQ(echo->send_burst(b1, sent), Status::kOk);
  for (const CanFrame& want : b1) {
    ASSERT_EQ(echo->receive(f, 0), Status::kOk) << "receive_own: the sender's own burst comes back";
    EXPECT_TRUE(f == want);
  }
  EXPECT_EQ(echo->receive(f, 0), Status::kTimeout);
}

// The default implementation (every transport without its own): one send() per frame.
class CountingTransport final : public Transport {
 public:
  CountingTransport() : Transport("fake:x", "x", BusOptions{}) {}
  Status send(const CanFrame& f) noexcept override {
    ++sends;
    return f.id == 0xBAD ? Status::kTxBufferFull : Status::kOk;
  }
  Status receive(CanFrame&, int64_t) noexcept override { return Status::kTimeout; }
  void set_filters(std::span<const CanFilter>) override {}
  Status set_bus_time_us(int64_t) noexcept override { return Status::kUnsupported; }
  Status clear_bus_time() noexcept override { return Status::kUnsupported; }
  int sends = 0;
};

TEST(SendBurst, DefaultIsOneSendPerFrame) {
  CountingTransport t;
  const std::vector<CanFrame> a{ext(0x1, 1), ext(0x2, 1), ext(0xBAD, 1), ext(0x3, 1)};
  std::size_t sent = 0;
  EXPECT_EQ(t.send_burst(a, sent), Status::kTxBufferFull);
  EXPECT_EQ(sent, 2u);
  EXPECT_EQ(t.sends, 3);
}

}  // namespace
}  // namespace hil::bus
