#include "bus_schedule.hpp"

#include "hil/controller_node/cli.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/options.hpp"

namespace hil::harness {

dronecan::VehicleRates vehicle_rates(const plant::World& world, const control::ParamValues& params) {
  dronecan::VehicleRates r;
  const plant_app::NodeIds plant_ids;  // the run gives hil-plant no node ID but --controller-node's default
  plant_app::set_plant_rates(world, plant_ids, plant_app::Options{}.gs_repeat_hz, r);
  controller_node::CliOptions c;  // as run.cpp starts hil-controller: --node-id, no --state-rate
  c.node_id = plant_ids.controller;
  controller_node::set_controller_rates(controller_node::node_options(c), control::make_config(params).nodes,
                                        r);
  return r;
}

dronecan::VehicleRates vehicle_rates(const Scenario& sc) {
  return vehicle_rates(sc.world, sc.params);
}

}  // namespace hil::harness
