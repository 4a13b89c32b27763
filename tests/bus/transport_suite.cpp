// Transport semantics, the same cases for every transport: every transport behaves like vcan to the
// letter (docs/bus.md, "The Transport API"). Multi-process cases run bus_peer (peer_process.hpp) and
// synchronise through pipes and the bus itself, never by sleeping.
#include "transport_suite.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <thread>

#include "hil/bus/candump.hpp"
#include "hil/bus/simbus.hpp"
#include "peer_process.hpp"

namespace hil::bus::test {

std::string kind_name(const ::testing::TestParamInfo<Kind>& info) {
  return info.param == Kind::kSimbus ? "simbus" : "socketcan";
}

CanFrame numbered(uint32_t id, uint32_t n) {
  CanFrame f;
  f.id = id;
  f.flags = id > CanFrame::kMaxStdId ? CanFrame::kExtended : 0;
  f.len = 4;
  f.data[0] = static_cast<uint8_t>(n >> 24);
  f.data[1] = static_cast<uint8_t>(n >> 16);
  f.data[2] = static_cast<uint8_t>(n >> 8);
  f.data[3] = static_cast<uint8_t>(n);
  return f;
}

uint32_t number_of(const CanFrame& f) {
  return uint32_t{f.data[0]} << 24 | uint32_t{f.data[1]} << 16 | uint32_t{f.data[2]} << 8 | f.data[3];
}

std::vector<CanFrame> receive_n(Transport& t, std::size_t n, int64_t timeout_us) {
  std::vector<CanFrame> v;
  CanFrame f;
  while (v.size() < n) {
    const Status s = t.receive(f, timeout_us);
    if (s == Status::kInterrupted) continue;
    if (s != Status::kOk) break;
    v.push_back(f);
  }
  return v;
}

void TransportSuite::SetUp() {
  if (simbus()) {
    // Private scope for this test process, fresh buses for this test.
    setenv("HIL_SIMBUS_SCOPE", ("test" + std::to_string(getpid())).c_str(), 1);
    std::string base = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : base)
      if (c == '/') c = '_';
    base.resize(std::min<std::size_t>(base.size(), 40));
    for (int i = 0; i < 2; ++i) {
      simbus_names_.push_back(base + "-" + std::to_string(i));
      simbus_create(simbus_names_.back());
    }
    return;
  }
  try {
    BusOptions o;
    o.fd = true;
    (void)open_bus("vcan0", o);
    (void)open_bus("vcan1", o);
  } catch (const std::exception& e) {
    if (std::getenv("HIL_REQUIRE_VCAN") != nullptr)
      FAIL() << "vcan0/vcan1 required but unusable: " << e.what();
    GTEST_SKIP() << "no usable vcan0/vcan1 here (the VM tier runs these cases): " << e.what();
  }
}

void TransportSuite::TearDown() {
  for (const auto& n : simbus_names_) simbus_destroy(n);
}

std::string TransportSuite::uri(int bus) const {
  if (simbus()) return "simbus:" + simbus_names_.at(static_cast<std::size_t>(bus));
  return bus == 0 ? "vcan0" : "vcan1";
}

std::unique_ptr<Transport> TransportSuite::open(int bus, BusOptions options) const {
  return open_bus(uri(bus), options);
}

namespace {

BusOptions fd_options() {
  BusOptions o;
  o.fd = true;
  return o;
}

}  // namespace

TEST_P(TransportSuite, EveryOtherEndpointReceivesButNotTheSender) {
  auto a = open(), b = open(), c = open();
  const uint8_t bytes[] = {0xDE, 0xAD, 0xBE, 0xEF};
  const CanFrame sent = CanFrame::make_ext(0x1801550A, bytes);
  ASSERT_EQ(a->send(sent), Status::kOk);
  CanFrame got;
  ASSERT_EQ(b->receive(got, 5'000'000), Status::kOk);
  EXPECT_EQ(got, sent);
  ASSERT_EQ(c->receive(got, 5'000'000), Status::kOk);
  EXPECT_EQ(got, sent);
  // c got it, so it was delivered; the sender must not see its own frame.
  EXPECT_EQ(a->receive(got, 0), Status::kTimeout);
  EXPECT_EQ(b->receive(got, 0), Status::kTimeout);
  EXPECT_EQ(a->stats()[Counter::kTxFrames], 1U);
  EXPECT_EQ(b->stats()[Counter::kRxFrames], 1U);
}

