// The vehicle-bus schedule of a configuration (bus_schedule.hpp): both sides' defaults give the bus
// library's default rates, and each configured rate or node ID reaches the schedule.
#include <gtest/gtest.h>

#include "bus_schedule.hpp"
#include "hil/controller_node/cli.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/options.hpp"

namespace hil::harness {
namespace {

using dronecan::VehicleRates;

TEST(BusSchedule, TheDefaultsOfBothSidesAreTheBusDefaults) {
  // The plant's world defaults and node IDs, the controller's parameter defaults, node ID and State
  // rate, as a run starts them: the rates dronecan::VehicleRates{} holds (and `hil bus-load` shows).
  const VehicleRates r = vehicle_rates(plant::World{}, control::ParamValues{});
  EXPECT_EQ(r, VehicleRates{});
  EXPECT_EQ(r.imu_hz, plant::ImuParams{}.rate_hz);
  EXPECT_EQ(r.command_hz, plant_app::Options{}.gs_repeat_hz);
  // hil-controller's --state-rate default gives the node's default State period.
  EXPECT_EQ(controller_node::node_options(controller_node::CliOptions{}).state_period_us,
            controller_node::NodeOptions{}.state_period_us);
}

TEST(BusSchedule, TheWorldsRatesAreThePlantsSide) {
  plant::World w;
  w.imu.rate_hz = 1000;
  w.mocap.rate_hz = 250;
  w.esc.status_rate_hz = 50;
  const VehicleRates r = vehicle_rates(w, control::ParamValues{});
  EXPECT_EQ(r.imu_hz, 1000);
  EXPECT_EQ(r.mocap_hz, 250);
  EXPECT_EQ(r.esc_status_hz, 50);
  VehicleRates expected;
  expected.imu_hz = 1000;
  expected.mocap_hz = 250;
  expected.esc_status_hz = 50;
  EXPECT_EQ(r, expected) << "nothing else changes";
  double raw = 0, imu = 0;
  for (const auto& e : dronecan::vehicle_schedule(r, dronecan::Transport::kClassic)) {
    if (e.type_name == dronecan::RawCommand::kFullName) raw += e.rate_hz;
    if (e.type_name == dronecan::ImuSample::kFullName) imu += e.rate_hz;
  }
  EXPECT_EQ(raw, 1000) << "one RawCommand per IMU sample";
  EXPECT_EQ(imu, 1000);
}

TEST(BusSchedule, TheParametersNodesAreTheControllersSide) {
  control::ParamValues p;
  p.set(control::ParamId::nodes_imu, 33);
  p.set(control::ParamId::nodes_esc_base, 60);
  const VehicleRates r = vehicle_rates(plant::World{}, p);
  EXPECT_EQ(r.imu, 33);
  EXPECT_EQ(r.esc_first, 60);
  EXPECT_EQ(r.mocap, VehicleRates{}.mocap);
  // The controller's own rates come from its node options.
  controller_node::NodeOptions o;
  o.node_id = 12;
  o.state_period_us = 40'000;
  o.status_period_us = 500'000;
  VehicleRates c;
  controller_node::set_controller_rates(o, control::make_config(control::ParamValues{}).nodes, c);
  EXPECT_EQ(c.controller, 12);
  EXPECT_DOUBLE_EQ(c.state_hz, 25.0);
  EXPECT_DOUBLE_EQ(c.controller_status_hz, 2.0);
  o.state_period_us = 0;  // State on changes only: no periodic entry
  controller_node::set_controller_rates(o, control::make_config(control::ParamValues{}).nodes, c);
  EXPECT_EQ(c.state_hz, 0.0);
}

TEST(BusSchedule, AScenarioIsItsWorldAndItsParameters) {
  Scenario sc;
  sc.world.mocap.rate_hz = 200;
  sc.params.set(control::ParamId::nodes_mocap, 35);
  const VehicleRates r = vehicle_rates(sc);
  EXPECT_EQ(r.mocap_hz, 200);
  EXPECT_EQ(r.mocap, 35);
  EXPECT_EQ(r, vehicle_rates(sc.world, sc.params));
}

}  // namespace
}  // namespace hil::harness
