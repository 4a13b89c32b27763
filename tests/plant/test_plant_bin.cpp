// hil-plant through its real interface: the built binary on a private simbus, a scripted controller
// node written here, and a recorder endpoint that writes the candump log.
#include <gtest/gtest.h>

#include <set>

#include "hil/json/json.hpp"
#include "plant_bin_util.hpp"

namespace hil::plant_app::test {
namespace {

using dronecan::ImuSample;
using Cmd = std::array<int32_t, 4>;

constexpr int64_t kExitWaitMs = 60'000;

// A world: hovering at 1 m, rotors at hover speed, default sensors.
struct WorldText {
  int64_t seed = 5;
  double duration_s = 2.0;
  bool noise = true;
  bool ft_sensors = false;
  double esc_timeout_s = 0.2;
  std::string extra;  // appended as is
  std::string text() const {
    std::ostringstream o;
    o << "seed: " << seed << "\nduration_s: " << duration_s << "\n"
      << "initial:\n  p_WB_W_m: [0.0, 0.0, -1.0]\n  rotor_speed_rad_s: hover\n"
      << "esc:\n  timeout_s: " << esc_timeout_s << "\n";
    if (!noise)
      o << "imu:\n  gyro_noise_density: 0\n  accel_noise_density: 0\n"
        << "mocap:\n  position_noise_m: 0\n  attitude_noise_rad: 0\n";
    if (ft_sensors)
      o << "walls:\n  - name: plate\n    point_W_m: [0.55, 0.0, 0.0]\n    normal_W: [-1.0, 0.0, 0.0]\n"
        << "    ft_sensor:\n      rate_hz: 500\n"
        << "hand_ft_sensor:\n  rate_hz: 250\n";
    o << "ground_station:\n  - t_s: 0.25\n    arm: true\n    mode: hold\n  - t_s: 1.0\n    mode: "
         "interaction\n"
      << "    f_v_W_N: [0.5, 0.0, 0.0]\n";
    o << extra;
    return o.str();
  }
};

ControllerScript hover_script() {
  ControllerScript s;
  const int32_t h = pelican_hover_command();
  s.answer = [h](const ImuSample&) { return std::optional<Cmd>(Cmd{h, h, h, h}); };
  return s;
}

// One test's buses, folder and processes.
struct Rig {
  TestDir dir;
  bus::SimbusOwner vehicle{"vehicle"};
  bus::SimbusOwner instrument{"instrument"};
  std::string world = dir.file("world.yaml");
  std::string telemetry = dir.file("telemetry.csv");
  std::string report = dir.file("report.json");

  std::vector<std::string> args(std::vector<std::string> extra = {}, bool ready_fd = true) const {
    std::vector<std::string> a{"--bus",       vehicle.uri(), "--world",  world,
                               "--telemetry", telemetry,     "--report", report};
    if (ready_fd) a.insert(a.end(), {"--ready-fd", "3"});
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  hil::json::Json load_report() const { return hil::json::parse(read_text(report), report); }
};

struct RunOut {
  std::optional<int> code;
  std::string err;
  int64_t wall_ms = 0;
};

// Plant first (until ready), then the controller; waits for the plant's exit.
RunOut run(Rig& rig, const std::vector<std::string>& args, const ControllerScript& script,
           ScriptedController** ctl_out = nullptr, std::unique_ptr<ScriptedController>* keep = nullptr) {
  RunOut out;
  PlantProcess plant(args, rig.dir.file("stderr.txt"));
  EXPECT_TRUE(plant.wait_ready());
  auto ctl = std::make_unique<ScriptedController>(rig.vehicle.uri(), script);
  const int64_t t0 = mono_us();
  out.code = plant.wait_exit(kExitWaitMs);
  out.wall_ms = (mono_us() - t0) / 1000;
  ctl->stop();
  out.err = plant.stderr_text();
  if (ctl_out != nullptr) *ctl_out = ctl.get();
  if (keep != nullptr) *keep = std::move(ctl);
  return out;
}

// ---------------------------------------------------------------------------------------------

TEST(PlantBin, LockstepOneAdvancePerReply) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  ControllerScript s = hover_script();
  s.probe_every = 97;  // now and then, check that the plant sends nothing until we reply
  std::unique_ptr<ScriptedController> ctl;
  Recorder rec(rig.vehicle.uri(), rig.dir.file("vehicle.log"));
  const RunOut r = run(rig, rig.args(), s, nullptr, &ctl);
  rec.stop();
  ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;

