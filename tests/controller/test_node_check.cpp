// The required-node rule of node_check.hpp (shared by the controller's arming and `hil preflight`):
// each condition on its own, their order, and the controller refusing to arm on each of them.
#include <gtest/gtest.h>

#include "hil/control/node_check.hpp"
#include "rig.hpp"

using namespace hil::control;
using hil::control::test::Rig;

namespace {

constexpr int64_t kTimeout = 3'000'000;

TEST(NodeCheck, EachConditionAndItsOrder) {
  EXPECT_EQ(check_required_node({false, 0, 0, 0}, kTimeout), NodeProblem::kNeverSeen);
  EXPECT_EQ(check_required_node({true, 0, 0, 0}, kTimeout), NodeProblem::kNone);
  EXPECT_EQ(check_required_node({true, kTimeout, 0, 0}, kTimeout), NodeProblem::kNone);  // bound inclusive
  EXPECT_EQ(check_required_node({true, kTimeout + 1, 0, 0}, kTimeout), NodeProblem::kSilent);
  for (uint8_t h = 1; h <= 3; ++h)
    EXPECT_EQ(check_required_node({true, 0, h, 0}, kTimeout), NodeProblem::kUnhealthy);
  for (uint8_t m : {1, 2, 3, 7})
    EXPECT_EQ(check_required_node({true, 0, 0, m}, kTimeout), NodeProblem::kNotOperational);
  // A silent node is reported as silent, whatever it said last; an unhealthy one before its mode.
  EXPECT_EQ(check_required_node({true, kTimeout + 1, 2, 1}, kTimeout), NodeProblem::kSilent);
  EXPECT_EQ(check_required_node({true, 0, 1, 1}, kTimeout), NodeProblem::kUnhealthy);
  EXPECT_EQ(problem_name(NodeProblem::kNeverSeen), "missing");
  EXPECT_EQ(health_name(1), "WARNING");
  EXPECT_EQ(node_mode_name(1), "INITIALIZATION");
}

TEST(NodeCheck, RequiredNodesInTheControllerSlotOrder) {
  const auto r = required_nodes(40, 30, 31, 20);
  ASSERT_EQ(r.size(), 7u);
  EXPECT_EQ(r[0].role, "ground_station");
  EXPECT_EQ(r[0].node_id, 40);
  EXPECT_EQ(r[1].node_id, 30);
  EXPECT_EQ(r[2].node_id, 31);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r[3 + i].node_id, 20 + i);
  EXPECT_EQ(r[6].role, "esc3");
}

// The controller applies the same rule when asked to arm: a required node reporting WARNING or a
// mode other than OPERATIONAL refuses, and the next good NodeStatus of that node allows it again.
TEST(NodeCheck, ControllerRefusesToArmOnEachFailingCondition) {
  struct Case {
    uint8_t node, health, mode;
  };
  for (const Case c : {Case{30, 1, 0}, Case{21, 2, 0}, Case{40, 0, 1}, Case{31, 0, 2}, Case{23, 3, 7}}) {
    SCOPED_TRACE(testing::Message() << "node " << int(c.node) << " health " << int(c.health) << " mode "
                                    << int(c.mode));
    Rig rig(make_config(ParamValues{}));
    rig.run_until(2'500'000);
    ASSERT_TRUE(rig.ctl.healthy());
    rig.ctl.on_node_status(NodeStatusSeen{c.node, c.health, c.mode, 2});
    EXPECT_FALSE(rig.ctl.healthy());
    EXPECT_EQ(rig.command(true, Mode::kHold, Vec3(0, 0, -1)), CommandResult::kArmUnhealthy);
    EXPECT_FALSE(rig.ctl.armed());
    rig.ctl.on_node_status(NodeStatusSeen{c.node, 0, 0, 2});
    EXPECT_TRUE(rig.ctl.healthy());
    EXPECT_EQ(rig.command(true, Mode::kHold, Vec3(0, 0, -1)), CommandResult::kAccepted);
  }
}

// A node silent for longer than fs.node_status_timeout refuses arming too (the timeout is the rule's).
TEST(NodeCheck, ControllerRefusesToArmWithASilentNode) {
  Rig rig(make_config(ParamValues{}));
  rig.node_on[2] = false;  // mocap bridge's NodeStatus never heard
  rig.run_until(2'500'000);
  EXPECT_FALSE(rig.ctl.healthy());
  EXPECT_EQ(rig.command(true, Mode::kHold, Vec3(0, 0, -1)), CommandResult::kArmUnhealthy);
}

}  // namespace
