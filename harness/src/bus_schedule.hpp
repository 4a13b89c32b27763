// The vehicle-bus schedule of a configuration: what `hil bus-load`, `hil bench`, `hil preflight` and
// a run's accounting (model_utilisation) judge. The harness knows both sides, so it puts them
// together: the plant's rates from a world (plant_app::set_plant_rates: imu.rate_hz, mocap.rate_hz,
// esc.status_rate_hz, the ground station's heartbeat, the nodes hil-plant plays), then the
// controller's from its parameters (controller_node::set_controller_rates: the State and NodeStatus
// periods, its node ID, the nodes.* it listens to), each as `hil run` starts that process (no
// --gs-repeat-hz or --state-rate given: their defaults; the controller as node 10). The schedule
// itself is dronecan::vehicle_schedule.
#pragma once

#include <string>

#include "hil/control/params.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/plant/world.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// The rates of `world` and `params` as a run gives them to hil-plant and hil-controller. The
/// controller's nodes.* come last: on a run they equal the plant's (load_scenario checks it).
/// Throws std::invalid_argument if the parameters do not make a configuration (make_config).
[[nodiscard]] dronecan::VehicleRates vehicle_rates(const plant::World& world,
                                                   const control::ParamValues& params);
/// The rates of a scenario's run: its world and its controller parameters.
[[nodiscard]] dronecan::VehicleRates vehicle_rates(const Scenario& sc);

}  // namespace hil::harness
