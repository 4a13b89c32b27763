// The simbus ring's memory: the owner allocates the whole ring when it creates the bus (a /dev/shm
// too small fails there, not with a SIGBUS mid-run), and Transport::prefault() maps it into the
// calling process so that sends and receives in a loop take no page faults on the ring.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "../common/ci_skip.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

constexpr std::size_t kRingBytes = std::size_t{kSimbusSlots} * 96;  // slots of 96 bytes
constexpr long kRingPages = static_cast<long>(kRingBytes / 4096);

std::string scope_name() {
  return "ring" + std::to_string(::getpid());
}

struct Scope {
  Scope() { ::setenv("HIL_SIMBUS_SCOPE", scope_name().c_str(), 1); }
};

std::string segment_path(const std::string& name) {
  return "/dev/shm/hil-simbus." + std::to_string(::getuid()) + "." + scope_name() + "." + name;
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

// Minor page faults of this thread while it sends one ring's worth of frames in bursts of 64.
long faults_sending_one_ring(Transport& tx) {
  std::vector<CanFrame> burst(64);
  for (std::size_t i = 0; i < burst.size(); ++i) {
    burst[i].id = 0x1000 + static_cast<uint32_t>(i);
    burst[i].flags = CanFrame::kExtended;
    burst[i].len = 8;
  }
  std::size_t sent = 0;
  const long before = minor_faults();
  for (uint32_t k = 0; k < kSimbusSlots / burst.size(); ++k)
    if (tx.send_burst(burst, sent) != Status::kOk || sent != burst.size()) return -1;
  return minor_faults() - before;
}

TEST(SimbusRing, TheOwnerAllocatesTheWholeRing) {
  Scope scope;
  SimbusOwner owner("alloc");
  struct stat st {};
  ASSERT_EQ(::stat(segment_path("alloc").c_str(), &st), 0) << segment_path("alloc");
  EXPECT_GE(static_cast<std::size_t>(st.st_blocks) * 512, kRingBytes)
      << "the ring's pages are not all allocated at creation";
}

TEST(SimbusRing, PrefaultMapsTheRingSoSendsTakeNoPageFaults) {
  Scope scope;
  SimbusOwner a("pf_a");
  SimbusOwner b("pf_b");
  auto cold = open_bus(a.uri());
  auto warm = open_bus(b.uri());
  if (!warm->prefault())
    HIL_SKIP_OR_FAIL("madvise(MADV_POPULATE_WRITE) is not supported by this kernel (Linux 5.14 or later)");
  const long cold_faults = faults_sending_one_ring(*cold);
  const long warm_faults = faults_sending_one_ring(*warm);
  ASSERT_GE(cold_faults, 0);
  ASSERT_GE(warm_faults, 0);
  // Without prefault about one fault per page of the ring; with it none on the ring (a sanitizer
  // build still faults in its shadow pages: one per 8 ring pages).
  EXPECT_GE(cold_faults, kRingPages / 2) << "the control case: a fresh mapping faults its pages in";
  EXPECT_LT(warm_faults, kRingPages / 4) << "prefault() left the ring's pages to fault in";
}

TEST(SimbusRing, PrefaultIsHarmlessOnAnEndpointInUse) {
  Scope scope;
  SimbusOwner owner("pf_use");
  auto tx = open_bus(owner.uri());
  auto rx = open_bus(owner.uri());
  CanFrame f;
  f.id = 0x42;
  f.len = 2;
  f.data[0] = 7;
  ASSERT_EQ(tx->send(f), Status::kOk);
  (void)rx->prefault();
  (void)tx->prefault();
  CanFrame got;
  ASSERT_EQ(rx->receive(got, 0), Status::kOk);
  EXPECT_EQ(got, f);
  EXPECT_EQ(rx->receive(got, 0), Status::kTimeout);
}

}  // namespace
}  // namespace hil::bus