TEST_P(TransportSuite, OwnFramesComeBackOnlyWhenAsked) {
  BusOptions own;
  own.receive_own = true;
  auto a = open(0, own), b = open();
  const CanFrame sent = numbered(0x123, 7);
  ASSERT_EQ(a->send(sent), Status::kOk);
  CanFrame got;
  ASSERT_EQ(a->receive(got, 5'000'000), Status::kOk);
  EXPECT_EQ(got, sent);
  ASSERT_EQ(b->receive(got, 5'000'000), Status::kOk);
  EXPECT_EQ(got, sent);
  // b did not ask: its own frame reaches a, not b.
  ASSERT_EQ(b->send(numbered(0x124, 8)), Status::kOk);
  ASSERT_EQ(a->receive(got, 5'000'000), Status::kOk);
  EXPECT_EQ(got.id, 0x124U);
  EXPECT_EQ(b->receive(got, 0), Status::kTimeout);
}

TEST_P(TransportSuite, OneGlobalOrderAcrossSendingProcesses) {
  // 150 frames in all: below a default socket receive buffer (~270 CAN frames), which the senders
  // can fill before the receivers run (under emulation in the VM they do).
  constexpr uint32_t kPerSender = 50;
  auto r1 = open(), r2 = open();
  std::vector<std::unique_ptr<PeerProcess>> senders;
  for (uint32_t i = 0; i < 3; ++i) {
    senders.push_back(std::make_unique<PeerProcess>(
        std::vector<std::string>{uri(), "send", std::to_string(0x100 + i), std::to_string(kPerSender)}));
    ASSERT_TRUE(senders.back()->ready());
  }
  PeerProcess r3({uri(), "recv", std::to_string(3 * kPerSender)});
  ASSERT_TRUE(r3.ready());
  for (auto& s : senders) s->go();
  // Read both local receivers as the frames come, so no socket queue overflows.
  std::vector<CanFrame> got1, got2;
  CanFrame f;
  while (got1.size() < 3 * kPerSender || got2.size() < 3 * kPerSender) {
    bool any = false;
    while (got1.size() < 3 * kPerSender && r1->receive(f, 0) == Status::kOk) got1.push_back(f), any = true;
    while (got2.size() < 3 * kPerSender && r2->receive(f, 0) == Status::kOk) got2.push_back(f), any = true;
    if (!any) {
      Transport& wait_on = got1.size() < 3 * kPerSender ? *r1 : *r2;
      const Status s = wait_on.receive(f, 5'000'000);
      ASSERT_EQ(s, Status::kOk) << "frames stopped after " << got1.size() << "/" << got2.size()
                                << "; rx_overrun " << r1->stats()[Counter::kRxOverrun] << "/"
                                << r2->stats()[Counter::kRxOverrun];
      (&wait_on == r1.get() ? got1 : got2).push_back(f);
    }
  }
  for (auto& s : senders) EXPECT_EQ(s->wait(), 0);
  std::vector<CanFrame> got3;
  for (std::size_t i = 0; i < got1.size(); ++i) {
    CandumpRecord rec;  // r3 prints ID#DATA; parse it back with a dummy timestamp and interface
    ASSERT_EQ(parse_candump_line("(0.000000) x " + r3.line(), rec), CandumpError::kNone);
    got3.push_back(rec.frame);
  }
  EXPECT_EQ(r3.wait(), 0);
  ASSERT_EQ(got1.size(), got2.size());
  if (simbus()) {
    // simbus: one global order, the same for every receiver in every process (as on a CAN wire).
    for (std::size_t i = 0; i < got1.size(); ++i) ASSERT_EQ(got1[i], got2[i]) << "at frame " << i;
    for (std::size_t i = 0; i < got1.size(); ++i) ASSERT_EQ(got3[i], got1[i]) << "at frame " << i;
  } else {
    // vcan on an SMP kernel delivers from the sending CPU's softirq, so frames sent at the same
    // moment on two CPUs may interleave differently in different sockets; each sender's order
    // holds (checked below for every receiver).
    ASSERT_EQ(got3.size(), got1.size());
  }
  for (const auto* got : {&got2, &got3}) {
    std::map<uint32_t, uint32_t> next;
    for (const CanFrame& g : *got) {
      EXPECT_EQ(number_of(g), next[g.id]) << "sender " << g.id;
      next[g.id] = number_of(g) + 1;
    }
    for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(next[0x100 + i], kPerSender);
  }
  // Each sender's frames in its own send order, none lost.
  std::map<uint32_t, uint32_t> next;
  for (const CanFrame& g : got1) {
    EXPECT_EQ(number_of(g), next[g.id]) << "sender " << g.id;
    next[g.id] = number_of(g) + 1;
  }
  for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(next[0x100 + i], kPerSender);
  EXPECT_EQ(r1->stats()[Counter::kRxOverrun], 0U);
}

