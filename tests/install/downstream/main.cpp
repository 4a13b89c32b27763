// Uses each installed library once through its public headers: the DroneCAN codec (a NodeStatus
// round trip), the parameter loader and the control configuration (the installed pelican.yaml), the
// world loader and the Simbody plant (the installed wall_contact.yaml, stepped for 0.1 s).
// Prints one line per check; exits 1 on the first that fails.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "hil/control/params.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant/world_file.hpp"

namespace {

int fail(const char* what) {
  std::printf("FAIL %s\n", what);
  return 1;
}

}  // namespace

int main() try {
  hil::dronecan::NodeStatus sent;
  sent.uptime_sec = 4242;
  sent.health = hil::dronecan::NodeStatus::kHealthWarning;
  sent.vendor_specific_status_code = 0xBEEF;
  std::array<uint8_t, 8> payload{};
  const std::size_t n = hil::dronecan::encode(sent, payload);
  hil::dronecan::NodeStatus back;
  if (n != hil::dronecan::NodeStatus::kMaxBytesClassic ||
      hil::dronecan::decode(std::span<const uint8_t>(payload.data(), n), back) !=
          hil::dronecan::DecodeStatus::kOk ||
      !(back == sent))
    return fail("dronecan: NodeStatus round trip");
  std::printf("ok dronecan: NodeStatus round trip (%zu bytes)\n", n);

  const hil::control::ParamValues params = hil::control::load_params_file(HIL_PARAMS_FILE);
  const double mass = params.get(hil::control::ParamId::vehicle_mass);
  if (!(mass > 0.0)) return fail("control: vehicle.mass from the installed parameter file");
  (void)hil::control::make_config(params);
  std::printf("ok control: %s loaded, vehicle.mass = %g kg\n", HIL_PARAMS_FILE, mass);

  const hil::plant::World world = hil::plant::load_world_file(HIL_WORLD_FILE);
  hil::plant::Plant plant(world);
  const int64_t t0 = plant.time_us();
  const int steps = static_cast<int>(100'000 / plant.dt_us());
  for (int i = 0; i < steps; ++i)
    if (plant.step() != hil::plant::StepStatus::kOk) return fail("plant: step");
  if (plant.time_us() - t0 != steps * plant.dt_us()) return fail("plant: clock");
  if (!plant.truth().p_WB_W_m.allFinite()) return fail("plant: state finite");
  std::printf("ok plant: %d steps of %lld us from %s\n", steps, static_cast<long long>(plant.dt_us()),
              HIL_WORLD_FILE);

  if (!std::filesystem::is_directory(HIL_DSDL_DIR)) return fail("dsdl folder installed");
  std::printf("ok dsdl: %s\n", HIL_DSDL_DIR);
  return 0;
} catch (const std::exception& e) {
  std::printf("FAIL exception: %s\n", e.what());
  return 1;
}