  // 2 s at 1 kHz physics and a 500 Hz IMU: 2000 steps, 1000 samples at 0, 2, ..., 1998 ms.
  hil::json::Json rep = rig.load_report();
  EXPECT_EQ(rep["exit_reason"].get<std::string>(), "completed");
  EXPECT_EQ(rep["physics_steps"].get<uint64_t>(), 2000u);
  EXPECT_EQ(rep["sim_time_us"].get<int64_t>(), 2'000'000);
  EXPECT_EQ(rep["imu_samples_sent"].get<uint64_t>(), 1000u);
  EXPECT_EQ(rep["raw_commands"]["received"].get<uint64_t>(), 1000u);
  EXPECT_EQ(rep["raw_commands"]["applied"].get<uint64_t>(), 1000u);
  EXPECT_EQ(rep["raw_commands"]["unsolicited"].get<uint64_t>(), 0u);
  EXPECT_EQ(rep["command_latency_steps"].get<int64_t>(), 1);
  ASSERT_EQ(ctl->sample_times.size(), 1000u);
  for (std::size_t k = 0; k < ctl->sample_times.size(); ++k)
    ASSERT_EQ(ctl->sample_times[k], int64_t(2000 * k));
  EXPECT_EQ(ctl->replies, 1000u);
  EXPECT_GT(ctl->probes, 5u);
  EXPECT_EQ(ctl->probe_violations, 0u) << "the plant sent frames while a reply was outstanding";

  // Every ImuSample on the bus is followed by exactly one RawCommand before the next sample.
  int outstanding = 0, pairs = 0;
  for (const bus::CanFrame& f : rec.frames()) {
    const dronecan::CanId id = dronecan::parse_can_id(f.id);
    const auto tail = dronecan::parse_tail_byte(f.data[f.len - 1]);
    if (id.data_type_id == ImuSample::kDefaultDtid && tail.end_of_transfer) {
      ASSERT_EQ(outstanding, 0);
      outstanding = 1;
    } else if (id.data_type_id == dronecan::RawCommand::kDefaultDtid) {
      ASSERT_EQ(outstanding, 1);
      outstanding = 0;
      ++pairs;
    }
  }
  EXPECT_EQ(pairs, 1000);

