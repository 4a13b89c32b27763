// Motors and ESCs: command map, first-order response with asymmetric time constants, command latency
// quantisation, the command timeout, rejections and their counters, the Status model.
#include <gtest/gtest.h>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

constexpr double kOmegaMax = 838.0;

TEST(PlantMotors, StepUpFollowsTauUp) {
  World w = test::quiet_world();
  Plant p(w);
  ASSERT_EQ(p.set_esc_command(2, 4000, 0), CommandStatus::kAccepted);
  const double target = kOmegaMax * 4000.0 / 8191.0;
  for (int k = 1; k <= 100; ++k) {
    p.step();
    const double t = k * 1e-3;
    EXPECT_NEAR(p.truth().rotor_speed_rad_s[2], target * (1.0 - std::exp(-t / 0.0125)), 1e-9) << k;
    EXPECT_EQ(p.truth().rotor_speed_rad_s[0], 0.0);
  }
  EXPECT_DOUBLE_EQ(p.truth().rotor_target_rad_s[2], target);
}

TEST(PlantMotors, StepDownFollowsTauDown) {
  World w = test::quiet_world();
  w.initial.rotor_speed_rad_s = {700.0, 700.0, 700.0, 700.0};
  Plant p(w);
  p.set_esc_commands({2000, 2000, 2000, 0}, 0);
  const double lo = kOmegaMax * 2000.0 / 8191.0;
  for (int k = 1; k <= 100; ++k) {
    p.step();
    const double t = k * 1e-3;
    EXPECT_NEAR(p.truth().rotor_speed_rad_s[0], lo + (700.0 - lo) * std::exp(-t / 0.025), 1e-9);
    EXPECT_NEAR(p.truth().rotor_speed_rad_s[3], 700.0 * std::exp(-t / 0.025), 1e-9);
  }
}

TEST(PlantMotors, CommandMapAndNonPositiveStops) {
  World w = test::quiet_world();
  Plant p(w);
  p.set_esc_commands({8191, 1, 0, -100}, 0);
  p.step();
  EXPECT_DOUBLE_EQ(p.truth().rotor_target_rad_s[0], kOmegaMax);
  EXPECT_DOUBLE_EQ(p.truth().rotor_target_rad_s[1], kOmegaMax / 8191.0);
  EXPECT_EQ(p.truth().rotor_target_rad_s[2], 0.0);
  EXPECT_EQ(p.truth().rotor_target_rad_s[3], 0.0);
}

// A command effective inside (t, t + h) acts from the next step start.
TEST(PlantMotors, EffectiveTimeIsQuantisedUpToTheStep) {
  World w = test::quiet_world();
  Plant p(w);
  p.set_esc_command(0, 5000, 1500);
  p.step();  // [0, 1 ms]
  p.step();  // [1, 2 ms]: 1500 µs not yet due at 1000 µs
  EXPECT_EQ(p.truth().rotor_speed_rad_s[0], 0.0);
  p.step();  // [2, 3 ms]: latched at 2000 µs
  const double target = kOmegaMax * 5000.0 / 8191.0;
  EXPECT_NEAR(p.truth().rotor_speed_rad_s[0], target * (1.0 - std::exp(-1e-3 / 0.0125)), 1e-9);
}

TEST(PlantEsc, TimeoutStopsMotorsWhichDecayWithTauDown) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.esc.timeout_us = 200000;
  const double omega = kOmegaMax * 6000.0 / 8191.0;
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  Plant p(w);
  const int64_t last_us = 500000;
  while (p.time_us() < 1500000) {
    if (p.time_us() <= last_us && p.time_us() % 2000 == 0)
      p.set_esc_commands({6000, 6000, 6000, 6000}, p.time_us());
    p.step();
    const int64_t t = p.time_us();
    // The rule: at a step start t0 with t0 − t_last > timeout the target drops to zero.
    const int64_t t_off = last_us + 200000 + 1000;
    const double expected = t <= t_off ? omega : omega * std::exp(-(t - t_off) * 1e-6 / 0.025);
    ASSERT_NEAR(p.truth().rotor_speed_rad_s[1], expected, 1e-9 * omega) << t;
  }
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.counters().esc_timeouts[i], 1u);
  EXPECT_LT(p.truth().rotor_speed_rad_s[0], 1e-10);
}

