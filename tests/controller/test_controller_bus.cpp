// hil-controller through its real interface: the built binary on a private simbus, and a test node
// (VehicleStub) that plays the IMU, the mocap bridge, the ESCs, the ground station and foreign nodes.
// What each test proves is in its comment. Every wait is bounded; none hides a race (the bus's one
// global order tells which frames answer which sample).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "controller_stub.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/json/json.hpp"

namespace hil::controller_test {
namespace {

using control::ParamId;
constexpr int64_t kDt = 2000;  // IMU period [µs], 500 Hz
const std::string kParams = HIL_SOURCE_DIR "/controller/params/pelican.yaml";

// The hover ESC command from the parameter file, written independently of the library:
// k_f ω² = m g / 4 per rotor, cmd = 8191 ω / ω_max.
struct Vehicle {
  double m, g, k_f, omega_max, omega_idle;
  Vehicle() {
    const control::ParamValues v = control::load_params_file(kParams);
    m = v.get(ParamId::vehicle_mass);
    g = v.get(ParamId::vehicle_gravity);
    k_f = v.get(ParamId::rotor_k_f);
    omega_max = v.get(ParamId::rotor_omega_max);
    omega_idle = v.get(ParamId::rotor_omega_min);
  }
  [[nodiscard]] double hover_cmd() const { return 8191.0 * std::sqrt(m * g / (4.0 * k_f)) / omega_max; }
  [[nodiscard]] double idle_cmd() const { return 8191.0 * omega_idle / omega_max; }
};

// Tolerance on the hover command [counts]. Rounding to an integer command: 0.5. The accelerometer
// goes over the wire as float16: 9.80665 is sent as 9.8046875, a 2e-3 m/s² bias that the
// position observer (ω_p = 8 rad/s) turns into a 3e-5 m offset, i.e. 1e-3 N of eq. 18 force, 0.2
// counts. 3 counts (0.05% of hover) covers both with margin, and is 50× smaller than the change a
// 1% thrust error would cause (33 counts).
constexpr double kHoverTolCounts = 3.0;

dc::InteractionCommand command(uint8_t seq, dc::InteractionCommand::Action action, dc::InteractionMode mode,
                               std::array<float, 3> p_ref = {0, 0, -1}) {
  dc::InteractionCommand c;
  c.sequence = seq;
  c.action = action;
  c.mode = mode;
  c.p_ref_W = p_ref;
  return c;
}
using Action = dc::InteractionCommand::Action;
using Mode = dc::InteractionMode;

// Checks the shape of one reply: complete, nothing stray, one RawCommand and it is last, the State
// (if any) before the NodeStatus (if any) before it. Returns the RawCommand.
dc::RawCommand check_reply(const Reply& r, int64_t t) {
  EXPECT_TRUE(r.complete) << "no RawCommand answered the sample at t=" << t;
  EXPECT_TRUE(r.stray.empty()) << r.stray.size() << " controller transfers before the sample at t=" << t;
  if (!r.complete) return {};
  int raws = 0, state_at = -1, status_at = -1;
  for (std::size_t i = 0; i < r.reply.size(); ++i) {
    const auto& m = r.reply[i].msg;
    if (std::holds_alternative<dc::RawCommand>(m)) ++raws;
    if (std::holds_alternative<dc::InteractionState>(m)) state_at = static_cast<int>(i);
    if (std::holds_alternative<dc::NodeStatus>(m)) status_at = static_cast<int>(i);
  }
  EXPECT_EQ(raws, 1) << "t=" << t;
  EXPECT_TRUE(std::holds_alternative<dc::RawCommand>(r.reply.back().msg)) << "t=" << t;
  if (state_at >= 0 && status_at >= 0) {
    EXPECT_LT(state_at, status_at) << "t=" << t;
  }
  const dc::RawCommand raw = *r.raw();
  EXPECT_EQ(raw.count, 4) << "t=" << t;
  return raw;
}

void expect_zero(const dc::RawCommand& raw, int64_t t) {
  for (int i = 0; i < raw.count; ++i)
    EXPECT_EQ(raw.cmd[static_cast<std::size_t>(i)], 0) << "ESC " << i << " t=" << t;
}

void expect_hover(const dc::RawCommand& raw, const Vehicle& v, int64_t t) {
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(raw.cmd[static_cast<std::size_t>(i)], v.hover_cmd(), kHoverTolCounts)
        << "ESC " << i << " t=" << t;
}

// Waits for the start-up NodeStatus (the controller is listening once it is out).
Seen wait_startup(Rig& rig) {
  auto s = rig.stub->next_from_controller(10'000'000);
  if (!s) {
    ADD_FAILURE() << "no start-up NodeStatus; output:\n" << rig.output();
    return {};
  }
  EXPECT_TRUE(std::holds_alternative<dc::NodeStatus>(s->msg));
  return *s;
}

hil::json::Json stop_and_read_report(Rig& rig, int sig = SIGTERM) {
  rig.proc->signal(sig);
  const auto rc = rig.proc->wait_exit(10'000'000);
  EXPECT_TRUE(rc.has_value()) << "controller did not exit";
  EXPECT_EQ(rc.value_or(-1), 0) << rig.output();
  return hil::json::parse(rig.report(), "controller report");
}

// Runs the default schedule from t to t_end (exclusive); checks every reply's shape. Returns the
// replies.
std::vector<Reply> run(Rig& rig, int64_t& t, int64_t t_end, const HoverData& h = {}) {
  std::vector<Reply> v;
  for (; t < t_end; t += kDt) {
    v.push_back(rig.stub->step(t, h));
    check_reply(v.back(), t);
    if (!v.back().complete) break;
  }
  return v;
}

// Brings the controller from start-up to armed in hold at the hover point: 1.2 s of sensor data
// (the mocap-silence reason needs fs.clear_time = 1 s to clear), then "arm, hold" from the ground
// station, then 1 s to settle.
void arm_and_hover(Rig& rig, int64_t& t, uint8_t& seq) {
  run(rig, t, t + 1'200'000);
  rig.stub->send_command(command(++seq, Action::kArm, Mode::kHold), rig.stub->ids().ground_station);
  run(rig, t, t + 1'000'000);
}

// The core contract: exactly one RawCommand per IMU sample, always the last frame of the reply,
// zeros while disarmed; State every 20 ms of sensor time and NodeStatus every 1 s, in that order
// before it. Rejected samples (time not increasing) are answered too.
TEST(ControllerBus, OneRawCommandPerSampleLastFrameZerosWhileDisarmed) {
  Rig rig("order");
  wait_startup(rig);
  int64_t t = 0;
  int states = 0, statuses = 0;
  for (const Reply& r : run(rig, t, 4'000'000)) {
    expect_zero(*r.raw(), t);
    for (const auto& s : r.reply) {
      states += std::holds_alternative<dc::InteractionState>(s.msg);
      statuses += std::holds_alternative<dc::NodeStatus>(s.msg);
    }
  }
  // 4 s of sensor time: 200 States on the 20 ms grid (+ at most a few on state changes) and 4
  // NodeStatus (t = 0, 1, 2, 3 s).
  EXPECT_GE(states, 200);
  EXPECT_LE(states, 205);
  EXPECT_EQ(statuses, 4);
  // A sample whose time does not increase is rejected by the library but still answered.
  for (int i = 0; i < 3; ++i) {
    const Reply r = rig.stub->cycle(VehicleStub::hover_imu(t - kDt));
    expect_zero(check_reply(r, t), t);
  }
  hil::json::Json rep = stop_and_read_report(rig);
  EXPECT_EQ(rep["cycles"].get<uint64_t>(), 2003u);
  EXPECT_EQ(rep["raw_commands_sent"].get<uint64_t>(), 2004u);  // + the final zero command
  EXPECT_EQ(rep["controller"]["imu_time_not_increasing"].get<uint64_t>(), 3u);
}

// Arming only from the ground station and only when healthy; then hover at the closed-form command.
// Foreign commands (arm, disarm, land from node 41) and a foreign IMU (node 33) are rejected,
// counted, and never acted on.
TEST(ControllerBus, ArmsOnlyFromGroundStationWhenHealthyThenHovers) {
  const Vehicle veh;
  ASSERT_GT(veh.hover_cmd(), veh.idle_cmd());
  Rig rig("arm");
  wait_startup(rig);
  int64_t t = 0;
  uint8_t seq = 0;
  const uint8_t gs = rig.stub->ids().ground_station;
  constexpr uint8_t kForeign = 41;

  // Unhealthy: no mocap pose yet (no estimate) at the first sample.
  rig.stub->send_command(command(++seq, Action::kArm, Mode::kHold), gs);
  for (const Reply& r : run(rig, t, 1'200'000)) expect_zero(*r.raw(), t);

  // Healthy now, but the command comes from another node.
  rig.stub->send_command(command(++seq, Action::kArm, Mode::kHold), kForeign);
  for (const Reply& r : run(rig, t, t + 200'000)) expect_zero(*r.raw(), t);

  // From the ground station: armed in hold; after 1 s the commands are the hover command.
  rig.stub->send_command(command(++seq, Action::kArm, Mode::kHold), gs);
  const auto armed = run(rig, t, t + 1'000'000);
  ASSERT_FALSE(armed.empty());
  ASSERT_NE(armed.front().state(), nullptr) << "arming is a state change: a State goes out at once";
  EXPECT_TRUE(armed.front().state()->armed);
  EXPECT_EQ(armed.front().state()->mode, Mode::kHold);
  for (const Reply& r : armed)
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(r.raw()->cmd[static_cast<std::size_t>(i)], std::floor(veh.idle_cmd()));
      EXPECT_LE(r.raw()->cmd[static_cast<std::size_t>(i)], 8191);
    }
  expect_hover(*armed.back().raw(), veh, t);

  // Foreign disarm and land while armed: nothing changes.
  rig.stub->send_command(command(++seq, Action::kDisarm, Mode::kIdle), kForeign);
  rig.stub->send_command(command(++seq, Action::kNone, Mode::kLand), kForeign);
  // A foreign IMU sample is not a control cycle: no reply to it (the next real sample's reply is the
  // only one, and nothing is stray).
  rig.stub->send_imu_from(33, VehicleStub::hover_imu(t));
  for (const Reply& r : run(rig, t, t + 500'000)) {
    expect_hover(*r.raw(), veh, t);
    if (r.state()) {
      EXPECT_TRUE(r.state()->armed);
      EXPECT_EQ(r.state()->mode, Mode::kHold);
    }
    for (const auto& s : r.reply)
      if (const auto* ns = std::get_if<dc::NodeStatus>(&s.msg)) {
        EXPECT_EQ(ns->mode, dc::NodeStatus::kModeOperational);
        EXPECT_EQ(ns->health, dc::NodeStatus::kHealthOk);
        EXPECT_EQ(ns->vendor_specific_status_code & 0x7, 0x4 | 1) << "armed, hold";
      }
  }
  hil::json::Json rep = stop_and_read_report(rig);
  EXPECT_EQ(rep["controller"]["cmd_foreign_source"].get<uint64_t>(), 3u);
  EXPECT_EQ(rep["controller"]["cmd_arm_unhealthy"].get<uint64_t>(), 1u);
  EXPECT_EQ(rep["node"]["imu_foreign_source"].get<uint64_t>(), 1u);
  EXPECT_EQ(rep["node"]["commands_applied"].get<uint64_t>(), 1u);
  EXPECT_TRUE(rep["final_state"]["armed"].get<bool>());
  EXPECT_GE(rep["rejections_total"].get<uint64_t>(), 5u);
}

// NaN and ±inf in every float field of every input type never reach a RawCommand: the message is
// rejected and counted (f_v: NaN means 0 on the wire, inf is rejected), the failsafe reason shows
// non_finite in the State, every command stays an armed command in [idle, 8191], and after each
// injection the controller re-arms and flies the closed-form hover command again (so no NaN got
// into its state).
TEST(ControllerBus, NonFiniteInAnyInputFieldNeverReachesRawCommand) {
  const Vehicle veh;
  Rig rig("nan");
  wait_startup(rig);
  int64_t t = 0;
  uint8_t seq = 0;
  const uint8_t gs = rig.stub->ids().ground_station;
  arm_and_hover(rig, t, seq);

  const float bad_values[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity()};
  struct Injection {
    std::string name;
    std::function<void(float, int64_t)> inject;  // sends the bad message (IMU: it is the step's sample)
    bool is_imu = false;
    bool rejected_if_nan = true;
  };
  std::vector<Injection> cases;
  for (int i = 0; i < 3; ++i) {
    for (int which = 0; which < 2; ++which)
      cases.push_back(
          {std::string(which ? "imu.specific_force" : "imu.angular_velocity") + "[" + std::to_string(i) + "]",
           [&, i, which](float v, int64_t tt) {
             dc::ImuSample s = VehicleStub::hover_imu(tt);
             (which ? s.specific_force_B : s.angular_velocity_B)[static_cast<std::size_t>(i)] = v;
             check_reply(rig.stub->cycle(s), tt);
           },
           true});
    cases.push_back({"mocap.p[" + std::to_string(i) + "]", [&, i](float v, int64_t tt) {
                       dc::MocapPose m;
                       m.timestamp_us = tt;
                       m.p_WB_W = HoverData{}.p_WB_W;
                       m.p_WB_W[static_cast<std::size_t>(i)] = v;
                       rig.stub->send_mocap(m);
                     }});
    cases.push_back({"cmd.f_v[" + std::to_string(i) + "]",
                     [&, i](float v, int64_t) {
                       auto c = command(++seq, Action::kNone, Mode::kHold);
                       c.f_v_W[static_cast<std::size_t>(i)] = v;
                       rig.stub->send_command(c, gs);
                     },
                     false, false});
    cases.push_back({"cmd.p_ref[" + std::to_string(i) + "]", [&, i](float v, int64_t) {
                       auto c = command(++seq, Action::kNone, Mode::kHold);
                       c.p_ref_W[static_cast<std::size_t>(i)] = v;
                       rig.stub->send_command(c, gs);
                     }});
  }
  for (int i = 0; i < 4; ++i)
    cases.push_back({"mocap.q[" + std::to_string(i) + "]", [&, i](float v, int64_t tt) {
                       dc::MocapPose m;
                       m.timestamp_us = tt;
                       m.p_WB_W = HoverData{}.p_WB_W;
                       m.q_WB[static_cast<std::size_t>(i)] = v;
                       rig.stub->send_mocap(m);
                     }});
  for (int i = 0; i < 3; ++i)
    cases.push_back({"esc.status[" + std::to_string(i) + "]", [&, i](float v, int64_t) {
                       dc::EscStatus e = VehicleStub::esc_status(1);
                       (i == 0 ? e.voltage : i == 1 ? e.current : e.temperature) = v;
                       rig.stub->send_esc_status(e, 1);
                     }});
  cases.push_back({"cmd.yaw", [&](float v, int64_t) {
                     auto c = command(++seq, Action::kNone, Mode::kHold);
                     c.yaw_ref = v;
                     rig.stub->send_command(c, gs);
                   }});
  cases.push_back({"cmd.contact_force_limit", [&](float v, int64_t) {
                     auto c = command(++seq, Action::kNone, Mode::kHold);
                     c.contact_force_limit = v;
                     rig.stub->send_command(c, gs);
                   }});

  for (const Injection& inj : cases) {
    for (const float bad : bad_values) {
      SCOPED_TRACE(inj.name + " = " + std::to_string(bad));
      const bool expect_rejection = !std::isnan(bad) || inj.rejected_if_nan;
      inj.inject(bad, t);
      if (inj.is_imu) t += kDt;
      bool saw_non_finite = false;
      for (const Reply& r : run(rig, t, t + 100'000)) {
        for (int i = 0; i < 4; ++i) {
          EXPECT_GE(r.raw()->cmd[static_cast<std::size_t>(i)], std::floor(veh.idle_cmd()));
          EXPECT_LE(r.raw()->cmd[static_cast<std::size_t>(i)], 8191);
        }
        if (const auto* st = r.state()) {
          EXPECT_TRUE(st->armed);
          saw_non_finite |= st->failsafe_reason == dc::InteractionState::FailsafeReason::kNonFinite;
        }
      }
      EXPECT_EQ(saw_non_finite, expect_rejection);
      // Recover: wait for the reason to clear (fs.clear_time = 1 s), re-arm in hold, settle.
      run(rig, t, t + 1'100'000);
      rig.stub->send_command(command(++seq, Action::kArm, Mode::kHold), gs);
      const auto after = run(rig, t, t + 300'000);
      ASSERT_FALSE(after.empty());
      ASSERT_TRUE(after.back().complete);
      expect_hover(*after.back().raw(), veh, t);
      if (HasFailure()) return;
    }
  }
  hil::json::Json rep = stop_and_read_report(rig);
  const auto c = rep["controller"];
  EXPECT_EQ(c["imu_non_finite"].get<uint64_t>(), 6u * 3u);
  EXPECT_EQ(c["mocap_non_finite"].get<uint64_t>(), 7u * 3u);
  EXPECT_EQ(c["esc_status_non_finite"].get<uint64_t>(), 3u * 3u);
  // f_v: ±inf (NaN is 0 by the wire rule), p_ref, yaw, the contact-force limit.
  EXPECT_EQ(c["cmd_non_finite"].get<uint64_t>(), 3u * 2u + 3u * 3u + 3u + 3u);
  EXPECT_EQ(rep["node"]["cmd_f_v_nan_zeroed"].get<uint64_t>(), 3u);
  EXPECT_EQ(c["output_non_finite"].get<uint64_t>(), 0u);
}

// The start-up NodeStatus comes at once; then a 1 Hz wall-clock heartbeat while no sample flows;
// none while samples flow (NodeStatus only in replies, on sensor time); the heartbeat resumes 1 s
// after the last sample.
TEST(ControllerBus, StartupNodeStatusAndHeartbeatOnlyWhileNoSamplesFlow) {
  Rig rig("heartbeat");
  const Seen first = wait_startup(rig);
  const auto* ns0 = std::get_if<dc::NodeStatus>(&first.msg);
  ASSERT_NE(ns0, nullptr);
  EXPECT_EQ(ns0->uptime_sec, 0u);
  EXPECT_EQ(ns0->mode, dc::NodeStatus::kModeInitialization);
  // Intervals by the frames' send stamps (simbus stamps CLOCK_REALTIME at send when no bus time is
  // set), so that a late receive in this process cannot shorten them.
  int64_t prev = first.bus_us;
  for (int i = 0; i < 2; ++i) {
    const auto hb = rig.stub->next_from_controller(3'000'000);
    ASSERT_TRUE(hb.has_value()) << "no heartbeat " << i;
    ASSERT_TRUE(std::holds_alternative<dc::NodeStatus>(hb->msg));
    EXPECT_GE(hb->bus_us - prev, 990'000) << "heartbeat " << i << " too early";
    prev = hb->bus_us;
  }
  // Samples for 2.5 s of wall time: every NodeStatus is inside a reply, one per second of sensor time.
  int64_t t = 0;
  int statuses = 0;
  const int64_t wall_end = monotonic_us() + 2'500'000;
  int64_t last_reply_us = 0;
  while (monotonic_us() < wall_end) {
    const Reply r = rig.stub->step(t);
    check_reply(r, t);
    ASSERT_TRUE(r.complete);
    for (const auto& s : r.reply) statuses += std::holds_alternative<dc::NodeStatus>(s.msg);
    last_reply_us = r.reply.back().bus_us;
    t += kDt;
  }
  EXPECT_EQ(statuses, (t - kDt) / 1'000'000 + 1);
  // Silence again: the next NodeStatus is a heartbeat, no earlier than 1 s after the last sample.
  const auto hb = rig.stub->next_from_controller(3'000'000);
  ASSERT_TRUE(hb.has_value());
  ASSERT_TRUE(std::holds_alternative<dc::NodeStatus>(hb->msg));
  EXPECT_GE(hb->bus_us - last_reply_us, 990'000);
  hil::json::Json rep = stop_and_read_report(rig);
  EXPECT_GE(rep["node"]["heartbeats_sent"].get<uint64_t>(), 4u);
}

// GetNodeInfo is answered to the requester with the node's name and version; SIGINT ends the
// process like SIGTERM.
TEST(ControllerBus, AnswersGetNodeInfo) {
  Rig rig("info");
  wait_startup(rig);
  rig.stub->request_node_info(10);
  const auto s = rig.stub->next_from_controller(5'000'000);
  ASSERT_TRUE(s.has_value());
  const auto* info = std::get_if<dc::GetNodeInfoResponse>(&s->msg);
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(s->can_id.kind, dc::TransferKind::kResponse);
  EXPECT_EQ(s->can_id.destination_node_id, rig.stub->ids().ground_station);
  EXPECT_EQ(info->name_view(), "org.hil.controller");
  EXPECT_EQ(info->software_version.major, 0);
  EXPECT_EQ(info->software_version.minor, 1);
  // The VCS commit the build embedded: the checkout's HEAD (git, asked here independently), or no
  // commit flag when the sources are not a git work tree.
  std::string head;
  if (FILE* p = ::popen(
          ("git -C '" + std::string(HIL_SOURCE_DIR) + "' rev-parse --verify -q HEAD 2>/dev/null").c_str(),
          "r")) {
    char buf[64] = {};
    if (std::fgets(buf, sizeof buf, p) != nullptr) head = buf;
    ::pclose(p);
  }
  if (head.size() >= 8) {
    EXPECT_EQ(info->software_version.optional_field_flags & dc::SoftwareVersion::kFlagVcsCommit,
              dc::SoftwareVersion::kFlagVcsCommit);
    EXPECT_EQ(info->software_version.vcs_commit, std::stoul(head.substr(0, 8), nullptr, 16));
  } else {
    EXPECT_EQ(info->software_version.optional_field_flags & dc::SoftwareVersion::kFlagVcsCommit, 0);
  }
  hil::json::Json rep = stop_and_read_report(rig, SIGINT);
  EXPECT_EQ(rep["exit_reason"].get<std::string>(), "SIGINT");
  EXPECT_EQ(rep["node"]["node_info_answered"].get<uint64_t>(), 1u);
}

// SIGTERM while armed and hovering: one final zero RawCommand, exit 0, the report written whole
// (no temporary file left) with the counters.
TEST(ControllerBus, SigtermDisarmsWithFinalZeroCommandAndWritesReport) {
  const Vehicle veh;
  Rig rig("sigterm");
  wait_startup(rig);
  int64_t t = 0;
  uint8_t seq = 0;
  arm_and_hover(rig, t, seq);
  const Reply r = rig.stub->step(t);
  expect_hover(check_reply(r, t), veh, t);
  ASSERT_FALSE(std::filesystem::exists(rig.report_path));
  rig.proc->signal(SIGTERM);
  const auto fin = rig.stub->next_from_controller(5'000'000);
  ASSERT_TRUE(fin.has_value());
  const auto* raw = std::get_if<dc::RawCommand>(&fin->msg);
  ASSERT_NE(raw, nullptr) << "the first frame after SIGTERM is the disarm command";
  EXPECT_EQ(raw->count, 4);
  expect_zero(*raw, t);
  const auto rc = rig.proc->wait_exit(10'000'000);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << rig.output();
  EXPECT_TRUE(rig.stub->drain(200'000).empty()) << "nothing after the final command";
  hil::json::Json rep = hil::json::parse(rig.report(), "report");
  EXPECT_EQ(rep["exit_reason"].get<std::string>(), "SIGTERM");
  EXPECT_EQ(rep["cycles"].get<uint64_t>(), static_cast<uint64_t>(t / kDt + 1));
  EXPECT_EQ(rep["raw_commands_sent"].get<uint64_t>(), static_cast<uint64_t>(t / kDt + 2));
  EXPECT_EQ(rep["rejections_total"].get<uint64_t>(), 0u);
  EXPECT_EQ(rep["transport"]["rx_overrun"].get<uint64_t>(), 0u);
  EXPECT_EQ(rep["dronecan_rx"]["crc_mismatch"].get<uint64_t>(), 0u);
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(rig.report_path).parent_path()))
    EXPECT_EQ(e.path().string().find(rig.report_path + ".tmp"), std::string::npos) << e.path();
  EXPECT_NE(rig.output().find("exit (SIGTERM)"), std::string::npos) << rig.output();
}

// Bad arguments and bad parameter files: exit 2 and a message naming FILE:LINE:COLUMN and the key.
TEST(ControllerBus, BadParamsAndArgumentsExit2NamingFileLineKey) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string scope = unique_scope("badparams");
  ::setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
  bus::SimbusOwner owner("vehicle");
  auto run_with = [&](const std::vector<std::string>& args, std::string& out) {
    const std::string path = dir + "/" + scope + ".out";
    std::optional<int> rc;
    {
      ControllerProcess p(args, path);
      rc = p.wait_exit(10'000'000);
    }
    out = read_file(path);
    ::unlink(path.c_str());
    return rc.value_or(-1);
  };
  struct Bad {
    std::string text, where, key;
  };
  const Bad files[] = {
      {"vehicle:\n  mass: 1.6\nrotor:\n  k_f: -1.0\n", ":4:", "rotor.k_f"},
      {"imp:\n  x: {kp: 14.4, stiff: 2}\n", ":2:", "imp.x.stiff"},
      {"fs:\n  imu_timeout: fast\n", ":2:", "fs.imu_timeout"},
  };
  int n = 0;
  for (const Bad& b : files) {
    const std::string file = dir + "/" + scope + "-" + std::to_string(n++) + ".yaml";
    std::ofstream(file) << b.text;
    std::string out;
    EXPECT_EQ(run_with({"--bus", owner.uri(), "--node-id", "10", "--params", file}, out), 2) << out;
    EXPECT_NE(out.find(file + b.where), std::string::npos) << out;
    EXPECT_NE(out.find(b.key), std::string::npos) << out;
    ::unlink(file.c_str());
  }
  std::string out;
  EXPECT_EQ(run_with({"--bus", owner.uri(), "--node-id", "10"}, out), 2);
  EXPECT_NE(out.find("--params"), std::string::npos) << out;
  EXPECT_EQ(run_with({"--bus", owner.uri(), "--node-id", "200", "--params", kParams}, out), 2);
  EXPECT_NE(out.find("--node-id"), std::string::npos) << out;
  EXPECT_EQ(run_with({"--bus", owner.uri(), "--node-id", "21", "--params", kParams}, out), 2);
  EXPECT_NE(out.find("ESC"), std::string::npos) << out;
  EXPECT_EQ(
      run_with({"--bus", owner.uri(), "--node-id", "10", "--params", kParams, "--ground-station-node", "10"},
               out),
      2);
  EXPECT_EQ(
      run_with({"--bus", owner.uri(), "--node-id", "10", "--params", dir + "/" + scope + "-missing.yaml"},
               out),
      2);
  EXPECT_NE(out.find("missing.yaml"), std::string::npos) << out;
  EXPECT_EQ(run_with({"--bus", "simbus:bad/name", "--node-id", "10", "--params", kParams}, out), 2);
  EXPECT_NE(out.find("cannot open bus"), std::string::npos) << out;
  EXPECT_EQ(run_with({"--print-params"}, out), 0);
  EXPECT_NE(out.find("vehicle.mass"), std::string::npos) << out;
}

}  // namespace
}  // namespace hil::controller_test
