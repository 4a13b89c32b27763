// The interaction command's contact-force limit (hil.interaction.Command.contact_force_limit): the
// operator's bound, applied by the library's force limit next to fl.max_force (the smaller wins).
#include <gtest/gtest.h>

#include <cmath>

#include "rig.hpp"

using namespace hil::control;
using hil::control::test::Rig;

namespace {

ControllerConfig config_with(std::initializer_list<std::pair<ParamId, double>> overrides) {
  ParamValues v;
  for (const auto& [id, x] : overrides) v.set(id, x);
  return make_config(v);
}

InteractionCommand cmd(Mode mode, const Vec3& f_v, double limit_N) {
  InteractionCommand c;
  c.source_node_id = 40;
  c.arm = true;
  c.mode = mode;
  c.p_ref_W_m = Vec3(0, 0, -1);
  c.f_v_W_N = f_v;
  c.contact_force_limit_N = limit_N;
  return c;
}

TEST(ForceLimitOperatorBound, TheSmallerPositiveBoundIsInForce) {
  // K_p^r/K_p^v = 2 on x: f_v = 0.4 N predicts 0.8 N.
  ForceLimit fl({0.0, Vec3(14.4, 14.4, 25.6), Vec3(7.2, 7.2, 25.6), 0.5});
  EXPECT_FALSE(fl.enabled());
  ASSERT_TRUE(fl.set_operator_bound(0.5));
  EXPECT_EQ(fl.bound_N(), 0.5);
  EXPECT_NEAR(fl.predicted_f_ext(fl.limit(Vec3(0.4, 0, 0), Vec3::Zero(), 0.002)).norm(), 0.5, 1e-12);
  ForceLimit both({0.3, Vec3(14.4, 14.4, 25.6), Vec3(7.2, 7.2, 25.6), 0.5});
  ASSERT_TRUE(both.set_operator_bound(0.5));
  EXPECT_EQ(both.bound_N(), 0.3);
  ASSERT_TRUE(both.set_operator_bound(0.2));
  EXPECT_EQ(both.bound_N(), 0.2);
  ASSERT_TRUE(both.set_operator_bound(0.0));
  EXPECT_EQ(both.bound_N(), 0.3);
  EXPECT_NEAR(both.predicted_f_ext(both.limit(Vec3(0.4, 0, 0), Vec3::Zero(), 0.002)).norm(), 0.3, 1e-12);
}

TEST(ForceLimitOperatorBound, BoundsThatCannotBeHonouredAreRefused) {
  ForceLimit fl({0.0, Vec3(14.4, 14.4, 25.6), Vec3(7.2, 7.2, 25.6), 0.5});
  for (double bad : {-0.1, std::nan(""), static_cast<double>(INFINITY)}) {
    EXPECT_FALSE(fl.accepts_operator_bound(bad));
    EXPECT_FALSE(fl.set_operator_bound(bad));
  }
  EXPECT_EQ(fl.bound_N(), 0.0);
  ForceLimit no_gains({0.0, Vec3(14.4, 0.0, 25.6), Vec3(7.2, 7.2, 25.6), 0.5});  // K_p^r,y = 0
  EXPECT_TRUE(no_gains.accepts_operator_bound(0.0));
  EXPECT_FALSE(no_gains.set_operator_bound(1.0));
}

TEST(ForceLimitOperatorBound, CommandsWithABadLimitAreRejectedAndCounted) {
  Rig rig(make_config(ParamValues{}));
  rig.run_until(2'500'000);
  ASSERT_TRUE(rig.ctl.healthy());
  EXPECT_EQ(rig.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), -1.0)), CommandResult::kBadForceLimit);
  EXPECT_EQ(rig.ctl.count(Counter::kCmdBadForceLimit), 1u);
  EXPECT_EQ(rig.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), std::nan(""))), CommandResult::kNonFinite);
  EXPECT_FALSE(rig.ctl.armed());
  EXPECT_EQ(rig.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), 1.0)), CommandResult::kAccepted);
  EXPECT_TRUE(rig.ctl.armed());
  Rig zero_kp(config_with({{ParamId::imp_y_kp, 0.0}}));
  zero_kp.run_until(2'500'000);
  EXPECT_EQ(zero_kp.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), 1.0)), CommandResult::kBadForceLimit);
  EXPECT_EQ(zero_kp.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), 0.0)), CommandResult::kAccepted);
}

// The closed loop of the library's ForceLimitKeepsTheContactForceUnderTheBound, with the bound
// coming from the command instead of fl.max_force: a wall at x = 0.3 m, f_v = 0.4 N would hold
// (K_p^r/K_p^v)·f_v = 0.8 N; the operator's 0.5 N holds.
TEST(ForceLimitOperatorBound, TheCommandsBoundHoldsTheContactForce) {
  const ControllerConfig cfg = config_with({{ParamId::vm_x_stiffness, 7.2}});
  ASSERT_EQ(cfg.fl.max_force_N, 0.0);
  Rig rig(cfg);
  rig.run_until(2'500'000);
  ASSERT_EQ(rig.ctl.on_command(cmd(Mode::kHold, Vec3::Zero(), 0.0)), CommandResult::kAccepted);
  rig.frozen = false;
  rig.run_until(6'000'000);
  rig.f_ext = [&rig](int64_t) -> Vec3 {
    const double d = rig.body.p.x() - 0.3;
    if (d <= 0) return Vec3::Zero();
    return Vec3(-std::max(0.0, 500.0 * d + 20.0 * rig.body.v.x()), 0, 0);
  };
  ASSERT_EQ(rig.ctl.on_command(cmd(Mode::kInteraction, Vec3(0.4, 0, 0), 0.5)), CommandResult::kAccepted);
  rig.run_until(rig.t_us + 40'000'000);
  const double force = -rig.f_ext(rig.t_us).x();
  EXPECT_GT(force, 0.45);
  EXPECT_LT(force, 0.5 * 1.01);
  EXPECT_TRUE(rig.last.state.force_limit_active);
  EXPECT_NEAR(rig.last.state.f_v_applied_W.x(), 0.25, 0.01);  // (K_p^v/K_p^r)·F_op
}

}  // namespace
