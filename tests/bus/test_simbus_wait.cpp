// simbus's wait/wake path: how a receive() that finds nothing pays for the wait (spin or futex
// sleep), what an endpoint publishes for SpinPolicy::kAdaptive, and that a sender makes no wake-up
// syscall for a receiver that spins. The decisions are checked through the transport counters
// (rx_waits, rx_spins, rx_spin_hits, rx_sleeps, tx_wakeups) and testing::activity(); threads are
// pinned where the rule depends on CPUs (skipped on a one-CPU machine).
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <future>
#include <thread>

#include "../common/ci_skip.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

class SimbusWait : public ::testing::Test {
 protected:
  void SetUp() override {
    sched_getaffinity(0, sizeof cpus_, &cpus_);
    setenv("HIL_SIMBUS_SCOPE", ("wait" + std::to_string(getpid())).c_str(), 1);
    owner_ = std::make_unique<SimbusOwner>("wait");
  }
  void TearDown() override { sched_setaffinity(0, sizeof cpus_, &cpus_); }  // tests pin this thread
  std::unique_ptr<Transport> open(int spin_us, SpinPolicy policy) {
    BusOptions o;
    o.spin_us = spin_us;
    o.spin_policy = policy;
    return open_bus("simbus:wait", o);
  }
  std::unique_ptr<SimbusOwner> owner_;
  cpu_set_t cpus_{};
};

CanFrame frame(uint32_t id) {
  CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = 0x5A;
  return f;
}

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0 && sched_getcpu() == cpu;
}

// The CPUs this process may run on (a CI runner may not include CPU 0): the first two of them.
int allowed_cpu(int k) {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set) && k-- == 0) return c;
  return -1;
}

// A peer endpoint in its own thread, pinned to `cpu`: it waits once (1 µs), so that it publishes
// "running" on that CPU, then stays out of receive() (running, as far as the bus knows) until
// release() — or, with wait_forever, sits in a blocking receive (waiting) until a frame comes.
class Peer {
 public:
  Peer(std::unique_ptr<Transport> t, int cpu, bool wait_forever) : t_(std::move(t)) {
    th_ = std::thread([this, cpu, wait_forever] {
      pinned_ = cpu < 0 || pin(cpu);
      CanFrame f;
      (void)t_->receive(f, 1);
      ready_.set_value();
      if (wait_forever)
        (void)t_->receive(f, 10'000'000);
      else
        release_.get_future().wait();
    });
    ready_.get_future().wait();
  }
  ~Peer() {
    release();
    th_.join();
  }
  void release() {
    if (!released_.exchange(true)) release_.set_value();
  }
  Transport& t() { return *t_; }
  bool pinned() const { return pinned_; }

 private:
  std::unique_ptr<Transport> t_;
  std::thread th_;
  std::promise<void> ready_, release_;
  std::atomic<bool> released_{false};
  bool pinned_ = false;
};

TEST_F(SimbusWait, SpinZeroSleepsAtOnce) {
  auto a = open(0, SpinPolicy::kFixed);
  CanFrame f;
  EXPECT_EQ(a->receive(f, 2000), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kRxWaits], 1U);
  EXPECT_EQ(a->stats()[Counter::kRxSpins], 0U);
  EXPECT_GE(a->stats()[Counter::kRxSleeps], 1U);
  EXPECT_EQ(a->receive(f, 0), Status::kTimeout);  // a poll is not a wait
  EXPECT_EQ(a->stats()[Counter::kRxWaits], 1U);
}

TEST_F(SimbusWait, AnEndpointPublishesWaitingThenRunningAndNothingOnceClosed) {
  auto a = open(0, SpinPolicy::kFixed);
  auto watcher = open(0, SpinPolicy::kFixed);
  EXPECT_EQ(testing::activity(*a).phase, 0);  // never waited: nothing known
  CanFrame f;
  (void)a->receive(f, 0);
  EXPECT_EQ(testing::activity(*a).phase, 0);  // polling is not waiting
  (void)a->receive(f, 1);
  const testing::Activity act = testing::activity(*a);
  EXPECT_EQ(act.phase, 1);  // back from the wait: running
  EXPECT_EQ(act.cpu, sched_getcpu());
  {
    Peer p(open(0, SpinPolicy::kFixed), -1, /*wait_forever=*/true);
    // The peer sits in its blocking receive: "waiting" (its phase is published before it sleeps).
    for (int i = 0; i < 1'000'000 && testing::activity(p.t()).phase != 2; ++i) std::this_thread::yield();
    EXPECT_EQ(testing::activity(p.t()).phase, 2);
    ASSERT_EQ(watcher->send(frame(0x10)), Status::kOk);  // ends its wait
  }
  a.reset();
  auto b = open(0, SpinPolicy::kFixed);
  EXPECT_EQ(testing::activity(*b).phase, 0);
}

TEST_F(SimbusWait, AdaptiveDoesNotSpinWithoutARunningPeer) {
  auto a = open(100'000, SpinPolicy::kAdaptive);
  auto silent = open(0, SpinPolicy::kFixed);  // an endpoint that never waits (like a recorder)
  CanFrame f;
  EXPECT_EQ(a->receive(f, 3000), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kRxWaits], 1U);
  EXPECT_EQ(a->stats()[Counter::kRxSpins], 0U);
  EXPECT_GE(a->stats()[Counter::kRxSleeps], 1U);
}

