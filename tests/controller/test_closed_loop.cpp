// Closed loop: the VehicleController flying the rigid-body model of rig.hpp (written in the test,
// not the plant). Hover holds within 1 cm; a constant external force shifts the equilibrium (or the
// drift) exactly as eq. 20 says; a step in f_v moves the vehicle as the virtual-mass model predicts.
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

const Vec3 kHover(0, 0, -1);

void arm_and_hover(Rig& rig) {
  rig.run_until(2'500'000);
  ASSERT_TRUE(rig.ctl.healthy());
  ASSERT_EQ(rig.command(true, Mode::kHold, kHover), CommandResult::kAccepted);
  rig.frozen = false;  // off the stand
  rig.run_until(6'000'000);
  ASSERT_EQ(rig.ctl.mode(), Mode::kHold);
}

}  // namespace

TEST(ClosedLoop, HoverHoldsWithinOneCentimetre) {
  Rig rig(make_config(ParamValues{}));
  arm_and_hover(rig);
  double worst = 0.0;
  rig.body.v += Vec3(0.05, -0.05, 0.02);  // a nudge: it must come back, too
  rig.run_until(8'000'000);
  rig.run_until(18'000'000, [&](const Rig& r) { worst = std::max(worst, (r.body.p - kHover).norm()); });
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(rig.ctl.mode(), Mode::kHold);
  EXPECT_EQ(rig.last.state.active_reasons, 0u);
  for (auto c : rig.cmd) {
    EXPECT_GT(c, 0);
    EXPECT_LE(c, 8191);
  }
}

TEST(ClosedLoop, ConstantExternalForceShiftsTheEquilibriumAsEq20Says) {
  // x: anchor k_a > 0 ⇒ an equilibrium; y: no anchor (the paper) ⇒ a steady drift.
  const double k_a = 10.0;
  const ControllerConfig cfg = config_with({{ParamId::vm_x_anchor, k_a}});
  Rig rig(cfg);
  arm_and_hover(rig);
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover), CommandResult::kAccepted);
  const Vec3 f_ext(0.5, 0.3, 0.0);
  rig.f_ext = [&](int64_t) { return f_ext; };
  rig.run_until(66'000'000);

  const double kp_r = cfg.imp[0].kp_N_m, kd_r = cfg.imp[0].kd_Ns_m, kp_v = cfg.vm[0].stiffness_N_m,
               kd_v = cfg.vm[0].damping_abs_Ns_m;
  // Eq. 20 at rest, x:  K_p^r (p_r − p_v) = f_ext;  K_p^v (p_v − p_r) + k_a (p_v − p_a) = 0
  //   ⇒ p_r − p_a = (f_ext / K_p^r)(1 + K_p^v / k_a),  p_v − p_r = −f_ext / K_p^r.
  const InteractionStateOut& s = rig.last.state;
  EXPECT_NEAR(rig.body.p.x(), f_ext.x() / kp_r * (1 + kp_v / k_a), 5e-4);
  EXPECT_NEAR(s.p_v_W.x() - rig.body.p.x(), -f_ext.x() / kp_r, 5e-4);
  // Eq. 20 at constant velocity V, y (f_v = 0):
  //   K_d^r V + K_p^r (p_r − p_v) = f_ext;  K_d^v V + K_p^v (p_v − p_r) = 0
  //   ⇒ V = (K_p^v/K_p^r) f_ext / (K_d^v + K_p^v K_d^r / K_p^r),  p_r − p_v = (f_ext − K_d^r V)/K_p^r.
  const double V = (kp_v / kp_r) * f_ext.y() / (kd_v + kp_v * kd_r / kp_r);
  EXPECT_NEAR(rig.body.v.y(), V, 0.02 * V);
  EXPECT_NEAR(rig.body.p.y() - s.p_v_W.y(), (f_ext.y() - kd_r * V) / kp_r, 5e-4);
  // The observer (eq. 19) sees the force.
  EXPECT_NEAR((s.f_ext_hat_W - f_ext).norm(), 0.0, 0.02);
  EXPECT_NEAR(rig.body.p.z(), -1.0, 2e-3);
}

