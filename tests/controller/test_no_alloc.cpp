// The controller library never allocates in a step: global operator new is counted while an armed
// VehicleController flies the rig (every input, mode switches, a failsafe, NaN inputs, a new step
// size for the virtual mass) and while the bench1d-style stages step. Its own binary, since it
// replaces operator new for the whole program.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "../common/counting_new.hpp"
#include "rig.hpp"

using hil::test::g_allocations;

using namespace hil::control;
using hil::control::test::Rig;

TEST(NoAlloc, TheWholeCascadeStepsWithoutAllocating) {
  Rig rig(make_config(ParamValues{}));
  // The rig itself allocates only for its mocap queue (a deque) and the std::function calls; warm
  // it up so that its storage exists, then count over a long stretch that exercises every path.
  rig.run_until(2'500'000);
  ASSERT_EQ(rig.command(true, Mode::kHold, Vec3(0, 0, -1)), CommandResult::kAccepted);
  rig.frozen = false;
  rig.run_until(4'000'000);
  const std::function<void(const Rig&)> inputs = [](const Rig& r) {
    auto& rr = const_cast<Rig&>(r);
    if (r.t_us == 4'500'000) (void)rr.command(true, Mode::kInteraction, Vec3(0, 0, -1), Vec3(0.5, 0, 0));
    if (r.t_us == 5'000'000)
      rr.ctl.on_mocap({r.t_us, Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), r.body.q});
    if (r.t_us == 5'100'000)
      (void)rr.command(true, Mode::kHold, Vec3(0, 0, -1), Vec3::Zero(), 77);  // foreign
  };
  const long before = g_allocations.load();
  rig.run_until(8'000'000, inputs);
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0) << "allocations while stepping";
  EXPECT_EQ(rig.ctl.mode(), Mode::kLand);  // the NaN pose forced a landing: the failsafe path ran too
  EXPECT_GE(rig.ctl.count(Counter::kCmdForeignSource), 1u);
}

TEST(NoAlloc, StagesStepWithoutAllocating) {
  VirtualMass vm(
      {VirtualMassAxisParams{1.6, 14.4, 9.6, 0, 0}, {1.6, 14.4, 9.6, 0, 0}, {1.6, 25.6, 12.8, 0, 25.6}},
      Coupling::kGeneric);
  Estimator est{EstimatorParams{}};
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {
    (void)vm.step({Vec3::Zero(), Vec3::Zero(), Vec3(0.1, 0, 0), Vec3::Zero()}, k % 2 ? 0.002 : 0.0021);
    (void)est.propagate(2000 * k, Vec3::Zero(), Vec3(0, 0, -9.81));
    if (k % 5 == 0) (void)est.fuse_mocap(2000 * k + 1000, Vec3::Zero(), Quat::Identity());
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}
