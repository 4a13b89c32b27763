// Bus-load model: worst-case bus time of CAN frames, DroneCAN transfers and a message schedule.
//
// Classic CAN (ISO 11898-1), worst-case bit stuffing (Davis, Burns, Bril, Lukkien, "Controller Area
// Network (CAN) schedulability analysis: Refuted, revisited and revised", Real-Time Systems 35, 2007,
// eq. 1):   bits(s) = g + 8s + 13 + floor((g + 8s - 1) / 4)
// with s data bytes and g = 34 (11-bit ID) or 54 (29-bit ID) bits subject to stuffing (SOF through CRC);
// 13 = CRC delimiter, ACK slot, ACK delimiter, 7-bit EOF and 3-bit interframe space (never stuffed).
// After the first 5 equal bits, every 4 more can force a stuff bit, hence floor((n - 1) / 4) for n
// stuffable bits. An 8-byte DroneCAN frame (29-bit ID) costs 160 bits, a 1-byte frame 90 bits.
//
// CAN FD (ISO 11898-1:2015), derived the same way:
//  - arbitration phase at the nominal bit rate: SOF, 11+18 ID bits, SRR, IDE, RRS, FDF, res, BRS = 36
//    bits (29-bit ID; 17 for 11-bit), with at most floor((36 - 1) / 4) = 8 stuff bits (4 for 11-bit),
//    plus CRC delimiter, ACK, ACK delimiter, EOF and IFS = 13 bits;
//  - data phase at the data bit rate (when BRS is used): ESI, 4-bit DLC and 8n data bits with dynamic
//    stuffing continuing from the arbitration phase (at most floor((36 + 5 + 8n - 1) / 4) - 8 = 2 + 2n
//    stuff bits), then the 4-bit stuff count, the CRC (17 bits for n <= 16, 21 above) and its fixed
//    stuff bits (one before the stuff count and one after every 4 bits: 6 for CRC-17, 7 for CRC-21).
//  Counting every arbitration stuff bit at the slower nominal rate makes this an upper bound.
// A classic frame on an FD bus costs what it costs on a classic bus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "hil/bus/can_frame.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "hil/dronecan/transfer.hpp"
#include "hil/preset/nodes.hpp"