TEST(PlantEsc, NoCommandAtAllTimesOutFromTimeZero) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.esc.timeout_us = 50000;
  w.initial.rotor_speed_rad_s = {400.0, 400.0, 400.0, 400.0};
  Plant p(w);
  test::run_steps(p, 51);
  EXPECT_EQ(p.truth().rotor_target_rad_s[0], 400.0);  // the 51st step started at 50 ms: not yet > timeout
  test::run_steps(p, 1);
  EXPECT_EQ(p.truth().rotor_target_rad_s[0], 0.0);
  EXPECT_EQ(p.counters().esc_timeouts[3], 1u);
}

TEST(PlantEsc, RejectionsAreCountedByReason) {
  World w = test::quiet_world();
  Plant p(w);
  EXPECT_EQ(p.set_esc_command(4, 100, 0), CommandStatus::kBadIndex);
  EXPECT_EQ(p.set_esc_command(-1, 100, 0), CommandStatus::kBadIndex);
  EXPECT_EQ(p.set_esc_command(1, 8192, 0), CommandStatus::kOutOfRange);
  EXPECT_EQ(p.set_esc_command(1, -8193, 0), CommandStatus::kOutOfRange);
  EXPECT_EQ(p.set_esc_command(0, 100, 5000), CommandStatus::kAccepted);
  EXPECT_EQ(p.set_esc_command(0, 100, 4000), CommandStatus::kOutOfOrder);
  for (int k = 1; k < kEscQueueDepth; ++k)
    EXPECT_EQ(p.set_esc_command(0, 100, 5000 + k), CommandStatus::kAccepted);
  EXPECT_EQ(p.set_esc_command(0, 100, 9999), CommandStatus::kQueueFull);
  const PlantCounters& c = p.counters();
  EXPECT_EQ(c.esc_rejected_bad_index, 2u);
  EXPECT_EQ(c.esc_rejected_out_of_range, 2u);
  EXPECT_EQ(c.esc_rejected_out_of_order, 1u);
  EXPECT_EQ(c.esc_rejected_queue_full, 1u);
  EXPECT_EQ(c.esc_commands_accepted, static_cast<uint64_t>(kEscQueueDepth));
  test::run_steps(p, 50);  // to the next Status at 50 ms
  ASSERT_TRUE(p.samples().esc_status_due[1]);
  EXPECT_EQ(p.samples().esc_status[1].error_count, 2u);  // its two out-of-range commands
  // ESC 0 restarted (its target went from 0 to > 0), which resets its count.
  EXPECT_EQ(p.samples().esc_status[0].error_count, 0u);
}

// Status: rpm from ω, the battery's terminal voltage V = V_oc − R·P/V, the current P_e/V, the
// temperature's first-order approach to T_amb + R_th (P_e − P_mech), at 20 Hz.
TEST(PlantEsc, StatusModelMatchesClosedForms) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.esc.timeout_us = 0;
  w.esc.thermal_time_constant_s = 2.0;
  const double omega = 650.0;
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  Plant p(w);
  const double km = 0.016 * 8.54858e-6;
  const double p_mech = km * omega * omega * omega;
  const double p_e = p_mech / 0.75 + 0.5;
  int seen = 0;
  while (p.time_us() < 3000000) {
    p.step();
    const int64_t t = p.time_us();
    ASSERT_EQ(p.samples().esc_status_due[2], t % 50000 == 0) << t;
    if (!p.samples().esc_status_due[2]) continue;
    ++seen;
    const EscStatusSample& s = p.samples().esc_status[2];
    const double soc = 1.0 - p.truth().battery_current_A * (t * 1e-6) / (3600.0 * 6.25);
    const double v_oc = 10.5 + 2.1 * soc;
    const double v = 0.5 * (v_oc + std::sqrt(v_oc * v_oc - 4.0 * 0.03 * 4.0 * p_e));
    EXPECT_NEAR(s.voltage_V, v, 1e-4);
    EXPECT_NEAR(s.current_A, p_e / v, 1e-4);
    EXPECT_EQ(s.rpm, std::lround(omega * 60.0 / (2.0 * std::numbers::pi)));
    const double t_eq = 298.15 + 1.0 * (p_e - p_mech);
    EXPECT_NEAR(s.temperature_K, t_eq + (298.15 - t_eq) * std::exp(-t * 1e-6 / 2.0), 1e-3);
    EXPECT_EQ(s.esc_index, 2);
  }
  EXPECT_EQ(seen, 60);
}

}  // namespace
}  // namespace hil::plant
