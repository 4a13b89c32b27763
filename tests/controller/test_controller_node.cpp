// hil_controller_node in-process: the DroneCAN <-> library conversions and the node's rules (frame
// order and schedules in sensor time, sequence numbers, sources, the watchdog, GetNodeInfo).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hil/controller_node/convert.hpp"
#include "node_harness.hpp"

namespace hil::controller_test {
namespace {

using Action = dc::InteractionCommand::Action;
using Mode = dc::InteractionMode;
using cn::NodeCounter;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

template <class T>
int count_of(const std::vector<dc::Message>& v) {
  int n = 0;
  for (const auto& m : v) n += std::holds_alternative<T>(m);
  return n;
}
template <class T>
const T* first_of(const std::vector<dc::Message>& v) {
  for (const auto& m : v)
    if (const auto* p = std::get_if<T>(&m)) return p;
  return nullptr;
}

TEST(ControllerNodeConvert, SensorsKeepUnitsFramesAndQuaternionOrder) {
  dc::ImuSample imu;
  imu.timestamp_us = 123456;
  imu.angular_velocity_B = {0.5f, -0.25f, 2.0f};
  imu.specific_force_B = {0.125f, 1.5f, -9.75f};
  const control::ImuSample c = cn::to_control(imu);
  EXPECT_EQ(c.t_us, 123456);
  EXPECT_EQ(c.gyro_B_rad_s, control::Vec3(0.5, -0.25, 2.0));
  EXPECT_EQ(c.accel_B_m_s2, control::Vec3(0.125, 1.5, -9.75));

  dc::MocapPose p;
  p.timestamp_us = 42;
  p.p_WB_W = {1.0f, -2.0f, -3.0f};
  p.q_WB = {0.5f, 0.5f, -0.5f, 0.5f};  // (w, x, y, z) on the wire
  const control::MocapPose cp = cn::to_control(p);
  EXPECT_EQ(cp.t_capture_us, 42);
  EXPECT_EQ(cp.p_WB_W_m, control::Vec3(1, -2, -3));
  EXPECT_EQ(cp.q_WB.w(), 0.5);
  EXPECT_EQ(cp.q_WB.x(), 0.5);
  EXPECT_EQ(cp.q_WB.y(), -0.5);
  EXPECT_EQ(cp.q_WB.z(), 0.5);

  dc::EscStatus e = NodeHarness::esc(3);
  e.rpm = -500;
  const control::EscStatus ce = cn::to_control(e);
  EXPECT_EQ(ce.esc_index, 3);
  EXPECT_EQ(ce.voltage_V, 12.0f);
  EXPECT_EQ(ce.rpm, -500);
}

TEST(ControllerNodeConvert, CommandActionsModesAndTheNanForceRule) {
  auto c = NodeHarness::command(7, Action::kArm, Mode::kInteraction);
  c.f_v_W = {kNaN, 2.0f, -kInf};
  c.yaw_ref = 0.5f;
  const cn::CommandConversion r = cn::to_control(c, 40, false);
  EXPECT_TRUE(r.cmd.arm);
  EXPECT_EQ(r.cmd.source_node_id, 40);
  EXPECT_EQ(r.cmd.mode, control::Mode::kInteraction);
  EXPECT_TRUE(r.f_v_nan_zeroed);
  EXPECT_EQ(r.cmd.f_v_W_N.x(), 0.0);  // NaN = 0 (DSDL)
  EXPECT_EQ(r.cmd.f_v_W_N.y(), 2.0);
  EXPECT_TRUE(std::isinf(r.cmd.f_v_W_N.z()));  // inf passes, for the library to reject
  EXPECT_EQ(r.cmd.p_ref_W_m, control::Vec3(0, 0, -1));
  EXPECT_EQ(r.cmd.yaw_ref_rad, 0.5);
  EXPECT_EQ(r.cmd.contact_force_limit_N, 0.0);
  c.contact_force_limit = 2.5f;
  EXPECT_EQ(cn::to_control(c, 40, false).cmd.contact_force_limit_N, 2.5);
  EXPECT_FALSE(cn::to_control(NodeHarness::command(1, Action::kDisarm, Mode::kHold), 40, true).cmd.arm);
  EXPECT_TRUE(cn::to_control(NodeHarness::command(1, Action::kNone, Mode::kHold), 40, true).cmd.arm);
  EXPECT_FALSE(cn::to_control(NodeHarness::command(1, Action::kNone, Mode::kHold), 40, false).cmd.arm);
  EXPECT_FALSE(cn::to_control(NodeHarness::command(1, Action::kNone, Mode::kHold), 40, false).f_v_nan_zeroed);
}

TEST(ControllerNodeConvert, StateCarriesTheLibraryFailsafeCodesByName) {
  using R = control::FailsafeReason;
  using W = dc::InteractionState::FailsafeReason;
  const std::pair<R, W> pairs[] = {{R::kNone, W::kNone},
                                   {R::kImuSilence, W::kImuSilence},
                                   {R::kMocapSilence, W::kMocapSilence},
                                   {R::kEscOffline, W::kEscOffline},
                                   {R::kNonFinite, W::kNonFinite},
                                   {R::kNodeStatusMissing, W::kNodeStatusMissing}};
  for (const auto& [lib, wire] : pairs) {
    control::InteractionStateOut s;
    s.failsafe_reason = lib;
    s.failsafe_action = control::action_of(lib);
    const dc::InteractionState m = cn::to_dronecan(s);
    EXPECT_EQ(m.failsafe_reason, wire);
    EXPECT_EQ(static_cast<int>(m.failsafe_action), static_cast<int>(control::action_of(lib)));
  }
  control::InteractionStateOut s;
  s.t_us = 99;
  s.mode = control::Mode::kLand;
  s.armed = true;
  s.p_v_W = control::Vec3(1, 2, 3);
  s.v_v_W = control::Vec3(-1, 0.5, 0);
  s.f_ext_hat_W = control::Vec3(4, 0, -2);
  const dc::InteractionState m = cn::to_dronecan(s);
  EXPECT_EQ(m.timestamp_us, 99);
  EXPECT_EQ(m.mode, Mode::kLand);
  EXPECT_TRUE(m.armed);
  EXPECT_EQ(m.p_v_W, (std::array<float, 3>{1, 2, 3}));
  EXPECT_EQ(m.v_v_W, (std::array<float, 3>{-1, 0.5f, 0}));
  EXPECT_EQ(m.f_ext_W, (std::array<float, 3>{4, 0, -2}));
}

TEST(ControllerNodeConvert, VendorStatusCodeLayout) {
  // hold (1), armed (bit 2), reasons mocap_silence (2) and node_status_missing (5), 3 rejections.
  const uint32_t reasons = (1u << 2) | (1u << 5);
  EXPECT_EQ(cn::vendor_status_code(control::Mode::kHold, true, reasons, 3),
            1 | 4 | (1 << (2 + 2)) | (1 << (2 + 5)) | (3 << 8));
  EXPECT_EQ(cn::vendor_status_code(control::Mode::kLand, false, 0, 100000), 3 | (255 << 8));
  EXPECT_EQ(cn::vendor_status_code(control::Mode::kIdle, false, 0, 0), 0);
}

// One cycle's frames: State (on the 20 ms grid), NodeStatus (on the 1 s grid), RawCommand last.
TEST(ControllerNode, CycleOrderAndSensorTimeSchedules) {
  NodeHarness h;
  std::vector<int64_t> state_t, status_t;
  for (int64_t t = 0; t <= 2'000'000; t += 2000) {
    const auto out = h.step(t);
    ASSERT_FALSE(out.empty());
    ASSERT_TRUE(std::holds_alternative<dc::RawCommand>(out.back())) << t;
    EXPECT_EQ(count_of<dc::RawCommand>(out), 1);
    if (out.size() == 3) {
      EXPECT_TRUE(std::holds_alternative<dc::InteractionState>(out[0]));
      EXPECT_TRUE(std::holds_alternative<dc::NodeStatus>(out[1]));
    }
    if (const auto* s = first_of<dc::InteractionState>(out)) {
      EXPECT_EQ(s->timestamp_us, t);
      state_t.push_back(t);
    }
    if (first_of<dc::NodeStatus>(out)) status_t.push_back(t);
  }
  // Disarmed all along; the only state changes are failsafe reasons clearing (mocap silence is
  // active at the first sample, before the first pose is fused, and clears 1 s later).
  std::vector<int64_t> grid;
  for (int64_t t = 0; t <= 2'000'000; t += 20'000) grid.push_back(t);
  for (int64_t t : grid) EXPECT_NE(std::find(state_t.begin(), state_t.end(), t), state_t.end()) << t;
  EXPECT_LE(state_t.size(), grid.size() + 3);
  EXPECT_EQ(status_t, (std::vector<int64_t>{0, 1'000'000, 2'000'000}));
  EXPECT_EQ(h.node.count(NodeCounter::kImuCycles), 1001u);
  EXPECT_EQ(h.node.count(NodeCounter::kRawCommandsSent), 1001u);
}

// Lockstep recovery: hil-plant retransmits a sample (the same frames, the same transfer ID) whose
// answer it did not get. The node answers the duplicate with its last RawCommand, frame for frame:
// a receiver that had it drops it as a duplicate, one that lost it takes it. A sample whose first
// copy arrived only in part runs its cycle once, from the retransmission. A new transfer with an old
// timestamp is not a duplicate: the library rejects the sample and a new RawCommand answers it.
TEST(ControllerNode, ADuplicateOfTheAnsweredSampleGetsTheSameAnswerFrameForFrame) {
  NodeHarness h;
  for (int64_t t = 0; t < 20'000; t += 2000) (void)h.step(t);
  auto feed = [&](const std::vector<CanFrame>& fs) {
    std::vector<CanFrame> out;
    for (const CanFrame& f : fs) {
      const auto o = h.node.on_frame(f);
      out.insert(out.end(), o.begin(), o.end());
    }
    return out;
  };
  const std::vector<CanFrame> sample = h.frames(NodeHarness::hover_imu(20'000), 30);
  ASSERT_EQ(sample.size(), 3U);
  const std::vector<CanFrame> first = feed(sample);
  ASSERT_FALSE(first.empty());
  const CanFrame answer = first.back();  // the RawCommand, last
  const uint64_t cycles = h.node.count(NodeCounter::kImuCycles);
  const uint64_t raws = h.node.count(NodeCounter::kRawCommandsSent);

  const std::vector<CanFrame> again = feed(sample);
  ASSERT_EQ(again.size(), 1U) << "only the RawCommand, once";
  EXPECT_EQ(again[0], answer);
  EXPECT_EQ(again[0].data[again[0].len - 1], answer.data[answer.len - 1])
      << "same tail byte: same transfer ID";
  EXPECT_EQ(h.node.count(NodeCounter::kImuResendsAnswered), 1U);
  EXPECT_EQ(h.node.count(NodeCounter::kImuCycles), cycles) << "no second cycle";
  EXPECT_EQ(h.node.count(NodeCounter::kRawCommandsSent), raws);
  // What the two copies mean to a receiver that got the first and to one that lost it.
  dc::Receiver had({.local_node_id = 0, .transport = dc::Transport::kClassic, .ids = {}});
  (void)had.on_frame(answer, 0);
  EXPECT_EQ(had.on_frame(again[0], 0).rx, dc::RxStatus::kDuplicate);
  dc::Receiver lost({.local_node_id = 0, .transport = dc::Transport::kClassic, .ids = {}});
  const auto& ev = lost.on_frame(again[0], 0);
  ASSERT_EQ(ev.rx, dc::RxStatus::kComplete);
  EXPECT_TRUE(std::holds_alternative<dc::RawCommand>(ev.message));

  // The next sample: its first frame arrives, the other two are lost; the retransmission completes
  // it and its cycle runs once.
  const std::vector<CanFrame> next = h.frames(NodeHarness::hover_imu(22'000), 30);
  EXPECT_TRUE(feed({next[0]}).empty());
  const std::vector<CanFrame> completed = feed(next);
  ASSERT_FALSE(completed.empty());
  EXPECT_EQ(h.node.count(NodeCounter::kImuCycles), cycles + 1);
  EXPECT_NE(completed.back(), answer);
  EXPECT_EQ(h.node.count(NodeCounter::kImuResendsAnswered), 1U);

  // A new transfer with the timestamp of the last sample: rejected by the library, answered anew.
  const std::vector<CanFrame> stale = h.frames(NodeHarness::hover_imu(22'000), 30);
  const std::vector<CanFrame> reply = feed(stale);
  ASSERT_FALSE(reply.empty());
  EXPECT_NE(reply.back().data[reply.back().len - 1], completed.back().data[completed.back().len - 1])
      << "a new RawCommand transfer";
  EXPECT_EQ(h.node.controller().counters()[static_cast<std::size_t>(control::Counter::kImuTimeNotIncreasing)],
            1U);
  EXPECT_EQ(h.node.count(NodeCounter::kImuResendsAnswered), 1U);
}

TEST(ControllerNode, StateOnEveryChangeAndNodeStatusUptimeNeverGoesBack) {
  cn::NodeOptions o;
  o.state_period_us = 0;  // on changes only
  NodeHarness h(o);
  const auto start = h.decode(h.node.start());
  ASSERT_EQ(start.size(), 1u);
  const auto* ns = std::get_if<dc::NodeStatus>(&start[0]);
  ASSERT_NE(ns, nullptr);
  EXPECT_EQ(ns->uptime_sec, 0u);
  EXPECT_EQ(ns->mode, dc::NodeStatus::kModeInitialization);
  const auto hb = h.decode(h.node.heartbeat(5));
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(std::get<dc::NodeStatus>(hb[0]).uptime_sec, 5u);

  int64_t t = 0;
  int states = 0;
  for (; t < 1'300'000; t += 2000) {
    const auto out = h.step(t);
    states += count_of<dc::InteractionState>(out);
    if (const auto* s = first_of<dc::NodeStatus>(out)) {
      EXPECT_GE(s->uptime_sec, 5u + static_cast<uint32_t>(t / 1'000'000));
    }
  }
  EXPECT_GE(states, 1);  // the first cycle, then the clearing of the start-up reasons
  EXPECT_LE(states, 4);
  const int before = states;
  EXPECT_TRUE(h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40).empty());
  const auto out = h.step(t);
  const auto* s = first_of<dc::InteractionState>(out);
  ASSERT_NE(s, nullptr) << "arming is sent at the next cycle";
  EXPECT_TRUE(s->armed);
  EXPECT_EQ(s->mode, Mode::kHold);
  EXPECT_EQ(before + 1, states + count_of<dc::InteractionState>(out));
  EXPECT_EQ(h.node.state_changes(), static_cast<uint64_t>(states));
}

// A repeat of the last accepted command (same sequence number) is not applied again: after the
// IMU-silence failsafe disarmed the vehicle, the ground station's periodic "arm" does not re-arm it;
// a new sequence number does.
TEST(ControllerNode, RepeatedSequenceIsNotReappliedButRejectedOnesAreRetried) {
  NodeHarness h;
  // "arm" before the controller is healthy (nothing heard yet): rejected, and retried when repeated.
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  EXPECT_FALSE(h.node.controller().armed());
  h.step(0);
  int64_t t = 2000;
  for (; t < 1'200'000; t += 2000) h.step(t);
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  EXPECT_TRUE(h.node.controller().armed());
  EXPECT_EQ(h.node.controller().count(control::Counter::kCmdArmUnhealthy), 1u);
  // A repeat changes nothing and is counted.
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  EXPECT_EQ(h.node.count(NodeCounter::kCmdRepeated), 1u);
  // IMU silence (a 100 ms gap) disarms.
  t += 100'000;
  h.step(t);
  EXPECT_FALSE(h.node.controller().armed());
  for (t += 2000; t < 2'600'000; t += 2000) h.step(t);  // the reason clears after 1 s
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  EXPECT_FALSE(h.node.controller().armed()) << "a repeat of the old arm must not re-arm";
  EXPECT_EQ(h.node.count(NodeCounter::kCmdRepeated), 2u);
  h.feed(NodeHarness::command(2, Action::kArm, Mode::kHold), 40);
  EXPECT_TRUE(h.node.controller().armed());
  EXPECT_EQ(h.node.count(NodeCounter::kCommandsApplied), 2u);
}

TEST(ControllerNode, SensorsFromForeignSourcesAndOwnIdAreRejected) {
  NodeHarness h;
  EXPECT_TRUE(h.feed(NodeHarness::hover_imu(0), 33).empty());
  EXPECT_TRUE(h.feed(NodeHarness::pose(0), 32).empty());
  EXPECT_TRUE(h.feed(NodeHarness::esc(0), 24).empty());
  EXPECT_TRUE(h.feed(dc::NodeStatus{}, 10).empty());
  EXPECT_EQ(h.node.count(NodeCounter::kImuForeignSource), 1u);
  EXPECT_EQ(h.node.count(NodeCounter::kMocapForeignSource), 1u);
  EXPECT_EQ(h.node.count(NodeCounter::kEscStatusForeignSource), 1u);
  EXPECT_EQ(h.node.count(NodeCounter::kNodeIdConflict), 1u);
  EXPECT_EQ(h.node.count(NodeCounter::kImuCycles), 0u);
  EXPECT_FALSE(h.node.controller().estimate().valid) << "the foreign pose was not fused";
  EXPECT_EQ(h.node.total_rejections(), 4u);
  // A foreign command is handed to the library, which rejects and counts it.
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 41);
  EXPECT_EQ(h.node.controller().count(control::Counter::kCmdForeignSource), 1u);
  EXPECT_EQ(h.node.total_rejections(), 5u);
  bus::TransportStats ts;
  ts.add(bus::Counter::kRxOverrun, 7);
  ts.add(bus::Counter::kRxFrames, 100);  // not a rejection
  h.node.attach_transport_stats(&ts);
  EXPECT_EQ(h.node.total_rejections(), 12u);
}

TEST(ControllerNode, ContactForceLimitGoesToTheLibraryWhichValidatesIt) {
  NodeHarness h;
  for (float bad : {kNaN, kInf, -1.0f}) {  // (a disarm is obeyed whatever its limit says)
    auto c = NodeHarness::command(1, Action::kArm, Mode::kHold);
    c.contact_force_limit = bad;
    h.feed(c, 40);
  }
  EXPECT_EQ(h.node.controller().count(control::Counter::kCmdNonFinite), 2u);
  EXPECT_EQ(h.node.controller().count(control::Counter::kCmdBadForceLimit), 1u);
  EXPECT_EQ(h.node.count(NodeCounter::kCommandsApplied), 0u);
}

// While armed, a pose captured more than fs.imu_timeout after the last IMU sample disarms and sends
// the state and one zero RawCommand; later poses send nothing.
TEST(ControllerNode, ImuSilenceWatchdogOnMocapTime) {
  NodeHarness h;
  int64_t t = 0;
  for (; t < 1'200'000; t += 2000) h.step(t);
  h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  for (; t < 1'400'000; t += 2000) h.step(t);
  ASSERT_TRUE(h.node.controller().armed());
  const int64_t last_imu = t - 2000;
  EXPECT_TRUE(h.feed(NodeHarness::pose(last_imu + 40'000), 31).empty());
  const auto out = h.feed(NodeHarness::pose(last_imu + 60'000), 31);
  ASSERT_EQ(out.size(), 2u);
  const auto& st = std::get<dc::InteractionState>(out[0]);
  EXPECT_FALSE(st.armed);
  EXPECT_EQ(st.failsafe_reason, dc::InteractionState::FailsafeReason::kImuSilence);
  const auto& raw = std::get<dc::RawCommand>(out[1]);
  EXPECT_EQ(raw.count, 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(raw.cmd[static_cast<std::size_t>(i)], 0);
  EXPECT_TRUE(h.feed(NodeHarness::pose(last_imu + 70'000), 31).empty());
  EXPECT_EQ(h.node.count(NodeCounter::kWatchdogDisarm), 1u);
}

TEST(ControllerNode, AnswersGetNodeInfoAddressedToIt) {
  NodeHarness h;
  dc::GetNodeInfoClient client(40, dc::Transport::kClassic);
  std::array<CanFrame, 1> rq;
  ASSERT_TRUE(client.request(10, rq).ok());
  const auto out = h.feed_frames({rq[0]});
  ASSERT_EQ(out.size(), 1u);
  const auto& info = std::get<dc::GetNodeInfoResponse>(out[0]);
  EXPECT_EQ(info.name_view(), "org.hil.controller");
  EXPECT_EQ(info.status.mode, dc::NodeStatus::kModeInitialization);
  ASSERT_TRUE(client.request(11, rq).ok());
  EXPECT_TRUE(h.feed_frames({rq[0]}).empty());
  EXPECT_EQ(h.node.count(NodeCounter::kNodeInfoAnswered), 1u);
}

TEST(ControllerNode, CanFdCycleIsOneFramePerTransfer) {
  cn::NodeOptions o;
  o.transport = dc::Transport::kFd;
  NodeHarness h(o);
  const uint64_t before = h.frames_out;
  const auto out = h.step(0);
  ASSERT_EQ(out.size(), 3u);  // State, NodeStatus, RawCommand
  EXPECT_EQ(h.frames_out - before, 3u);
  EXPECT_TRUE(std::holds_alternative<dc::RawCommand>(out.back()));
}

TEST(ControllerNode, RejectsNodeIdsThatClashWithRequiredNodes) {
  const auto cfg = control::make_config({});
  for (int id : {0, 128, 20, 23, 30, 31, 40}) {
    cn::NodeOptions o;
    o.node_id = static_cast<uint8_t>(id);
    EXPECT_THROW(cn::ControllerNode(o, cfg), std::invalid_argument) << id;
  }
  cn::NodeOptions o;
  o.node_id = 24;
  EXPECT_NO_THROW(cn::ControllerNode(o, cfg));
}

}  // namespace
}  // namespace hil::controller_test
