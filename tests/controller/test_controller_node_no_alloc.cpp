// The node's per-frame and per-cycle path never allocates: global operator new is counted while an
// armed node runs the full default schedule (IMU, mocap, ESC Status, NodeStatus, commands, states,
// GetNodeInfo answers). Its own binary, since it replaces operator new for the whole program.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../common/counting_new.hpp"
#include "node_harness.hpp"

using hil::test::g_allocations;

namespace hil::controller_test {
namespace {

TEST(ControllerNodeNoAlloc, FramesInFramesOutAllocateNothing) {
  NodeHarness h;
  // Encode everything beforehand (the harness's encoding allocates; the node must not).
  std::vector<std::vector<CanFrame>> inputs;
  Encoder enc;
  dc::GetNodeInfoClient client(40, dc::Transport::kClassic);
  auto schedule = [&](int64_t from, int64_t to) {
    for (int64_t t = from; t < to; t += 2000) {
      // The ground station at 10 Hz: arm in hold, then interaction with a force (new sequence
      // numbers every 0.5 s, repeats in between).
      auto c =
          Schedule::command(static_cast<uint8_t>(t / 500'000), dc::InteractionCommand::Action::kArm,
                            t < 2'000'000 ? dc::InteractionMode::kHold : dc::InteractionMode::kInteraction);
      c.f_v_W = {1.0f, 0.0f, 0.0f};
      const Schedule::Period p = Schedule::period(enc, t, t >= 1'100'000 ? &c : nullptr);
      if (t % 500'000 == 0) {
        std::array<CanFrame, 1> rq;
        (void)client.request(10, rq);
        inputs.push_back({rq[0]});
      }
      inputs.push_back(p.before);
      inputs.push_back(p.imu);
    }
  };
  schedule(0, 1'200'000);
  for (const auto& fs : inputs)
    for (const auto& f : fs) (void)h.node.on_frame(f);  // warm-up, outside the count
  inputs.clear();
  schedule(1'200'000, 4'000'000);
  uint64_t out_frames = 0;
  const long before = g_allocations.load();
  for (const auto& fs : inputs)
    for (const auto& f : fs) out_frames += h.node.on_frame(f).size();
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(h.node.controller().armed());
  EXPECT_EQ(h.node.controller().mode(), control::Mode::kInteraction);
  EXPECT_GT(h.node.count(cn::NodeCounter::kNodeInfoAnswered), 0u);
  EXPECT_GT(out_frames, 1400u);
}

}  // namespace
}  // namespace hil::controller_test
