// The bus-load model against hand computations.
#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "hil/dronecan/bus_load.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/standard_types.hpp"

namespace hil::dronecan {
namespace {

TEST(BusLoad, ClassicWorstCaseFrameBits) {
  // Extended frame: 54 stuffable header/CRC bits + 8s data bits, floor((54 + 8s - 1) / 4) stuff bits,
  // 13 fixed-form bits (CRC delimiter, ACK, ACK delimiter, EOF, interframe space).
  EXPECT_EQ(classic_frame_bits(8), 54U + 64 + 29 + 13);         // 160
  EXPECT_EQ(classic_frame_bits(1), 54U + 8 + 15 + 13);          // 90
  EXPECT_EQ(classic_frame_bits(0), 54U + 0 + 13 + 13);          // 80
  EXPECT_EQ(classic_frame_bits(3), 54U + 24 + 19 + 13);         // 110
  EXPECT_EQ(classic_frame_bits(8, false), 34U + 64 + 24 + 13);  // 135, the textbook 11-bit figure
}

TEST(BusLoad, FdWorstCaseFrameBits) {
  // 8 bytes: data phase = ESI+DLC 5 + 64 + stuff (floor(104/4) - 8 = 18) + SBC 4 + CRC17 + 6 fixed stuff
  // bits.
  EXPECT_EQ(fd_frame_bits(8).nominal, 36U + 8 + 13);
  EXPECT_EQ(fd_frame_bits(8).data, 5U + 64 + 18 + 4 + 17 + 6);
  // 64 bytes: stuff floor(552/4) - 8 = 130, CRC21 with 7 fixed stuff bits.
  EXPECT_EQ(fd_frame_bits(64).data, 5U + 512 + 130 + 4 + 21 + 7);
  const BusTiming t{1'000'000, 5'000'000};
  EXPECT_NEAR(frame_time_us(64, true, true, t), 57 + 679 / 5.0, 1e-9);
  EXPECT_NEAR(frame_time_us(64, true, false, t), 57 + 679, 1e-9);  // no BRS: everything at 1 Mbit/s
  EXPECT_NEAR(frame_time_us(13, true, true, t), frame_time_us(16, true, true, t), 1e-12);  // padded to 16
}

TEST(BusLoad, FrameTimeOfAFrame) {
  bus::CanFrame f = bus::CanFrame::make_ext(0x10040601, std::array<uint8_t, 8>{});
  EXPECT_DOUBLE_EQ(frame_time_us(f, BusTiming{1'000'000, 0}), 160.0);
  EXPECT_DOUBLE_EQ(frame_time_us(f, BusTiming{500'000, 0}), 320.0);
}

TEST(BusLoad, TransferFrameLengths) {
  EXPECT_EQ(transfer_frame_lengths(7, Transport::kClassic), (std::vector<std::size_t>{8}));
  EXPECT_EQ(transfer_frame_lengths(25, Transport::kClassic), (std::vector<std::size_t>{8, 8, 8, 7}));
  EXPECT_EQ(transfer_frame_lengths(14, Transport::kClassic), (std::vector<std::size_t>{8, 8, 3}));
  EXPECT_EQ(transfer_frame_lengths(0, Transport::kClassic), (std::vector<std::size_t>{1}));
  EXPECT_EQ(transfer_frame_lengths(19, Transport::kFd), (std::vector<std::size_t>{20}));
  EXPECT_EQ(transfer_frame_lengths(100, Transport::kFd),
            (std::vector<std::size_t>{64, 48}));  // 63 + 39+1 -> 48
}

// The schedule `hil bus-load` printed when it was a fixed table: type, node, rate.
struct Expected {
  std::string_view type;
  int node;
  double hz;
};
constexpr Expected kFixedTable[] = {
    {"uavcan.equipment.esc.RawCommand", 10, 500}, {"hil.interaction.State", 10, 50},
    {"hil.sensors.ImuSample", 30, 500},           {"hil.sensors.MocapPose", 31, 100},
    {"hil.interaction.Command", 40, 10},          {"uavcan.equipment.esc.Status", 20, 20},
    {"uavcan.equipment.esc.Status", 21, 20},      {"uavcan.equipment.esc.Status", 22, 20},
    {"uavcan.equipment.esc.Status", 23, 20},      {"uavcan.protocol.NodeStatus", 10, 1},
    {"uavcan.protocol.NodeStatus", 20, 1},        {"uavcan.protocol.NodeStatus", 21, 1},
    {"uavcan.protocol.NodeStatus", 22, 1},        {"uavcan.protocol.NodeStatus", 23, 1},
    {"uavcan.protocol.NodeStatus", 30, 1},        {"uavcan.protocol.NodeStatus", 31, 1},
    {"uavcan.protocol.NodeStatus", 40, 1},
};

TEST(BusLoad, DefaultRatesGiveTheFixedTable) {
  const auto sched = vehicle_schedule(VehicleRates{}, Transport::kClassic);
  ASSERT_EQ(sched.size(), std::size(kFixedTable));
  for (std::size_t i = 0; i < sched.size(); ++i) {
    EXPECT_EQ(sched[i].type_name, kFixedTable[i].type) << i;
    EXPECT_EQ(sched[i].node_id, kFixedTable[i].node) << i;
    EXPECT_EQ(sched[i].rate_hz, kFixedTable[i].hz) << i;
  }
}

/// Transfers per second of one type in a schedule.
double transfers_per_s(const std::vector<ScheduleEntry>& s, std::string_view type) {
  double n = 0;
  for (const auto& e : s)
    if (e.type_name == type) n += e.rate_hz;
  return n;
}

TEST(BusLoad, DoublingTheImuRateDoublesSamplesAndCommands) {
  VehicleRates fast;
  fast.imu_hz = 1000;
  const auto base = vehicle_schedule(VehicleRates{}, Transport::kClassic);
  const auto sched = vehicle_schedule(fast, Transport::kClassic);
  EXPECT_EQ(transfers_per_s(sched, ImuSample::kFullName) - transfers_per_s(base, ImuSample::kFullName), 500);
  EXPECT_EQ(transfers_per_s(sched, RawCommand::kFullName) - transfers_per_s(base, RawCommand::kFullName),
            500);
  for (std::string_view other : {InteractionState::kFullName, MocapPose::kFullName, EscStatus::kFullName,
                                 InteractionCommand::kFullName, NodeStatus::kFullName})
    EXPECT_EQ(transfers_per_s(sched, other), transfers_per_s(base, other)) << other;
  // By hand: 500 more ImuSample (3 frames of 8 B, 160 bits each) and 500 more RawCommand (one 8-byte
  // frame) per second.
  const double added = 500 * (3 * 160.0) + 500 * 160.0;
  EXPECT_DOUBLE_EQ(compute_load(sched, Transport::kClassic, BusTiming{}).bits_per_second, 464880.0 + added);
}

TEST(BusLoad, RatesAndNodesComeFromTheConfiguration) {
  VehicleRates r;
  r.state_hz = 0;  // the controller's "on changes only"
  r.command_hz = 0;
  r.mocap_hz = 120;
  r.esc_status_hz = 50;
  r.imu = 33;
  r.esc_first = 60;
  r.controller = 11;
  const auto s = vehicle_schedule(r, Transport::kClassic);
  EXPECT_EQ(transfers_per_s(s, InteractionState::kFullName), 0);
  EXPECT_EQ(transfers_per_s(s, InteractionCommand::kFullName), 0);
  EXPECT_EQ(transfers_per_s(s, MocapPose::kFullName), 120);
  EXPECT_EQ(transfers_per_s(s, EscStatus::kFullName), 4 * 50);
  EXPECT_EQ(transfers_per_s(s, NodeStatus::kFullName), 8);  // still 8 nodes
  std::vector<int> esc_nodes, status_nodes;
  for (const auto& e : s) {
    if (e.type_name == EscStatus::kFullName) esc_nodes.push_back(e.node_id);
    if (e.type_name == NodeStatus::kFullName) status_nodes.push_back(e.node_id);
    if (e.type_name == ImuSample::kFullName) {
      EXPECT_EQ(e.node_id, 33);
    }
    if (e.type_name == RawCommand::kFullName) {
      EXPECT_EQ(e.node_id, 11);
    }
  }
  EXPECT_EQ(esc_nodes, (std::vector<int>{60, 61, 62, 63}));
  EXPECT_EQ(status_nodes, (std::vector<int>{11, 60, 61, 62, 63, 33, 31, 40}));
}

TEST(BusLoad, DefaultScheduleByHand) {
  const auto sched = vehicle_schedule(VehicleRates{}, Transport::kClassic);
  const LoadReport r = compute_load(sched, Transport::kClassic, BusTiming{});
  // Per transfer, from the frame lengths (classic_frame_bits: 8 B -> 160, 7 B -> 150, 6 B -> 140, 3 B ->
  // 110):
  const double raw_command = 500 * 160.0;                // 7 B payload, 1 frame
  const double imu = 500 * 3 * 160.0;                    // 19 B + CRC = 21 = 3 full frames
  const double mocap = 100 * (3 * 160.0 + 150);          // 25 + 2 = 27 = 7+7+7+6
  const double state = 50 * 5 * 160.0;                   // 33 + 2 = 35 = 5 full frames
  const double command = 10 * (3 * 160.0 + 140);         // 24 + 2 = 26 = 7+7+7+5
  const double esc_status = 4 * 20 * (2 * 160.0 + 110);  // 14 + 2 = 16 = 7+7+2
  const double node_status = 8 * 1 * 160.0;              // 8 vehicle nodes
  const double total = raw_command + imu + mocap + state + command + esc_status + node_status;
  EXPECT_DOUBLE_EQ(total, 464880.0);
  EXPECT_NEAR(r.bits_per_second, total, 1e-6);
  EXPECT_NEAR(r.utilisation, total / 1e6, 1e-12);
  EXPECT_LT(r.utilisation, kVehicleBusBudget);
  EXPECT_EQ(sched.size(), 5U + 4 + 8);
  double sum = 0;
  for (const auto& l : r.lines) sum += l.bits_per_second;
  EXPECT_NEAR(sum, r.bits_per_second, 1e-6);
}

TEST(BusLoad, FdWithBitRateSwitchIsLighter) {
  const auto classic =
      compute_load(vehicle_schedule(VehicleRates{}, Transport::kClassic), Transport::kClassic, BusTiming{});
  const auto fd = compute_load(vehicle_schedule(VehicleRates{}, Transport::kFd), Transport::kFd,
                               BusTiming{1'000'000, 4'000'000});
  EXPECT_LT(fd.utilisation, classic.utilisation / 2);
  // Every FD transfer of the default schedule fits one frame.
  for (const auto& l : fd.lines) EXPECT_EQ(l.frames, 1U) << l.entry.type_name;
}

}  // namespace
}  // namespace hil::dronecan
