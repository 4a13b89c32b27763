// The bus accounting of a run (bus_accounting.hpp) on a run built here: frames in memory by bus and
// source node, the processes' reports as files, the drivers' link snapshots. The load is checked
// against the worst-case frame length written here from the CAN 2.0B frame layout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string_view>

#include "bus_accounting.hpp"
#include "hil/dronecan/can_id.hpp"
#include "hil/json/json.hpp"
#include "report.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;

// Worst-case bits of an extended data frame with n data bytes: 67 + 8n bits of frame (SOF, 29-bit
// identifier with SRR/IDE/RTR, r1 r0, DLC, data, CRC 15, delimiters, ACK, EOF 7, IFS 3) plus one
// stuff bit per 4 bits of the 54 + 8n stuffable bits after the first.
double worst_case_bits(std::size_t n) {
  return static_cast<double>(67 + 8 * n + (54 + 8 * n - 1) / 4);
}

bus::CanFrame from(uint8_t source, std::size_t len) {
  dronecan::CanId id;
  id.priority = 16;
  id.kind = dronecan::TransferKind::kMessage;
  id.data_type_id = 1030;
  id.source_node_id = source;
  bus::CanFrame f;
  f.id = dronecan::compose_can_id(id);
  f.flags = bus::CanFrame::kExtended;
  f.len = static_cast<uint8_t>(len);
  return f;
}

