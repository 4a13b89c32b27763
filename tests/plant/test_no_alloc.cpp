// The plant's own code never allocates in step(): global operator new is counted while a busy plant
// steps (contact, pushes, every sensor, ESC commands). The one exception is inside Simbody 3.7:
// realize(Stage::Acceleration) allocates two nu-sized temporaries per call
// (SimbodyMatterSubsystemRep::calcTreeForwardDynamicsOperator); every other Simbody route to udot
// allocates more. The test pins that count, measured on the bare realisation, and requires the step to
// add nothing to it. Its own binary, since it replaces operator new for the whole program.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hil/plant/plant.hpp"
#include "simbody_body.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// A replacement allocator: new → malloc, delete → free. GCC's -Wmismatched-new-delete cannot tell a
// replacement from a mismatch, so it is silenced for these definitions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace hil::plant {
namespace {

// Allocations per call of the bare Simbody realisation.
long realisation_allocations() {
  detail::SimbodyFreeBody body(1.6, Vec3(0.016, 0.016, 0.032));
  detail::RigidBodyState x;
  detail::Wrench f;
  body.accelerations(x, f);
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    x.p_WB_W.x() = 1e-3 * k;
    body.accelerations(x, f);
  }
  return (g_allocations.load() - before) / 100;
}

TEST(PlantNoAlloc, SimbodyRealisationAllocatesAsDocumented) {
  EXPECT_EQ(realisation_allocations(), 2);
}

TEST(PlantNoAlloc, StepAllocatesNothingBeyondTheRealisation) {
  const long per_realisation = realisation_allocations();
  World w;
  const double omega = std::sqrt(1.6 * 9.81 / (4.0 * w.vehicle.k_f_N_per_rad2_s2));
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  WallParams wall;
  wall.point_W_m = Vec3(0.40, 0.0, -1.0);
  wall.ft_sensor = FtSensorParams{};
  w.walls.push_back(wall);
  w.hand_ft = HandFtParams{};
  PushParams push;
  push.magnitude_N = 5.0;
  push.point_B_m = Vec3(0.4, 0.0, 0.0);
  w.pushes.push_back(push);
  PushParams samples;
  samples.profile = PushProfile::kSamples;
  samples.samples = {{0, Vec3::Zero()}, {500000, Vec3(0.0, 1.0, 0.0)}, {1000000, Vec3::Zero()}};
  w.pushes.push_back(samples);
  Plant p(w);
  p.step();  // the first realisation may size Simbody's caches
  const long before = g_allocations.load();
  for (int k = 0; k < 2000; ++k) {
    if (p.time_us() % 2000 == 0) p.set_esc_commands({6622, 6622, 6622, 6622}, p.time_us() + 300);
    ASSERT_EQ(p.step(), StepStatus::kOk);
  }
  EXPECT_EQ(g_allocations.load() - before, 2000 * per_realisation);
  EXPECT_TRUE(p.truth().walls[0].in_contact);
  EXPECT_GT(g_allocations.load(), 0);  // the counter works: construction allocated
}

}  // namespace
}  // namespace hil::plant
