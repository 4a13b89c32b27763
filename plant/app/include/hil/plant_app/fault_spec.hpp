// The fault schedule of a run: the `faults:` list of a scenario (docs/faults.md).
//
// One schema for every fault; the harness and hil-plant read it with the same parser, so an error
// names the scenario file's line and key either way:
//
//   faults:
//     - at_s: 5.0                  # start, simulated time [s] (required)
//       until_s: 6.0               # end (optional; default: the end of the run)
//       <kind>: {...}              # exactly one of the kinds below
//
// Kinds and where they act:
//   process: controller|plant, signal: KILL|SEGV|ABRT|TERM|INT|STOP     the harness (a signal at at_s)
//   frames:  {message, direction, node, action, ...}                    hil-plant's bus adapter
//   sensor:  {device, mode, ...}                                        hil-plant's sensor nodes
//   motor:   {index, thrust_scale}                                      hil-plant's ESC input
//   esc:     {index, mode: silent}                                      hil-plant's ESC node (tx)
//   flood:   {node, rate_hz, priority, bus}                             an extra node in hil-plant
//   foreign_command: {node, rate_hz, arm, mode}                         an extra node in hil-plant
//   bus_off: {bus}                                                      hil-plant's endpoint
// Every field is described at its struct below. Times are simulated time in µs after parsing; a
// window is [at_us, until_us) and until_us = -1 means "to the end of the run".
//
// Determinism: every random choice (probability triggers, noise, bit positions) comes from one
// generator seeded by the run's seed (FaultInjector), so a fault run is reproducible like any other.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace hil::plant_app {

