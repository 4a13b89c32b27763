// Facts shared across the bus, each defined once, checked here against every place that uses it:
// - the vehicle preset (hil/preset/vehicle.hpp): the controller's parameter defaults and the
//   plant's World defaults are the same numbers (gravity included);
// - the failsafe reason codes: the controller's (hil/control/failsafe.hpp), the wire's enum
//   (hil/dronecan/hil_types.hpp), the DSDL's constants (hil.interaction.State) and the names the
//   harness judges and reports by (fault_metrics.hpp, scenario `reason:`).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "fault_metrics.hpp"
#include "hil/control/params.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/plant/world.hpp"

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

TEST(SharedFacts, FailsafeReasonCodesAgreeEverywhere) {
  // The DSDL's constants, read from the definition itself.
  std::ifstream in(std::string(HIL_DSDL_DIR) + "/hil/interaction/20604.State.uavcan");
  ASSERT_TRUE(in) << HIL_DSDL_DIR;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, int> dsdl;
  const std::regex constant(R"(uint6 FAILSAFE_REASON_([A-Z_]+) = (\d+))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), constant); it != std::sregex_iterator(); ++it)
    dsdl[(*it)[1]] = std::stoi((*it)[2]);
  // DSDL name of each controller reason (upper case of its name; node_status_missing is NODE_MISSING).
  auto dsdl_name = [](std::string n) {
    if (n == "node_status_missing") n = "node_missing";
    for (char& ch : n) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return n;
  };
  ASSERT_GE(std::size(hil::control::kFailsafeReasons), 8u);
  for (const FailsafeReason r : hil::control::kFailsafeReasons) {
    const int code = static_cast<int>(r);
    const std::string name(hil::control::reason_name(r));
    SCOPED_TRACE(name);
    EXPECT_NE(name, "unknown");
    EXPECT_EQ(dsdl.at(dsdl_name(name)), code);
    // The wire's enum names the same code the same way (the DroneCAN library's spelling).
    std::string wire = hil::dronecan::to_string(static_cast<WireReason>(code));
    EXPECT_EQ(wire == "node_missing" ? "node_status_missing" : wire, name);
    // The harness reports and parses it by the controller's name.
    EXPECT_EQ(hil::harness::failsafe_reason_name(code), name);
    EXPECT_EQ(hil::harness::failsafe_reason_code(name), code);
    EXPECT_LT(code, hil::control::kFailsafeReasonCount);
  }
  EXPECT_EQ(dsdl.at("NONE"), 0);
  EXPECT_EQ(hil::harness::failsafe_reason_name(0), "none");
  // The codes the wire reserves and this controller never raises keep their wire names.
  EXPECT_EQ(hil::harness::failsafe_reason_name(dsdl.at("COMMAND_TIMEOUT")), "command_timeout");
  EXPECT_EQ(hil::harness::failsafe_reason_name(dsdl.at("OTHER")), "other");
  EXPECT_EQ(hil::harness::failsafe_reason_name(63), "reason 63");
  EXPECT_FALSE(hil::harness::failsafe_reason_code("command_timeout"));
}

}  // namespace
