// CPU reservation and pinning (bus/cpu_affinity.hpp). Reservations here use CPU numbers far above
// any real CPU (4000+), so the tests never take a CPU from a hil run going on at the same time.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include "hil/bus/cpu_affinity.hpp"

namespace hil::bus {
namespace {

TEST(CpuAffinity, AllowedCpusAreThisProcessSet) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  const std::vector<int> cpus = allowed_cpus();
  ASSERT_EQ(static_cast<int>(cpus.size()), CPU_COUNT(&set));
  EXPECT_TRUE(std::is_sorted(cpus.begin(), cpus.end()));
  for (int c : cpus) EXPECT_TRUE(CPU_ISSET(c, &set)) << c;
}

TEST(CpuAffinity, ListText) {
  EXPECT_EQ(cpu_list_text({}), "");
  EXPECT_EQ(cpu_list_text({3}), "3");
  EXPECT_EQ(cpu_list_text({0, 2, 17}), "0,2,17");
}

TEST(CpuAffinity, ReservationIsExclusiveAndReleased) {
  CpuReservation a = CpuReservation::take(2, {4001, 4002});
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.cpus(), (std::vector<int>{4001, 4002}));
  // Held: nobody else gets them (the same process included); the free one after them is taken.
  EXPECT_TRUE(CpuReservation::take(1, {4001}).empty());
  CpuReservation b = CpuReservation::take(1, {4002, 4001, 4003});
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(b.cpus(), std::vector<int>{4003});
  // Moving keeps the hold; release gives it back.
  CpuReservation moved = std::move(a);
  EXPECT_TRUE(a.empty());
  EXPECT_TRUE(CpuReservation::take(1, {4001}).empty());
  moved.release();
  EXPECT_FALSE(CpuReservation::take(1, {4001}).empty());
}

TEST(CpuAffinity, AllOrNothing) {
  CpuReservation held = CpuReservation::take(1, {4011});
  ASSERT_FALSE(held.empty());
  // Two wanted, only 4012 free: nothing is kept, so 4012 is still free afterwards.
  EXPECT_TRUE(CpuReservation::take(2, {4011, 4012}).empty());
  EXPECT_FALSE(CpuReservation::take(1, {4012}).empty());
}

TEST(CpuAffinity, ReleasedWhenTheHolderDies) {
  int to_parent[2], to_child[2];
  ASSERT_EQ(pipe(to_parent), 0);
  ASSERT_EQ(pipe(to_child), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    CpuReservation r = CpuReservation::take(1, {4021});
    const char ok = r.empty() ? 'n' : 'y';
    (void)!write(to_parent[1], &ok, 1);
    char go;
    (void)!read(to_child[0], &go, 1);  // hold until told to die
    _exit(0);                          // no destructor runs: the kernel releases the socket
  }
  char ok = 0;
  ASSERT_EQ(read(to_parent[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  EXPECT_TRUE(CpuReservation::take(1, {4021}).empty()) << "held by the child";
  ASSERT_EQ(write(to_child[1], "x", 1), 1);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_FALSE(CpuReservation::take(1, {4021}).empty()) << "released at the child's exit";
  for (int fd : {to_parent[0], to_parent[1], to_child[0], to_child[1]}) close(fd);
}

TEST(CpuAffinity, PinToCpu) {
  EXPECT_NE(pin_to_cpu(-1, "--cpu -1").find("--cpu -1: this machine has CPUs 0.."), std::string::npos);
  EXPECT_NE(pin_to_cpu(CPU_SETSIZE + 5, "--cpu X").find("--cpu X"), std::string::npos);
  const int target = allowed_cpus().back();
  // In a child, so this test process keeps its CPUs.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const bool ok = pin_to_cpu(target, "--cpu").empty() && allowed_cpus() == std::vector<int>{target};
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "pinning to CPU " << target;
}

}  // namespace
}  // namespace hil::bus
