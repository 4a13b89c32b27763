// VehicleController::retune: parameters that are safe in flight change while the vehicle flies,
// with the state kept. Checked on the rigid-body rig against the closed form of the steady contact
// force, (K_p^r/K_p^v)|f_v| (eq. 20 in steady state), before and after the change; and the parameter
// table's attribute and fingerprint.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "rig.hpp"

using namespace hil::control;
using hil::control::test::Rig;

namespace {

const Vec3 kHover(0, 0, -1);

void arm_and_hover(Rig& rig) {
  rig.run_until(2'500'000);
  ASSERT_TRUE(rig.ctl.healthy());
  ASSERT_EQ(rig.command(true, Mode::kHold, kHover), CommandResult::kAccepted);
  rig.frozen = false;
  rig.run_until(6'000'000);
  ASSERT_EQ(rig.ctl.mode(), Mode::kHold);
}

void add_wall(Rig& rig, double x_w) {
  rig.f_ext = [&rig, x_w](int64_t) -> Vec3 {
    const double d = rig.body.p.x() - x_w;
    if (d <= 0) return Vec3::Zero();
    return Vec3(-std::max(0.0, 500.0 * d + 20.0 * rig.body.v.x()), 0, 0);
  };
}

}  // namespace

TEST(Retune, InFlightStiffnessChangeMovesTheWallForceToTheNewClosedForm) {
  ParamValues values;
  values.set(ParamId::vm_x_stiffness, 7.2);
  Rig rig(make_config(values));
  arm_and_hover(rig);
  add_wall(rig, 0.3);
  const double f_v = 0.4;
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover, Vec3(f_v, 0, 0)), CommandResult::kAccepted);
  rig.run_until(rig.t_us + 40'000'000);
  const double kpr = values.get(ParamId::imp_x_kp);
  EXPECT_NEAR(-rig.f_ext(rig.t_us).x(), kpr / 7.2 * f_v, 0.01 * kpr / 7.2 * f_v);

  // In flight: K_p^v of x from 7.2 to 28.8 N/m (the ratio K_p^r/K_p^v from 2 to 0.5).
  values.set(ParamId::vm_x_stiffness, 28.8);
  const EstimatorState est = rig.ctl.estimate();
  ASSERT_TRUE(rig.ctl.retune(make_config(values)));
  EXPECT_EQ(rig.ctl.config().vm[0].stiffness_N_m, 28.8);
  EXPECT_EQ(rig.ctl.mode(), Mode::kInteraction);  // nothing else moved
  EXPECT_TRUE(rig.ctl.armed());
  EXPECT_EQ(rig.ctl.estimate().p_WB_W, est.p_WB_W);
  bool stayed = true;
  rig.run_until(rig.t_us + 40'000'000, [&](const Rig& r) {
    stayed =
        stayed && r.ctl.mode() == Mode::kInteraction && r.last.state.failsafe_reason == FailsafeReason::kNone;
  });
  EXPECT_TRUE(stayed);
  const double expected = kpr / 28.8 * f_v;
  EXPECT_NEAR(-rig.f_ext(rig.t_us).x(), expected, 0.01 * expected);
  EXPECT_NEAR(-rig.last.state.f_ext_hat_W.x(), expected, 0.05 * expected + 0.005);
}

TEST(Retune, KeepsTheVirtualMassStateAndRefusesGainsTheForceBoundCannotUse) {
  ParamValues values;
  Rig rig(make_config(values));
  arm_and_hover(rig);
  ASSERT_EQ(rig.command(true, Mode::kInteraction, kHover, Vec3(0.2, 0, 0)), CommandResult::kAccepted);
  rig.run_until(rig.t_us + 1'000'000);
  // The next step of a retuned controller starts from the same virtual-mass state as one that was
  // not retuned: with gains changed by a factor of 1 (the same config), both step identically.
  VehicleController twin = rig.ctl;
  ASSERT_TRUE(twin.retune(rig.ctl.config()));
  ImuSample s;
  s.t_us = rig.t_us + Rig::kImuDt;
  s.accel_B_m_s2 = Vec3(0, 0, -Rig::kG);
  const ControlOutput a = rig.ctl.step(s);
  const ControlOutput b = twin.step(s);
  EXPECT_EQ(a.esc_cmd, b.esc_cmd);
  EXPECT_EQ(a.state.p_v_W, b.state.p_v_W);

  // With an operator's contact-force bound in force, K_p^r = 0 on an axis would leave the limit
  // unable to work: refused, nothing changed.
  InteractionCommand c;
  c.source_node_id = 40;
  c.arm = true;
  c.mode = Mode::kInteraction;
  c.p_ref_W_m = kHover;
  c.f_v_W_N = Vec3(0.2, 0, 0);
  c.contact_force_limit_N = 1.0;
  ASSERT_EQ(rig.ctl.on_command(c), CommandResult::kAccepted);
  ParamValues zero = values;
  zero.set(ParamId::imp_y_kp, 0.0);
  EXPECT_FALSE(rig.ctl.retune(make_config(zero)));
  EXPECT_EQ(rig.ctl.config().imp[1].kp_N_m, values.get(ParamId::imp_y_kp));
  // Without the bound the same gains are taken.
  c.contact_force_limit_N = 0.0;
  ASSERT_EQ(rig.ctl.on_command(c), CommandResult::kAccepted);
  EXPECT_TRUE(rig.ctl.retune(make_config(zero)));
  EXPECT_EQ(rig.ctl.config().imp[1].kp_N_m, 0.0);
}

TEST(Retune, SafeInFlightAttributeAndFingerprint) {
  // The interaction gains and limits may change in flight; the vehicle model, estimator, attitude
  // loop, failsafe bounds and node IDs may not.
  std::set<std::string_view> safe;
  for (const ParamSpec& s : param_table())
    if (s.safe_in_flight) safe.insert(s.key);
  for (const char* k : {"vm.x.stiffness", "vm.z.damping_abs", "vm.y.mass", "vm.f_v_max", "imp.x.kp",
                        "imp.z.kd", "fl.max_force", "hold.max_speed", "land.speed"})
    EXPECT_TRUE(safe.count(k)) << k;
  for (const char* k : {"vehicle.mass", "rotor.k_f", "est.att_gain", "att.zeta", "fs.imu_timeout",
                        "nodes.imu", "vm.coupling", "thrust.tilt_max", "nodes.require_node_status"})
    EXPECT_FALSE(safe.count(k)) << k;
  EXPECT_EQ(safe.size(), 27U);
  // The fingerprint is a function of the table: stable, and not that of an empty table.
  EXPECT_EQ(params_fingerprint(), params_fingerprint());
  EXPECT_NE(params_fingerprint(), 0xcbf29ce484222325ULL);
  EXPECT_EQ(spec(ParamId::nodes_require_status).kind, ParamKind::kBool);
}
