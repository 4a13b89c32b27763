// The plant's fault layer (plant_app/fault_spec.hpp, faults.hpp): the schema's errors, and each fault
// against an independent receiver — a DroneCAN Receiver fed with what reached a simbus — whose
// counters must equal what the injector says it did and predicts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hil/bus/simbus.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/plant_app/fault_spec.hpp"
#include "hil/plant_app/faults.hpp"

namespace hil::plant_app {
namespace {

namespace dc = hil::dronecan;
using bus::CanFrame;

FaultPlan plan_of(const std::string& yaml) {
  return parse_faults_text("faults:\n" + yaml, "t.yaml", 100'000'000);
}

std::string error_of(const std::string& yaml) {
  try {
    (void)plan_of(yaml);
  } catch (const FaultSpecError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- schema -----------------------------------------------------------------------------------

TEST(FaultSpec, ParsesEveryKind) {
  const FaultPlan p = plan_of(
      "  - {at_s: 1, process: controller, signal: STOP}\n"
      "  - {at_s: 1, until_s: 2, frames: {message: mocap, action: corrupt, mode: dlc, every: 3}}\n"
      "  - {at_s: 1, sensor: {device: imu, mode: bias, gyro_rad_s: [0.1, 0, 0]}}\n"
      "  - {at_s: 1, motor: {index: 2, thrust_scale: 0.5}}\n"
      "  - {at_s: 1, esc: {index: 1}}\n"
      "  - {at_s: 1, flood: {node: 99, rate_hz: 500}}\n"
      "  - {at_s: 1, foreign_command: {node: 41}}\n"
      "  - {at_s: 1, until_s: 1.5, bus_off: {}}\n");
  ASSERT_EQ(p.entries.size(), 8u);
  EXPECT_EQ(p.entries[0].kind, FaultKind::kProcess);
  EXPECT_EQ(p.entries[0].process.signal, 19);
  EXPECT_EQ(p.entries[1].frames.mode, CorruptMode::kDlc);
  EXPECT_EQ(p.entries[1].frames.trigger.every, 3u);
  EXPECT_EQ(p.entries[1].until_us, 2'000'000);
  EXPECT_DOUBLE_EQ(p.entries[2].sensor.gyro_rad_s[0], 0.1);
  EXPECT_DOUBLE_EQ(p.entries[3].motor.thrust_scale, 0.5);
  EXPECT_EQ(p.entries[7].kind, FaultKind::kBusOff);
  EXPECT_TRUE(p.has_plant_faults());
  EXPECT_EQ(p.entries[1].where, "t.yaml:3:5");
}

TEST(FaultSpec, ErrorsNameLineAndKey) {
  struct Case {
    const char* yaml;
    const char* want;
  };
  const Case cases[] = {
      {"  - {at_s: 1}\n", "t.yaml:2:5: faults[0]: a fault needs one kind"},
      {"  - {at_s: 1, frames: {message: imu, action: burn}}\n",
       "faults[0].frames.action: must be one of drop"},
      {"  - {at_s: 1, frames: {message: raw_command, action: corrupt, mode: bit_flip}}\n",
       "single-frame transfer without a CRC"},
      {"  - {at_s: 1, frames: {message: imu, direction: rx, action: drop}}\n", "imu is sent by the plant"},
      {"  - {at_s: 1, frames: {message: mocap, action: drop, every: 2, probability: 0.5}}\n",
       "give either probability or every"},
      {"  - {at_s: 2, until_s: 1, frames: {message: mocap, action: drop}}\n",
       "faults[0].until_s: must be after at_s"},
      {"  - {at_s: 1, sensor: {device: imu, mode: noise}}\n", "needs the values it adds"},
      {"  - {at_s: 1, sensor: {device: mocap, mode: bias, gyro_rad_s: [1, 0, 0]}}\n",
       "does not belong to device mocap"},
      {"  - {at_s: 1, motor: {index: 4}}\n", "faults[0].motor.index: must be in [0, 3]"},
      {"  - {at_s: 1, process: controller, until_s: 3}\n", "a process fault is an instant"},
      {"  - {at_s: 1, frames: {message: mocap, action: delay}}\n", "action delay needs delay_s"},
      {"  - {at_s: 1, frames: {message: raw_command, action: reorder}}\n",
       "reorder applies to transfers the plant sends"},
      {"  - {at_s: 1, bogus: 3}\n", "faults[0].bogus: unknown key"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.want), std::string::npos) << c.yaml << " gave: " << e;
  }
}

TEST(FaultSpec, WorldRules) {
  WorldShape w;
  w.walls = 1;
  w.wall_has_sensor = {false};
  EXPECT_THROW(check_against_world(plan_of("  - {at_s: 1, sensor: {device: wall_ft, mode: dropout}}\n"), w),
               FaultSpecError);
  EXPECT_THROW(check_against_world(plan_of("  - {at_s: 1, sensor: {device: hand_ft, mode: dropout}}\n"), w),
               FaultSpecError);
  w.wall_has_sensor = {true};
  EXPECT_NO_THROW(
      check_against_world(plan_of("  - {at_s: 1, sensor: {device: wall_ft, mode: dropout}}\n"), w));
}

// ---- transfers through a simbus to an independent receiver -------------------------------------

class Rig {
 public:
  explicit Rig(const std::string& faults) {
    static int n = 0;
    scope_ = "faults-test-" + std::to_string(::getpid()) + "-" + std::to_string(n++);
    setenv("HIL_SIMBUS_SCOPE", scope_.c_str(), 1);
    owner_ = std::make_unique<bus::SimbusOwner>("v");
    tx_ = bus::open_bus("simbus:v", {});
    rx_ = bus::open_bus("simbus:v", {});
    dc::Receiver::Config rc;
    rc.local_node_id = 0;
    port_ = std::make_unique<BusPort>(*tx_, rc);
    receiver_ = std::make_unique<dc::Receiver>(dc::Receiver::Config{.local_node_id = 10});
    world_.duration_us = 100'000'000;
    inj_ = std::make_unique<FaultInjector>(plan_of(faults), world_, NodesConfig{}, 7,
                                           FaultInjector::Ports{port_.get(), nullptr});
    port_->set_tx_hook(inj_.get());
  }

  /// One boundary at t: the injector's own sends, then the transfers of `publish`, flushed.
  template <class F>
  void boundary(int64_t t, F&& publish) {
    (void)tx_->set_bus_time_us(t);
    inj_->begin_boundary(t);
    inj_->before_emit();
    publish(*port_);
    ASSERT_EQ(port_->flush(), bus::Status::kOk);
    drain();
  }

  void drain() {
    CanFrame f;
    while (rx_->receive(f, 0) == bus::Status::kOk) {
      frames_.push_back(f);
      const auto& ev = receiver_->on_frame(f, f.timestamp_us);
      if (ev.has_message()) messages_.push_back(ev.message);
    }
  }

  [[nodiscard]] uint64_t rx(dc::RxStatus s) const { return receiver_->rx_counters()[s]; }
  [[nodiscard]] uint64_t expected(Predicted p, int bus = 0) const {
    return inj_->expected()[static_cast<std::size_t>(bus)][static_cast<std::size_t>(p)];
  }
  FaultInjector& inj() { return *inj_; }
  BusPort& port() { return *port_; }
  std::vector<CanFrame> frames_;
  std::vector<dc::Message> messages_;

 private:
  std::string scope_;
  std::unique_ptr<bus::SimbusOwner> owner_;
  std::unique_ptr<bus::Transport> tx_, rx_;
  std::unique_ptr<BusPort> port_;
  std::unique_ptr<dc::Receiver> receiver_;
  plant::World world_;
  std::unique_ptr<FaultInjector> inj_;
};

template <class T>
void publish_one(BusPort& port, dc::Publisher<T>& pub, const T& msg, TxKind kind) {
  std::array<CanFrame, dc::Publisher<T>::kMaxFrames> f{};
  const dc::EncodeResult r = pub.publish(msg, f);
  ASSERT_TRUE(r.ok());
  (void)port.queue(kind, std::span<const CanFrame>(f.data(), r.frames));
}

dc::MocapPose pose(int64_t t) {
  dc::MocapPose m;
  m.timestamp_us = t;
  m.p_WB_W = {0.1f * static_cast<float>(t % 7), 0.2f, -1.0f};
  return m;
}

template <class T>
std::size_t count_of(const std::vector<dc::Message>& ms) {
  std::size_t n = 0;
  for (const auto& m : ms) n += std::holds_alternative<T>(m) ? 1 : 0;
  return n;
}

TEST(FaultInjector, EachCorruptionIsOneRejectionOfItsReason) {
  for (const char* mode : {"bit_flip", "tail", "dlc"}) {
    Rig rig(std::string("  - {at_s: 0, frames: {message: mocap, action: corrupt, mode: ") + mode +
            ", every: 3}}\n");
    dc::Publisher<dc::MocapPose> pub(31, dc::MocapPose::kDefaultDtid, 1, dc::Transport::kClassic);
    for (int k = 0; k < 300; ++k)
      rig.boundary(k * 10'000,
                   [&](BusPort& p) { publish_one(p, pub, pose(k * 10'000), TxKind::kMocapPose); });
    const auto reason = std::string(mode) == "tail" ? dc::RxStatus::kWrongToggle : dc::RxStatus::kCrcMismatch;
    const auto pred = std::string(mode) == "tail" ? Predicted::kWrongToggle : Predicted::kCrcMismatch;
    EXPECT_EQ(rig.inj().counts()[0].applied, 100u) << mode;
    EXPECT_EQ(rig.expected(pred), 100u) << mode;
    EXPECT_EQ(rig.rx(reason), 100u) << mode;
    EXPECT_EQ(count_of<dc::MocapPose>(rig.messages_), 200u) << mode;  // none of the damaged ones
    uint64_t rejected = 0;
    for (std::size_t s = 0; s < dc::kRxStatusCount; ++s)
      if (dc::is_rejection(static_cast<dc::RxStatus>(s))) rejected += rig.rx(static_cast<dc::RxStatus>(s));
    EXPECT_EQ(rejected, 100u) << mode << ": exactly one rejection per damaged transfer";
  }
}

TEST(FaultInjector, DuplicatesAreOneDuplicateAndMissedStartsNoSecondDelivery) {
  Rig rig("  - {at_s: 0, frames: {message: mocap, action: duplicate, every: 2}}\n");
  dc::Publisher<dc::MocapPose> pub(31, dc::MocapPose::kDefaultDtid, 1, dc::Transport::kClassic);
  for (int k = 0; k < 100; ++k)
    rig.boundary(k * 10'000, [&](BusPort& p) { publish_one(p, pub, pose(k * 10'000), TxKind::kMocapPose); });
  EXPECT_EQ(count_of<dc::MocapPose>(rig.messages_), 100u);  // each delivered once
  EXPECT_EQ(rig.rx(dc::RxStatus::kDuplicate), 50u);
  EXPECT_EQ(rig.rx(dc::RxStatus::kMissedStart), 150u);  // a pose is 4 frames: 3 after the duplicate start
  EXPECT_EQ(rig.expected(Predicted::kDuplicate), 50u);
  EXPECT_EQ(rig.expected(Predicted::kMissedStart), 150u);
}

TEST(FaultInjector, ReorderSwapsTwoTransfersBothDelivered) {
  Rig rig("  - {at_s: 0, frames: {message: mocap, action: reorder, every: 5}}\n");
  dc::Publisher<dc::MocapPose> pub(31, dc::MocapPose::kDefaultDtid, 1, dc::Transport::kClassic);
  // Every 5th pose (k = 4, 9, ..., 49) is held and goes out right after the next one (k = 50 ends it).
  for (int k = 0; k < 51; ++k)
    rig.boundary(k * 10'000, [&](BusPort& p) { publish_one(p, pub, pose(k * 10'000), TxKind::kMocapPose); });
  ASSERT_EQ(count_of<dc::MocapPose>(rig.messages_), 51u);
  int out_of_order = 0;
  int64_t last = -1;
  for (const auto& m : rig.messages_) {
    const int64_t t = std::get<dc::MocapPose>(m).timestamp_us;
    if (t < last) ++out_of_order;
    last = std::max(last, t);
  }
  EXPECT_EQ(out_of_order, 10);
  EXPECT_EQ(rig.inj().expected_controller()[static_cast<std::size_t>(PredictedCtl::kMocapOutOfOrder)], 10u);
}

TEST(FaultInjector, DelayHoldsUntilItsTime) {
  Rig rig("  - {at_s: 0.1, until_s: 0.3, frames: {message: mocap, action: delay, delay_s: 0.05}}\n");
  dc::Publisher<dc::MocapPose> pub(31, dc::MocapPose::kDefaultDtid, 1, dc::Transport::kClassic);
  std::vector<std::pair<int64_t, int64_t>> seen;  // (stamp of arrival, capture time)
  for (int k = 0; k < 60; ++k) {
    const int64_t t = k * 10'000;
    const std::size_t before = rig.messages_.size();
    rig.boundary(t, [&](BusPort& p) { publish_one(p, pub, pose(t), TxKind::kMocapPose); });
    for (std::size_t i = before; i < rig.messages_.size(); ++i)
      seen.emplace_back(t, std::get<dc::MocapPose>(rig.messages_[i]).timestamp_us);
  }
  ASSERT_EQ(seen.size(), 60u);
  for (const auto& [arrival, capture] : seen) {
    const bool in_window = capture >= 100'000 && capture < 300'000;
    EXPECT_EQ(arrival - capture, in_window ? 50'000 : 0) << "pose of " << capture;
  }
  EXPECT_EQ(rig.inj().held_now(), 0u);
}

TEST(FaultInjector, DropEveryNthAndProbabilityAreSeeded) {
  auto run = [](const char* yaml) {
    Rig rig(yaml);
    dc::Publisher<dc::MocapPose> pub(31, dc::MocapPose::kDefaultDtid, 1, dc::Transport::kClassic);
    std::vector<int64_t> got;
    for (int k = 0; k < 2000; ++k)
      rig.boundary(k * 1'000, [&](BusPort& p) { publish_one(p, pub, pose(k * 1'000), TxKind::kMocapPose); });
    for (const auto& m : rig.messages_) got.push_back(std::get<dc::MocapPose>(m).timestamp_us);
    return got;
  };
  EXPECT_EQ(run("  - {at_s: 0, frames: {message: mocap, action: drop, every: 4}}\n").size(), 1500u);
  const auto a = run("  - {at_s: 0, frames: {message: mocap, action: drop, probability: 0.3}}\n");
  const auto b = run("  - {at_s: 0, frames: {message: mocap, action: drop, probability: 0.3}}\n");
  EXPECT_EQ(a, b);  // same seed, same transfers lost
  // Binomial(2000, 0.3): mean 600 dropped, sigma 20.5; 4 sigma.
  EXPECT_NEAR(static_cast<double>(2000 - a.size()), 600.0, 82.0);
}