  // Telemetry every 4 ms from 0 to 2 s.
  const Csv csv = read_csv(rig.telemetry);
  ASSERT_EQ(csv.rows.size(), 501u);
  EXPECT_EQ(csv.at(500, "t_s"), 2.0);
  EXPECT_EQ(rep["telemetry"]["rows"].get<uint64_t>(), 501u);
}

TEST(PlantBin, MissingReplyEndsAsStallWithExit3) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  ControllerScript s = hover_script();
  const int32_t h = pelican_hover_command();
  s.answer = [h](const ImuSample& m) -> std::optional<Cmd> {
    if (m.timestamp_us > 300'000) return std::nullopt;  // the sample of 302 ms is never answered
    return Cmd{h, h, h, h};
  };
  const RunOut r = run(rig, rig.args({"--stall-timeout", "0.5"}), s);
  ASSERT_EQ(r.code, std::optional<int>(3)) << r.err;
  EXPECT_NE(r.err.find("controller stalled at t=0.303000 s"), std::string::npos) << r.err;
  EXPECT_LT(r.wall_ms, 5000) << "the stall bound is 0.5 s";
  hil::json::Json rep = rig.load_report();
  EXPECT_EQ(rep["exit_code"].get<int>(), 3);
  EXPECT_EQ(rep["exit_reason"].get<std::string>(), "stalled");
  EXPECT_EQ(rep["stall"]["at_start"].get<bool>(), false);
  EXPECT_EQ(rep["stall"]["t_us"].get<int64_t>(), 303'000);
  EXPECT_EQ(rep["stall"]["sample_t_us"].get<int64_t>(), 302'000);
  EXPECT_GE(rep["stall"]["waited_us"].get<int64_t>(), 500'000);
  EXPECT_EQ(rep["physics_steps"].get<uint64_t>(), 303u);
  // The telemetry is complete up to the stall: rows 0, 4, ..., 300 ms.
  const Csv csv = read_csv(rig.telemetry);
  ASSERT_EQ(csv.rows.size(), 76u);
  EXPECT_DOUBLE_EQ(csv.at(75, "t_s"), 0.3);
}

// Frames lost on a real bus, in lockstep: the sample of 302 ms loses its middle frame on the way to
// the controller, or the controller's answer to it is lost, or the answer comes late. Each time the
// plant retransmits the sample after its reply timeout (counted), the controller answers exactly
// once per sample, and the physics is that of the lossless run (the same truth, byte for byte).
struct LossRun {
  hil::json::Json report;
  std::string truth;
  std::vector<int64_t> sample_times;
  uint64_t frames_lost = 0, replies_lost = 0, duplicates_answered = 0;
  int64_t wall_ms = 0;
};

LossRun run_with_loss(const std::function<void(ControllerScript&)>& lossy, const std::string& reply_timeout) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  ControllerScript s;
  const int32_t h = pelican_hover_command();
  // An answer that depends on the sample: a command applied to the wrong sample changes the truth.
  s.answer = [h](const ImuSample& m) {
    const int32_t d = static_cast<int32_t>((m.timestamp_us / 2000) % 5) - 2;
    return std::optional<Cmd>(Cmd{h + d, h - d, h + d, h - d});
  };
  lossy(s);
  std::unique_ptr<ScriptedController> ctl;
  std::vector<std::string> extra;
  if (!reply_timeout.empty()) extra = {"--reply-timeout", reply_timeout};
  const RunOut r = run(rig, rig.args(extra), s, nullptr, &ctl);
  EXPECT_EQ(r.code, std::optional<int>(0)) << r.err;
  LossRun out;
  out.report = rig.load_report();
  out.truth = read_text(rig.telemetry);
  out.sample_times = ctl->sample_times;
  out.frames_lost = ctl->frames_lost;
  out.replies_lost = ctl->replies_lost;
  out.duplicates_answered = ctl->duplicates_answered;
  out.wall_ms = r.wall_ms;
  return out;
}

void expect_every_sample_answered_once(const LossRun& r) {
  ASSERT_EQ(r.sample_times.size(), 1000u);
  for (std::size_t k = 0; k < r.sample_times.size(); ++k) ASSERT_EQ(r.sample_times[k], int64_t(2000 * k));
  EXPECT_EQ(r.report["raw_commands"]["applied"].get<uint64_t>(), 1000u);
  EXPECT_EQ(r.report["raw_commands"]["unsolicited"].get<uint64_t>(), 0u);
  EXPECT_EQ(r.report["imu_samples_sent"].get<uint64_t>(), 1000u);
}

TEST(PlantBin, LostFramesInLockstepAreResentAndAnsweredOnce) {
  // A loaded machine may delay an answer past the timeout (a resend that changes nothing): the
  // counts below are lower bounds, the flight and the answers are exact.
  const LossRun clean = run_with_loss([](ControllerScript&) {}, "0.2");
  expect_every_sample_answered_once(clean);
  EXPECT_EQ(clean.report["reply_timeout_us"].get<int64_t>(), 200'000);

  // The middle frame of the sample of 302 ms (the controller's first 3 frames are the sample of 0).
  const LossRun frame = run_with_loss(
      [](ControllerScript& s) {
        // Sample k (at 2k ms) is the k-th IMU transfer; each has one middle frame: k = 151.
        s.lose_frame = [middles = 0](const bus::CanFrame& f, uint64_t) mutable {
          const auto tail = dronecan::parse_tail_byte(f.data[f.len - 1]);
          if (dronecan::parse_can_id(f.id).source_node_id != 30 || tail.start_of_transfer ||
              tail.end_of_transfer)
            return false;
          return middles++ == 151;
        };
      },
      "0.2");
  EXPECT_EQ(frame.frames_lost, 1u);
  expect_every_sample_answered_once(frame);
  EXPECT_GE(frame.report["imu_resends"].get<uint64_t>(), 1u);
  EXPECT_EQ(frame.truth, clean.truth) << "the lost frame changed the physics";

  const LossRun reply = run_with_loss(
      [](ControllerScript& s) {
        s.lose_reply = [](const ImuSample& m) { return m.timestamp_us == 302'000; };
      },
      "0.2");
  EXPECT_EQ(reply.replies_lost, 1u);
  EXPECT_GE(reply.duplicates_answered, 1u);
  expect_every_sample_answered_once(reply);
  EXPECT_GE(reply.report["imu_resends"].get<uint64_t>(), 1u);
  EXPECT_EQ(reply.truth, clean.truth) << "the lost answer changed the physics";

  // Late, not lost: the first answer comes after the resends; every further copy is a duplicate.
  const LossRun late = run_with_loss(
      [](ControllerScript& s) {
        s.reply_delay_us = [](const ImuSample& m) -> int64_t {
          return m.timestamp_us == 302'000 ? 500'000 : 0;
        };
      },
      "0.2");
  expect_every_sample_answered_once(late);
  EXPECT_GE(late.report["imu_resends"].get<uint64_t>(), 2u) << "500 ms late against a 200 ms reply timeout";
  EXPECT_EQ(late.duplicates_answered, late.report["imu_resends"].get<uint64_t>());
  EXPECT_EQ(late.report["buses"]["vehicle"]["dronecan_rx"]["duplicate"].get<uint64_t>(),
            late.report["imu_resends"].get<uint64_t>())
      << "each extra answer dropped as a duplicate, none applied twice";
  EXPECT_EQ(late.truth, clean.truth);
}

// Without a reply timeout (simbus, which loses nothing) a lost answer is waited for until the stall
// bound, as before; the plant never resends.
TEST(PlantBin, WithoutAReplyTimeoutALostAnswerIsAStall) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  ControllerScript s = hover_script();
  s.lose_reply = [](const ImuSample& m) { return m.timestamp_us == 302'000; };
  std::unique_ptr<ScriptedController> ctl;
  const RunOut r = run(rig, rig.args({"--stall-timeout", "0.5"}), s, nullptr, &ctl);
  ASSERT_EQ(r.code, std::optional<int>(3)) << r.err;
  hil::json::Json rep = rig.load_report();
  EXPECT_EQ(rep["reply_timeout_us"].get<int64_t>(), 0);
  EXPECT_EQ(rep["imu_resends"].get<uint64_t>(), 0u);
  EXPECT_EQ(ctl->duplicates_answered, 0u);
}

TEST(PlantBin, HoversOnTheHoverCommand) {
  Rig rig;
  WorldText w;
  w.noise = false;
  write_text(rig.world, w.text());
  const RunOut r = run(rig, rig.args({"--telemetry-every-us", "1000"}), hover_script());
  ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;
  const Csv csv = read_csv(rig.telemetry);
  ASSERT_EQ(csv.rows.size(), 2001u);
  // The integer command gives ω = ω_max cmd / 8191, slightly off the exact hover speed: the residual
  // vertical acceleration is a_z = g − 4 k_f ω² / m (NED, + down), so z drifts by a_z t² / 2.
  const double omega = 838.0 * pelican_hover_command() / 8191.0;
  const double a_z = hil::preset::kGravity_m_s2 - 4.0 * 8.54858e-6 * omega * omega / 1.6;
  double max_dev = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const double t = csv.at(i, "t_s");
    max_dev = std::max(max_dev, std::abs(csv.at(i, "p_z_m") - (-1.0)));
    EXPECT_NEAR(csv.at(i, "p_z_m"), -1.0 + 0.5 * a_z * t * t, 5e-4) << "t=" << t;
    EXPECT_NEAR(csv.at(i, "p_x_m"), 0.0, 1e-9);
    EXPECT_NEAR(csv.at(i, "p_y_m"), 0.0, 1e-9);
    EXPECT_NEAR(csv.at(i, "omega0_rad_s"), omega, 0.1);
  }
  EXPECT_LT(max_dev, 5e-3) << "within a few mm over 2 s";
}

TEST(PlantBin, SameSeedSameBytesOtherSeedDiffers) {
  // The controller feeds the IMU back (cmd = hover + 20·(f_z + g)), so the seed reaches the physics.
  ControllerScript s;
  const int32_t h = pelican_hover_command();
  s.answer = [h](const ImuSample& m) -> std::optional<Cmd> {
    const int32_t c =
        h + static_cast<int32_t>(std::lround(20.0 * (m.specific_force_B[2] + hil::preset::kGravity_m_s2)));
    return Cmd{c, c, c, c};
  };
  auto once = [&](int64_t seed, std::string* log, std::string* ilog, std::string* tel) {
    Rig rig;
    WorldText w;
    w.seed = seed;
    w.ft_sensors = true;
    w.duration_s = 1.5;
    write_text(rig.world, w.text());
    Recorder rv(rig.vehicle.uri(), rig.dir.file("vehicle.log"));
    Recorder ri(rig.instrument.uri(), rig.dir.file("instrument.log"));
    const RunOut r = run(rig, rig.args({"--instrument-bus", rig.instrument.uri()}), s);
    rv.stop();
    ri.stop();
    ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;
    *log = read_text(rig.dir.file("vehicle.log"));
    *ilog = read_text(rig.dir.file("instrument.log"));
    *tel = read_text(rig.telemetry);
  };
  std::string log1, ilog1, tel1, log2, ilog2, tel2, log3, ilog3, tel3;
  once(11, &log1, &ilog1, &tel1);
  once(11, &log2, &ilog2, &tel2);
  once(12, &log3, &ilog3, &tel3);
  ASSERT_GT(log1.size(), 100'000u);
  ASSERT_GT(ilog1.size(), 10'000u);
  EXPECT_TRUE(log1 == log2) << "same seed: the vehicle bus logs differ";
  EXPECT_TRUE(ilog1 == ilog2) << "same seed: the instrument bus logs differ";
  EXPECT_TRUE(tel1 == tel2) << "same seed: the telemetry differs";
  EXPECT_FALSE(log1 == log3);
  EXPECT_FALSE(ilog1 == ilog3);
  EXPECT_FALSE(tel1 == tel3);
  // The log is stamped with simulated time: it starts at 0 and ends before 1.5 s.
  EXPECT_EQ(log1.rfind("(0000000000.000000) vehicle ", 0), 0u) << log1.substr(0, 80);
  const std::size_t last = log1.rfind("\n(");
  ASSERT_NE(last, std::string::npos);
  // The last frame is the reply to the last sample (1.498 s), stamped with that sample's time: the
  // plant moves the bus time on only once the reply is in.
  EXPECT_EQ(log1.substr(last + 1, 37), "(0000000001.498000) vehicle 0804060A#") << log1.substr(last);
}

TEST(PlantBin, DoesNotStartBeforeTheControllersNodeStatus) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  Recorder rec(rig.vehicle.uri(), rig.dir.file("vehicle.log"));
  PlantProcess plant(rig.args(), rig.dir.file("stderr.txt"));
  ASSERT_TRUE(plant.wait_ready());
  // The plant is up and listening; for 300 ms of wall time nobody speaks, so it must stay silent.
  ::usleep(300'000);
  EXPECT_EQ(rec.count(), 0u) << "the plant sent frames before the controller's NodeStatus";
  EXPECT_FALSE(plant.wait_exit(0).has_value());
  ScriptedController ctl(rig.vehicle.uri(), hover_script());
  ASSERT_EQ(plant.wait_exit(kExitWaitMs), std::optional<int>(0)) << plant.stderr_text();
  ctl.stop();
  rec.stop();
  ASSERT_FALSE(rec.frames().empty());
  const dronecan::CanId first = dronecan::parse_can_id(rec.frames().front().id);
  EXPECT_EQ(first.data_type_id, dronecan::NodeStatus::kDefaultDtid);
  EXPECT_EQ(first.source_node_id, 10);
  EXPECT_EQ(rec.frames().front().timestamp_us, 0) << "stamped with the bus time the plant set";
  ASSERT_FALSE(ctl.sample_times.empty());
  EXPECT_EQ(ctl.sample_times.front(), 0);
  EXPECT_EQ(ctl.sample_times.size(), 1000u);
}

TEST(PlantBin, StartsWhenTheControllerCameFirst) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  // The controller's first NodeStatus goes out before the plant exists; the plant starts on the
  // controller's wall-clock heartbeat (1 Hz while no samples flow).
  ScriptedController ctl(rig.vehicle.uri(), hover_script());
  ::usleep(100'000);
  PlantProcess plant(rig.args({"--start-timeout", "5"}), rig.dir.file("stderr.txt"));
  ASSERT_TRUE(plant.wait_ready());
  ASSERT_EQ(plant.wait_exit(kExitWaitMs), std::optional<int>(0)) << plant.stderr_text();
  ctl.stop();
  EXPECT_GE(ctl.wall_heartbeats, 1u);
  ASSERT_EQ(ctl.sample_times.size(), 1000u);
  EXPECT_EQ(ctl.sample_times.front(), 0);
  EXPECT_EQ(rig.load_report()["raw_commands"]["applied"].get<uint64_t>(), 1000u);
}

TEST(PlantBin, NoControllerStallsAtStart) {
  Rig rig;
  write_text(rig.world, WorldText{}.text());
  PlantProcess plant(rig.args({"--stall-timeout", "0.3"}), rig.dir.file("stderr.txt"));
  ASSERT_TRUE(plant.wait_ready());
  ASSERT_EQ(plant.wait_exit(kExitWaitMs), std::optional<int>(3));
  EXPECT_NE(plant.stderr_text().find("controller stalled at t=0.000000 s"), std::string::npos)
      << plant.stderr_text();
  hil::json::Json rep = rig.load_report();
  EXPECT_EQ(rep["exit_reason"].get<std::string>(), "stalled");
  EXPECT_EQ(rep["stall"]["at_start"].get<bool>(), true);
  EXPECT_EQ(rep["physics_steps"].get<uint64_t>(), 0u);
  // Only the header: no row before simulated time starts.
  EXPECT_EQ(read_csv(rig.telemetry).rows.size(), 0u);
}

TEST(PlantBin, EscTimeoutInRealTimeStopsTheRotors) {
  Rig rig;
  WorldText w;
  w.duration_s = 1.2;
  w.noise = false;
  write_text(rig.world, w.text());
  ControllerScript s = hover_script();
  const int32_t h = pelican_hover_command();
  s.answer = [h](const ImuSample& m) -> std::optional<Cmd> {
    if (m.timestamp_us > 400'000) return std::nullopt;  // silence after 0.4 s
    return Cmd{h, h, h, h};
  };
  const RunOut r = run(rig, rig.args({"--realtime", "--telemetry-every-us", "1000"}), s);
  ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;
  hil::json::Json rep = rig.load_report();
  EXPECT_EQ(rep["mode"].get<std::string>(), "realtime");
  for (int i = 0; i < 4; ++i) EXPECT_GE(rep["esc_timeouts"][i].get<uint64_t>(), 1u);
  EXPECT_GT(rep["realtime"]["command_latency_us"]["count"].get<uint64_t>(), 100u);
  const Csv csv = read_csv(rig.telemetry);
  ASSERT_EQ(csv.rows.size(), 1201u);
  const double omega_h = 838.0 * h / 8191.0;
  // Answered until 0.4 s (the last command arrives a few ms later in wall time): hover speed.
  EXPECT_NEAR(csv.at(400, "omega0_rad_s"), omega_h, 1.0);
  // The ESCs stop after 0.2 s without a command (the exact instant depends on wall-clock arrival),
  // then decay with τ_down = 25 ms: nothing is left by 1.2 s.
  EXPECT_NEAR(csv.at(550, "omega0_rad_s"), omega_h, 1.0);
  for (const char* c : {"omega0_rad_s", "omega1_rad_s", "omega2_rad_s", "omega3_rad_s"}) {
    EXPECT_LT(csv.at(1200, c), 1.0) << c;
    EXPECT_EQ(csv.at(1200, std::string("esc_cmd") + c[5]), 0.0);
  }
}

TEST(PlantBin, EveryNodeAnswersGetNodeInfoAndPublishesNodeStatus) {
  Rig rig;
  WorldText w;
  w.ft_sensors = true;
  write_text(rig.world, w.text());
  // A bus monitor (node 100) on each bus asks every node for its info, from the controller's
  // thread at the sample of 0.5 s (the plant answers between steps).
  auto vreq = bus::open_bus(rig.vehicle.uri());
  auto ireq = bus::open_bus(rig.instrument.uri());
  dronecan::GetNodeInfoClient client(100, dronecan::Transport::kClassic);
  ControllerScript s = hover_script();
  s.on_sample = [&](const ImuSample& m) {
    if (m.timestamp_us != 500'000) return;
    std::array<bus::CanFrame, 1> f;
    for (uint8_t n : {20, 21, 22, 23, 30, 31, 40})
      if (client.request(n, f).ok()) (void)vreq->send(f[0]);
    for (uint8_t n : {50, 51})
      if (client.request(n, f).ok()) (void)ireq->send(f[0]);
  };
  Recorder rv(rig.vehicle.uri(), rig.dir.file("vehicle.log"));
  Recorder ri(rig.instrument.uri(), rig.dir.file("instrument.log"));
  const RunOut r = run(rig, rig.args({"--instrument-bus", rig.instrument.uri()}), s);
  rv.stop();
  ri.stop();
  ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;

  auto scan = [](const std::vector<bus::CanFrame>& frames, std::map<int, std::string>* names,
                 std::map<int, std::vector<uint32_t>>* uptimes) {
    dronecan::Receiver mon({0, dronecan::Transport::kClassic, {}, 64});
    for (const bus::CanFrame& f : frames) {
      const auto& ev = mon.on_frame(f, f.timestamp_us);
      const int src = ev.transfer.can_id.source_node_id;
      if (const auto* st = std::get_if<dronecan::NodeStatus>(&ev.message))
        (*uptimes)[src].push_back(st->uptime_sec);
      if (const auto* info = std::get_if<dronecan::GetNodeInfoResponse>(&ev.message)) {
        EXPECT_EQ(ev.transfer.can_id.destination_node_id, 100);
        (*names)[src] = std::string(info->name_view());
      }
    }
  };
  std::map<int, std::string> vnames, inames;
  std::map<int, std::vector<uint32_t>> vup, iup;
  scan(rv.frames(), &vnames, &vup);
  scan(ri.frames(), &inames, &iup);
  const std::map<int, std::string> want_v = {{20, "org.hil.plant.esc0"},          {21, "org.hil.plant.esc1"},
                                             {22, "org.hil.plant.esc2"},          {23, "org.hil.plant.esc3"},
                                             {30, "org.hil.plant.imu"},           {31, "org.hil.plant.mocap"},
                                             {40, "org.hil.plant.ground_station"}};
  const std::map<int, std::string> want_i = {{50, "org.hil.plant.wall_ft0"}, {51, "org.hil.plant.hand_ft"}};
  EXPECT_EQ(vnames, want_v);
  EXPECT_EQ(inames, want_i);
  // NodeStatus at 1 Hz of simulated time from t = 0: two in a 2 s run, uptime 0 and 1.
  for (const auto& [id, name] : want_v) EXPECT_EQ(vup[id], (std::vector<uint32_t>{0, 1})) << name;
  for (const auto& [id, name] : want_i) EXPECT_EQ(iup[id], (std::vector<uint32_t>{0, 1})) << name;
  EXPECT_EQ(vup.count(50), 0u) << "instrument nodes stay off the vehicle bus";
  EXPECT_EQ(rig.load_report()["get_node_info_answered"].get<uint64_t>(), 9u);
}

TEST(PlantBin, CommandActsAfterTheConfiguredLatency) {
  // cmd A for samples before 100 ms, B from the sample of 100 ms on. The telemetry's esc_cmd is
  // the command latched over the step that ended at t: a command effective at t_e shows at t_e + dt.
  const int32_t h = pelican_hover_command();
  ControllerScript s;
  s.answer = [h](const ImuSample& m) -> std::optional<Cmd> {
    const int32_t c = m.timestamp_us < 100'000 ? h : h + 100;
    return Cmd{c, c, c, c};
  };
  for (const auto& [flag, steps] : std::vector<std::pair<std::string, int>>{{"", 1}, {"2500", 3}, {"0", 0}}) {
    Rig rig;
    WorldText w;
    w.duration_s = 0.2;
    write_text(rig.world, w.text());
    std::vector<std::string> extra{"--telemetry-every-us", "1000"};
    if (!flag.empty()) extra.insert(extra.end(), {"--latency-us", flag});
    const RunOut r = run(rig, rig.args(extra), s);
    ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;
    const Csv csv = read_csv(rig.telemetry);
    const std::size_t shows = static_cast<std::size_t>(100 + steps + 1);
    EXPECT_EQ(csv.at(shows - 1, "esc_cmd2"), h) << "latency steps " << steps;
    EXPECT_EQ(csv.at(shows, "esc_cmd2"), h + 100) << "latency steps " << steps;
    EXPECT_EQ(rig.load_report()["command_latency_steps"].get<int>(), steps);
  }
}

TEST(PlantBin, SigtermAndSigintFlushAndExit143And130) {
  for (const auto& [sig, code] : std::vector<std::pair<int, int>>{{SIGTERM, 143}, {SIGINT, 130}}) {
    Rig rig;
    WorldText w;
    w.duration_s = 0;  // until stopped
    write_text(rig.world, w.text());
    PlantProcess plant(rig.args(), rig.dir.file("stderr.txt"));
    ASSERT_TRUE(plant.wait_ready());
    ScriptedController ctl(rig.vehicle.uri(), hover_script());
    // 2001 samples seen: the one of t = 4 s was sent, so the plant has reached 4 s (with 2000 it may
    // still be at 3.999 s when the signal lands: one IMU sample every 2 ms, from t = 0).
    while (ctl.samples.load() < 2001) ::usleep(1000);
    plant.signal(sig);
    ASSERT_EQ(plant.wait_exit(kExitWaitMs), std::optional<int>(code)) << plant.stderr_text();
    ctl.stop();
    hil::json::Json rep = rig.load_report();
    EXPECT_EQ(rep["exit_reason"].get<std::string>(), "signal");
    EXPECT_EQ(rep["exit_code"].get<int>(), code);
    EXPECT_EQ(rep["signal"].get<int>(), sig);
    const std::string tel = read_text(rig.telemetry);
    ASSERT_FALSE(tel.empty());
    EXPECT_EQ(tel.back(), '\n') << "the last row is complete";
    EXPECT_EQ(read_csv(rig.telemetry).rows.size(), rep["telemetry"]["rows"].get<std::size_t>());
    EXPECT_GE(rep["sim_time_us"].get<int64_t>(), 4'000'000);
  }
}

TEST(PlantBin, CanFdLockstep) {
  Rig rig;
  WorldText w;
  w.duration_s = 0.5;
  write_text(rig.world, w.text());
  ControllerScript s = hover_script();
  s.fd = true;
  Recorder rec(rig.vehicle.uri(), rig.dir.file("vehicle.log"), /*fd=*/true);
  const RunOut r = run(rig, rig.args({"--fd"}), s);
  rec.stop();
  ASSERT_EQ(r.code, std::optional<int>(0)) << r.err;
  EXPECT_EQ(rig.load_report()["raw_commands"]["applied"].get<uint64_t>(), 250u);
  // Every frame is an FD frame, and an ImuSample (19 bytes) fits in one of them.
  std::size_t imu_frames = 0;
  for (const bus::CanFrame& f : rec.frames()) {
    EXPECT_TRUE(f.fd());
    imu_frames += dronecan::parse_can_id(f.id).data_type_id == ImuSample::kDefaultDtid ? 1 : 0;
  }
  EXPECT_EQ(imu_frames, 250u);
}

// ---- bad input --------------------------------------------------------------------------------

struct BadCase {
  std::string world;               // world text ("" = the good world)
  std::vector<std::string> flags;  // extra flags
  std::string expect;              // in stderr
};

TEST(PlantBin, BadInputExits2AndWritesNothing) {
  const std::string good = WorldText{}.text();
  const std::string wobble_line = std::to_string(std::count(good.begin(), good.end(), '\n') + 1);
  const std::vector<BadCase> cases = {
      {good + "wobble: 3\n", {}, "world.yaml:" + wobble_line + ":1: wobble: unknown key"},
      {"seed: 1\nphysics:\n  dt_us: -5\n", {}, "world.yaml:3:10: physics.dt_us"},
      {"seed: 1\nimu:\n  rate_hz: 300\n", {}, "imu.rate_hz"},
      {"seed: [1\n", {}, "world.yaml:"},
      {good,
       {"--telemetry-every-us", "1500"},
       "--telemetry-every-us: 1500 is not a multiple of physics.dt_us"},
      {good, {"--controller-node", "0"}, "--controller-node"},
      {good, {"--gs-repeat-hz", "3"}, "--gs-repeat-hz"},
      {good, {"--latency-us", "-1"}, "--latency-us"},
      {good, {"--frobnicate"}, "--frobnicate"},
      {good, {"--instrument-bus", "simbus:bad name"}, "simbus"},
      {good, {"--ready-fd", "77"}, "--ready-fd"},
      {good, {"--report", "/nonexistent-folder/r.json"}, "--report"},
  };
  for (const BadCase& c : cases) {
    Rig rig;
    write_text(rig.world, c.world);
    PlantProcess plant(rig.args(c.flags, /*ready_fd=*/c.flags.empty() || c.flags[0] != "--ready-fd"),
                       rig.dir.file("stderr.txt"));
    EXPECT_FALSE(plant.wait_ready());
    ASSERT_EQ(plant.wait_exit(kExitWaitMs), std::optional<int>(2)) << c.expect;
    EXPECT_NE(plant.stderr_text().find(c.expect), std::string::npos)
        << "want '" << c.expect << "' in: " << plant.stderr_text();
    EXPECT_FALSE(std::filesystem::exists(rig.telemetry)) << c.expect;
    EXPECT_FALSE(std::filesystem::exists(rig.report)) << c.expect;
  }
}

}  // namespace
}  // namespace hil::plant_app::test
