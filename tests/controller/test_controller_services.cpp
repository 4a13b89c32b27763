// hil-controller's configuration services in process (ControllerNode + ParamServer + answer_pending,
// as run.cpp wires them, without the bus): GetSet over the whole table by index and by name with the
// standard's rules for unknown names and refused values, the kinds on the wire, parameters that are
// not safe in flight, SAVE/ERASE of the file, RestartNode's magic number, and sessions: a second
// scenario from t = 0 on the same node gives exactly the frames of the first.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "hil/control/params_yaml.hpp"
#include "hil/controller_node/services.hpp"
#include "node_harness.hpp"

namespace hil::controller_test {
namespace {

using Action = dc::InteractionCommand::Action;
using Mode = dc::InteractionMode;
using control::ParamId;

struct ServiceRig {
  explicit ServiceRig(std::string file = "") : params(control::ParamValues{}, std::move(file), 10) {}
  NodeHarness h;
  cn::ParamServer params;
  dc::ServiceClient client{126, dc::Transport::kClassic, dc::kPriorityLow};
  bool in_flight = false;
  cn::ServiceAction last;

  template <class Rs, class Rq>
  std::optional<Rs> call(uint16_t dtid, const Rq& rq) {
    std::array<CanFrame, dc::kServiceMaxFrames<dc::GetSetResponse>> frames{};
    const dc::EncodeResult r = client.request(10, dtid, rq, frames);
    if (!r.ok()) throw std::runtime_error("request encode failed");
    for (std::size_t i = 0; i < r.frames; ++i)
      if (!h.node.on_frame(frames[i]).empty()) throw std::runtime_error("a request answered by on_frame");
    EXPECT_NE(h.node.pending_request(), nullptr);
    std::span<const CanFrame> reply;
    last = cn::answer_pending(h.node, params, in_flight, reply);
    EXPECT_EQ(h.node.pending_request(), nullptr);
    for (const dc::Message& m : h.decode(reply))
      if (const auto* p = std::get_if<Rs>(&m)) return *p;
    return std::nullopt;
  }
  dc::GetSetResponse get(std::string_view name, uint16_t index = 0) {
    dc::GetSetRequest rq;
    rq.index = index;
    rq.set_name(name);
    return call<dc::GetSetResponse>(11, rq).value();
  }
  dc::GetSetResponse set(std::string_view name, const dc::ParamValue& v) {
    dc::GetSetRequest rq;
    rq.set_name(name);
    rq.value = v;
    return call<dc::GetSetResponse>(11, rq).value();
  }
};

TEST(ControllerServices, ListsTheWholeTableByIndexWithKindsAndBounds) {
  ServiceRig s;
  for (std::size_t i = 0; i < control::kParamCount; ++i) {
    const control::ParamSpec& spec = control::param_table()[i];
    const dc::GetSetResponse r = s.get("", static_cast<uint16_t>(i));
    ASSERT_EQ(r.name_view(), spec.key) << i;
    switch (spec.kind) {
      case control::ParamKind::kReal:
        EXPECT_EQ(r.value, dc::ParamValue::real(static_cast<float>(spec.default_value))) << spec.key;
        EXPECT_EQ(r.max_value, dc::ParamNumericValue::real(static_cast<float>(spec.max))) << spec.key;
        EXPECT_EQ(r.min_value, dc::ParamNumericValue::real(static_cast<float>(spec.min))) << spec.key;
        break;
      case control::ParamKind::kInt:
        EXPECT_EQ(r.value, dc::ParamValue::integer(std::llround(spec.default_value))) << spec.key;
        EXPECT_EQ(r.max_value, dc::ParamNumericValue::integer(std::llround(spec.max))) << spec.key;
        break;
      case control::ParamKind::kBool:
        EXPECT_EQ(r.value, dc::ParamValue::boolean(true)) << spec.key;
        EXPECT_TRUE(r.max_value.empty() && r.min_value.empty()) << spec.key;
        break;
      case control::ParamKind::kChoice:
        EXPECT_EQ(r.value, dc::ParamValue::string("quadrotor")) << spec.key;
        EXPECT_TRUE(r.max_value.empty() && r.min_value.empty()) << spec.key;
        break;
    }
    EXPECT_EQ(r.default_value, r.value) << spec.key;
  }
  // Past the end: the standard's "no such parameter" (empty name, empty value).
  const dc::GetSetResponse end = s.get("", static_cast<uint16_t>(control::kParamCount));
  EXPECT_EQ(end.name_len, 0);
  EXPECT_TRUE(end.value.empty());
  EXPECT_EQ(s.h.node.count(cn::NodeCounter::kServiceRequests), control::kParamCount + 1);
}

TEST(ControllerServices, NameIsPreferredAndUnknownNamesGetTheEmptyAnswer) {
  ServiceRig s;
  EXPECT_EQ(s.get("vm.x.stiffness", 0).name_view(), "vm.x.stiffness");  // index 0 is vehicle.mass
  const dc::GetSetResponse none = s.get("vm.x.stifness");
  EXPECT_EQ(none.name_len, 0);
  EXPECT_TRUE(none.value.empty() && none.default_value.empty());
  // A set of an unknown name changes nothing and gets the same answer.
  const dc::GetSetResponse none2 = s.set("no.such.key", dc::ParamValue::real(1));
  EXPECT_EQ(none2.name_len, 0);
  EXPECT_EQ(s.params.values(), control::ParamValues{});
}

TEST(ControllerServices, SetsTakeEffectAtOnceAndRefusalsKeepTheValue) {
  ServiceRig s;
  // A real: the float32 7.2 is read as the decimal 7.2, the double the file "7.2" gives.
  dc::GetSetResponse r = s.set("vm.x.stiffness", dc::ParamValue::real(7.2F));
  EXPECT_EQ(r.value, dc::ParamValue::real(7.2F));
  const double from_file =
      control::load_params_text("vm: {x: {stiffness: 7.2}}\n", "t.yaml").get(ParamId::vm_x_stiffness);
  EXPECT_EQ(s.params.values().get(ParamId::vm_x_stiffness), from_file);
  EXPECT_EQ(s.h.node.controller().config().vm[0].stiffness_N_m, 7.2);  // the library has it now
  EXPECT_EQ(s.h.node.count(cn::NodeCounter::kConfigApplied), 1u);
  // An integer for a real is fine.
  EXPECT_EQ(s.set("vm.y.stiffness", dc::ParamValue::integer(20)).value, dc::ParamValue::real(20.0F));

  auto refused = [&](std::string_view key, const dc::ParamValue& v) {
    const control::ParamValues before = s.params.values();
    const control::ControllerConfig cfg_before = s.h.node.controller().config();
    const dc::GetSetResponse a = s.set(key, v);
    EXPECT_EQ(a.name_view(), key);
    EXPECT_EQ(a.value, cn::value_to_wire(control::spec(*control::find_param(key)),
                                         before.get(*control::find_param(key))))
        << key << ": the answer carries the value in force";
    EXPECT_EQ(s.params.values(), before) << key;
    EXPECT_EQ(s.h.node.controller().config().vm[0].stiffness_N_m, cfg_before.vm[0].stiffness_N_m);
    EXPECT_NE(s.last.log.find("not changed"), std::string::npos) << s.last.log;
  };
  refused("vm.x.stiffness", dc::ParamValue::real(-1.0F));            // below min
  refused("vm.x.stiffness", dc::ParamValue::real(2e4F));             // above max
  refused("vm.x.stiffness", dc::ParamValue::string("soft"));         // a kind that does not fit
  refused("vm.x.stiffness", dc::ParamValue::real(std::nanf("")));    // not finite
  refused("nodes.imu", dc::ParamValue::real(31.5F));                 // not an integer
  refused("nodes.imu", dc::ParamValue::integer(10));                 // this node's own ID
  refused("est.mocap_period", dc::ParamValue::real(0.1F));           // 2 bw T >= 1 (make_config)
  refused("nodes.require_node_status", dc::ParamValue::integer(2));  // a boolean
  refused("vm.coupling", dc::ParamValue::string("stiff"));           // not a choice name
  refused("vm.coupling", dc::ParamValue::integer(2));                // not a choice index

  // The other kinds.
  EXPECT_EQ(s.set("nodes.imu", dc::ParamValue::integer(33)).value, dc::ParamValue::integer(33));
  EXPECT_EQ(s.h.node.controller().config().nodes.imu, 33);
  EXPECT_EQ(s.set("nodes.require_node_status", dc::ParamValue::boolean(false)).value,
            dc::ParamValue::boolean(false));
  EXPECT_FALSE(s.h.node.controller().config().nodes.require_node_status);
  EXPECT_EQ(s.set("vm.coupling", dc::ParamValue::string("generic")).value, dc::ParamValue::string("generic"));
  EXPECT_EQ(s.h.node.controller().config().coupling, control::Coupling::kGeneric);
  EXPECT_EQ(s.set("vm.coupling", dc::ParamValue::integer(0)).value, dc::ParamValue::string("quadrotor"));
}

// Arms the node through the default schedule (every required node heard) and a ground-station arm.
int64_t arm(ServiceRig& s) {
  int64_t t = 0;
  for (; t < 1'500'000; t += 2000) s.h.step(t);
  s.h.feed(NodeHarness::command(1, Action::kArm, Mode::kHold), 40);
  EXPECT_TRUE(s.h.node.controller().armed());
  s.h.step(t);
  return t + 2000;
}

TEST(ControllerServices, InFlightOnlyTheSafeParametersChangeAndTheStateIsKept) {
  ServiceRig s;
  const int64_t t = arm(s);
  s.in_flight = true;  // armed with IMU samples arriving (the shell's rule)
  const auto est_before = s.h.node.controller().estimate().p_WB_W;
  EXPECT_EQ(s.set("vm.x.stiffness", dc::ParamValue::real(20.0F)).value, dc::ParamValue::real(20.0F));
  EXPECT_TRUE(s.h.node.controller().armed()) << "retune keeps the state";
  EXPECT_EQ(s.h.node.controller().estimate().p_WB_W, est_before);
  EXPECT_EQ(s.h.node.controller().mode(), control::Mode::kHold);
  // Not safe in flight: refused, the value in force comes back; the same value is no change and fine.
  const dc::GetSetResponse k = s.set("rotor.k_f", dc::ParamValue::real(9e-6F));
  EXPECT_EQ(k.value,
            dc::ParamValue::real(static_cast<float>(control::spec(ParamId::rotor_k_f).default_value)));
  EXPECT_NE(s.last.log.find("not safe to change in flight"), std::string::npos) << s.last.log;
  (void)s.set("rotor.k_f", cn::value_to_wire(control::spec(ParamId::rotor_k_f),
                                             s.params.values().get(ParamId::rotor_k_f)));
  EXPECT_TRUE(s.h.node.controller().armed());
  // ERASE, RestartNode and Session START are refused in flight too.
  EXPECT_FALSE(s.call<dc::ExecuteOpcodeResponse>(10, dc::ExecuteOpcodeRequest{1, 0})->ok);
  EXPECT_FALSE(
      s.call<dc::RestartNodeResponse>(5, dc::RestartNodeRequest{dc::RestartNodeRequest::kMagicNumber})->ok);
  EXPECT_FALSE(s.last.restart);
  const auto sr = s.call<dc::SessionResponse>(230, dc::SessionRequest{dc::SessionRequest::kOpcodeStart});
  EXPECT_EQ(sr->status, dc::SessionResponse::kStatusArmed);
  EXPECT_TRUE(sr->armed);
  EXPECT_TRUE(s.h.node.controller().armed());
  // Disarmed (not in flight), the same change goes through and rebuilds the library.
  s.in_flight = false;
  EXPECT_EQ(s.set("rotor.k_f", dc::ParamValue::real(9e-6F)).value, dc::ParamValue::real(9e-6F));
  EXPECT_FALSE(s.h.node.controller().armed()) << "a new library starts disarmed";
  (void)t;
}

TEST(ControllerServices, SaveWritesTheFileAtomicallyAndEraseRestoresTheDefaults) {
  const std::string dir = ::testing::TempDir() + "/hil-services-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/controller.yaml";
  { std::ofstream(file) << "vm: {x: {stiffness: 7.2}}\n"; }
  ServiceRig s(file);
  (void)s.set("vm.z.anchor", dc::ParamValue::real(12.5F));
  EXPECT_TRUE(s.call<dc::ExecuteOpcodeResponse>(10, dc::ExecuteOpcodeRequest{0, 0})->ok);
  control::ParamValues want;
  want.set(ParamId::vm_z_anchor, 12.5);
  EXPECT_EQ(control::load_params_file(file), want);  // every parameter in force, read back exactly
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "controller.yaml") << "no temporary file left";
  // ERASE: the defaults in force and in the file.
  EXPECT_TRUE(s.call<dc::ExecuteOpcodeResponse>(10, dc::ExecuteOpcodeRequest{1, 0})->ok);
  EXPECT_EQ(s.params.values(), control::ParamValues{});
  EXPECT_EQ(s.h.node.controller().config().vm[2].anchor_N_m,
            control::spec(ParamId::vm_z_anchor).default_value);
  EXPECT_EQ(control::load_params_file(file), control::ParamValues{});
  // An unknown opcode, and SAVE into a folder that is gone: ok = false with an error argument.
  const auto bad = s.call<dc::ExecuteOpcodeResponse>(10, dc::ExecuteOpcodeRequest{7, 0});
  EXPECT_FALSE(bad->ok);
  EXPECT_NE(bad->argument, 0);
  std::filesystem::remove_all(dir);
  EXPECT_FALSE(s.call<dc::ExecuteOpcodeResponse>(10, dc::ExecuteOpcodeRequest{0, 0})->ok);
}

TEST(ControllerServices, RestartNeedsTheMagicNumber) {
  ServiceRig s;
  EXPECT_FALSE(s.call<dc::RestartNodeResponse>(5, dc::RestartNodeRequest{0xACCE551B1DULL})->ok);
  EXPECT_FALSE(s.last.restart);
  EXPECT_TRUE(
      s.call<dc::RestartNodeResponse>(5, dc::RestartNodeRequest{dc::RestartNodeRequest::kMagicNumber})->ok);
  EXPECT_TRUE(s.last.restart);  // the shell re-executes once the answer is out
}

// The decoded RawCommand and State transfers the node sends for a scenario: hover, arm, hold.
std::vector<dc::Message> scenario(ServiceRig& s) {
  Encoder enc;  // a new plant: its transfer IDs start at 0
  std::vector<dc::Message> out;
  const auto arm_cmd = NodeHarness::command(1, Action::kArm, Mode::kHold);
  for (int64_t t = 0; t < 2'000'000; t += 2000) {
    const Schedule::Period p = Schedule::period(enc, t, t >= 1'500'000 ? &arm_cmd : nullptr);
    for (const CanFrame& f : p.before) s.h.decode(s.h.node.on_frame(f), out);
    for (const CanFrame& f : p.imu) s.h.decode(s.h.node.on_frame(f), out);
  }
  std::erase_if(out, [](const dc::Message& m) {
    return !std::holds_alternative<dc::RawCommand>(m) && !std::holds_alternative<dc::InteractionState>(m);
  });
  return out;
}

TEST(ControllerServices, ASessionServesTheNextScenarioExactlyAsANewProcess) {
  ServiceRig s;
  (void)s.h.decode(s.h.node.start());
  const std::vector<dc::Message> first = scenario(s);
  ASSERT_GT(first.size(), 900u);
  EXPECT_TRUE(s.h.node.controller().armed());
  // The plant has gone (no IMU for a while): not in flight, START resets and disarms.
  const auto r = s.call<dc::SessionResponse>(230, dc::SessionRequest{dc::SessionRequest::kOpcodeStart});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, dc::SessionResponse::kStatusOk);
  EXPECT_FALSE(r->armed);
  EXPECT_EQ(r->session, 1u);
  EXPECT_EQ(r->cycles, 0u);
  EXPECT_EQ(r->params_fingerprint, control::params_fingerprint());
  // The next scenario's time starts at 0 again; every frame the controller sends is as the first's.
  const std::vector<dc::Message> second = scenario(s);
  ASSERT_EQ(second.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) ASSERT_TRUE(first[i] == second[i]) << "transfer " << i;
  const auto q = s.call<dc::SessionResponse>(230, dc::SessionRequest{dc::SessionRequest::kOpcodeQuery});
  EXPECT_EQ(q->session, 1u);
  EXPECT_EQ(q->cycles, 1000u);
  EXPECT_TRUE(q->armed);
  // A Session answer is followed by a NodeStatus (a plant waiting for it starts at once).
  std::array<CanFrame, 4> frames{};
  const dc::EncodeResult e = s.client.request(10, 230, dc::SessionRequest{0}, frames);
  for (std::size_t i = 0; i < e.frames; ++i) (void)s.h.node.on_frame(frames[i]);
  std::span<const CanFrame> reply;
  (void)cn::answer_pending(s.h.node, s.params, false, reply);
  const auto msgs = s.h.decode(reply);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<dc::SessionResponse>(msgs[0]));
  EXPECT_TRUE(std::holds_alternative<dc::NodeStatus>(msgs[1]));
  // Without the session start the second scenario would not even run: its samples' time goes back.
  ServiceRig t;
  (void)scenario(t);
  const std::vector<dc::Message> again = scenario(t);
  EXPECT_GT(t.h.node.controller().count(control::Counter::kImuTimeNotIncreasing), 0u);
  EXPECT_FALSE(again.size() == first.size() && std::equal(again.begin(), again.end(), first.begin()));
}

}  // namespace
}  // namespace hil::controller_test