TEST(ClosedLoop, StepInFvMovesTheVehicleAsTheVirtualMassPredicts) {
  const ControllerConfig cfg = make_config(ParamValues{});
  Rig rig(cfg);
  arm_and_hover(rig);
  const double f_v = 1.0;
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover, Vec3(f_v, 0, 0)), CommandResult::kAccepted);
  // Prediction: eq. 20 on x with f_ext = 0, from the state at the switch, by RK4 at 0.1 ms.
  const double m = cfg.mass_kg, kp_r = cfg.imp[0].kp_N_m, kd_r = cfg.imp[0].kd_Ns_m, mv = cfg.vm[0].mass_kg,
               kp_v = cfg.vm[0].stiffness_N_m, kd_v = cfg.vm[0].damping_abs_Ns_m;
  auto f = [&](const Eigen::Vector4d& s) {  // s = [x_r, v_r, x_v, v_v]
    return Eigen::Vector4d(s[1], (-kp_r * (s[0] - s[2]) - kd_r * s[1]) / m, s[3],
                           (f_v - kd_v * s[3] - kp_v * (s[2] - s[0])) / mv);
  };
  Eigen::Vector4d pred(rig.body.p.x(), rig.body.v.x(), rig.body.p.x(), rig.body.v.x());
  const double x0 = pred[0];
  double t_pred = 0.0, worst = 0.0, final_disp = 0.0;
  const int64_t t0 = rig.t_us;
  rig.run_until(t0 + 8'000'000, [&](const Rig& r) {
    const double t = (r.t_us - t0) * 1e-6;
    while (t_pred < t - 1e-12) {
      const double h = 1e-4;
      const auto k1 = f(pred), k2 = f(pred + h / 2 * k1), k3 = f(pred + h / 2 * k2), k4 = f(pred + h * k3);
      pred += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t_pred += h;
    }
    worst = std::max(worst, std::abs(r.body.p.x() - pred[0]));
    final_disp = pred[0] - x0;
  });
  // The model ignores the attitude loop (about 0.1 s of lag at 20 rad/s) and the motor lags: allow
  // 2 mm plus 1 % of the displacement.
  EXPECT_GT(final_disp, 0.2);
  EXPECT_LT(worst, 0.002 + 0.01 * final_disp) << "final displacement " << final_disp;
  // The virtual mass reported is the model's x_v, too.
  EXPECT_NEAR(rig.last.state.p_v_W.x(), pred[2], 0.002 + 0.01 * final_disp);
}

TEST(ClosedLoop, ModeSwitchesAreBumpless) {
  Rig rig(make_config(ParamValues{}));
  arm_and_hover(rig);
  const auto before = rig.cmd;
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover), CommandResult::kAccepted);
  rig.run_until(rig.t_us + Rig::kImuDt);
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(rig.cmd[i], before[i], 20) << "rotor " << i;
  EXPECT_NEAR((rig.last.state.p_v_W - rig.body.p).norm(), 0.0, 2e-3);
  ASSERT_EQ(rig.command(true, Mode::kHold, kHover), CommandResult::kAccepted);
  rig.run_until(rig.t_us + Rig::kImuDt);
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(rig.cmd[i], before[i], 20) << "rotor " << i;
}

TEST(ClosedLoop, LandsAndDisarmsOnTheGround) {
  Rig rig(make_config(ParamValues{}));
  arm_and_hover(rig);
  ASSERT_EQ(rig.command(true, Mode::kLand, kHover), CommandResult::kAccepted);
  rig.floor = true;
  int64_t t_down = -1;
  rig.run_until(rig.t_us + 20'000'000, [&](const Rig& r) {
    if (t_down < 0 && r.body.p.z() > -0.01) t_down = r.t_us;
  });
  ASSERT_GT(t_down, 0);
  EXPECT_EQ(rig.ctl.mode(), Mode::kIdle);
  EXPECT_EQ(rig.cmd, (std::array<int16_t, 4>{0, 0, 0, 0}));
}

namespace {

// A wall at x = x_w in the rig: spring-damper on penetration, pushing toward −x (felt by the IMU).
void add_wall(Rig& rig, double x_w) {
  rig.f_ext = [&rig, x_w](int64_t) -> Vec3 {
    const double d = rig.body.p.x() - x_w;
    if (d <= 0) return Vec3::Zero();
    return Vec3(-std::max(0.0, 500.0 * d + 20.0 * rig.body.v.x()), 0, 0);
  };
}

}  // namespace

TEST(ClosedLoop, WallContactForceIsKprOverKpvTimesFv) {
  // K_p^r/K_p^v = 2 on x: a steady push of f_v = 0.4 N holds 0.8 N on the wall.
  const ControllerConfig cfg = config_with({{ParamId::vm_x_stiffness, 7.2}});
  Rig rig(cfg);
  arm_and_hover(rig);
  add_wall(rig, 0.3);
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover, Vec3(0.4, 0, 0)), CommandResult::kAccepted);
  rig.run_until(rig.t_us + 40'000'000);
  const double expected = cfg.imp[0].kp_N_m / cfg.vm[0].stiffness_N_m * 0.4;
  EXPECT_NEAR(-rig.f_ext(rig.t_us).x(), expected, 0.01 * expected);
  EXPECT_NEAR(-rig.last.state.f_ext_hat_W.x(), expected, 0.02 * expected);  // the observer agrees
}

TEST(ClosedLoop, ForceLimitKeepsTheContactForceUnderTheBound) {
  const ControllerConfig cfg = config_with({{ParamId::vm_x_stiffness, 7.2}, {ParamId::fl_max_force, 0.5}});
  Rig rig(cfg);
  arm_and_hover(rig);
  add_wall(rig, 0.3);
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover, Vec3(0.4, 0, 0)), CommandResult::kAccepted);
  rig.run_until(rig.t_us + 40'000'000);
  const double force = -rig.f_ext(rig.t_us).x();
  EXPECT_GT(force, 0.45);  // in contact, pushing
  EXPECT_LT(force, 0.5 * 1.01);
  EXPECT_LT(rig.last.state.f_ext_hat_W.norm(), 0.5 * 1.02);
  EXPECT_TRUE(rig.last.state.force_limit_active);
  EXPECT_NEAR(rig.last.state.f_v_applied_W.x(), 0.25, 0.01);  // (K_p^v/K_p^r)·F_max
}
