// simbus's lifecycle: no segment outlives every process that uses it. The last endpoint to close
// unlinks the bus; a process killed with SIGKILL cannot, so the next bus created by the same user
// reclaims a segment whose recorded users are all dead; SimbusOwner can unlink the name as soon as
// everyone is attached (what hil run does), after which the memory goes with the last mapping.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

class SimbusLifecycle : public ::testing::Test {
 protected:
  void SetUp() override { setenv("HIL_SIMBUS_SCOPE", ("life" + std::to_string(getpid())).c_str(), 1); }
  void TearDown() override { unsetenv("HIL_SIMBUS_SCOPE"); }
  static bool exists(const std::string& name) { return access(simbus_path(name).c_str(), F_OK) == 0; }
};

CanFrame frame(uint32_t id) {
  CanFrame f;
  f.id = id;
  f.len = 1;
  return f;
}

// A child process that opens `name`, says so on a pipe and then dies by SIGKILL (no cleanup).
pid_t child_killed_with_bus_open(const std::string& name) {
  int p[2];
  if (pipe(p) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(p[0]);
    auto t = open_bus("simbus:" + name);
    const char c = 'x';
    (void)!write(p[1], &c, 1);
    raise(SIGKILL);
    _exit(1);
  }
  close(p[1]);
  char c = 0;
  (void)!read(p[0], &c, 1);
  close(p[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return pid;
}

TEST_F(SimbusLifecycle, TheLastEndpointToCloseRemovesTheBus) {
  auto a = open_bus("simbus:last");
  {
    auto b = open_bus("simbus:last");
    ASSERT_EQ(a->send(frame(1)), Status::kOk);
  }
  EXPECT_TRUE(exists("last")) << "removed while an endpoint was still open";
  a.reset();
  EXPECT_FALSE(exists("last")) << "the bus outlived its last endpoint";
}

TEST_F(SimbusLifecycle, AnOwnerKeepsTheBusAndRemovesItWhenItGoes) {
  {
    SimbusOwner owner("owned");
    { auto e = open_bus(owner.uri()); }
    EXPECT_TRUE(exists("owned"));
    const std::vector<int> pids = owner.attached_pids();
    EXPECT_EQ(std::count(pids.begin(), pids.end(), static_cast<int>(getpid())), 1);
  }
  EXPECT_FALSE(exists("owned"));
}

TEST_F(SimbusLifecycle, AfterUnlinkTheAttachedKeepTalkingAndNothingIsLeft) {
  SimbusOwner owner("early");
  auto a = open_bus(owner.uri()), b = open_bus(owner.uri());
  EXPECT_EQ(owner.attached_pids().size(), 3U);  // the owner and two endpoints, all this process
  owner.unlink();
  EXPECT_FALSE(exists("early"));
  ASSERT_EQ(a->send(frame(7)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 100'000), Status::kOk);
  EXPECT_EQ(f.id, 7U);
  // A newcomer gets a bus of its own (the name is free), not the unlinked one.
  auto c = open_bus(owner.uri());
  ASSERT_EQ(a->send(frame(8)), Status::kOk);
  EXPECT_EQ(c->receive(f, 0), Status::kTimeout);
}

// The owner unlinks the name as soon as everyone it waits for is attached; an endpoint whose
// attach is the one the owner waited for must keep the segment it attached to, not take the
// missing name for a bus its last user destroyed and open a fresh one of its own.
SimbusOwner* g_unlinking_owner = nullptr;
void unlink_owner_now() {
  if (g_unlinking_owner != nullptr) g_unlinking_owner->unlink();
}

TEST_F(SimbusLifecycle, AnEndpointKeepsTheBusItsOwnerUnlinksRightAfterItsAttach) {
  SimbusOwner owner("race");
  auto a = open_bus(owner.uri());
  g_unlinking_owner = &owner;
  testing::set_after_attach_hook(&unlink_owner_now);
  auto b = open_bus(owner.uri());
  testing::set_after_attach_hook(nullptr);
  g_unlinking_owner = nullptr;
  EXPECT_FALSE(exists("race"));
  ASSERT_EQ(a->send(frame(9)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 100'000), Status::kOk);
  EXPECT_EQ(f.id, 9U);
  EXPECT_FALSE(exists("race"));  // and no fresh segment was left under the name
}

// The other case of a missing name: the last user closed the bus (and unlinked it) between this
// endpoint's open and its attach. Alone on a segment nobody can find, it opens a fresh bus. The
// hook plays that user: it closes its endpoint and removes the name, as its close would have done
// had this endpoint not been attached yet.
std::unique_ptr<Transport>* g_closing = nullptr;
void close_other_now() {
  if (g_closing != nullptr) {
    g_closing->reset();
    g_closing = nullptr;
    (void)simbus_destroy("alone");
  }
}

TEST_F(SimbusLifecycle, AnEndpointAloneOnAnUnlinkedBusOpensAFreshOne) {
  auto a = open_bus("simbus:alone");
  g_closing = &a;
  testing::set_after_attach_hook(&close_other_now);
  auto b = open_bus("simbus:alone");
  testing::set_after_attach_hook(nullptr);
  EXPECT_EQ(a, nullptr);
  EXPECT_TRUE(exists("alone"));  // b's bus has the name: a newcomer finds it
  auto c = open_bus("simbus:alone");
  ASSERT_EQ(c->send(frame(3)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 100'000), Status::kOk);
  EXPECT_EQ(f.id, 3U);
}

TEST_F(SimbusLifecycle, AnEndpointOfAKilledProcessDoesNotKeepTheBusAlive) {
  // The killed child's attachment stays in the segment; the last live endpoint sees it dead.
  auto a = open_bus("simbus:killed");
  ASSERT_GT(child_killed_with_bus_open("killed"), 0);
  EXPECT_TRUE(exists("killed"));
  a.reset();
  EXPECT_FALSE(exists("killed")) << "a dead process's endpoint kept the bus";
}

TEST_F(SimbusLifecycle, ASegmentWhoseOnlyUserWasKilledIsReclaimedByTheNextBus) {
  ASSERT_GT(child_killed_with_bus_open("orphan"), 0);
  ASSERT_TRUE(exists("orphan")) << "a SIGKILLed process cannot clean up: the segment is still there";
  { SimbusOwner next("next"); }  // any new bus of this user reclaims it
  EXPECT_FALSE(exists("orphan")) << "the segment of a dead process was not reclaimed";
}

TEST_F(SimbusLifecycle, AReclaimLeavesLiveBusesAlone) {
  auto a = open_bus("simbus:live");
  ASSERT_GT(child_killed_with_bus_open("live"), 0);  // one dead user, one live
  (void)simbus_reclaim_stale();
  EXPECT_TRUE(exists("live"));
  ASSERT_EQ(a->send(frame(3)), Status::kOk);
}

}  // namespace
}  // namespace hil::bus
