// The shell's per-step work allocates nothing: sending the frames due at a boundary (every node,
// F/T sensors included), formatting telemetry, and handling received frames (RawCommand, the
// controller's NodeStatus, a GetNodeInfo request and its multi-frame answer). Global operator new is
// counted; its own binary, since it replaces operator new for the whole program. Physics (which
// allocates inside Simbody, see test_no_alloc) is stepped outside the counted sections.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>

#include "../common/counting_new.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/telemetry.hpp"

using hil::test::g_allocations;

namespace hil::plant_app {
namespace {

TEST(PlantNodeNoAlloc, EmitTelemetryAndReceiveAllocateNothing) {
  ::setenv("HIL_SIMBUS_SCOPE", ("pbna" + std::to_string(::getpid())).c_str(), 1);
  bus::SimbusOwner v_owner("v"), i_owner("i");
  auto vehicle = bus::open_bus(v_owner.uri());
  auto instrument = bus::open_bus(i_owner.uri());
  auto peer = bus::open_bus(v_owner.uri());  // plays the controller and a bus monitor

  const std::string world =
      (std::filesystem::temp_directory_path() / "hil-plant-noalloc-world.yaml").string();
  std::ofstream(world)
      << "seed: 3\ninitial:\n  rotor_speed_rad_s: hover\nwalls:\n  - name: a\n    ft_sensor:\n"
         "      rate_hz: 500\nhand_ft_sensor:\n  rate_hz: 500\npushes:\n  - magnitude_N: 1\n"
         "ground_station:\n  - t_s: 0.1\n    arm: true\n  - t_s: 0.2\n    mode: hold\n";
  const char* argv[] = {"hil-plant", "--world", world.c_str()};
  const RunConfig c = make_run_config(*parse_options(3, argv));
  PlantLoop loop(c, *vehicle, instrument.get(), nullptr, nullptr);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  TelemetryWriter telemetry(null_fd, loop.plant().world());
  loop.set_telemetry(&telemetry);

  // Frames the plant will receive: a RawCommand and NodeStatus from the controller, and a
  // GetNodeInfo request to the IMU node.
  dronecan::Publisher<dronecan::RawCommand> cmd_pub(10, dronecan::RawCommand::kDefaultDtid, 8,
                                                    dronecan::Transport::kClassic);
  dronecan::Publisher<dronecan::NodeStatus> st_pub(10, dronecan::NodeStatus::kDefaultDtid, 24,
                                                   dronecan::Transport::kClassic);
  dronecan::GetNodeInfoClient client(100, dronecan::Transport::kClassic);
  dronecan::RawCommand cmd;
  cmd.count = 4;
  cmd.cmd = {6600, 6600, 6600, 6600};
  std::array<bus::CanFrame, 1> f{};
  PlantNodes& nodes = loop.nodes();
  BusPort& port = loop.vehicle_port();

  long emitted = 0, received = 0;
  for (int k = 0; k < 3000; ++k) {
    const long a0 = g_allocations.load();
    bus::Status worst;
    (void)loop.emit_due(worst);
    ASSERT_TRUE(loop.record_telemetry());
    const long a1 = g_allocations.load();
    emitted += a1 - a0;
    if (k % 2 == 0) {
      ASSERT_TRUE(cmd_pub.publish(cmd, f).ok());
      ASSERT_EQ(peer->send(f[0]), bus::Status::kOk);
      if (k % 500 == 0) {
        ASSERT_TRUE(st_pub.publish(dronecan::NodeStatus{}, f).ok());
        ASSERT_EQ(peer->send(f[0]), bus::Status::kOk);
        ASSERT_TRUE(client.request(30, f).ok());
        ASSERT_EQ(peer->send(f[0]), bus::Status::kOk);
      }
    }
    const long b0 = g_allocations.load();
    bus::CanFrame in;
    while (vehicle->receive(in, 0) == bus::Status::kOk) {
      const PlantNodes::RxEvent ev = nodes.on_frame(port, in, loop.plant().time_us());
      if (ev.raw_command)
        (void)loop.plant().set_esc_commands({6600, 6600, 6600, 6600}, loop.plant().time_us() + 1000);
    }
    received += g_allocations.load() - b0;
    bus::CanFrame drop;
    while (peer->receive(drop, 0) == bus::Status::kOk) {
    }
    ASSERT_EQ(loop.step_physics(), plant::StepStatus::kOk);
  }
  EXPECT_EQ(emitted, 0) << "allocations while sending and formatting";
  EXPECT_EQ(received, 0) << "allocations while receiving";
  EXPECT_EQ(loop.nodes().get_node_info_answered(), 6u);
  EXPECT_GT(loop.vehicle_port().counters.tx_transfers[static_cast<std::size_t>(TxKind::kInteractionCommand)],
            20u);
  EXPECT_EQ(telemetry.rows(), 750u);
  ::close(null_fd);
  std::filesystem::remove(world);
}

}  // namespace
}  // namespace hil::plant_app
