// Failsafe table with an injected clock (the IMU timestamps of rig.hpp; the body sits on a stand):
// each reason triggers its action at the first sample past its bound, never before, and clears
// exactly fs.clear_time after its condition went false; failsafe modes are sticky; commands from a
// foreign node are rejected and counted; NaN in any input never reaches an ESC command.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "rig.hpp"

using namespace hil::control;
using hil::control::test::Rig;

namespace {

ControllerConfig fs_config() {
  ParamValues v;
  v.set(ParamId::land_detect_time, 10.0);  // on the stand the land detector would disarm: keep LAND visible
  return make_config(v);
}

const Vec3 kRef(0, 0, -1);

void arm(Rig& rig) {
  rig.run_until(2'500'000);
  ASSERT_TRUE(rig.ctl.healthy());
  ASSERT_EQ(rig.command(true, Mode::kHold, kRef), CommandResult::kAccepted);
}

uint32_t bit(FailsafeReason r) {
  return 1u << static_cast<unsigned>(r);
}

struct Row {
  const char* name;
  FailsafeReason reason;
  FailsafeAction action;
  Mode mode_after;
  std::function<void(Rig&, bool on)> feed;  // switch the provoking condition off (false) / on (true)
  int64_t t_off_us, t_on_us;
  int64_t expect_trigger_us, expect_clear_us;
};

}  // namespace

