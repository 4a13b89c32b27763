// The built hil-controller on a private simbus, configured through the harness's ControllerLink (the
// client `hil params` and `hil run --controller external` use): the whole table listed by index,
// GetSet by name with the standard's answers, SAVE writing the file that a restart then reads,
// RestartNode re-executing the same process (same PID, uptime back to 0), ERASE, and the in-flight
// rule while a test node flies it (controller_stub.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../controller/controller_stub.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/controller_node/services.hpp"
#include "vehicle/controller_link.hpp"

namespace hil::controller_test {
namespace {

using harness::ControllerLink;
using harness::LinkOptions;
using Action = dc::InteractionCommand::Action;
using Mode = dc::InteractionMode;

struct Board {
  explicit Board(const std::string& tag, const std::string& params_text = "vm: {x: {stiffness: 7.2}}\n") {
    scope = unique_scope(tag);
    ::setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
    owner = std::make_unique<bus::SimbusOwner>("board");
    dir = std::filesystem::temp_directory_path().string() + "/" + scope;
    std::filesystem::create_directories(dir);
    params = dir + "/controller.yaml";
    std::ofstream(params) << params_text;
    stub = std::make_unique<VehicleStub>(owner->uri());
    proc = std::make_unique<ControllerProcess>(
        std::vector<std::string>{"--bus", owner->uri(), "--node-id", "10", "--params", params},
        dir + "/out.txt");
    LinkOptions lo;
    lo.bus = owner->uri();
    lo.client = 126;
    link = std::make_unique<ControllerLink>(lo);
    EXPECT_TRUE(link->wait_for_server(10'000'000)) << read_file(dir + "/out.txt");
  }
  ~Board() {
    link.reset();
    proc.reset();
    std::filesystem::remove_all(dir);
  }
  std::string scope, dir, params;
  std::unique_ptr<bus::SimbusOwner> owner;
  std::unique_ptr<VehicleStub> stub;
  std::unique_ptr<ControllerProcess> proc;
  std::unique_ptr<ControllerLink> link;
};

dc::InteractionCommand arm_hold() {
  dc::InteractionCommand c;
  c.sequence = 1;
  c.action = Action::kArm;
  c.mode = Mode::kHold;
  c.p_ref_W = {0.0F, 0.0F, -1.0F};
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

TEST(BoardServices, ListsGetsAndSetsTheTableOverTheBus) {
  Board b("list");
  std::vector<std::string> names;
  for (uint16_t i = 0;; ++i) {
    const auto r = b.link->get_index(i);
    ASSERT_TRUE(r) << "no answer at index " << i;
    if (r->name_len == 0) break;
    names.emplace_back(r->name_view());
  }
  ASSERT_EQ(names.size(), control::kParamCount);
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(names[i], control::param_table()[i].key);
  // The file's value is in force; the default is the table's.
  const auto k = b.link->get("vm.x.stiffness");
  ASSERT_TRUE(k);
  EXPECT_EQ(k->value, dc::ParamValue::real(7.2F));
  EXPECT_EQ(k->default_value, dc::ParamValue::real(14.4F));
  EXPECT_EQ(k->min_value, dc::ParamNumericValue::real(0.0F));
  EXPECT_EQ(k->max_value, dc::ParamNumericValue::real(1e4F));
  // Set, refused set, unknown name.
  EXPECT_EQ(b.link->set("vm.x.stiffness", dc::ParamValue::real(20.5F))->value, dc::ParamValue::real(20.5F));
  EXPECT_EQ(b.link->get("vm.x.stiffness")->value, dc::ParamValue::real(20.5F));
  EXPECT_EQ(b.link->set("vm.x.stiffness", dc::ParamValue::real(-3.0F))->value, dc::ParamValue::real(20.5F));
  const auto none = b.link->get("vm.x.stiffnes");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->name_len, 0);
  EXPECT_TRUE(none->value.empty());
  std::printf(
      "GetSet round trip over simbus (hil-controller asleep between requests): median %.0f us of %zu\n",
      median(b.link->round_trips_us()), b.link->round_trips_us().size());
  EXPECT_GT(median(b.link->round_trips_us()), 0.0);
}

TEST(BoardServices, SaveThenRestartReadsTheSavedFileAndEraseRestoresTheDefaults) {
  Board b("restart");
  ASSERT_EQ(b.link->set("vm.z.anchor", dc::ParamValue::real(12.5F))->value, dc::ParamValue::real(12.5F));
  const auto saved = b.link->execute(dc::ExecuteOpcodeRequest::kOpcodeSave);
  ASSERT_TRUE(saved);
  EXPECT_TRUE(saved->ok);
  control::ParamValues want;
  want.set(control::ParamId::vm_x_stiffness, 7.2);
  want.set(control::ParamId::vm_z_anchor, 12.5);
  EXPECT_EQ(control::load_params_file(b.params), want);
  // A set that is not saved is lost by the restart.
  ASSERT_EQ(b.link->set("vm.y.stiffness", dc::ParamValue::real(30.0F))->value, dc::ParamValue::real(30.0F));
  // Uptime first past 0 s (the heartbeat runs on the wall clock while no IMU sample comes).
  while (b.link->liveness().last.uptime_sec < 1) ASSERT_TRUE(b.link->wait_for_server(3'000'000));
  EXPECT_FALSE(b.link->restart(0x1234)->ok);  // the standard's magic number only
  const auto r = b.link->restart(dc::RestartNodeRequest::kMagicNumber);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok);
  const int64_t end = monotonic_us() + 10'000'000;
  while (!b.link->liveness().went_back && monotonic_us() < end)
    (void)b.link->wait_for_server(end - monotonic_us());
  ASSERT_TRUE(b.link->liveness().went_back) << "no NodeStatus with a smaller uptime after RestartNode";
  EXPECT_EQ(b.link->liveness().uptime_after, 0u);
  EXPECT_EQ(::kill(b.proc->pid(), 0), 0) << "the same process (re-executed), not a new one";
  EXPECT_FALSE(b.proc->wait_exit(0).has_value());
  EXPECT_EQ(b.link->get("vm.z.anchor")->value, dc::ParamValue::real(12.5F))
      << "the saved file was read again";
  EXPECT_EQ(b.link->get("vm.y.stiffness")->value, dc::ParamValue::real(14.4F)) << "the unsaved set is gone";
  // ERASE: defaults in force and in the file.
  ASSERT_TRUE(b.link->execute(dc::ExecuteOpcodeRequest::kOpcodeErase)->ok);
  EXPECT_EQ(b.link->get("vm.x.stiffness")->value, dc::ParamValue::real(14.4F));
  EXPECT_EQ(control::load_params_file(b.params), control::ParamValues{});
  const std::string log = read_file(b.dir + "/out.txt");
  EXPECT_NE(log.find("re-executing"), std::string::npos) << log;
}

TEST(BoardServices, InFlightOnlySafeParametersChangeAndNoSessionStarts) {
  Board b("flight", "");
  // Fly it: the default schedule for 1.2 s, then arm and hold (controller_stub.hpp).
  int64_t t = 0;
  for (; t < 1'200'000; t += 2000) ASSERT_TRUE(b.stub->step(t).complete);
  b.stub->send_command(arm_hold(), b.stub->ids().ground_station);
  for (; t < 1'600'000; t += 2000) ASSERT_TRUE(b.stub->step(t).complete);
  const auto st = b.link->session(dc::SessionRequest::kOpcodeQuery);
  ASSERT_TRUE(st);
  ASSERT_TRUE(st->armed);
  // Armed with IMU samples arriving: a gain changes, the vehicle model does not, no session starts.
  EXPECT_EQ(b.link->set("vm.x.stiffness", dc::ParamValue::real(10.0F))->value, dc::ParamValue::real(10.0F));
  const float k_f = static_cast<float>(control::spec(control::ParamId::rotor_k_f).default_value);
  EXPECT_EQ(b.link->set("rotor.k_f", dc::ParamValue::real(9e-6F))->value, dc::ParamValue::real(k_f));
  EXPECT_EQ(b.link->session(dc::SessionRequest::kOpcodeStart)->status, dc::SessionResponse::kStatusArmed);
  for (int i = 0; i < 10; ++i, t += 2000) ASSERT_TRUE(b.stub->step(t).complete);  // it flies on
  EXPECT_TRUE(b.link->session(dc::SessionRequest::kOpcodeQuery)->armed);
  // The plant has gone (no IMU for over 1 s): not in flight any more; a session starts, disarmed.
  ::usleep(1'200'000);
  const auto s2 = b.link->session(dc::SessionRequest::kOpcodeStart);
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->status, dc::SessionResponse::kStatusOk);
  EXPECT_FALSE(s2->armed);
  EXPECT_EQ(s2->session, 1u);
  EXPECT_EQ(b.link->set("rotor.k_f", dc::ParamValue::real(9e-6F))->value, dc::ParamValue::real(9e-6F));
}

}  // namespace
}  // namespace hil::controller_test