/// A bad fault entry; what() is "file:line:col: faults[i].key: reason".
class FaultSpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The transfer types a frame fault may select (DroneCAN types on the plant's buses).
enum class FaultMessage : uint8_t {
  kAny,
  kImu,                 ///< hil.sensors.ImuSample (tx, node 30)
  kMocap,               ///< hil.sensors.MocapPose (tx, node 31)
  kEscStatus,           ///< uavcan.equipment.esc.Status (tx, nodes 20..23)
  kNodeStatus,          ///< uavcan.protocol.NodeStatus (tx: the plant's nodes; rx: the controller's)
  kInteractionCommand,  ///< hil.interaction.Command (tx, ground station 40)
  kWrench,              ///< hil.sensors.Wrench (tx, instrument bus, F/T nodes)
  kGetNodeInfo,         ///< uavcan.protocol.GetNodeInfo (tx: responses; rx: requests)
  kRawCommand,          ///< uavcan.equipment.esc.RawCommand (rx: the controller's commands)
};
const char* to_string(FaultMessage m) noexcept;

enum class FaultDirection : uint8_t { kTx, kRx };

enum class FrameAction : uint8_t { kDrop, kDelay, kDuplicate, kReorder, kCorrupt };
const char* to_string(FrameAction a) noexcept;

/// How a corrupted transfer is damaged; always its LAST frame, so each corrupted transfer makes
/// exactly one rejection at a receiver (docs/faults.md):
///   kBitFlip  1..3 bits flipped in the data bytes before the tail byte (multi-frame transfers
///             only: a single-frame transfer has no CRC, and on a real bus CAN's own CRC would
///             drop such a frame; model that with `drop`)            -> crc_mismatch
///   kTail     the tail byte's toggle bit flipped (any transfer)      -> wrong_toggle
///   kDlc      the frame one data byte short (DLC - 1, the tail byte kept; multi-frame only; a
///             value whose CRC would still match is never produced)  -> crc_mismatch
enum class CorruptMode : uint8_t { kBitFlip, kTail, kDlc };
const char* to_string(CorruptMode m) noexcept;

/// Which matching transfers a fault acts on, inside its window. At most one of probability/every;
/// neither = all of them (a burst).
struct FaultTrigger {
  double probability = 1.0;  ///< each matching transfer independently (seeded)
  uint32_t every = 1;        ///< every Nth matching transfer, counted from the window start
};

struct FrameFault {
  FaultMessage message = FaultMessage::kAny;
  FaultDirection direction = FaultDirection::kTx;
  int node = -1;  ///< source node ID filter; -1 = any
  FrameAction action = FrameAction::kDrop;
  CorruptMode mode = CorruptMode::kBitFlip;
  int bits = 1;          ///< kBitFlip: bits to flip (1..3; CRC-16-CCITT detects up to 3)
  int64_t delay_us = 0;  ///< kDelay: extra latency (tx: the transfer is held; rx: the command acts later)
  FaultTrigger trigger;
};

enum class SensorDevice : uint8_t { kImu, kMocap, kWallFt, kHandFt };
const char* to_string(SensorDevice d) noexcept;
/// kStuck: the reading freezes at its value at the fault start (timestamps go on); kNoise: zero-mean
/// normal noise of the given standard deviations is added; kBias: the given offsets are added;
/// kDropout: the device sends nothing.
enum class SensorMode : uint8_t { kStuck, kNoise, kBias, kDropout };
const char* to_string(SensorMode m) noexcept;

struct SensorFault {
  SensorDevice device = SensorDevice::kImu;
  SensorMode mode = SensorMode::kDropout;
  int wall = -1;  ///< kWallFt: index into walls (default: the first wall with a sensor)
  // kNoise: standard deviations; kBias: offsets. Unused fields stay zero.
  std::array<double, 3> gyro_rad_s{};    ///< IMU, body FRD
  std::array<double, 3> accel_m_s2{};    ///< IMU specific force, body FRD
  std::array<double, 3> position_m{};    ///< mocap, world NED
  std::array<double, 3> attitude_rad{};  ///< mocap, small rotation vector in world axes
  std::array<double, 3> force_N{};       ///< F/T, sensor frame
  std::array<double, 3> torque_N_m{};    ///< F/T, sensor frame
};

/// Motor i's thrust scaled: 0 = dead (it never spins), (0, 1) = weak. Applied to the RawCommand
/// value the ESC receives: the target speed scales by sqrt(thrust_scale), so thrust k_f ω² (and the
/// drag torque) scale by thrust_scale in steady state; the ESC still reports what the motor does.
struct MotorFault {
  int index = 0;
  double thrust_scale = 0.0;
};

/// ESC i's node sends nothing (esc.Status, NodeStatus, GetNodeInfo); it still drives its motor.
struct EscFault {
  int index = 0;
};

/// A babbling node: single-frame transfers of a data type nobody consumes (DTID kFloodDtid), from
/// `node`, at `rate_hz` of simulated time. With the simbus bitrate model on (scenario
/// buses.bitrate), its frames occupy the medium and delay every later frame.
struct FloodFault {
  int node = 99;
  double rate_hz = 1000.0;
  int priority = 0;         ///< DroneCAN priority 0 (highest) .. 31
  bool instrument = false;  ///< on the instrument bus instead of the vehicle bus
};
inline constexpr uint16_t kFloodDtid = 20999;

/// A node that is not the ground station sends interaction commands (the worst ones by default:
/// disarm and land); the controller must reject and count every one (cmd_foreign_source).
struct ForeignCommandFault {
  int node = 41;
  double rate_hz = 10.0;
  bool arm = false;  ///< false: the command asks to disarm
  int mode = 3;      ///< hil.interaction.Command mode: 0 idle, 1 hold, 2 interaction, 3 land
};

/// The plant's endpoint on a bus goes bus-off for the window: it neither sends nor receives. On
/// simbus the bus itself refuses its frames (tx_network_down) and tells the others with an error
/// frame; on other transports the adapter drops them.
struct BusOffFault {
  bool instrument = false;
};

enum class ProcessName : uint8_t { kController, kPlant };

struct ProcessFault {
  ProcessName process = ProcessName::kController;
  int signal = 9;
  std::string signal_name = "KILL";  ///< without the SIG prefix
};

enum class FaultKind : uint8_t { kProcess, kFrames, kSensor, kMotor, kEsc, kFlood, kForeignCommand, kBusOff };
const char* to_string(FaultKind k) noexcept;

struct FaultEntry {
  int64_t at_us = 0;
  int64_t until_us = -1;  ///< -1: to the end of the run
  FaultKind kind = FaultKind::kFrames;
  std::string where;  ///< "file:line:col" of the entry
  std::string label;  ///< one line describing it ("frames: corrupt(bit_flip) mocap tx every 3")
  ProcessFault process;
  FrameFault frames;
  SensorFault sensor;
  MotorFault motor;
  EscFault esc;
  FloodFault flood;
  ForeignCommandFault foreign;
  BusOffFault bus_off;

  [[nodiscard]] bool active(int64_t t_us) const noexcept {
    return t_us >= at_us && (until_us < 0 || t_us < until_us);
  }
  [[nodiscard]] bool plant_side() const noexcept { return kind != FaultKind::kProcess; }
};

struct FaultPlan {
  std::vector<FaultEntry> entries;  ///< in file order (the index is the fault's number in reports)
  [[nodiscard]] bool has_plant_faults() const noexcept;
};

/// Parses a `faults:` sequence node of `file` (path "faults"). `duration_us` > 0 bounds the times.
/// Throws FaultSpecError naming file:line:col and the key path.
FaultPlan parse_fault_list(const YAML::Node& list, const std::string& file, int64_t duration_us);

/// A faults file: a YAML mapping whose `faults` key is the list (other keys are ignored, so a
/// scenario file with its other keys blanked is one). Throws FaultSpecError.
FaultPlan parse_faults_text(const std::string& text, const std::string& file, int64_t duration_us);
FaultPlan load_faults_file(const std::string& path, int64_t duration_us);

/// The world-dependent rules (a wall index with a sensor, an F/T device that exists): what() names
/// the entry. Checked by the harness at load and by hil-plant at start.
struct WorldShape {
  int walls = 0;
  std::vector<bool> wall_has_sensor;
  bool hand_sensor = false;
  int64_t dt_us = 1000;
};
void check_against_world(const FaultPlan& plan, const WorldShape& world);

}  // namespace hil::plant_app
