// The plant at the edges of the documented ranges: whatever a world inside them asks, step() never
// throws (an exception of Simbody's would abort hil-plant). A state that stops being representable
// ends the run with kNonFiniteState and a named reason; the initial state is bounded where one
// step cannot represent it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "hil/plant/plant.hpp"
#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

// Steps up to n times; returns the number of steps that ran. Fails the test if a step throws or
// stops without a reason.
int step_through(Plant& p, int n) {
  for (int i = 0; i < n; ++i) {
    StepStatus s = StepStatus::kOk;
    EXPECT_NO_THROW(s = p.step()) << "step " << i;
    if (s != StepStatus::kOk) {
      EXPECT_GT(std::strlen(p.failure_reason()), 0U) << "stopped without a reason at step " << i;
      EXPECT_EQ(p.step(), StepStatus::kNonFiniteState);  // and stays stopped
      return i;
    }
  }
  EXPECT_STREQ(p.failure_reason(), "");
  return n;
}

World with_push(double magnitude, double mass, bool wall = true) {
  World w = test::quiet_world();
  w.vehicle.mass_kg = mass;
  w.vehicle.inertia_diag_kg_m2 = Vec3(1, 1, 1.5) * (0.016 * mass / 1.6);
  PushParams p;
  p.profile = PushProfile::kStep;
  p.magnitude_N = magnitude;
  p.direction = Vec3(1, 0.3, -0.2);
  p.point_B_m = Vec3(0.3, 0.1, 0.05);  // off the centre of mass: a torque too
  w.pushes.push_back(p);
  if (wall) {  // a wall the push drives the vehicle into
    WallParams plate;
    plate.point_W_m = Vec3(2.0, 0, 0);
    w.walls.push_back(plate);
  }
  return w;
}

TEST(Extremes, TheLargestPushNeverThrows) {
  // 10 kN (the documented limit) on the preset vehicle, into a wall, for 10 s of simulated time.
  Plant p(with_push(1e4, 1.6));
  std::printf("10 kN into the wall: %d steps\n", step_through(p, 10000));
  Plant q(with_push(-1e4, 1.6));
  std::printf("10 kN away from it: %d steps\n", step_through(q, 10000));
}

TEST(Extremes, ADivergingStateStopsThePlantWithAReason) {
  // 10 kN on a 1 mg vehicle: the state leaves double's range within a few hundred steps.
  Plant p(with_push(1e4, 1e-6, false));
  const int ran = step_through(p, 200000);
  EXPECT_LT(ran, 200000) << "the state never diverged";
  const std::string why = p.failure_reason();
  EXPECT_TRUE(why.find("not finite") != std::string::npos || why.rfind("Simbody: ", 0) == 0) << why;
}

TEST(Extremes, TheInitialStateAtItsLimitsNeverThrows) {
  for (const double s : {-1.0, 1.0}) {
    World w = test::quiet_world();
    w.initial.v_WB_W_m_s = Vec3::Constant(s * kMaxInitialSpeed_m_s);
    // At 1 ms per step the rate limit is 0.1 rad per step = 100 rad/s.
    w.initial.w_WB_B_rad_s =
        Vec3::Constant(s * kMaxInitialTurnPerStep_rad / (static_cast<double>(w.dt_us) * 1e-6));
    w.initial.p_WB_W_m = Vec3::Constant(s * kMaxInitialPosition_m);
    Plant p(w);
    // Inside the limits the state stays representable: all 5000 steps run.
    EXPECT_EQ(step_through(p, 5000), 5000) << "at " << s << " x the limits";
  }
}

TEST(Extremes, TheInitialStateBeyondItsLimitsIsRefusedByName) {
  auto refused = [](World w) -> std::string {
    try {
      validate_world(w);
    } catch (const WorldError& e) {
      return e.field();
    }
    return "";
  };
  World v;
  v.initial.v_WB_W_m_s = Vec3(1e8, 0, 0);
  EXPECT_EQ(refused(v), "initial.v_WB_W_m_s");
  World r;
  r.initial.w_WB_B_rad_s = Vec3(0, 0, -1e8);
  EXPECT_EQ(refused(r), "initial.w_WB_B_rad_s");
  World r2;
  r2.initial.w_WB_B_rad_s = Vec3(0, 0, 101);  // 0.101 rad per 1 ms step
  EXPECT_EQ(refused(r2), "initial.w_WB_B_rad_s");
  World q;
  q.initial.q_WB = Eigen::Quaterniond(1e200, 1e200, 0, 0);  // its norm overflows: it would normalise to 0
  EXPECT_EQ(refused(q), "initial.q_WB_wxyz");
  World u;
  u.initial.q_WB = Eigen::Quaterniond(0.7071, 0, 0, 0.7071);  // a rounded unit quaternion is fine
  EXPECT_EQ(refused(u), "");
}

}  // namespace
}  // namespace hil::plant