namespace hil::dronecan {

/// Worst-case bits of one classic data frame with `data_len` (0..8) bytes, interframe space included.
[[nodiscard]] constexpr std::size_t classic_frame_bits(std::size_t data_len, bool extended = true) noexcept {
  const std::size_t g = extended ? 54 : 34;
  return g + 8 * data_len + 13 + (g + 8 * data_len - 1) / 4;
}

/// Worst-case bits of one FD frame, split by the rate they are sent at.
struct FdFrameBits {
  std::size_t nominal = 0;  ///< at the nominal (arbitration) bit rate
  std::size_t data = 0;     ///< at the data bit rate (nominal rate too if BRS is off)
};
/// data_len must be a valid FD length (0..8, 12, 16, 20, 24, 32, 48, 64).
[[nodiscard]] constexpr FdFrameBits fd_frame_bits(std::size_t data_len, bool extended = true) noexcept {
  const std::size_t arb = extended ? 36 : 17;
  const std::size_t arb_stuff = (arb - 1) / 4;
  const std::size_t data_stuff = (arb + 5 + 8 * data_len - 1) / 4 - arb_stuff;
  const bool crc21 = data_len > 16;
  return {arb + arb_stuff + 13, 5 + 8 * data_len + data_stuff + 4 + (crc21 ? 21 : 17) + (crc21 ? 7 : 6)};
}

/// The bit rates of a bus.
struct BusTiming {
  uint32_t bitrate = 1'000'000;  ///< nominal (arbitration) bit rate [bit/s]
  uint32_t data_bitrate = 0;     ///< FD data-phase bit rate [bit/s]; 0 = same as bitrate (no BRS)
  [[nodiscard]] uint32_t data_rate() const noexcept { return data_bitrate == 0 ? bitrate : data_bitrate; }
};

/// Worst-case time a frame occupies the bus [µs] (FD frames with BRS use the data bit rate for their
/// data phase). For latency emulation: the plant delays a frame by this much.
[[nodiscard]] double frame_time_us(const bus::CanFrame& frame, const BusTiming& timing) noexcept;
/// The same from a length: an FD frame of data_len (rounded up to a valid FD length) or a classic one.
[[nodiscard]] double frame_time_us(std::size_t data_len, bool fd, bool brs, const BusTiming& timing,
                                   bool extended = true) noexcept;

/// Data lengths of the frames a DroneCAN transfer of payload_len bytes takes (tail and padding included).
[[nodiscard]] std::vector<std::size_t> transfer_frame_lengths(std::size_t payload_len, Transport t);
/// Worst-case bus time of one transfer [µs].
[[nodiscard]] double transfer_time_us(std::size_t payload_len, Transport t, const BusTiming& timing);

/// One periodic transfer in a schedule.
struct ScheduleEntry {
  std::string_view type_name;
  uint8_t node_id = 0;
  double rate_hz = 0;
  std::size_t payload_bytes = 0;  ///< serialized size on the schedule's transport
};

struct LoadLine {
  ScheduleEntry entry;
  std::size_t frames = 0;
  double bits_per_transfer = 0;  ///< worst case, at the nominal bit rate (FD data bits scaled to it)
  double bits_per_second = 0;
  double utilisation = 0;  ///< fraction of the bus, 0..1
};

struct LoadReport {
  std::vector<LoadLine> lines;
  double bits_per_second = 0;
  double utilisation = 0;  ///< fraction of the bus, 0..1
};

[[nodiscard]] LoadReport compute_load(std::span<const ScheduleEntry> schedule, Transport t,
                                      const BusTiming& timing);

/// What the vehicle-bus schedule is computed from: the rates the plant's nodes and the controller
/// are configured with, and their node IDs. The defaults are the project's defaults (they reproduce
/// `hil bus-load` without a configuration); the two sides fill their own fields from their own
/// configuration: hil::plant_app::set_plant_rates (the world's sensor rates, the ground station's
/// heartbeat, the nodes the plant plays) and hil::controller_node::set_controller_rates (the State
/// and NodeStatus periods, its node ID and the nodes.* parameters). A test checks these defaults
/// against both sides' defaults (tests/harness/test_bus_schedule.cpp).
struct VehicleRates {
  // The plant's side (on a real vehicle: the sensors, ESCs and the ground station).
  double imu_hz = 500.0;        ///< hil.sensors.ImuSample (world imu.rate_hz)
  double mocap_hz = 100.0;      ///< hil.sensors.MocapPose (world mocap.rate_hz)
  double esc_status_hz = 20.0;  ///< uavcan.equipment.esc.Status, per ESC (world esc.status_rate_hz)
  double command_hz = 10.0;     ///< hil.interaction.Command: the ground station's heartbeat
  double node_status_hz = 1e6 / NodeStatus::kMaxBroadcastingPeriodUs;  ///< NodeStatus of each node
  // The controller's side. It sends one RawCommand per IMU sample (controller_node/node.hpp), so
  // RawCommand goes at imu_hz.
  double state_hz = 50.0;                                                    ///< hil.interaction.State
  double controller_status_hz = 1e6 / NodeStatus::kMaxBroadcastingPeriodUs;  ///< its NodeStatus
  // Node IDs (hil/preset/nodes.hpp).
  uint8_t controller = preset::kControllerNode;
  uint8_t esc_first = preset::kEscFirstNode;  ///< ESC i is esc_first + i
  uint8_t imu = preset::kImuNode;
  uint8_t mocap = preset::kMocapNode;
  uint8_t ground_station = preset::kGroundStationNode;
  int esc_count = preset::kEscCount;

  bool operator==(const VehicleRates&) const = default;
};

/// The vehicle-bus schedule of `rates`: RawCommand (one per IMU sample, 4 ESC values) and State from
/// the controller, ImuSample, MocapPose, Command, esc.Status per ESC, and NodeStatus from each of the
/// vehicle nodes (controller, ESCs, IMU, mocap bridge, ground station); a rate of 0 drops its
/// entries. Payload sizes come from encoding representative messages on transport t. Only periodic
/// traffic is counted: a State sent on a mode change, a new ground-station command between two
/// heartbeats, GetNodeInfo and parameter services are not; nor is the instrument bus (F/T sensors).
/// With the default rates: RawCommand and ImuSample 500 Hz, MocapPose 100 Hz, State 50 Hz, Command
/// 10 Hz, esc.Status 20 Hz per ESC, NodeStatus 1 Hz from each of the 8 nodes.
[[nodiscard]] std::vector<ScheduleEntry> vehicle_schedule(const VehicleRates& rates, Transport t);

/// The project's budget for the vehicle-bus schedule on classic CAN at 1 Mbit/s: half the bit rate,
/// counted with worst-case bit stuffing (a faster schedule needs CAN FD).
inline constexpr double kVehicleBusBudget = 0.5;

}  // namespace hil::dronecan
