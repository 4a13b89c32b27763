// Facts shared across the bus, each defined once, checked here against every place that uses it:
// - the vehicle preset (hil/preset/vehicle.hpp): the controller's parameter defaults and the
//   plant's World defaults are the same numbers (gravity included);
// - the failsafe reasons and actions: the DSDL's constants (hil.interaction.State) are the one table
//   of hil/dronecan/failsafe_codes.hpp, both ways; the controller (hil/control/failsafe.hpp), the
//   wire's text (hil_types.hpp) and the harness's names (fault_metrics.hpp, scenario `reason:`)
//   are that table's, and so are the actions a scenario may await (and the reference table's list).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>

#include "fault_metrics.hpp"
#include "hil/control/failsafe.hpp"
#include "hil/control/params.hpp"
#include "hil/dronecan/failsafe_codes.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/plant/world.hpp"
#include "scenario_keys.hpp"

namespace {

using hil::control::FailsafeReason;
using hil::control::ParamId;
using WireReason = hil::dronecan::InteractionState::FailsafeReason;

TEST(SharedFacts, TheVehiclePresetIsTheSameOnBothSidesOfTheBus) {
  const hil::control::ControllerConfig c = hil::control::make_config(hil::control::ParamValues{});
  const hil::plant::World w;
  EXPECT_EQ(c.gravity_m_s2, w.gravity_m_s2);
  EXPECT_EQ(c.gravity_m_s2, 9.80665);  // standard gravity
  EXPECT_EQ(c.mass_kg, w.vehicle.mass_kg);
  EXPECT_EQ(c.att.inertia_kg_m2, w.vehicle.inertia_diag_kg_m2);
  EXPECT_EQ(c.rotor.k_f, w.vehicle.k_f_N_per_rad2_s2);
  EXPECT_EQ(c.rotor.k_m, w.vehicle.k_m());
  EXPECT_EQ(c.rotor.omega_max_rad_s, w.vehicle.omega_max_rad_s);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(c.rotor.x_m[i], w.vehicle.rotor_positions_B_m[i].x()) << "rotor " << i;
    EXPECT_EQ(c.rotor.y_m[i], w.vehicle.rotor_positions_B_m[i].y()) << "rotor " << i;
    EXPECT_EQ(w.vehicle.rotor_positions_B_m[i].z(), 0.0) << "rotor " << i;
    EXPECT_EQ(c.rotor.spin[i], w.vehicle.rotor_spin[i]) << "rotor " << i;
  }
  EXPECT_EQ(c.contact_B_m, w.vehicle.probe_B_m);
}

// The DSDL's constants NAME -> value whose name starts with prefix (the State definition itself).
std::map<std::string, int> dsdl_constants(const std::string& prefix) {
  std::ifstream in(std::string(HIL_DSDL_DIR) + "/hil/interaction/20604.State.uavcan");
  EXPECT_TRUE(in) << HIL_DSDL_DIR;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, int> out;
  const std::regex constant(R"(^uint\d+ )" + prefix + R"(([A-Z0-9_]+) = (\d+)\s*$)", std::regex::multiline);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), constant); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = std::stoi((*it)[2]);
  return out;
}
std::string upper(std::string_view n) {
  std::string s(n);
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

TEST(SharedFacts, TheFailsafeTableIsTheDsdlsConstants) {
  // Every constant FAILSAFE_REASON_<X> is a row of the table named x (and NONE is 0), and every row
  // is a constant: the same set both ways.
  std::map<std::string, int> table{{"NONE", 0}};
  for (const auto& r : hil::dronecan::kFailsafeReasons) table[upper(r.name)] = static_cast<int>(r.reason);
  const auto dsdl = dsdl_constants("FAILSAFE_REASON_");
  ASSERT_GE(dsdl.size(), 9u);
  EXPECT_EQ(dsdl, table);
  std::map<std::string, int> actions;
  for (const auto& a : hil::dronecan::kFailsafeActions) actions[upper(a.name)] = static_cast<int>(a.action);
  EXPECT_EQ(dsdl_constants("FAILSAFE_ACTION_"), actions);
  EXPECT_EQ(actions.size(), 4u);
}

TEST(SharedFacts, EveryoneNamesTheFailsafeReasonsByTheTable) {
  using hil::dronecan::FailsafeAction;
  ASSERT_EQ(std::size(hil::control::kFailsafeReasons), std::size(hil::dronecan::kFailsafeReasons));
  for (std::size_t i = 0; i < std::size(hil::dronecan::kFailsafeReasons); ++i) {
    const auto& row = hil::dronecan::kFailsafeReasons[i];
    const int code = static_cast<int>(row.reason);
    SCOPED_TRACE(std::string(row.name));
    EXPECT_FALSE(row.condition.empty());
    // The controller raises it by this code and demands the table's action.
    EXPECT_EQ(hil::control::kFailsafeReasons[i], row.reason);
    EXPECT_EQ(hil::control::reason_name(row.reason), row.name);
    EXPECT_EQ(hil::control::action_of(row.reason), row.action);
    EXPECT_NE(row.action, FailsafeAction::kNone);
    EXPECT_LT(code, hil::control::kFailsafeReasonCount);
    // The wire's text (hil decode) and the harness (scenario `reason:`, result.json events).
    EXPECT_EQ(std::string(hil::dronecan::to_string(static_cast<WireReason>(code))), row.name);
    EXPECT_EQ(hil::harness::failsafe_reason_name(code), row.name);
    EXPECT_EQ(hil::harness::failsafe_reason_code(std::string(row.name)), code);
  }
  std::string awaitable;
  for (const auto& a : hil::dronecan::kFailsafeActions) {
    EXPECT_EQ(hil::control::action_name(a.action), a.name);
    EXPECT_EQ(std::string(hil::dronecan::to_string(a.action)), a.name);
    // A scenario's `action:` (failsafe_delay) is any of them but none, by the table's name.
    const auto code = hil::harness::failsafe_action_code(std::string(a.name));
    if (a.action == FailsafeAction::kNone) {
      EXPECT_FALSE(code);
    } else {
      EXPECT_EQ(code, static_cast<int>(a.action));
      awaitable += (awaitable.empty() ? "" : ", ") + std::string(a.name);
    }
  }
  EXPECT_EQ(hil::harness::failsafe_action_names(), awaitable);
  EXPECT_FALSE(hil::harness::failsafe_action_code("loiter"));
  // The generated reference table states the same choices.
  const hil::harness::ScenarioKey* key = hil::harness::find_scenario_key("expect[].action");
  ASSERT_NE(key, nullptr);
  EXPECT_EQ(key->rule, awaitable);
  EXPECT_EQ(hil::control::action_of(FailsafeReason::kNone), FailsafeAction::kNone);
  EXPECT_EQ(hil::harness::failsafe_reason_name(0), "none");
  // The retired codes 6 and 7 and the free ones are no reason of anyone's.
  for (const int code : {6, 7, 11, 63}) {
    SCOPED_TRACE(code);
    EXPECT_EQ(hil::harness::failsafe_reason_name(code), "reason " + std::to_string(code));
    EXPECT_EQ(hil::control::reason_name(static_cast<FailsafeReason>(code)), "unknown");
    EXPECT_EQ(std::string(hil::dronecan::to_string(static_cast<WireReason>(code))), "reserved");
  }
  EXPECT_FALSE(hil::harness::failsafe_reason_code("command_timeout"));
  EXPECT_FALSE(hil::harness::failsafe_reason_code("none"));
}

}  // namespace
