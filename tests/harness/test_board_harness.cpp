// The harness's side of the board in the loop, without a controller process: the controller choice
// (spawn / external[=N]) and the scenario rules for an external controller, which expectations a
// bus log can judge, and hil judge's time base on a log whose frames carry wall-clock stamps (as
// candump -l writes them on the vehicle) while the messages carry the IMU's time.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "evaluate.hpp"
#include "hil/bus/candump.hpp"
#include "hil/dronecan/node.hpp"
#include "judge.hpp"
#include "scenario.hpp"

using namespace hil::harness;
namespace dc = hil::dronecan;

namespace {

const char* kBase = R"(name: board
duration_s: 10
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor: {rate_hz: 500}
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
)";

std::string error_of(const std::string& text, const ScenarioOverrides& ov = {}) {
  try {
    (void)parse_scenario(text, "s.yaml", ".", ov);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(BoardHarness, ControllerChoice) {
  HarnessOptions h;
  EXPECT_TRUE(parse_controller_choice("external", h));
  EXPECT_TRUE(h.external_controller);
  EXPECT_EQ(h.controller_node, 10);
  EXPECT_TRUE(parse_controller_choice("external=42", h));
  EXPECT_EQ(h.controller_node, 42);
  EXPECT_TRUE(parse_controller_choice("spawn", h));
  EXPECT_FALSE(h.external_controller);
  for (const char* bad : {"", "externa", "external=", "external=0", "external=128", "external=1x", "Spawn"})
    EXPECT_FALSE(parse_controller_choice(bad, h)) << bad;
}

TEST(BoardHarness, ScenarioRulesForAnExternalController) {
  ScenarioOverrides named;
  named.vehicle_bus = "simbus:board";
  named.controller = "external=12";
  const Scenario sc = parse_scenario(kBase, "s.yaml", ".", named);
  EXPECT_TRUE(sc.harness.external_controller);
  EXPECT_EQ(sc.harness.controller_node, 12);
  // The key in the file, with its place in messages.
  const std::string with_key =
      std::string(kBase) + "buses: {vehicle: vcan0}\nharness:\n  controller: external\n";
  EXPECT_TRUE(parse_scenario(with_key, "s.yaml", ".").harness.external_controller);
  EXPECT_NE(error_of(std::string(kBase) + "harness:\n  controller: board\n")
                .find("s.yaml:14:15: harness.controller"),
            std::string::npos)
      << error_of(std::string(kBase) + "harness:\n  controller: board\n");
  // The run's private simbus cannot have a controller on it.
  EXPECT_NE(
      error_of(std::string(kBase) + "harness:\n  controller: external\n").find("needs a named vehicle bus"),
      std::string::npos);
  ScenarioOverrides cli;
  cli.controller = "external";
  EXPECT_NE(
      error_of(kBase, cli).find("s.yaml: --controller: an external controller needs a named vehicle bus"),
      std::string::npos);
  cli.controller = "elsewhere";
  EXPECT_NE(error_of(kBase, cli).find("--controller: 'elsewhere'"), std::string::npos);
  // A process fault of the controller, or an end that needs it stopped, cannot be had.
  const std::string kill = std::string(kBase) + "buses: {vehicle: vcan0}\nharness: {controller: external}\n" +
                           "faults:\n  - {at_s: 2, process: controller, signal: KILL}\n";
  EXPECT_NE(error_of(kill).find("faults: process: controller: the controller is external"), std::string::npos)
      << error_of(kill);
  const std::string end = std::string(kBase) + "buses: {vehicle: vcan0}\nharness: {controller: external, " +
                          "expect_end: controller_stalled}\n";
  EXPECT_NE(error_of(end).find("needs a spawned controller"), std::string::npos) << error_of(end);
}

TEST(BoardHarness, WhichExpectationsABusLogCanJudge) {
  auto exp = [](std::string metric) {
    Expectation e;
    e.metric = std::move(metric);
    return e;
  };
  for (const char* m :
       {"contact_force", "peak_contact_force", "contact_force_error", "force_estimate_error", "ctl_mode",
        "ctl_fext_normal_N", "ft0_fz_N", "ft12_tx_N_m", "hand_fx_N", "esc_cmd3_bus"})
    EXPECT_FALSE(needs_beyond_bus(exp(m)).has_value()) << m;
  for (const char* m : {"max_penetration", "contact_losses", "settling_time", "contact_time",
                        "rest_displacement", "rest_displacement_error", "position_error", "p_z_m",
                        "wall1_fn_N", "esc_cmd0", "ftx_fz_N", "failsafe_delay"})
    EXPECT_TRUE(needs_beyond_bus(exp(m)).has_value()) << m;
  Expectation c;
  c.counter = "bus.frames";
  EXPECT_FALSE(needs_beyond_bus(c).has_value());
  c.counter = "plant.samples_unanswered";
  EXPECT_EQ(needs_beyond_bus(c).value_or(""), "a counter of the processes' reports");
}

TEST(BoardHarness, JudgeTakesTheMessagesClockAndListsWhatItCannotJudge) {
  // A vehicle log: frames stamped with the wall clock (1.7e9 s), messages with the IMU's time, which
  // starts at 100 s. The wall F/T sensor (node 50) reads 1 N until 105 s of IMU time, 2 N after.
  const std::string path = ::testing::TempDir() + "/board-judge-" + std::to_string(::getpid()) + ".log";
  {
    hil::bus::CandumpWriter w(path);
    dc::Publisher<dc::ImuSample> imu(30, dc::ImuSample::kDefaultDtid, dc::kPriorityHigh,
                                     dc::Transport::kClassic);
    dc::Publisher<dc::Wrench> ft(50, dc::Wrench::kDefaultDtid, dc::kPriorityMedium, dc::Transport::kClassic);
    std::array<hil::bus::CanFrame, 8> f{};
    const int64_t wall0 = 1'700'000'000'000'000;
    for (int64_t t = 100'000'000; t <= 110'000'000; t += 10'000) {
      dc::ImuSample s;
      s.timestamp_us = t;
      const auto a = imu.publish(s, f);
      for (std::size_t i = 0; i < a.frames; ++i) {
        f[i].timestamp_us = wall0 + (t - 100'000'000) + 300;  // received 0.3 ms later
        ASSERT_EQ(w.write(f[i], "can0"), hil::bus::Status::kOk);
      }
      dc::Wrench m;
      m.timestamp_us = t;
      m.force_S = {0.0F, 0.0F, t < 105'000'000 ? 1.0F : 2.0F};
      const auto b = ft.publish(m, f);
      for (std::size_t i = 0; i < b.frames; ++i) {
        f[i].timestamp_us = wall0 + (t - 100'000'000) + 500;
        ASSERT_EQ(w.write(f[i], "can0"), hil::bus::Status::kOk);
      }
    }
  }
  const std::string text =
      std::string(kBase) +
      "expect:\n"
      "  - {name: late force, metric: contact_force, window_s: [6, 10], near: 2, tol: 0.001}\n"
      "  - {name: early force, metric: contact_force, window_s: [0, 4], near: 1, tol: 0.001}\n"
      "  - {name: depth, metric: max_penetration, max: 0.001}\n"
      "  - {name: height, metric: p_z_m, max: -0.5}\n"
      "  - {name: state, metric: ctl_mode, max: 3}\n";
  const Scenario sc = parse_scenario(text, "s.yaml", ".");
  const LogJudgement j = judge_bus_log(sc, path, std::nullopt);
  ASSERT_TRUE(j.t0_us);
  EXPECT_EQ(*j.t0_us, 100'000'000);
  EXPECT_EQ(j.frame_offset_us, 1'700'000'000'000'000 - 100'000'000 + 300);
  ASSERT_EQ(j.verdicts.size(), 5U);
  using S = LogVerdict::Status;
  EXPECT_EQ(j.verdicts[0].status, S::kPass) << j.verdicts[0].detail;
  EXPECT_EQ(j.verdicts[1].status, S::kPass) << j.verdicts[1].detail;
  EXPECT_EQ(j.verdicts[2].status, S::kNotJudgeable);
  EXPECT_NE(j.verdicts[2].detail.find("the plant's ground truth"), std::string::npos);
  EXPECT_EQ(j.verdicts[3].status, S::kNotJudgeable);
  EXPECT_EQ(j.verdicts[4].status, S::kFail) << "a bus signal the log does not have fails";
  EXPECT_FALSE(j.pass());
  EXPECT_EQ(j.count(S::kNotJudgeable), 2U);
  // Another t = 0: the windows move, the verdicts with them.
  const LogJudgement k = judge_bus_log(sc, path, 103'000'000);
  EXPECT_EQ(k.verdicts[0].status, S::kPass);  // [109, 113]: 2 N
  EXPECT_EQ(k.verdicts[1].status, S::kFail);  // [103, 107]: 1 N, then 2 N
  std::filesystem::remove(path);
  EXPECT_THROW((void)judge_bus_log(sc, path, std::nullopt), std::runtime_error);
}
