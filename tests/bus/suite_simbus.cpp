// The transport suite on simbus, plus what only simbus has: crash safety of its lock, overrun
// detection, name isolation, lifecycle and the bus clock.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "hil/bus/candump.hpp"
#include "hil/bus/simbus.hpp"
#include "peer_process.hpp"
#include "transport_suite.hpp"

namespace hil::bus::test {

INSTANTIATE_TEST_SUITE_P(Simbus, TransportSuite, ::testing::Values(Kind::kSimbus), kind_name);

class SimbusOnly : public TransportSuite {};

TEST_P(SimbusOnly, CrashWhileHoldingTheLockIsRecovered) {
  auto a = open(), b = open();
  PeerProcess crasher({uri(), "crash-lock"});
  ASSERT_TRUE(crasher.ready());
  crasher.go();
  const int st = crasher.wait();
  ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
  // The lock's owner is dead; the next sender takes it over and the bus goes on.
  ASSERT_EQ(a->send(numbered(0x10, 1)), Status::kOk);
  EXPECT_EQ(a->stats()[Counter::kLockRecovered], 1U);
  EXPECT_EQ(testing::lock_recoveries(*b), 1U);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0), Status::kOk);
  EXPECT_EQ(f, numbered(0x10, 1));
  ASSERT_EQ(b->send(numbered(0x11, 2)), Status::kOk);
  ASSERT_EQ(a->receive(f, 0), Status::kOk);
  EXPECT_EQ(f, numbered(0x11, 2));
  EXPECT_EQ(b->stats()[Counter::kLockRecovered], 0U);
}

TEST_P(SimbusOnly, OverrunIsDetectedAndCounted) {
  auto tx = open(), slow = open();
  constexpr uint32_t kSent = kSimbusSlots + 1000;
  for (uint32_t i = 0; i < kSent; ++i) ASSERT_EQ(tx->send(numbered(0x10, i)), Status::kOk);
  CanFrame f;
  std::vector<uint32_t> got;
  while (slow->receive(f, 0) == Status::kOk) got.push_back(number_of(f));
  ASSERT_FALSE(got.empty());
  const uint64_t lost = slow->stats()[Counter::kRxOverrun];
  EXPECT_GE(lost, 1000U);
  EXPECT_EQ(got.size() + lost, kSent);  // every frame either received or counted as lost
  EXPECT_EQ(got.front(), lost);         // the oldest frames were the ones lost
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_EQ(got[i], got[i - 1] + 1);
  EXPECT_EQ(got.back(), kSent - 1);
}