// receive_burst takes what is there, in order, as receive(f, 0) would one by one: filtered and own
// frames are not taken, a short buffer leaves the rest for the next call, nothing there is kTimeout.
TEST_P(TransportSuite, ReceiveBurstTakesWhatIsThereInOrder) {
  BusOptions only_1xx;
  only_1xx.filters = {CanFilter::standard(0x100, 0x700)};
  auto rx = open(0, only_1xx);
  auto tx = open();
  constexpr uint32_t kFrames = 10;
  for (uint32_t i = 0; i < kFrames; ++i) {
    ASSERT_EQ(tx->send(numbered(0x200, i)), Status::kOk);  // filtered out
    ASSERT_EQ(tx->send(numbered(0x100 + i, i)), Status::kOk);
  }
  // The first frame by a blocking receive: SocketCAN may deliver a moment after the sends.
  std::vector<CanFrame> got(1);
  ASSERT_EQ(rx->receive(got[0], 5'000'000), Status::kOk);
  std::vector<CanFrame> buf(4);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.size() < kFrames && std::chrono::steady_clock::now() < deadline) {
    std::size_t n = 99;
    const Status s = rx->receive_burst(buf, n);
    ASSERT_TRUE(s == Status::kOk || s == Status::kTimeout) << to_string(s);
    ASSERT_LE(n, buf.size());
    EXPECT_EQ(s == Status::kOk, n > 0);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // not yet delivered
  }
  ASSERT_EQ(got.size(), kFrames);
  for (uint32_t i = 0; i < kFrames; ++i) EXPECT_EQ(got[i], numbered(0x100 + i, i)) << "frame " << i;
  std::size_t n = 99;
  EXPECT_EQ(rx->receive_burst(buf, n), Status::kTimeout);
  EXPECT_EQ(n, 0U);
  EXPECT_EQ(tx->receive_burst(buf, n), Status::kTimeout) << "own frames are not taken";
  EXPECT_EQ(n, 0U);
  EXPECT_EQ(rx->stats()[Counter::kRxFrames], kFrames);
}

TEST_P(TransportSuite, FiltersStandardExtendedMasksRtrAndInverted) {
  const CanFrame marker = numbered(0x1FFFFFFF, 0);
  BusOptions o;
  o.filters = {CanFilter::standard(0x120, 0x7F0),          // base 0x120..0x12F
               CanFilter::extended(0x0AB000, 0x1FFFF000),  // extended 0x0AB000..0x0ABFFF
               {0x300 | CanFilter::kRtrFlag, 0x7FF | CanFilter::kEffFlag | CanFilter::kRtrFlag},  // RTR 0x300
               CanFilter::extended(0x1FFFFFFF)};  // the marker
  auto rx = open(0, o);
  BusOptions inv;
  inv.filters = {CanFilter::standard(0x123).inverted()};  // everything but base 0x123
  auto rx_inv = open(0, inv);
  auto tx = open();
  CanFrame rtr300 = numbered(0x300, 0);
  rtr300.flags |= CanFrame::kRtr;
  rtr300.len = 0;
  const std::vector<CanFrame> frames = {numbered(0x123, 1),
                                        numbered(0x223, 2),
                                        numbered(0x12F, 3),
                                        CanFrame::make_ext(0x123, {}),
                                        numbered(0x0AB123, 4),
                                        numbered(0x1AB123, 5),
                                        numbered(0x300, 6),
                                        rtr300,
                                        marker};
  for (const CanFrame& f : frames) ASSERT_EQ(tx->send(f), Status::kOk);
  const std::vector<CanFrame> want = {frames[0], frames[2], frames[4], frames[7], marker};
  const auto got = receive_n(*rx, want.size());
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(got[i], want[i]) << "frame " << i;
  const auto got_inv = receive_n(*rx_inv, frames.size() - 1);
  ASSERT_EQ(got_inv.size(), frames.size() - 1);
  for (std::size_t i = 0; i + 1 < frames.size(); ++i) EXPECT_EQ(got_inv[i], frames[i + 1]);
  // Replacing the filters at run time: now only the marker.
  const CanFilter only_marker[] = {CanFilter::extended(0x1FFFFFFF)};
  rx->set_filters(only_marker);
  ASSERT_EQ(tx->send(numbered(0x123, 9)), Status::kOk);
  ASSERT_EQ(tx->send(marker), Status::kOk);
  CanFrame f;
  ASSERT_EQ(rx->receive(f, 5'000'000), Status::kOk);
  EXPECT_EQ(f, marker);
}

