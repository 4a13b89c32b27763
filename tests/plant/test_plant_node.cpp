// Units of the hil-plant shell (hil_plant_node): ground-station script, telemetry writer, latency
// histogram, latency model, run configuration and the report, without starting the binary.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hil/bus/simbus.hpp"
#include "hil/json/json.hpp"
#include "hil/plant_app/ground_station.hpp"
#include "hil/plant_app/latency_stats.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/options.hpp"
#include "hil/plant_app/report.hpp"
#include "hil/plant_app/telemetry.hpp"

namespace hil::plant_app {
namespace {

using dronecan::InteractionCommand;
using dronecan::InteractionMode;

std::string tmp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("hil-plant-node-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- ground station ---------------------------------------------------------------------------

plant::World gs_world() {
  plant::World w;
  w.initial.p_WB_W_m = plant::Vec3(1.0, 2.0, -3.0);
  const double yaw = 0.5;
  w.initial.q_WB = Eigen::Quaterniond(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  plant::GroundStationCommand a;
  a.t_us = 250'500;  // between steps: sent at 251 ms
  a.arm = true;
  a.mode = plant::GsMode::kHold;
  plant::GroundStationCommand b;
  b.t_us = 1'000'000;
  b.f_v_W_N = plant::Vec3(0.5, 0.0, 0.0);
  plant::GroundStationCommand c;
  c.t_us = 1'000'000;  // same boundary as b
  c.mode = plant::GsMode::kInteraction;
  c.force_limit_N = 7.0;
  plant::GroundStationCommand d;
  d.t_us = 1'500'000;
  d.arm = false;
  w.ground_station = {a, b, c, d};
  return w;
}

TEST(GroundStation, CommandsCarryTheirFieldsAndSequences) {
  GroundStationScript gs(gs_world(), 100'000);
  const auto& s = gs.script();
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].send_us, 251'000);
  EXPECT_EQ(s[0].command.sequence, 1);
  EXPECT_EQ(s[0].command.action, InteractionCommand::Action::kArm);
  EXPECT_EQ(s[0].command.mode, InteractionMode::kHold);
  EXPECT_EQ(s[0].command.p_ref_W, (std::array<float, 3>{1.0f, 2.0f, -3.0f}))
      << "default p_ref: initial position";
  EXPECT_FLOAT_EQ(s[0].command.yaw_ref, 0.5f) << "default yaw: the initial yaw";
  // b changes f_v only; hold stays, and the arm action does not repeat (it is one-shot: a later
  // command must not re-arm a vehicle that a failsafe disarmed).
  EXPECT_EQ(s[1].command.sequence, 2);
  EXPECT_EQ(s[1].command.action, InteractionCommand::Action::kNone);
  EXPECT_EQ(s[1].command.mode, InteractionMode::kHold);
  EXPECT_EQ(s[1].command.f_v_W, (std::array<float, 3>{0.5f, 0.0f, 0.0f}));
  EXPECT_EQ(s[2].command.sequence, 3);
  EXPECT_EQ(s[2].command.mode, InteractionMode::kInteraction);
  EXPECT_EQ(s[2].command.f_v_W, (std::array<float, 3>{0.5f, 0.0f, 0.0f}));
  EXPECT_FLOAT_EQ(s[2].command.contact_force_limit, 7.0f);
  EXPECT_EQ(s[2].command.action, InteractionCommand::Action::kNone);
  EXPECT_EQ(s[3].command.action, InteractionCommand::Action::kDisarm);
  EXPECT_EQ(s[3].command.mode, InteractionMode::kInteraction);
}

TEST(GroundStation, NewCommandsAtTheirBoundaryAndHeartbeatsBetween) {
  GroundStationScript gs(gs_world(), 100'000);
  std::vector<std::pair<int64_t, uint8_t>> sent;  // (t, sequence)
  for (int64_t t = 0; t <= 1'600'000; t += 1000)
    for (const InteractionCommand& c : gs.due(t)) sent.emplace_back(t, c.sequence);
  // Nothing before the first command; then 251 ms (seq 1), heartbeats at 300..900 ms (seq 1),
  // two new ones at 1 s, heartbeats 1.1..1.4 s (seq 3), the disarm at 1.5 s, a heartbeat at 1.6 s.
  std::vector<std::pair<int64_t, uint8_t>> want{{251'000, 1}};
  for (int64_t t = 300'000; t <= 900'000; t += 100'000) want.emplace_back(t, 1);
  want.emplace_back(1'000'000, 2);
  want.emplace_back(1'000'000, 3);
  for (int64_t t = 1'100'000; t <= 1'400'000; t += 100'000) want.emplace_back(t, 3);
  want.emplace_back(1'500'000, 4);
  want.emplace_back(1'600'000, 4);
  EXPECT_EQ(sent, want);
  EXPECT_EQ(gs.new_commands_sent(), 4u);
  EXPECT_EQ(gs.repeats_sent(), 12u);
}

TEST(GroundStation, NoRepeatsWhenDisabled) {
  GroundStationScript gs(gs_world(), 0);
  std::size_t n = 0;
  for (int64_t t = 0; t <= 3'000'000; t += 1000) n += gs.due(t).size();
  EXPECT_EQ(n, 4u);
}

// ---- telemetry --------------------------------------------------------------------------------

TEST(Telemetry, HeaderNamesEveryColumnWithUnits) {
  plant::World w;
  plant::WallParams a;
  a.ft_sensor = plant::FtSensorParams{};
  plant::WallParams b;
  b.point_W_m = plant::Vec3(-3, 0, 0);
  b.normal_W = plant::Vec3(1, 0, 0);
  w.walls = {a, b};
  w.hand_ft = plant::HandFtParams{};
  const std::string h = TelemetryWriter::make_header(w);
  EXPECT_EQ(h.rfind("t_s,p_x_m,p_y_m,p_z_m,q_w,q_x,q_y,q_z,v_x_m_s,", 0), 0u);
  for (const char* c : {"omega3_rad_s", "esc_cmd0", "contact_z_N", "penetration_m", "wall0_fn_N",
                        "wall0_ft_tz_N_m", "wall1_penetration_m", "push_y_N", "hand_ft_fz_N", "battery_V"})
    EXPECT_NE(h.find(c), std::string::npos) << c;
  EXPECT_EQ(h.find("wall1_ft_"), std::string::npos) << "wall 1 has no sensor";
  // 14 + 8 + 4 + 6 + 6 (wall 0 F/T) + 6 + 3 + 3 + 1 columns
  EXPECT_EQ(std::count(h.begin(), h.end(), ',') + 1, 51);
}

TEST(Telemetry, RowsAreExactAndBuffered) {
  plant::World w;
  w.walls.clear();
  const std::string path = tmp_path("rows.csv");
  {
    TelemetryWriter t(path, w);
    plant::GroundTruth g;
    g.t_us = 1'234'567;
    g.p_WB_W_m = plant::Vec3(0.1, -2.5e-7, -1.0);
    g.rotor_speed_rad_s = {677.5, 1.0 / 3.0, 0.0, -0.0};
    g.esc_command = {6622, 0, -1, 8191};
    g.battery_voltage_V = 12.6;
    EXPECT_TRUE(t.add(g));
    EXPECT_EQ(t.bytes_written(), TelemetryWriter::make_header(w).size() + 1)
        << "the header goes out at once; the row stays in memory until finish()";
    g.t_us = 2'000'000;
    EXPECT_TRUE(t.add(g));
    EXPECT_EQ(t.rows(), 2u);
  }  // flushed by the destructor
  std::istringstream in(slurp(path));
  std::string header, r1, r2;
  std::getline(in, header);
  std::getline(in, r1);
  std::getline(in, r2);
  EXPECT_EQ(header, TelemetryWriter::make_header(w));
  EXPECT_EQ(r1.rfind("1.234567,0.1,-2.5e-07,-1,1,0,0,0,", 0), 0u) << r1;
  EXPECT_NE(r1.find(",677.5,0.3333333333333333,0,-0,6622,0,-1,8191,"), std::string::npos) << r1;
  EXPECT_EQ(r1.substr(r1.size() - 5), ",12.6");
  EXPECT_EQ(r2.rfind("2.000000,", 0), 0u);
  // Every value reads back exactly.
  EXPECT_EQ(std::strtod("0.3333333333333333", nullptr), 1.0 / 3.0);
  std::filesystem::remove(path);
}

TEST(Telemetry, ManyRowsGoOutInLargeWrites) {
  plant::World w;
  const int fd = ::open("/dev/null", O_WRONLY);
  ASSERT_GE(fd, 0);
  TelemetryWriter t(fd, w);
  plant::GroundTruth g;
  for (int i = 0; i < 1000; ++i) {
    g.t_us = i * 4000;
    ASSERT_TRUE(t.add(g));
  }
  ASSERT_TRUE(t.finish());
  EXPECT_EQ(t.rows(), 1000u);
  EXPECT_GT(t.bytes_written(), 1000u * 50u) << "every row written";
  ::close(fd);
}

// Rows beyond the 64 KiB row buffer go to PATH.rows; finish() gives the same CSV as rows that never
// left memory, and removes it. A process that dies before finish() leaves PATH.rows, which
// recover() turns into the CSV of every complete row.
namespace {
plant::GroundTruth truth_row(int i) {
  plant::GroundTruth g;
  g.t_us = i * 4000;
  g.p_WB_W_m = plant::Vec3(0.001 * i, -1.0 / (i + 3), std::sin(0.01 * i));
  g.esc_command = {i, -i, 8191, 0};
  g.walls[0].in_contact = i % 2 == 1;
  g.walls[0].normal_force_N = 0.5 * i;
  g.battery_voltage_V = 12.6 - 1e-4 * i;
  return g;
}
}  // namespace

TEST(Telemetry, RowsFileGivesTheSameCsvAndRecoversAfterACrash) {
  plant::World w;  // one wall with an F/T sensor by default
  const std::string direct = tmp_path("direct.csv"), spilled = tmp_path("spilled.csv");
  constexpr int kFew = 20, kMany = 3000;  // 3000 rows of 57 doubles: several 64 KiB spills
  {
    TelemetryWriter a(direct, w), b(spilled, w);
    for (int i = 0; i < kMany; ++i) {
      ASSERT_TRUE(a.add(truth_row(i)));
      if (i == kFew) {
        ASSERT_TRUE(a.finish());  // finish, then more rows: appended at the next one
      }
    }
    for (int i = 0; i < kMany; ++i) ASSERT_TRUE(b.add(truth_row(i)));
    EXPECT_TRUE(std::filesystem::exists(spilled + ".rows")) << "rows beyond the buffer are on disk";
    EXPECT_EQ(slurp(spilled), TelemetryWriter::make_header(w) + "\n") << "no text before finish()";
    ASSERT_TRUE(b.finish());
    EXPECT_FALSE(std::filesystem::exists(spilled + ".rows"));
  }
  const std::string text = slurp(spilled);
  EXPECT_EQ(text, slurp(direct));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), kMany + 1);

  // A process that dies without finish(): only the header in the CSV, the rows in PATH.rows.
  const std::string crashed = tmp_path("crashed.csv");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    TelemetryWriter c(crashed, w);
    for (int i = 0; i < kMany; ++i) (void)c.add(truth_row(i));
    _exit(0);  // no destructor: the rows still in memory are lost, those in the file are not
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(std::filesystem::exists(crashed + ".rows"));
  std::string error;
  const int64_t n = TelemetryWriter::recover(crashed, error);
  ASSERT_GT(n, 0) << error;
  EXPECT_LT(n, kMany);
  EXPECT_FALSE(std::filesystem::exists(crashed + ".rows"));
  // The recovered CSV is the first n rows of the complete one, byte for byte.
  const std::string rec = slurp(crashed);
  std::size_t cut = 0;
  for (int64_t k = 0; k <= n; ++k) cut = text.find('\n', cut) + 1;
  EXPECT_EQ(rec, text.substr(0, cut));
  // Nothing to recover: -1 and no error.
  EXPECT_EQ(TelemetryWriter::recover(crashed, error = ""), -1);
  EXPECT_EQ(error, "");
  for (const auto& p : {direct, spilled, crashed}) std::filesystem::remove(p);
}

// ---- latency histogram ------------------------------------------------------------------------

TEST(LatencyStats, PercentilesOfAKnownSet) {
  LatencyStats s;
  EXPECT_EQ(s.percentile(0.5), 0);
  for (int v = 1; v <= 100; ++v) s.record(v);
  EXPECT_EQ(s.count(), 100u);
  EXPECT_EQ(s.percentile(0.5), 50);
  EXPECT_EQ(s.percentile(0.99), 99);
  EXPECT_EQ(s.percentile(1.0), 100);
  EXPECT_EQ(s.max(), 100);
  EXPECT_DOUBLE_EQ(s.mean(), 50.5);
  s.record(5'000'000);  // beyond the histogram: counted in the overflow bin, max exact
  EXPECT_EQ(s.max(), 5'000'000);
  EXPECT_EQ(s.percentile(1.0), 5'000'000);
  s.record(-3);  // clamped to 0
  EXPECT_EQ(s.percentile(0.0), 0);
}

// ---- latency model and run configuration --------------------------------------------------------

TEST(RunConfig, DefaultLatencyIsTheBusTimeOfTheFrames) {
  // Classic, 1 Mbit/s: ImuSample = 19 bytes + CRC = 3 frames of 8 bytes; RawCommand of 4 ESCs =
  // 7 bytes + tail = 1 frame of 8 bytes. Worst case (extended ID, stuffing) per 8-byte frame:
  // 54 + 64 + 13 + floor((54 + 64 − 1) / 4) = 160 bits.
  EXPECT_EQ(default_command_latency_us(false, 1'000'000, 0), 4 * 160);
  EXPECT_EQ(default_command_latency_us(false, 500'000, 0), 2 * 4 * 160);
  // FD is shorter per byte and has fewer frames: less than classic at the same rate.
  EXPECT_LT(default_command_latency_us(true, 1'000'000, 5'000'000),
            default_command_latency_us(false, 1'000'000, 0));
}

std::string write_world(const std::string& name, const std::string& text) {
  const std::string p = tmp_path(name);
  std::ofstream(p) << text;
  return p;
}

TEST(RunConfig, FlagsAndWorldCombine) {
  const std::string world = write_world("w.yaml", "seed: 3\nduration_s: 1.0005\n");
  const char* argv[] = {"hil-plant",    "--world", world.c_str(),    "--seed", "9",
                        "--latency-us", "2500",    "--gs-repeat-hz", "5"};
  const auto o = parse_options(9, argv);
  ASSERT_TRUE(o.has_value());
  const RunConfig c = make_run_config(*o);
  EXPECT_EQ(c.world.seed, 9u);
  EXPECT_EQ(c.duration_us, 1'001'000) << "rounded up to the step";
  EXPECT_EQ(c.latency_us, 2500);
  EXPECT_EQ(c.latency_steps, 3);
  EXPECT_FALSE(c.latency_from_bus_model);
  EXPECT_EQ(c.gs_repeat_period_us, 200'000);
  EXPECT_EQ(c.stall_timeout_us, 2'000'000);
  EXPECT_EQ(c.start_timeout_us, 2'000'000);
  EXPECT_EQ(c.spin_us, kDefaultLockstepSpinUs);
  const char* rt[] = {"hil-plant", "--world", world.c_str(), "--realtime", "--spin-us", "7"};
  EXPECT_EQ(make_run_config(*parse_options(6, rt)).spin_us, 7);
  std::filesystem::remove(world);
}

TEST(RunConfig, BadFlagsNameTheFlag) {
  const std::string world = write_world("w2.yaml", "seed: 3\n");
  auto err = [&](std::vector<const char*> extra) {
    std::vector<const char*> argv{"hil-plant", "--world", world.c_str()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    try {
      const auto o = parse_options(static_cast<int>(argv.size()), argv.data());
      (void)make_run_config(*o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(err({"--stall-timeout", "-1"}).find("--stall-timeout"), std::string::npos);
  EXPECT_NE(err({"--duration", "nan"}).find("--duration"), std::string::npos);
  EXPECT_NE(err({"--spin-us", "-2"}).find("--spin-us"), std::string::npos);
  EXPECT_NE(err({"--bitrate", "5"}).find("--bitrate"), std::string::npos);
  EXPECT_NE(err({"--telemetry-every-us", "0"}).find("--telemetry-every-us"), std::string::npos);
  EXPECT_NE(err({"--controller-node", "128"}).find("--controller-node"), std::string::npos);
  EXPECT_EQ(err({}), "no error");
  std::filesystem::remove(world);
}

// ---- the loop without a controller: counters and the report ------------------------------------

TEST(Report, IsJsonWithTheDocumentedFields) {
  ::setenv("HIL_SIMBUS_SCOPE", ("pbn" + std::to_string(::getpid())).c_str(), 1);
  bus::SimbusOwner owner("report");
  auto vehicle = bus::open_bus(owner.uri());
  const std::string world = write_world("w3.yaml", "seed: 3\nduration_s: 1\n");
  const char* argv[] = {"hil-plant", "--world", world.c_str(), "--start-timeout", "0.01"};
  const Options o = *parse_options(5, argv);
  const RunConfig c = make_run_config(o);
  PlantLoop loop(c, *vehicle, nullptr, nullptr, nullptr);
  const RunResult r = loop.run();  // nobody answers: a stall at start
  EXPECT_EQ(r.reason, ExitReason::kStalled);
  EXPECT_EQ(exit_code_of(r), kExitStalled);
  hil::json::Json j = hil::json::parse(report_json(o, c, loop, r, exit_code_of(r)), "report");
  EXPECT_EQ(j["exit_reason"].get<std::string>(), "stalled");
  EXPECT_EQ(j["stall"]["at_start"].get<bool>(), true);
  EXPECT_EQ(j["stall"]["timeout_us"].get<int64_t>(), 10'000);
  EXPECT_TRUE(j["buses"]["instrument"].is_null());
  EXPECT_EQ(j["buses"]["vehicle"]["nodes"].size(), 7u);
  EXPECT_EQ(j["buses"]["vehicle"]["transport"]["rx_overrun"].get<uint64_t>(), 0u);
  EXPECT_EQ(j["buses"]["vehicle"]["dronecan_rx"]["crc_mismatch"].get<uint64_t>(), 0u);
  EXPECT_EQ(j["buses"]["vehicle"]["tx_transfers"]["hil.sensors.ImuSample"].get<uint64_t>(), 0u);
  EXPECT_TRUE(j["realtime"].is_null());
  for (const char* k : {"program", "exit_code", "message", "mode", "seed", "sim_time_us", "physics_steps",
                        "command_latency_us", "imu_samples_sent", "raw_commands", "esc_timeouts", "plant",
                        "ground_station", "telemetry", "timing"})
    EXPECT_TRUE(j.contains(k)) << k;
  // Atomic write: the file appears whole.
  const std::string rp = tmp_path("r.json");
  write_file_atomically(rp, "{}\n");
  EXPECT_EQ(slurp(rp), "{}\n");
  std::filesystem::remove(rp);
  std::filesystem::remove(world);
}

TEST(Loop, OpenLoopStepsSendTheScheduleWithTheImuLast) {
  // The per-step work without a controller (as bench_plant_loop runs it): over 1 s, every node's
  // schedule, and the ImuSample is the last transfer of its boundary.
  ::setenv("HIL_SIMBUS_SCOPE", ("pbn" + std::to_string(::getpid())).c_str(), 1);
  bus::SimbusOwner owner("openloop");
  bus::SimbusOwner inst_owner("openloop_i");
  auto vehicle = bus::open_bus(owner.uri());
  auto instrument = bus::open_bus(inst_owner.uri());
  bus::BusOptions all;
  auto listener = bus::open_bus(owner.uri(), all);
  const std::string world = write_world(
      "w4.yaml",
      "seed: 3\nwalls:\n  - name: a\n    ft_sensor:\n      rate_hz: 500\nhand_ft_sensor:\n  rate_hz: 250\n");
  const char* argv[] = {"hil-plant", "--world", world.c_str()};
  const RunConfig c = make_run_config(*parse_options(3, argv));
  PlantLoop loop(c, *vehicle, instrument.get(), nullptr, nullptr);
  std::size_t last_kind_imu_violations = 0;
  for (int k = 0; k < 1000; ++k) {
    bus::Status worst;
    const bool imu = loop.emit_due(worst);
    EXPECT_EQ(worst, bus::Status::kOk);
    EXPECT_EQ(imu, k % 2 == 0);
    // Read this boundary's frames back: if an ImuSample went out, its frames are the last ones.
    bus::CanFrame f;
    uint16_t last_dtid = 0;
    while (listener->receive(f, 0) == bus::Status::kOk) last_dtid = dronecan::parse_can_id(f.id).data_type_id;
    if (imu && last_dtid != dronecan::ImuSample::kDefaultDtid) ++last_kind_imu_violations;
    ASSERT_EQ(loop.step_physics(), plant::StepStatus::kOk);
  }
  EXPECT_EQ(last_kind_imu_violations, 0u);
  const BusPort::Counters& v = loop.vehicle_port().counters;
  auto tx = [&](const BusPort::Counters& cn, TxKind k) {
    return cn.tx_transfers[static_cast<std::size_t>(k)];
  };
  EXPECT_EQ(tx(v, TxKind::kImuSample), 500u);
  EXPECT_EQ(tx(v, TxKind::kMocapPose), 99u) << "100 Hz, delivered 10 ms later: 10, 20, ..., 990 ms";
  EXPECT_EQ(tx(v, TxKind::kEscStatus), 4u * 20u);
  EXPECT_EQ(tx(v, TxKind::kNodeStatus), 7u);
  EXPECT_EQ(tx(v, TxKind::kInteractionCommand), 0u) << "no ground-station entries";
  EXPECT_EQ(v.tx_frames[static_cast<std::size_t>(TxKind::kImuSample)], 1500u) << "3 frames each";
  const BusPort::Counters& i = loop.instrument_port()->counters;
  EXPECT_EQ(tx(i, TxKind::kWrench), 500u + 250u);
  EXPECT_EQ(tx(i, TxKind::kNodeStatus), 2u);
  std::filesystem::remove(world);
}

}  // namespace
}  // namespace hil::plant_app
