// hil-plant's whole per-step loop allocates nothing, fault injection included: PlantLoop::run() in
// lockstep against a scripted controller thread, from the first boundary to the end of the run:
// waiting for replies, handling received frames (RawCommand, NodeStatus, GetNodeInfo), the fault
// layer (frames out and in: corrupt, duplicate, delay, reorder, drop; sensors: stuck, noise, bias,
// dropout; a weak and a dead motor; a silent ESC; a flood; a foreign node; bus-off on simbus),
// sending, telemetry and physics (Simbody included: simbody_body.cpp). Global operator new is
// counted on the plant's thread only; its own binary, since it replaces operator new.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <thread>

#include "../common/counting_new.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/telemetry.hpp"

using hil::test::g_allocations;

namespace hil::plant_app {
namespace {

namespace dc = hil::dronecan;

constexpr const char* kFaults = R"(faults:
  - {at_s: 0.5, until_s: 2.5, frames: {message: mocap, action: corrupt, mode: bit_flip, bits: 2, every: 3}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: imu, action: corrupt, mode: tail, every: 40}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: esc_status, action: corrupt, mode: dlc, every: 4}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: mocap, action: duplicate, every: 5}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: mocap, action: reorder, every: 7}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: wrench, action: delay, delay_s: 0.02}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: node_status, action: drop, probability: 0.5}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: raw_command, action: corrupt, mode: tail, every: 50}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: raw_command, action: duplicate, every: 30}}
  - {at_s: 0.5, until_s: 2.5, frames: {message: raw_command, action: delay, delay_s: 0.003, every: 7}}
  - {at_s: 0.5, until_s: 1.0, sensor: {device: imu, mode: stuck}}
  - {at_s: 1.0, until_s: 1.5, sensor: {device: imu, mode: noise, gyro_rad_s: [0.01, 0.01, 0.01]}}
  - {at_s: 0.5, sensor: {device: mocap, mode: bias, position_m: [0.01, 0, 0], attitude_rad: [0, 0, 0.01]}}
  - {at_s: 0.5, sensor: {device: wall_ft, mode: noise, force_N: [1, 1, 1]}}
  - {at_s: 0.5, until_s: 2.0, sensor: {device: hand_ft, mode: dropout}}
  - {at_s: 0.5, motor: {index: 1, thrust_scale: 0.8}}
  - {at_s: 2.5, motor: {index: 3}}
  - {at_s: 1.0, esc: {index: 2}}
  - {at_s: 0.5, until_s: 2.5, flood: {node: 99, rate_hz: 3000}}
  - {at_s: 0.5, foreign_command: {node: 41, rate_hz: 50}}
  - {at_s: 2.6, until_s: 2.7, bus_off: {bus: vehicle}}
)";

TEST(PlantLoopNoAlloc, RunWithEveryFaultAllocatesNothing) {
  ::setenv("HIL_SIMBUS_SCOPE", ("plna" + std::to_string(::getpid())).c_str(), 1);
  bus::SimbusOwner v_owner("v"), i_owner("i");
  auto vehicle = bus::open_bus(v_owner.uri());
  auto instrument = bus::open_bus(i_owner.uri());
  auto ctl = bus::open_bus(v_owner.uri());  // the scripted controller

  const auto dir = std::filesystem::temp_directory_path();
  const std::string world = (dir / ("hil-plna-world-" + std::to_string(::getpid()) + ".yaml")).string();
  const std::string faults = (dir / ("hil-plna-faults-" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(world)
      << "seed: 3\nduration_s: 3\ninitial:\n  rotor_speed_rad_s: hover\nwalls:\n  - name: a\n    ft_sensor:\n"
         "      rate_hz: 500\nhand_ft_sensor:\n  rate_hz: 500\npushes:\n  - magnitude_N: 1\n"
         "ground_station:\n  - t_s: 0.1\n    arm: true\n  - t_s: 0.2\n    mode: hold\n";
  std::ofstream(faults) << kFaults;
  const char* argv[] = {"hil-plant",       "--world", world.c_str(), "--faults", faults.c_str(),
                        "--stall-timeout", "5"};
  const RunConfig c = make_run_config(*parse_options(7, argv));
  PlantLoop loop(c, *vehicle, instrument.get(), nullptr, nullptr);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  TelemetryWriter telemetry(null_fd, loop.plant().world());
  loop.set_telemetry(&telemetry);
  (void)vehicle->set_bus_time_us(0);
  (void)instrument->set_bus_time_us(0);

  std::atomic<bool> done{false};
  std::thread controller([&] {
    dc::Receiver rx(dc::Receiver::Config{.local_node_id = 10});
    dc::Publisher<dc::RawCommand> cmd(10, dc::RawCommand::kDefaultDtid, 8, dc::Transport::kClassic);
    dc::Publisher<dc::NodeStatus> st(10, dc::NodeStatus::kDefaultDtid, 24, dc::Transport::kClassic);
    dc::GetNodeInfoClient client(10, dc::Transport::kClassic);
    std::array<bus::CanFrame, 4> f{};
    (void)st.publish(dc::NodeStatus{}, f);
    (void)ctl->send(f[0]);
    dc::RawCommand r;
    r.count = 4;
    r.cmd = {6622, 6622, 6622, 6622};
    uint64_t samples = 0;
    bus::CanFrame in;
    while (!done.load()) {
      if (ctl->receive(in, 2000) != bus::Status::kOk) continue;
      const auto& ev = rx.on_frame(in, in.timestamp_us);
      if (!std::holds_alternative<dc::ImuSample>(ev.message)) continue;
      ++samples;
      if (samples % 250 == 0) {  // now and then a GetNodeInfo request to the IMU node
        (void)client.request(30, f);
        (void)ctl->send(f[0]);
      }
      (void)cmd.publish(r, f);
      (void)ctl->send(f[0]);
    }
  });

  const long probe0 = g_allocations.load();
  hil::test::count_this_thread(true);     // the counter counts on this thread
  ::operator delete(::operator new(16));  // a call, not a new-expression: never elided
  hil::test::count_this_thread(false);
  ASSERT_EQ(g_allocations.load() - probe0, 1);

  const long before = g_allocations.load();
  hil::test::count_this_thread(true);
  const RunResult res = loop.run();
  hil::test::count_this_thread(false);
  const long during = g_allocations.load() - before;
  done = true;
  controller.join();

  EXPECT_EQ(res.reason, ExitReason::kCompleted) << res.message;
  EXPECT_EQ(during, 0) << "allocations in PlantLoop::run() with every fault active";
  const FaultInjector* inj = loop.faults();
  ASSERT_NE(inj, nullptr);
  for (std::size_t i = 0; i < inj->counts().size(); ++i)
    EXPECT_GT(inj->counts()[i].applied + inj->counts()[i].frames, 0u) << "fault " << i << " never acted";
  EXPECT_EQ(loop.stats().physics_steps, 3000u);
  EXPECT_GT(loop.stats().replies_lost_to_faults, 10u);
  ::close(null_fd);
  std::filesystem::remove(world);
  std::filesystem::remove(faults);
}

}  // namespace
}  // namespace hil::plant_app