TEST_P(TransportSuite, FdFramesKeepTheirExactBytes) {
  auto a = open(0, fd_options()), b = open(0, fd_options()), classic = open();
  CanFrame fd64;
  fd64.id = 0x1ABCDE;
  fd64.flags = CanFrame::kExtended | CanFrame::kFd | CanFrame::kBrs;
  fd64.len = 64;
  for (int i = 0; i < 64; ++i) fd64.data[i] = static_cast<uint8_t>(0xFF - 3 * i);
  CanFrame fd12;
  fd12.id = 0x42;
  fd12.flags = CanFrame::kFd | CanFrame::kEsi;
  fd12.len = 12;
  for (int i = 0; i < 12; ++i) fd12.data[i] = static_cast<uint8_t>(i * 17);
  CanFrame fd0;
  fd0.id = 0x43;
  fd0.flags = CanFrame::kFd;
  const CanFrame classic8 = CanFrame::make_ext(0x10, std::array<uint8_t, 8>{1, 2, 3, 4, 5, 6, 7, 8});
  for (const CanFrame* f : std::initializer_list<const CanFrame*>{&fd64, &fd12, &fd0, &classic8})
    ASSERT_EQ(a->send(*f), Status::kOk);
  const auto got = receive_n(*b, 4);
  ASSERT_EQ(got.size(), 4U);
  EXPECT_EQ(got[0], fd64);
  EXPECT_EQ(got[1], fd12);
  EXPECT_EQ(got[2], fd0);
  EXPECT_EQ(got[3], classic8);
  // An endpoint without FD never sees FD frames; its classic frames arrive.
  CanFrame f;
  ASSERT_EQ(classic->receive(f, 5'000'000), Status::kOk);
  EXPECT_EQ(f, classic8);
  if (simbus()) {
    EXPECT_EQ(classic->stats()[Counter::kRxFdOnClassic], 3U);
  }
  // ... and cannot send them.
  EXPECT_EQ(classic->send(fd12), Status::kFdNotEnabled);
  EXPECT_EQ(classic->stats()[Counter::kTxFdNotEnabled], 1U);
}

TEST_P(TransportSuite, InvalidFramesAreRejectedAndCounted) {
  auto a = open(0, fd_options());
  CanFrame f;
  f.id = 0x800;  // base id out of range
  EXPECT_EQ(a->send(f), Status::kInvalidFrame);
  f = CanFrame{};
  f.len = 9;  // DLC > 8 on classic
  EXPECT_EQ(a->send(f), Status::kInvalidFrame);
  f = CanFrame{};
  f.flags = CanFrame::kBrs;  // FD flag on a classic frame
  EXPECT_EQ(a->send(f), Status::kInvalidFrame);
  f = CanFrame{};
  f.flags = CanFrame::kFd;
  f.len = 13;  // not an FD length
  EXPECT_EQ(a->send(f), Status::kInvalidFrame);
  f = CanFrame{};
  f.flags = CanFrame::kError;  // error frames come from controllers, not from send()
  f.len = 8;
  EXPECT_EQ(a->send(f), Status::kInvalidFrame);
  EXPECT_EQ(a->stats()[Counter::kTxInvalidFrame], 5U);
  EXPECT_EQ(a->stats()[Counter::kTxFrames], 0U);
}

TEST_P(TransportSuite, ManyEndpointsAllSeeOneOrder) {
  constexpr int kEndpoints = 20;
  std::vector<std::unique_ptr<Transport>> eps;
  for (int i = 0; i < kEndpoints; ++i) eps.push_back(open());
  for (int i = 0; i < kEndpoints; ++i) ASSERT_EQ(eps[i]->send(numbered(0x200 + i, i)), Status::kOk);
  for (int i = 0; i < kEndpoints; ++i) {
    const auto got = receive_n(*eps[i], kEndpoints - 1);
    ASSERT_EQ(got.size(), static_cast<std::size_t>(kEndpoints - 1)) << "endpoint " << i;
    std::size_t k = 0;
    for (int j = 0; j < kEndpoints; ++j) {
      if (j == i) continue;
      EXPECT_EQ(got[k++], numbered(0x200 + j, j)) << "endpoint " << i;
    }
    CanFrame f;
    EXPECT_EQ(eps[i]->receive(f, 0), Status::kTimeout);
  }
}

