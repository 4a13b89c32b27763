// hil-controller's whole per-sample loop allocates nothing once it flies: receiving every frame of
// a cycle from the bus (simbus), ControllerNode::on_frame (reassembly, decoding, the library's
// control cycle, State/NodeStatus/RawCommand encoding, GetNodeInfo answers, rejections of foreign
// and damaged frames, the IMU-silence watchdog) and sending what it returns. Global operator new is
// counted after start-up (arming, take-off); its own binary, since it replaces operator new for the
// whole program. test_no_alloc.cpp covers the library's cascade alone, test_controller_node_no_alloc
// the node's frame path without the bus.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../common/counting_new.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/control/params.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/dronecan/node.hpp"

using hil::test::g_allocations;

namespace hil::controller_node {
namespace {

namespace dc = hil::dronecan;
using bus::CanFrame;

template <class T>
void send(bus::Transport& peer, dc::Publisher<T>& pub, const T& m) {
  std::array<CanFrame, dc::Publisher<T>::kMaxFrames> f{};
  const dc::EncodeResult r = pub.publish(m, f);
  ASSERT_TRUE(r.ok());
  for (std::size_t i = 0; i < r.frames; ++i) ASSERT_EQ(peer.send(f[i]), bus::Status::kOk);
}

TEST(ControllerLoopNoAlloc, TheWholePerSampleLoopAllocatesNothing) {
  ::setenv("HIL_SIMBUS_SCOPE", ("cnna" + std::to_string(::getpid())).c_str(), 1);
  bus::SimbusOwner owner("v");
  auto bus = bus::open_bus(owner.uri());   // the controller's endpoint
  auto peer = bus::open_bus(owner.uri());  // every other node of the vehicle bus
  const control::ControllerConfig cfg = control::make_config(control::ParamValues{});
  ControllerNode node(NodeOptions{}, cfg);
  const dc::DataTypeIds ids;

  dc::Publisher<dc::ImuSample> imu(30, dc::dtid_of<dc::ImuSample>(ids), 2, dc::Transport::kClassic);
  dc::Publisher<dc::MocapPose> mocap(31, dc::dtid_of<dc::MocapPose>(ids), 3, dc::Transport::kClassic);
  dc::Publisher<dc::InteractionCommand> gs(40, dc::dtid_of<dc::InteractionCommand>(ids), 16,
                                           dc::Transport::kClassic);
  dc::Publisher<dc::InteractionCommand> foreign(41, dc::dtid_of<dc::InteractionCommand>(ids), 16,
                                                dc::Transport::kClassic);
  std::vector<dc::Publisher<dc::EscStatus>> esc;
  std::vector<dc::Publisher<dc::NodeStatus>> status;
  for (uint8_t i = 0; i < 4; ++i)
    esc.emplace_back(20 + i, dc::EscStatus::kDefaultDtid, 16, dc::Transport::kClassic);
  for (uint8_t id : {20, 21, 22, 23, 30, 31, 40})
    status.emplace_back(id, dc::NodeStatus::kDefaultDtid, 24, dc::Transport::kClassic);
  dc::GetNodeInfoClient client(100, dc::Transport::kClassic);
  dc::Publisher<dc::NodeStatus> damaged(42, dc::NodeStatus::kDefaultDtid, 24, dc::Transport::kClassic);

  long in_loop = 0;
  uint64_t cycles = 0, sent = 0;
  auto controller_side = [&] {
    // Exactly what run.cpp's loop does per frame: receive, on_frame, send what it returns.
    CanFrame f;
    const long before = g_allocations.load();
    while (bus->receive(f, 0) == bus::Status::kOk) {
      for (const CanFrame& out : node.on_frame(f)) {
        (void)bus->send(out);
        ++sent;
      }
      cycles += node.cycle_ran() ? 1 : 0;
    }
    in_loop += g_allocations.load() - before;
    CanFrame drop;
    while (peer->receive(drop, 0) == bus::Status::kOk) {
    }
  };

  const long probe0 = g_allocations.load();
  hil::test::count_all();                 // the counter counts
  ::operator delete(::operator new(16));  // a call, not a new-expression: never elided
  hil::test::count_none();
  ASSERT_EQ(g_allocations.load() - probe0, 1);
  g_allocations = 0;

  for (const CanFrame& f : node.start()) ASSERT_EQ(bus->send(f), bus::Status::kOk);
  uint8_t seq = 0;
  const int warmup = 2000;  // 4 s of sensor time: estimate valid, armed, climbing in hold
  for (int k = 0; k < warmup + 5000; ++k) {
    const int64_t t = 2000 * static_cast<int64_t>(k + 1);
    k >= warmup ? hil::test::count_all() : hil::test::count_none();
    (void)peer->set_bus_time_us(t);
    if (k % 5 == 0) {
      dc::MocapPose m;
      m.timestamp_us = t - 10'000;
      m.p_WB_W = {k % 10 == 0 ? 1e-6f : -1e-6f, 0.0f, -1.0f};  // a real pose's noise: never stuck
      send(*peer, mocap, m);
    }
    if (k % 25 == 0)
      for (uint8_t i = 0; i < 4; ++i) {
        dc::EscStatus s;
        s.esc_index = i;
        s.voltage = 12.0f;
        s.rpm = 6000;
        send(*peer, esc[i], s);
      }
    if (k % 500 == 0)
      for (auto& p : status) send(*peer, p, dc::NodeStatus{});
    if (k % 50 == 0) {  // the ground station: arm and hold at 1 m, re-sent at 10 Hz
      dc::InteractionCommand c;
      c.sequence = seq;
      c.action = dc::InteractionCommand::Action::kArm;
      c.mode = dc::InteractionMode::kHold;
      c.p_ref_W = {0.0f, 0.0f, -1.0f};
      send(*peer, gs, c);
      if (k == 1000) ++seq;
    }
    if (k % 97 == 0) {  // a foreign node asks to disarm: rejected, counted
      dc::InteractionCommand c;
      c.action = dc::InteractionCommand::Action::kDisarm;
      send(*peer, foreign, c);
    }
    if (k % 311 == 0) {  // a bus monitor asks for the node info: a multi-frame answer
      std::array<CanFrame, 1> f{};
      ASSERT_TRUE(client.request(10, f).ok());
      ASSERT_EQ(peer->send(f[0]), bus::Status::kOk);
    }
    if (k % 203 == 0) {  // a damaged frame (bad tail toggle) from node 42: rejected, counted
      std::array<CanFrame, 1> f{};
      ASSERT_TRUE(damaged.publish(dc::NodeStatus{}, f).ok());
      f[0].data[f[0].len - 1U] ^= 0x20;
      ASSERT_EQ(peer->send(f[0]), bus::Status::kOk);
    }
    dc::ImuSample s;
    s.timestamp_us = t;
    s.angular_velocity_B = {k % 2 == 0 ? 1e-5f : -1e-5f, 0.0f, 0.0f};  // a real IMU's noise: never stuck
    s.specific_force_B = {0.0f, 0.0f, -9.81f};
    send(*peer, imu, s);
    controller_side();
  }
  hil::test::count_none();
  EXPECT_EQ(in_loop, 0) << "allocations in the controller's per-sample loop";
  EXPECT_EQ(cycles, 7000u);
  EXPECT_TRUE(node.controller().armed());  // the loop flew (nothing was refused)
  EXPECT_GT(node.count(NodeCounter::kStatesSent), 300u);
  EXPECT_GT(node.count(NodeCounter::kNodeInfoAnswered), 15u);
  EXPECT_GT(node.controller().counters()[static_cast<std::size_t>(control::Counter::kCmdForeignSource)], 50u);
  EXPECT_GT(node.receiver().rx_counters()[dc::RxStatus::kWrongToggle], 20u);
  EXPECT_GT(sent, 7000u);
}

}  // namespace
}  // namespace hil::controller_node