TEST(Failsafe, EachReasonTriggersWithinItsBoundAndClearsAsSpecified) {
  const ControllerConfig cfg = fs_config();
  ASSERT_EQ(cfg.fs.mocap_timeout_us, 100'000);
  ASSERT_EQ(cfg.fs.esc_timeout_us, 250'000);
  ASSERT_EQ(cfg.fs.node_status_timeout_us, 3'000'000);
  ASSERT_EQ(cfg.fs.imu_timeout_us, 50'000);
  ASSERT_EQ(cfg.fs.clear_us, 1'000'000);
  const Row rows[] = {
      // mocap off at 4.0 s: last capture 3.990 ⇒ first sample with age > 100 ms is 4.092.
      // back at 6.0 s: that capture arrives at 6.010 (10 ms latency) ⇒ false from 6.010, clear 7.010.
      {"mocap silence", FailsafeReason::kMocapSilence, FailsafeAction::kLand, Mode::kLand,
       [](Rig& r, bool on) { r.mocap_on = on; }, 4'000'000, 6'000'000, 4'092'000, 7'010'000},
      // ESC 2 Status off at 4.0 s. The last one was sent just before the 3.950 sample, so it is
      // stamped 3.948 (the newest IMU time before it) ⇒ silent > 250 ms first at 4.200.
      // Back at 6.0 (stamped 5.998) ⇒ false at the 6.0 sample ⇒ clear 7.0.
      {"ESC offline", FailsafeReason::kEscOffline, FailsafeAction::kLand, Mode::kLand,
       [](Rig& r, bool on) { r.esc_status_on[2] = on; }, 4'000'000, 6'000'000, 4'200'000, 7'000'000},
      // IMU node's NodeStatus off at 4.0 s: last stamped 2.998 ⇒ silent > 3 s first at 6.000;
      // back at 8.0 ⇒ clear 9.0.
      {"NodeStatus missing", FailsafeReason::kNodeStatusMissing, FailsafeAction::kHold, Mode::kHold,
       [](Rig& r, bool on) { r.node_on[1] = on; }, 4'000'000, 8'000'000, 6'000'000, 9'000'000},
      // The pose captured at 4.0 s carries a NaN; it arrives at 4.010 ⇒ trigger 4.010; no more NaN
      // from the next sample (4.012) ⇒ clear 5.012.
      {"non-finite input", FailsafeReason::kNonFinite, FailsafeAction::kLand, Mode::kLand,
       [](Rig& r, bool on) {
         if (on) return;
         r.mocap_tamper = [](MocapPose& p) {
           if (p.t_capture_us == 4'000'000) p.p_WB_W_m.y() = std::numeric_limits<double>::quiet_NaN();
         };
       },
       4'000'000, 4'100'000, 4'010'000, 5'012'000},
      // No IMU samples in (4.0, 4.06]: the next one at 4.062 shows a 62 ms gap > 50 ms ⇒ disarm; the
      // condition is false from 4.064 ⇒ clear 5.064.
      {"IMU silence", FailsafeReason::kImuSilence, FailsafeAction::kDisarm, Mode::kIdle,
       [](Rig& r, bool on) {
         if (!on) r.imu_drop = [](int64_t t) { return t > 4'000'000 && t <= 4'060'000; };
       },
       4'000'000, 4'100'000, 4'062'000, 5'064'000},
      // The IMU repeats its 4.000 s sample from then on: every later sample equals the previous one,
      // so the run of identical samples starts at 4.000 and reaches fs.imu_stuck_time (0.1 s) at the
      // 4.100 sample ⇒ disarm. Fresh samples again from 4.200 ⇒ false at 4.200, clear 5.200.
      {"IMU stuck", FailsafeReason::kImuStuck, FailsafeAction::kDisarm, Mode::kIdle,
       [](Rig& r, bool on) {
         if (on) {
           r.imu_tamper = nullptr;
           return;
         }
         r.imu_tamper = [frozen = ImuSample{}, have = false](ImuSample& s) mutable {
           if (!have) frozen = s, have = true;
           s.gyro_B_rad_s = frozen.gyro_B_rad_s;
           s.accel_B_m_s2 = frozen.accel_B_m_s2;
         };
       },
       4'000'000, 4'200'000, 4'100'000, 5'200'000},
      // Every pose captured from 4.000 s on equals that one: the run reaches fs.mocap_stuck_time
      // (0.1 s) with the pose captured at 4.100, which arrives at 4.110 ⇒ land (and, the frozen poses
      // no longer counting, mocap silence follows at 4.192). Fresh poses captured from 5.000 arrive
      // from 5.010 ⇒ false at 5.010, clear 6.010.
      {"mocap stuck", FailsafeReason::kMocapStuck, FailsafeAction::kLand, Mode::kLand,
       [](Rig& r, bool on) {
         if (on) {
           r.mocap_tamper = nullptr;
           return;
         }
         r.mocap_tamper = [frozen = MocapPose{}, have = false](MocapPose& p) mutable {
           if (!have) frozen = p, have = true;
           p.p_WB_W_m = frozen.p_WB_W_m;
           p.q_WB = frozen.q_WB;
         };
       },
       4'000'000, 5'000'000, 4'110'000, 6'010'000},
      // ESC 1 reports 0 rpm from its 4.000 s Status on (stamped 3.998, the newest IMU time before
      // it) while commanded; its 4.050 Status says the same: fs.rotor_lost_time (0.1 s) is
      // reached at the 4.098 sample ⇒ disarm. Disarmed, no rotor is judged: false from the next
      // sample, 4.100 ⇒ clear 5.100.
      {"rotor lost", FailsafeReason::kRotorLost, FailsafeAction::kDisarm, Mode::kIdle,
       [](Rig& r, bool on) { r.esc_rpm[1] = on ? 5000 : 0; }, 4'000'000, 4'300'000, 4'098'000, 5'100'000},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.name);
    Rig rig(cfg);
    arm(rig);
    rig.run_until(row.t_off_us - Rig::kImuDt);
    row.feed(rig, false);
    int64_t t_trigger = -1, t_clear = -1;
    bool rejected_while_active = false, mode_ok = true;
    const int64_t t_end = row.expect_clear_us + 500'000;
    rig.run_until(t_end, [&](const Rig& r) {
      const bool active = (r.last.state.active_reasons & bit(row.reason)) != 0;
      if (t_trigger < 0 && active) {
        t_trigger = r.t_us;
        mode_ok = r.ctl.mode() == row.mode_after && r.last.state.failsafe_action == row.action;
      }
      if (t_trigger >= 0 && t_clear < 0 && !active) t_clear = r.t_us;
      if (t_trigger >= 0) mode_ok = mode_ok && r.ctl.mode() == row.mode_after;  // sticky
      if (r.t_us == row.t_on_us - Rig::kImuDt) row.feed(const_cast<Rig&>(r), true);
      if (active && r.t_us == t_trigger + 20'000 && row.action != FailsafeAction::kDisarm)
        rejected_while_active =
            const_cast<Rig&>(r).command(true, Mode::kInteraction, kRef) == CommandResult::kFailsafeActive;
    });
    EXPECT_EQ(t_trigger, row.expect_trigger_us);
    EXPECT_EQ(t_clear, row.expect_clear_us);
    EXPECT_TRUE(mode_ok) << "mode " << mode_name(rig.ctl.mode());
    if (row.action != FailsafeAction::kDisarm) {
      EXPECT_TRUE(rejected_while_active);
      EXPECT_GE(rig.ctl.count(Counter::kCmdFailsafeActive), 1u);
    }
    // After clearing, the ground station takes over again.
    EXPECT_EQ(rig.command(true, Mode::kHold, kRef), CommandResult::kAccepted);
    EXPECT_EQ(rig.ctl.mode(), Mode::kHold);
  }
}

TEST(Failsafe, ActionsEscalateAndNeverRelax) {
  Rig rig(fs_config());
  arm(rig);
  rig.node_on[2] = false;  // mocap node's NodeStatus ⇒ hold (after 3 s)
  rig.run_until(6'500'000);
  EXPECT_EQ(rig.ctl.mode(), Mode::kHold);
  EXPECT_EQ(rig.last.state.failsafe_action, FailsafeAction::kHold);
  rig.mocap_on = false;  // ⇒ land
  rig.run_until(7'000'000);
  EXPECT_EQ(rig.ctl.mode(), Mode::kLand);
  EXPECT_EQ(rig.last.state.failsafe_reason, FailsafeReason::kMocapSilence);
  rig.mocap_on = true;
  rig.node_on[2] = true;
  rig.run_until(10'000'000);
  EXPECT_EQ(rig.last.state.active_reasons, 0u);
  EXPECT_EQ(rig.ctl.mode(), Mode::kLand);  // not back to hold by itself
  rig.imu_drop = [](int64_t t) { return t > 10'000'000 && t <= 10'100'000; };
  rig.run_until(10'200'000);
  EXPECT_EQ(rig.ctl.mode(), Mode::kIdle);
  EXPECT_EQ(rig.cmd, (std::array<int16_t, 4>{0, 0, 0, 0}));
}

TEST(Failsafe, WatchdogDisarmsASilentImu) {
  Rig rig(fs_config());
  arm(rig);
  const int64_t last = rig.t_us;
  EXPECT_EQ(rig.ctl.check_imu_silence(last + 50'000), nullptr);  // exactly at the bound: not yet
  const ControlOutput* out = rig.ctl.check_imu_silence(last + 50'001);
  ASSERT_NE(out, nullptr);
  EXPECT_FALSE(out->state.armed);
  EXPECT_EQ(out->esc_cmd, (std::array<int16_t, 4>{0, 0, 0, 0}));
  EXPECT_EQ(out->state.failsafe_reason, FailsafeReason::kImuSilence);
}

TEST(Failsafe, ArmingOnlyFromTheGroundStationAndOnlyWhenHealthy) {
  Rig rig(fs_config());
  rig.run_until(500'000);
  EXPECT_FALSE(rig.ctl.healthy());
  EXPECT_EQ(rig.command(true, Mode::kHold, kRef), CommandResult::kArmUnhealthy);
  EXPECT_EQ(rig.ctl.count(Counter::kCmdArmUnhealthy), 1u);
  rig.run_until(2'500'000);
  ASSERT_TRUE(rig.ctl.healthy());
  EXPECT_EQ(rig.command(true, Mode::kHold, kRef, Vec3::Zero(), 41), CommandResult::kForeignSource);
  EXPECT_FALSE(rig.ctl.armed());
  EXPECT_EQ(rig.command(true, Mode::kHold, kRef), CommandResult::kAccepted);
  EXPECT_TRUE(rig.ctl.armed());
  // A foreign node can neither disarm nor change mode or force.
  EXPECT_EQ(rig.command(false, Mode::kHold, kRef, Vec3::Zero(), 99), CommandResult::kForeignSource);
  EXPECT_EQ(rig.command(true, Mode::kInteraction, kRef, Vec3(3, 0, 0), 10), CommandResult::kForeignSource);
  rig.run_until(3'000'000);
  EXPECT_TRUE(rig.ctl.armed());
  EXPECT_EQ(rig.ctl.mode(), Mode::kHold);
  EXPECT_EQ(rig.ctl.count(Counter::kCmdForeignSource), 3u);
  // Bad mode values are rejected with their own counter.
  InteractionCommand bad;
  bad.source_node_id = 40;
  bad.arm = true;
  bad.mode = static_cast<Mode>(9);
  EXPECT_EQ(rig.ctl.on_command(bad), CommandResult::kBadMode);
  EXPECT_EQ(rig.ctl.count(Counter::kCmdBadMode), 1u);
  // The ground station's disarm is always obeyed; disarmed means zeros.
  EXPECT_EQ(rig.command(false, Mode::kHold, kRef), CommandResult::kAccepted);
  rig.run_until(3'010'000);
  EXPECT_EQ(rig.cmd, (std::array<int16_t, 4>{0, 0, 0, 0}));
}

TEST(Failsafe, DisarmedOutputsZerosAndOneOutputPerImuSample) {
  Rig rig(fs_config());
  rig.run_until(1'000'000, [](const Rig& r) { EXPECT_EQ(r.cmd, (std::array<int16_t, 4>{0, 0, 0, 0})); });
  EXPECT_EQ(rig.outputs, 500);
}

TEST(Failsafe, NanInAnyInputNeverReachesAnEscCommand) {
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()};
  // Every field of every input, one at a time.
  // (name, is an IMU field, inject)
  std::vector<std::tuple<std::string, bool, std::function<void(Rig&, double)>>> injections;
  for (int i = 0; i < 3; ++i) {
    injections.push_back({"gyro " + std::to_string(i), true, [i](Rig& r, double x) {
                            r.imu_tamper = [i, x](ImuSample& s) { s.gyro_B_rad_s[i] = x; };
                          }});
    injections.push_back({"accel " + std::to_string(i), true, [i](Rig& r, double x) {
                            r.imu_tamper = [i, x](ImuSample& s) { s.accel_B_m_s2[i] = x; };
                          }});
    injections.push_back({"mocap p " + std::to_string(i), false, [i](Rig& r, double x) {
                            MocapPose p{r.t_us, r.body.p, r.body.q};
                            p.p_WB_W_m[i] = x;
                            r.ctl.on_mocap(p);
                          }});
    injections.push_back({"f_v " + std::to_string(i), false, [i](Rig& r, double x) {
                            Vec3 f = Vec3::Zero();
                            f[i] = x;
                            r.command(true, Mode::kInteraction, kRef, f);
                          }});
    injections.push_back({"p_ref " + std::to_string(i), false, [i](Rig& r, double x) {
                            Vec3 p = kRef;
                            p[i] = x;
                            r.command(true, Mode::kInteraction, p);
                          }});
  }
  for (int i = 0; i < 4; ++i)
    injections.push_back({"mocap q " + std::to_string(i), false, [i](Rig& r, double x) {
                            MocapPose p{r.t_us, r.body.p, r.body.q};
                            p.q_WB.coeffs()[i] = x;
                            r.ctl.on_mocap(p);
                          }});
  injections.push_back({"yaw", false, [](Rig& r, double x) {
                          r.command(true, Mode::kInteraction, kRef, Vec3::Zero(), 40, x);
                        }});
  injections.push_back({"esc voltage", false, [](Rig& r, double x) {
                          r.ctl.on_esc_status(EscStatus{1, 0, static_cast<float>(x), 1.0f, 300.0f, 0});
                        }});
  injections.push_back({"esc current", false, [](Rig& r, double x) {
                          r.ctl.on_esc_status(EscStatus{1, 0, 16.0f, static_cast<float>(x), 300.0f, 0});
                        }});
  injections.push_back({"esc temperature", false, [](Rig& r, double x) {
                          r.ctl.on_esc_status(EscStatus{1, 0, 16.0f, 1.0f, static_cast<float>(x), 0});
                        }});
  for (const auto& [name, is_imu, inject] : injections) {
    for (double bad : bad_values) {
      SCOPED_TRACE(name + (std::isnan(bad) ? " = NaN" : " = Inf"));
      Rig rig(fs_config());
      arm(rig);
      rig.run_until(3'000'000);
      const auto before = rig.cmd;
      uint64_t rejections_before = 0;
      for (auto c : rig.ctl.counters()) rejections_before += c;
      inject(rig, bad);
      rig.run_until(3'002'000);  // one sample
      rig.imu_tamper = nullptr;
      uint64_t rejections_after = 0;
      for (auto c : rig.ctl.counters()) rejections_after += c;
      EXPECT_GT(rejections_after, rejections_before);
      // A bad IMU sample: the last finite command is repeated. Other inputs are dropped; the
      // next command is computed (in land mode) from finite data only.
      if (is_imu) {
        EXPECT_EQ(rig.cmd, before);
      }
      rig.run_until(3'200'000, [](const Rig& r) {
        for (auto c : r.cmd) {
          EXPECT_GE(c, 0);
          EXPECT_LE(c, 8191);
        }
        const auto& s = r.last.state;
        EXPECT_TRUE(all_finite(s.p_v_W) && all_finite(s.v_v_W) && all_finite(s.f_ext_hat_W));
      });
      EXPECT_TRUE(rig.last.state.active_reasons & bit(FailsafeReason::kNonFinite));
      EXPECT_TRUE(rig.ctl.mode() == Mode::kLand);
    }
  }
}