TEST_P(TransportSuite, ReceiveTimeouts) {
  auto a = open(), b = open();
  CanFrame f;
  EXPECT_EQ(a->receive(f, 0), Status::kTimeout);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(a->receive(f, 30'000), Status::kTimeout);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::microseconds(30'000));
  // A negative timeout waits until a frame comes, here from another process.
  PeerProcess peer({uri(), "send", "0x77", "1"});
  ASSERT_TRUE(peer.ready());
  peer.go();
  ASSERT_EQ(a->receive(f, -1), Status::kOk);
  EXPECT_EQ(f, numbered(0x77, 0));
  EXPECT_EQ(peer.wait(), 0);
  ASSERT_EQ(b->receive(f, 5'000'000), Status::kOk);
  EXPECT_EQ(f, numbered(0x77, 0));
  if (simbus()) {  // simbus: a frame is receivable as soon as send() has returned
    ASSERT_EQ(a->send(numbered(0x78, 1)), Status::kOk);
    ASSERT_EQ(b->receive(f, 0), Status::kOk);
    EXPECT_EQ(f, numbered(0x78, 1));
  }
  EXPECT_EQ(b->receive(f, 0), Status::kTimeout);
}

TEST_P(TransportSuite, PeersThatDieDoNotDisturbTheOthers) {
  auto a = open(), b = open();
  {
    PeerProcess sleeper({uri(), "sleep"});  // killed while blocked in receive()
    ASSERT_TRUE(sleeper.ready());
    PeerProcess dying({uri(), "die-after", "0x55", "10"});  // killed right after sending
    ASSERT_TRUE(dying.ready());
    dying.go();
    const int st = dying.wait();
    EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    const auto got = receive_n(*b, 10);
    ASSERT_EQ(got.size(), 10U);
    for (uint32_t i = 0; i < 10; ++i) EXPECT_EQ(got[i], numbered(0x55, i));
    sleeper.kill_now();
    sleeper.wait();
  }
  // The bus goes on.
  PeerProcess echo({uri(), "echo"});
  ASSERT_TRUE(echo.ready());
  CanFrame f;
  for (uint32_t i = 0; i < 5; ++i) {
    ASSERT_EQ(a->send(numbered(0x60, i)), Status::kOk);
    Status s;
    do s = a->receive(f, 5'000'000);
    while (s == Status::kOk && f.id != 0x61);
    ASSERT_EQ(s, Status::kOk);
    EXPECT_EQ(f, numbered(0x61, i));
  }
  ASSERT_EQ(a->send(numbered(0x7FF, 0)), Status::kOk);
  EXPECT_EQ(echo.wait(), 0);
  EXPECT_EQ(b->stats()[Counter::kRxOverrun], 0U);
}

TEST_P(TransportSuite, BusesAreIsolated) {
  auto a0 = open(0), b0 = open(0), b1 = open(1);
  ASSERT_EQ(a0->send(numbered(0x10, 1)), Status::kOk);
  auto a1 = open(1);
  ASSERT_EQ(a1->send(numbered(0x11, 2)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b0->receive(f, 5'000'000), Status::kOk);
  EXPECT_EQ(f, numbered(0x10, 1));
  ASSERT_EQ(b1->receive(f, 5'000'000), Status::kOk);
  EXPECT_EQ(f, numbered(0x11, 2));  // the frame of bus 0 never arrived on bus 1
  EXPECT_EQ(b0->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(b1->receive(f, 0), Status::kTimeout);
}

TEST_P(TransportSuite, TimestampsAreWallClockMicroseconds) {
  auto a = open(), b = open();
  const auto before = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  ASSERT_EQ(a->send(numbered(0x10, 1)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 5'000'000), Status::kOk);
  const auto after = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
  EXPECT_GE(f.timestamp_us, before - 1);  // µs truncation of the kernel's ns
  EXPECT_LE(f.timestamp_us, after);
}

}  // namespace hil::bus::test