TEST_F(SimbusWait, AdaptiveDoesNotSpinForAPeerThatWaitsItself) {
  Peer p(open(0, SpinPolicy::kFixed), -1, /*wait_forever=*/true);
  for (int i = 0; i < 1'000'000 && testing::activity(p.t()).phase != 2; ++i) std::this_thread::yield();
  ASSERT_EQ(testing::activity(p.t()).phase, 2);
  auto a = open(100'000, SpinPolicy::kAdaptive);
  CanFrame f;
  EXPECT_EQ(a->receive(f, 3000), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kRxSpins], 0U);
  ASSERT_EQ(a->send(frame(0x11)), Status::kOk);  // lets the peer go
}

TEST_F(SimbusWait, AdaptiveDoesNotSpinForAPeerOnThisCpu) {
  const int c0 = allowed_cpu(0);
  if (c0 < 0 || !pin(c0)) HIL_SKIP_OR_FAIL("cannot pin to an allowed CPU");
  Peer p(open(0, SpinPolicy::kFixed), c0, false);
  ASSERT_TRUE(p.pinned());
  ASSERT_EQ(testing::activity(p.t()).phase, 1);
  ASSERT_EQ(testing::activity(p.t()).cpu, c0);
  auto a = open(100'000, SpinPolicy::kAdaptive);
  CanFrame f;
  EXPECT_EQ(a->receive(f, 3000), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kRxSpins], 0U);
  EXPECT_GE(a->stats()[Counter::kRxSleeps], 1U);
}

TEST_F(SimbusWait, AdaptiveSpinsForAPeerRunningOnAnotherCpuAndStopsWhenItCloses) {
  const int c0 = allowed_cpu(0), c1 = allowed_cpu(1);
  if (c1 < 0 || !pin(c0)) HIL_SKIP_OR_FAIL("needs two CPUs this process may run on");
  auto a = open(100'000, SpinPolicy::kAdaptive);
  CanFrame f;
  {
    Peer p(open(0, SpinPolicy::kFixed), c1, false);
    ASSERT_TRUE(p.pinned());
    ASSERT_EQ(testing::activity(p.t()).phase, 1);
    ASSERT_EQ(testing::activity(p.t()).cpu, c1);
    EXPECT_EQ(a->receive(f, 3000), Status::kTimeout);
    EXPECT_EQ(a->stats()[Counter::kRxSpins], 1U);  // spun (briefly: no wait learnt yet), then slept
  }
  EXPECT_EQ(a->receive(f, 3000), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kRxSpins], 1U);  // the peer closed: nothing to spin for
}

TEST_F(SimbusWait, ASenderMakesNoWakeupForASpinningReceiver) {
  // A fixed 2 s spin bound: the receiver is spinning (not asleep) when the frame comes.
  auto tx = open(0, SpinPolicy::kFixed);
  auto rx = open(2'000'000, SpinPolicy::kFixed);
  Transport* r = rx.get();
  std::thread th([&] {
    CanFrame f;
    EXPECT_EQ(r->receive(f, 5'000'000), Status::kOk);
    EXPECT_EQ(f.id, 0x12U);
  });
  for (int i = 0; i < 1'000'000 && testing::activity(*r).phase != 2; ++i) std::this_thread::yield();
  ASSERT_EQ(testing::activity(*r).phase, 2);
  ASSERT_EQ(tx->send(frame(0x12)), Status::kOk);
  th.join();
  EXPECT_EQ(tx->stats()[Counter::kTxWakeups], 0U);
  EXPECT_EQ(r->stats()[Counter::kRxSpinHits], 1U);
  EXPECT_EQ(r->stats()[Counter::kRxSleeps], 0U);
}

TEST_F(SimbusWait, ASenderWakesASleepingReceiverOnce) {
  auto tx = open(0, SpinPolicy::kFixed);
  auto rx = open(0, SpinPolicy::kFixed);
  Transport* r = rx.get();
  std::thread th([&] {
    CanFrame f;
    EXPECT_EQ(r->receive(f, 5'000'000), Status::kOk);
  });
  for (int i = 0; i < 1'000'000 && testing::activity(*r).phase != 2; ++i) std::this_thread::yield();
  ASSERT_EQ(testing::activity(*r).phase, 2);
  // Published "waiting" comes just before the futex: the receiver may not be asleep yet, so the
  // send either wakes it (one FUTEX_WAKE) or it sees the frame before it sleeps (none).
  std::array<CanFrame, 3> burst{frame(0x13), frame(0x14), frame(0x15)};
  std::size_t sent = 0;
  ASSERT_EQ(tx->send_burst(burst, sent), Status::kOk);
  th.join();
  EXPECT_LE(tx->stats()[Counter::kTxWakeups], 1U);  // one burst, at most one wake-up
  EXPECT_EQ(r->stats()[Counter::kRxSpins], 0U);
}

}  // namespace
}  // namespace hil::bus