TEST(FaultInjector, EscSilenceDropsEverythingOfItsNode) {
  Rig rig("  - {at_s: 0.5, esc: {index: 1}}\n");
  dc::Publisher<dc::EscStatus> e1(21, dc::EscStatus::kDefaultDtid, 16, dc::Transport::kClassic);
  dc::Publisher<dc::EscStatus> e2(22, dc::EscStatus::kDefaultDtid, 16, dc::Transport::kClassic);
  std::array<int, 2> n{};
  for (int k = 0; k < 20; ++k)
    rig.boundary(k * 50'000, [&](BusPort& p) {
      publish_one(p, e1, dc::EscStatus{.esc_index = 1}, TxKind::kEscStatus);
      publish_one(p, e2, dc::EscStatus{.esc_index = 2}, TxKind::kEscStatus);
    });
  for (const auto& m : rig.messages_) ++n[std::get<dc::EscStatus>(m).esc_index - 1];
  EXPECT_EQ(n[0], 10);  // node 21 silent from 0.5 s on
  EXPECT_EQ(n[1], 20);
}

TEST(FaultInjector, ForeignCommandsAndFloodAtTheirRates) {
  Rig rig(
      "  - {at_s: 0.1, until_s: 0.6, foreign_command: {node: 41, rate_hz: 20}}\n"
      "  - {at_s: 0.2, until_s: 0.4, flood: {node: 99, rate_hz: 5000}}\n");
  for (int k = 0; k < 1000; ++k) rig.boundary(k * 1'000, [](BusPort&) {});
  const std::size_t cmds = count_of<dc::InteractionCommand>(rig.messages_);
  EXPECT_EQ(cmds, 10u);  // 20 Hz over 0.5 s
  EXPECT_EQ(rig.inj().expected_controller()[static_cast<std::size_t>(PredictedCtl::kCmdForeignSource)], 10u);
  for (const auto& m : rig.messages_) {
    if (const auto* c = std::get_if<dc::InteractionCommand>(&m)) {
      EXPECT_EQ(c->action, dc::InteractionCommand::Action::kDisarm);
    }
  }
  std::size_t flood = 0;
  for (const CanFrame& f : rig.frames_) flood += dc::parse_can_id(f.id).data_type_id == kFloodDtid ? 1 : 0;
  // 5000/s from 0.2 s: the frames due at or before each 1 ms boundary go out there; the last
  // boundary in the window is 0.399 s, so floor(199 ms * 5 /ms) + 1 = 996 of them.
  EXPECT_EQ(flood, 996u);
}

TEST(FaultInjector, ReceiveSideTailAndDuplicate) {
  Rig rig(
      "  - {at_s: 0, frames: {message: raw_command, action: corrupt, mode: tail, every: 2}}\n"
      "  - {at_s: 0, frames: {message: raw_command, action: duplicate, every: 3}}\n");
  dc::Receiver plant_rx(dc::Receiver::Config{.local_node_id = 0});
  dc::Publisher<dc::RawCommand> pub(10, dc::RawCommand::kDefaultDtid, 0, dc::Transport::kClassic);
  std::size_t delivered = 0, damaged = 0;
  rig.inj().begin_boundary(0);
  for (int k = 0; k < 60; ++k) {
    dc::RawCommand c;
    c.count = 4;
    c.cmd[0] = k;
    std::array<CanFrame, 8> f{};
    const auto r = pub.publish(c, f);
    ASSERT_EQ(r.frames, 1u);
    const auto v = rig.inj().on_rx(rig.port(), f[0]);
    damaged += v.damaged ? 1 : 0;
    for (std::size_t i = 0; i < v.count; ++i)
      delivered += plant_rx.on_frame(v.out[i], 0).has_message() ? 1 : 0;
  }
  // Odd-numbered commands corrupted (30); of the other 30, every third duplicated (10).
  EXPECT_EQ(damaged, 30u);
  EXPECT_EQ(delivered, 30u);
  EXPECT_EQ(plant_rx.rx_counters()[dc::RxStatus::kWrongToggle], rig.expected(Predicted::kWrongToggle, 2));
  EXPECT_EQ(plant_rx.rx_counters()[dc::RxStatus::kDuplicate], rig.expected(Predicted::kDuplicate, 2));
  EXPECT_EQ(rig.expected(Predicted::kWrongToggle, 2), 30u);
  EXPECT_EQ(rig.expected(Predicted::kDuplicate, 2), 10u);
}

TEST(FaultInjector, MotorThrustScaleActsOnTheSquareRootOfTheCommand) {
  Rig rig("  - {at_s: 1, motor: {index: 1, thrust_scale: 0.64}}\n  - {at_s: 1, motor: {index: 3}}\n");
  dc::RawCommand c;
  c.count = 4;
  c.cmd = {5000, 5000, 5000, 5000};
  rig.inj().begin_boundary(0);
  dc::RawCommand before = c;
  rig.inj().on_command(before);
  EXPECT_EQ(before, c);  // not yet
  rig.inj().begin_boundary(1'000'000);
  rig.inj().on_command(c);
  EXPECT_EQ(c.cmd[0], 5000);
  EXPECT_EQ(c.cmd[1], 4000);  // sqrt(0.64) = 0.8: the target speed, so thrust k_f w^2 scales by 0.64
  EXPECT_EQ(c.cmd[2], 5000);
  EXPECT_EQ(c.cmd[3], 0);  // dead
}

TEST(FaultInjector, SensorFaults) {
  Rig rig(
      "  - {at_s: 1, until_s: 2, sensor: {device: imu, mode: stuck}}\n"
      "  - {at_s: 1, sensor: {device: mocap, mode: bias, position_m: [0.5, 0, 0]}}\n"
      "  - {at_s: 3, sensor: {device: imu, mode: dropout}}\n"
      "  - {at_s: 2, until_s: 3, sensor: {device: imu, mode: noise, gyro_rad_s: [0.1, 0.1, 0.1]}}\n");
  plant::Samples s;
  s.imu_due = true;
  s.mocap_due = true;
  auto at = [&](int64_t t, double gyro_x) -> plant::Samples {
    s.t_us = t;
    s.imu.t_us = t;
    s.imu.gyro_B_rad_s = plant::Vec3(gyro_x, 0, 0);
    s.mocap.p_WB_W_m = plant::Vec3(1, 2, 3);
    rig.inj().begin_boundary(t);
    return rig.inj().sensors(s);
  };
  EXPECT_DOUBLE_EQ(at(500'000, 0.3).imu.gyro_B_rad_s.x(), 0.3);
  EXPECT_DOUBLE_EQ(at(1'000'000, 0.4).imu.gyro_B_rad_s.x(), 0.4);  // frozen here
  const plant::Samples stuck = at(1'500'000, 0.9);
  EXPECT_DOUBLE_EQ(stuck.imu.gyro_B_rad_s.x(), 0.4);
  EXPECT_EQ(stuck.imu.t_us, 1'500'000);  // the timestamps go on
  EXPECT_DOUBLE_EQ(stuck.mocap.p_WB_W_m.x(), 1.5);
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double g = at(2'000'000 + k * 250, 1.0).imu.gyro_B_rad_s.y();
    sum += g;
    sum2 += g * g;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.1, 0.1 * 4 / std::sqrt(2.0 * n));
  EXPECT_FALSE(at(3'000'000, 1.0).imu_due);
  EXPECT_TRUE(at(3'000'000, 1.0).mocap_due);
}

}  // namespace
}  // namespace hil::plant_app