TEST_P(SimbusOnly, NamesAndScopesAreIsolated) {
  // Same name, different scopes (as two parallel runs): different buses.
  const std::string name = "isolation";
  const std::string own_scope = std::getenv("HIL_SIMBUS_SCOPE");
  const std::string scope_a = "testA" + std::to_string(getpid()),
                    scope_b = "testB" + std::to_string(getpid());
  setenv("HIL_SIMBUS_SCOPE", scope_a.c_str(), 1);
  simbus_create(name);
  const std::string path_a = simbus_path(name);
  auto a1 = open_bus("simbus:" + name), a2 = open_bus("simbus:" + name);
  setenv("HIL_SIMBUS_SCOPE", scope_b.c_str(), 1);
  simbus_create(name);
  auto b1 = open_bus("simbus:" + name);
  EXPECT_NE(simbus_path(name), path_a);
  ASSERT_EQ(a1->send(numbered(0x10, 1)), Status::kOk);
  CanFrame f;
  EXPECT_EQ(b1->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(a2->receive(f, 0), Status::kOk);
  // Different names in one scope: different buses (bus 0 and 1 of the fixture).
  setenv("HIL_SIMBUS_SCOPE", own_scope.c_str(), 1);
  auto c0 = open(0), c1 = open(1), d0 = open(0);
  ASSERT_EQ(c0->send(numbered(0x10, 2)), Status::kOk);
  EXPECT_EQ(c1->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(d0->receive(f, 0), Status::kOk);
  setenv("HIL_SIMBUS_SCOPE", scope_b.c_str(), 1);
  EXPECT_TRUE(simbus_destroy(name));
  setenv("HIL_SIMBUS_SCOPE", scope_a.c_str(), 1);
  EXPECT_TRUE(simbus_destroy(name));
  setenv("HIL_SIMBUS_SCOPE", own_scope.c_str(), 1);
}

TEST(SimbusNames, AreValidated) {
  for (const char* bad : {"", ".hidden", "a/b", "a b", "../x", "a:b", "ä"})
    EXPECT_THROW(validate_simbus_name(bad), std::invalid_argument) << bad;
  EXPECT_THROW(validate_simbus_name(std::string(49, 'a')), std::invalid_argument);
  EXPECT_NO_THROW(validate_simbus_name(std::string(48, 'a')));
  EXPECT_NO_THROW(validate_simbus_name("vehicle-run_3.x"));
  EXPECT_THROW((void)open_bus("simbus:a/b"), std::invalid_argument);
  setenv("HIL_SIMBUS_SCOPE", "bad/scope", 1);
  EXPECT_THROW((void)simbus_path("x"), std::invalid_argument);
  unsetenv("HIL_SIMBUS_SCOPE");
}

TEST_P(SimbusOnly, LifecycleAndStaleSegments) {
  const std::string name = "lifecycle";
  EXPECT_FALSE(simbus_destroy(name));
  {
    auto e = open_bus("simbus:" + name);  // open creates
    EXPECT_EQ(access(simbus_path(name).c_str(), F_OK), 0);
  }
  // The last endpoint to close removed it: nobody else was using it (test_simbus_lifecycle.cpp).
  EXPECT_EQ(access(simbus_path(name).c_str(), F_OK), -1);
  EXPECT_FALSE(simbus_destroy(name));
  // A stale file of another layout under the name: open refuses with a message, create replaces it.
  { std::ofstream(simbus_path(name)) << "stale segment of a crashed run"; }
  try {
    (void)open_bus("simbus:" + name);
    ADD_FAILURE() << "opened a foreign segment";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("simbus_create"), std::string::npos) << e.what();
  }
  simbus_create(name);
  auto a = open_bus("simbus:" + name), b = open_bus("simbus:" + name);
  ASSERT_EQ(a->send(numbered(0x10, 1)), Status::kOk);
  CanFrame f;
  EXPECT_EQ(b->receive(f, 0), Status::kOk);
  // Re-creating a live bus gives a new, empty bus: old endpoints stay on the old one.
  simbus_create(name);
  auto c = open_bus("simbus:" + name);
  ASSERT_EQ(a->send(numbered(0x10, 2)), Status::kOk);
  EXPECT_EQ(c->receive(f, 0), Status::kTimeout);
  EXPECT_EQ(b->receive(f, 0), Status::kOk);
  EXPECT_TRUE(simbus_destroy(name));
}

TEST_P(SimbusOnly, VirtualTimeStampsEveryFrame) {
  auto plant = open(), ctrl = open(), recorder = open();
  ASSERT_EQ(plant->set_bus_time_us(1'000), Status::kOk);
  ASSERT_EQ(plant->send(numbered(0x10, 1)), Status::kOk);
  ASSERT_EQ(ctrl->send(numbered(0x20, 2)), Status::kOk);  // any endpoint's frames get bus time
  ASSERT_EQ(plant->set_bus_time_us(2'000), Status::kOk);
  ASSERT_EQ(plant->send(numbered(0x10, 3)), Status::kOk);
  const auto got = receive_n(*recorder, 3);
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got[0].timestamp_us, 1'000);
  EXPECT_EQ(got[1].timestamp_us, 1'000);
  EXPECT_EQ(got[2].timestamp_us, 2'000);
  ASSERT_EQ(plant->clear_bus_time(), Status::kOk);
  ASSERT_EQ(plant->send(numbered(0x10, 4)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(recorder->receive(f, 0), Status::kOk);
  EXPECT_GT(f.timestamp_us, 1'600'000'000'000'000);  // wall clock again (after 2020)
}

// Two identical "lockstep runs" on virtual time give byte-identical candump logs.
TEST_P(SimbusOnly, LockstepRunsGiveIdenticalLogs) {
  auto run = [this](const std::string& path) {
    auto plant = open(), ctrl = open(), rec = open();
    CandumpWriter log(path);
    CanFrame f;
    for (uint32_t k = 0; k < 50; ++k) {
      EXPECT_EQ(plant->set_bus_time_us(1'000 * k), Status::kOk);
      EXPECT_EQ(plant->send(numbered(0x1401E01E, k)), Status::kOk);
      EXPECT_EQ(ctrl->receive(f, 5'000'000), Status::kOk);
      EXPECT_EQ(ctrl->send(numbered(0x1404060A, k * 3)), Status::kOk);
      EXPECT_EQ(plant->receive(f, 5'000'000), Status::kOk);
    }
    while (rec->receive(f, 0) == Status::kOk) EXPECT_EQ(log.write(f, "vehicle"), Status::kOk);
    EXPECT_EQ(log.lines(), 100U);
  };
  const std::string dir = ::testing::TempDir();
  const std::string p1 = dir + "/lockstep1." + std::to_string(getpid()) + ".log";
  const std::string p2 = dir + "/lockstep2." + std::to_string(getpid()) + ".log";
  run(p1);
  run(p2);
  std::stringstream s1, s2;
  s1 << std::ifstream(p1).rdbuf();
  s2 << std::ifstream(p2).rdbuf();
  EXPECT_FALSE(s1.str().empty());
  EXPECT_EQ(s1.str(), s2.str());
  EXPECT_NE(s1.str().find("(0000000000.049000) vehicle 1404060A#00000093"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Simbus, SimbusOnly, ::testing::Values(Kind::kSimbus), kind_name);

}  // namespace hil::bus::test
