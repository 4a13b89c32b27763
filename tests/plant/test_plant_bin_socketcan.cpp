// hil-plant in lockstep over SocketCAN (vcan0 vehicle bus, vcan1 instrument bus) with the scripted
// controller and a recorder. Runs where vcan exists: in the VM tier (ctest vm_plant_lockstep, through
// tests/vm/socketcan-tier.sh), or on a host with vcan. Elsewhere it is skipped with the reason, and
// HIL_REQUIRE_VCAN=1 turns that skip into a failure.
#include <gtest/gtest.h>

#include "hil/json/json.hpp"
#include "plant_bin_util.hpp"

namespace hil::plant_app::test {
namespace {

bool have_vcan(std::string* why) {
  try {
    (void)bus::open_bus("socketcan:vcan0");
    (void)bus::open_bus("socketcan:vcan1");
    return true;
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
}

TEST(PlantBinSocketCan, LockstepOverVcan) {
  std::string why;
  if (!have_vcan(&why)) {
    if (const char* r = std::getenv("HIL_REQUIRE_VCAN"); r != nullptr && std::string(r) == "1")
      FAIL() << "vcan0/vcan1 required: " << why;
    GTEST_SKIP() << "no vcan0/vcan1 here: " << why;
  }
  TestDir dir;
  const std::string world = dir.file("world.yaml");
  write_text(
      world,
      "seed: 5\nduration_s: 1\ninitial:\n  rotor_speed_rad_s: hover\nwalls:\n  - name: plate\n"
      "    ft_sensor:\n      rate_hz: 500\nground_station:\n  - t_s: 0.25\n    arm: true\n    mode: hold\n");
  const std::string report = dir.file("report.json");
  Recorder rec("socketcan:vcan0", dir.file("vehicle.log"));
  Recorder irec("socketcan:vcan1", dir.file("instrument.log"));
  // Emulated machines are slow: a generous stall bound, still a bound.
  PlantProcess plant(
      {"--bus", "socketcan:vcan0", "--instrument-bus", "socketcan:vcan1", "--world", world, "--report",
       report, "--telemetry", dir.file("t.csv"), "--ready-fd", "3", "--stall-timeout", "10"},
      dir.file("stderr.txt"));
  ASSERT_TRUE(plant.wait_ready()) << plant.stderr_text();
  ControllerScript s;
  const int32_t h = pelican_hover_command();
  s.answer = [h](const dronecan::ImuSample&) { return std::optional<std::array<int32_t, 4>>({h, h, h, h}); };
  ScriptedController ctl("socketcan:vcan0", s);
  ASSERT_EQ(plant.wait_exit(300'000), std::optional<int>(0)) << plant.stderr_text();
  ctl.stop();
  rec.stop();
  irec.stop();

  hil::json::Json r = hil::json::parse(read_text(report), "report");
  EXPECT_EQ(r["physics_steps"].get<uint64_t>(), 1000u);
  EXPECT_EQ(r["imu_samples_sent"].get<uint64_t>(), 500u);
  EXPECT_EQ(r["raw_commands"]["applied"].get<uint64_t>(), 500u);
  EXPECT_EQ(r["raw_commands"]["unsolicited"].get<uint64_t>(), 0u);
  EXPECT_EQ(r["buses"]["vehicle"]["uri"].get<std::string>(), "socketcan:vcan0");
  EXPECT_EQ(r["buses"]["vehicle"]["transport"]["rx_overrun"].get<uint64_t>(), 0u);
  ASSERT_EQ(ctl.sample_times.size(), 500u);
  for (std::size_t k = 0; k < ctl.sample_times.size(); ++k) ASSERT_EQ(ctl.sample_times[k], int64_t(2000 * k));
  // On the wire: every ImuSample is answered by one RawCommand before the next sample goes out.
  // The recorder's own socket may see a reply just before the sample's last frame: vcan on an SMP
  // guest delivers each frame from the sending CPU's softirq, so the controller (woken by the frame
  // on another CPU) can get its reply to the recorder first (docs/bus.md, "The Transport API"). So the count
  // of unanswered samples stays within [-1, 1], and there are exactly 500 pairs.
  int outstanding = 0, pairs = 0;
  for (const bus::CanFrame& f : rec.frames()) {
    const dronecan::CanId id = dronecan::parse_can_id(f.id);
    if (id.data_type_id == dronecan::ImuSample::kDefaultDtid &&
        dronecan::parse_tail_byte(f.data[f.len - 1]).end_of_transfer) {
      ASSERT_LE(++outstanding, 1);
    } else if (id.data_type_id == dronecan::RawCommand::kDefaultDtid) {
      ASSERT_GE(--outstanding, -1);
      ++pairs;
    }
  }
  EXPECT_EQ(outstanding, 0);
  EXPECT_EQ(pairs, 500);
  // The wall F/T sensor on vcan1: 500 Wrench transfers of 3 frames and its NodeStatus of t = 0.
  EXPECT_EQ(irec.frames().size(), 500u * 3u + 1u);
  std::fprintf(stderr, "lockstep over vcan: real-time factor %.2f (emulated machine when in the VM)\n",
               r["timing"]["real_time_factor"].get<double>());
}

}  // namespace
}  // namespace hil::plant_app::test