struct Fixture {
  fs::path dir = fs::temp_directory_path() / ("hil-accounting-" + std::to_string(::getpid()));
  RunOutcome run;
  Scenario sc;
  Fixture() {
    fs::create_directories(dir);
    run.end = RunEnd::kCompleted;
    run.sim_time_reached_us = 2'000'000;
    run.buses = {{"can0", "can0", "", false}, {"can2", "can2", "", false}};
    run.recorder.resize(2);
    run.plant.report_path = (dir / "plant.json").string();
    run.controller.report_path = (dir / "controller.json").string();
    sc.world.duration_us = 2'000'000;
    // can0: 30 frames of the plant's nodes (30, 31, 20), 10 of the controller (10); can2: 5 of node 50.
    for (int i = 0; i < 30; ++i)
      run.frames.push_back({from(static_cast<uint8_t>(i % 3 == 0 ? 30 : 20 + i % 3), 8), 0});
    for (int i = 0; i < 10; ++i) run.frames.push_back({from(10, 8), 0});
    for (int i = 0; i < 5; ++i) run.frames.push_back({from(50, 3), 1});
    bus::CanFrame err;
    err.flags = bus::CanFrame::kError;
    err.len = 8;
    run.frames.push_back({err, 0});
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  void reports(int plant_vehicle_tx, int controller_tx, int resends = 0, int answered = 0,
               int rx_overflow = 0, int duplicates_at_plant = 0) {
    std::ofstream(dir / "plant.json")
        << "{\"imu_resends\": " << resends << ", \"buses\": {\"vehicle\": {\"transport\": "
        << "{\"tx_frames\": " << plant_vehicle_tx << ", \"rx_overrun\": 0, "
        << "\"err_rx_overflow\": " << rx_overflow << ", \"tx_queue_waits\": 4, "
        << "\"tx_queue_wait_us\": 120}, \"dronecan_rx\": {\"duplicate\": " << duplicates_at_plant
        << "}}, \"instrument\": {\"transport\": "
        << "{\"tx_frames\": 5}}}}\n";
    std::ofstream(dir / "controller.json") << "{\"node\": {\"imu_resends_answered\": " << answered
                                           << "}, \"transport\": {\"tx_frames\": " << controller_tx
                                           << ", \"tx_queue_waits\": 2, \"tx_queue_wait_us\": 30}}\n";
  }
};

TEST(BusAccounting, EveryFrameSentIsRecordedAndTheLoadIsTheFramesBits) {
  Fixture f;
  f.reports(30, 10);
  const RunAccounting a = account_run(f.run, f.sc, 10, -1);
  ASSERT_TRUE(a.computed) << a.note;
  ASSERT_EQ(a.buses.size(), 2U);
  const BusAccount& v = a.buses[0];
  EXPECT_EQ(v.frames, 40U);
  EXPECT_EQ(v.error_frames, 1U);
  EXPECT_EQ(v.from_plant, 30U);
  EXPECT_EQ(v.from_controller, 10U);
  EXPECT_EQ(v.plant_sent, std::optional<uint64_t>(30));
  EXPECT_EQ(v.controller_sent, std::optional<uint64_t>(10));
  EXPECT_EQ(a.buses[1].from_plant, 5U);
  EXPECT_EQ(a.missing(), 0U);
  EXPECT_EQ(a.lost(), 0U);
  EXPECT_TRUE(a.problems().empty());
  EXPECT_DOUBLE_EQ(a.sim_seconds, 2.0);
  EXPECT_DOUBLE_EQ(v.bits, 40 * worst_case_bits(8));
  EXPECT_DOUBLE_EQ(a.buses[1].bits, 5 * worst_case_bits(3));
  EXPECT_DOUBLE_EQ(v.bits_per_s(), 40 * worst_case_bits(8) / 2.0);
  EXPECT_EQ(v.bitrate, 1'000'000U) << "no driver, no scenario bit rate: the vehicle bus's 1 Mbit/s";
  ASSERT_TRUE(v.model_utilisation.has_value());
  EXPECT_NEAR(*v.model_utilisation, 0.465, 0.001) << "hil bus-load's figure of the default configuration";
  EXPECT_EQ(a.plant_tx_queue_waits, 4U);
  EXPECT_EQ(a.controller_tx_queue_wait_us, 30U);
  const hil::json::Json j = accounting_json(a);
  EXPECT_EQ(j["buses"][0]["sent_by_controller"], 10) << j;
  EXPECT_EQ(j["tx_queue_full"]["plant_waits_per_sim_s"], 2.0) << j;  // 4 waits in 2 simulated seconds
  // The bits are a whole number (the sum of the frames' worst-case bit times, rounded).
  EXPECT_EQ(j["buses"][0]["load"]["bits"], static_cast<uint64_t>(std::nearbyint(40 * worst_case_bits(8))))
      << j;
  EXPECT_TRUE(j["buses"][0]["load"]["bits"].is_number_integer()) << j;
}

TEST(BusAccounting, TheModelIsTheScheduleOfTheRunsOwnConfiguration) {
  Fixture f;
  f.reports(30, 10);
  f.sc.world.imu.rate_hz = 1000;  // 500 more ImuSample and 500 more RawCommand per second
  f.sc.buses.bitrate = 500'000;
  const RunAccounting a = account_run(f.run, f.sc, 10, -1);
  ASSERT_TRUE(a.computed) << a.note;
  ASSERT_TRUE(a.buses[0].model_utilisation.has_value());
  // The default schedule's 464880 bit/s plus 500 ImuSample (3 frames of 8 data bytes) and 500
  // RawCommand (one frame of 8 data bytes: 7 B payload and the tail byte) per second, at 500 kbit/s.
  const double bits = 464880.0 + 500 * 3 * worst_case_bits(8) + 500 * worst_case_bits(8);
  EXPECT_DOUBLE_EQ(*a.buses[0].model_utilisation, bits / 500'000);
  const hil::json::Json j = accounting_json(a);
  EXPECT_EQ(j["buses"][0]["load"]["model_utilisation"], 1.5698) << j;  // rounded to 4 decimals
}

TEST(BusAccounting, MissingFramesLossesAndResendsFailRecordComplete) {
  Fixture f;
  f.reports(33, 12, 2, 1, 3);  // 3 plant and 2 controller frames never reached bus.log
  // The driver of can0 counted 4 RX FIFO overruns during the run.
  LinkRecord l;
  l.role = "vehicle";
  l.ifname = "can0";
  l.have_start = l.have_end = true;
  std::strcpy(l.start.kind.data(), "can");
  l.start.bitrate = 500000;
  l.end = l.start;
  l.start.counters.rx_over_errors = 1;
  l.end.counters.rx_over_errors = 5;
  f.run.links.push_back(l);
  const RunAccounting a = account_run(f.run, f.sc, 10, -1);
  EXPECT_EQ(a.buses[0].missing(), 5U);
  EXPECT_EQ(a.buses[0].driver_rx_over_errors, 4U);
  EXPECT_EQ(a.buses[0].bitrate, 500000U) << "the driver's bit rate";
  EXPECT_EQ(a.buses[0].bitrate_source, "driver");
  EXPECT_EQ(a.imu_resends, 2U);
  EXPECT_EQ(a.imu_resends_answered, 1U);
  const auto p = a.problems();
  auto has = [&](const std::string& s) {
    for (const auto& x : p)
      if (x.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("can0: 3 frames sent by hil-plant are missing from bus.log (sent 33, recorded 30)"));
  EXPECT_TRUE(has("can0: 2 frames sent by hil-controller are missing from bus.log (sent 12, recorded 10)"));
  EXPECT_TRUE(has("can0: 3 controller RX FIFO overruns reported to hil-plant"));
  EXPECT_TRUE(has("can0: 4 RX overruns counted by the drivers"));
  EXPECT_TRUE(has("lockstep: 2 IMU samples resent"));
  BusLogSummary bus;
  bus.frames = 46;
  const auto checks = run_checks(f.run, bus, "completed", &a);
  ASSERT_EQ(checks.size(), 2U);
  EXPECT_TRUE(checks[0].pass);
  EXPECT_FALSE(checks[1].pass);
  EXPECT_NE(checks[1].detail.find("lockstep: 2 IMU samples resent"), std::string::npos) << checks[1].detail;
}

// A resend whose first answer came after all (the plant got both answers: one dropped as a DroneCAN
// duplicate) lost nothing: the controller was late. Only the rest fail "record complete"; a fault
// that duplicates frames makes the duplicates no evidence.
TEST(BusAccounting, AResendAnsweredTwiceWasLateNotLost) {
  Fixture f;
  f.reports(30, 10, 2, 2, 0, 2);
  RunAccounting a = account_run(f.run, f.sc, 10, -1);
  EXPECT_EQ(a.imu_resends_late, 2U);
  EXPECT_TRUE(a.problems().empty()) << a.problems().front();
  EXPECT_EQ(accounting_json(a)["lockstep"]["imu_resends_late"], 2);

  f.reports(30, 10, 3, 2, 0,
            1);  // one late; one reply lost (answered again, one copy arrived); one sample lost
  a = account_run(f.run, f.sc, 10, -1);
  EXPECT_EQ(a.imu_resends_late, 1U);
  ASSERT_EQ(a.problems().size(), 1U);
  EXPECT_EQ(a.problems()[0],
            "lockstep: 2 IMU samples resent after hil-plant's reply timeout (a sample or its RawCommand was "
            "lost; 2 "
            "answered again by hil-controller, 1 more only late)");

  plant_app::FaultEntry dup;
  dup.kind = plant_app::FaultKind::kFrames;
  dup.frames.action = plant_app::FrameAction::kDuplicate;
  f.sc.faults.entries.push_back(dup);
  f.reports(30, 10, 2, 2, 0, 2);
  a = account_run(f.run, f.sc, 10, -1);
  EXPECT_EQ(a.imu_resends_late, 0U);
  EXPECT_EQ(a.problems().size(), 1U);
}

TEST(BusAccounting, AProcessWithoutAReportIsNotCompared) {
  Fixture f;
  std::ofstream(f.dir / "plant.json") << "{\"buses\": {\"vehicle\": {\"transport\": {\"tx_frames\": 30}}}}\n";
  const RunAccounting a = account_run(f.run, f.sc, 10, -1);
  EXPECT_FALSE(a.buses[0].controller_sent.has_value());
  EXPECT_NE(a.note.find("no hil-controller report"), std::string::npos);
  EXPECT_EQ(a.missing(), 0U);
  f.run.frames.clear();
  EXPECT_FALSE(account_run(f.run, f.sc, 10, -1).computed);
}

// The links before the start, from a reader that answers with links built here (the states an
// emulated controller cannot reach): each SocketCAN interface read once, simbus skipped, vcan
// accepted without a bit rate, and hil run's refusals named by role.
class Links : public bus::CanLinkReader {
 public:
  std::map<std::string, bus::CanLinkInfo, std::less<>> by_name;
  int reads = 0;
  bool read(std::string_view ifname, bus::CanLinkInfo& out, std::string& error) override {
    ++reads;
    const auto it = by_name.find(ifname);
    if (it == by_name.end()) {
      error = "no such interface";
      return false;
    }
    out = it->second;
    return true;
  }
  void add(const char* name, const char* kind, uint32_t bitrate, bus::CanState state, bool up = true) {
    bus::CanLinkInfo l;
    std::strcpy(l.name.data(), name);
    std::strcpy(l.kind.data(), kind);
    l.up = l.running = up;
    l.mtu = 16;
    l.txqueuelen = 10;
    if (std::strcmp(kind, "can") == 0) {
      l.has_state = l.has_berr = l.has_restart_ms = true;
      l.state = state;
      l.bitrate = bitrate;
      l.restart_ms = 100;
    }
    by_name[name] = l;
  }
};

TEST(BusAccounting, LinksAtTheStartAreReadOnceAndJudgedAgainstTheRunsBitRate) {
  Links links;
  links.add("can0", "can", 1000000, bus::CanState::kErrorActive);
  links.add("can1", "can", 500000, bus::CanState::kErrorActive);
  links.add("can2", "can", 1000000, bus::CanState::kBusOff);
  links.add("can3", "can", 1000000, bus::CanState::kErrorActive, false);
  links.add("vcan0", "vcan", 0, bus::CanState::kErrorActive);

  RunOutcome ok;
  EXPECT_TRUE(
      read_links_at_start(
          ok, {{"vehicle", "can0"}, {"instrument", "simbus:instrument"}, {"controller", "socketcan:can0"}},
          1000000, links)
          .empty());
  ASSERT_EQ(ok.links.size(), 1U) << "can0 once, simbus not at all";
  EXPECT_EQ(links.reads, 1);
  EXPECT_EQ(ok.links[0].role, "vehicle");
  EXPECT_TRUE(ok.links[0].have_start);

  RunOutcome v;
  EXPECT_TRUE(read_links_at_start(v, {{"vehicle", "vcan0"}}, 1000000, links).empty())
      << "vcan has no bit rate";

  RunOutcome bad;
  const auto refused = read_links_at_start(
      bad, {{"vehicle", "can0"}, {"instrument", "can2"}, {"controller", "can1"}}, 1000000, links);
  ASSERT_EQ(refused.size(), 2U);
  EXPECT_NE(refused[0].find("instrument bus: can2 is BUS-OFF"), std::string::npos) << refused[0];
  EXPECT_EQ(
      refused[1].rfind("controller bus: can1 runs at 500000 bit/s, the configuration says 1000000 bit/s", 0),
      0U)
      << refused[1];
  RunOutcome any;
  EXPECT_TRUE(read_links_at_start(any, {{"controller", "can1"}}, 0, links).empty()) << "0: any bit rate";

  RunOutcome down;
  const auto d = read_links_at_start(down, {{"controller", "can3"}}, 1000000, links);
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(
      d[0],
      "controller bus: can3 is down; as root: ip link set can3 type can bitrate 1000000 restart-ms 100 && "
      "ip link set can3 up");
  RunOutcome gone;
  EXPECT_TRUE(read_links_at_start(gone, {{"vehicle", "can9"}}, 1000000, links).empty())
      << "an interface that cannot be read is left to the processes (they name it)";
  ASSERT_EQ(gone.links.size(), 1U);
  EXPECT_FALSE(gone.links[0].have_start);
  EXPECT_EQ(gone.links[0].error, "no such interface");
}

}  // namespace
}  // namespace hil::harness
