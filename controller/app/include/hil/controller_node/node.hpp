// ControllerNode: hil-controller's DroneCAN node without the I/O. Frames come in, the frames to send
// go out (in order, in a buffer the node owns); the shell (controller/app/src/run.cpp) owns the bus,
// the clock, the signals and the logging. Nothing here reads a clock, allocates, throws or logs
// after construction, so the in-process tests and benchmarks run exactly what flies.
//
// Consumed (every other node's traffic; hil.sensors.* and hil.interaction.* at the DTIDs of `ids`):
//   hil.sensors.ImuSample          from nodes.imu only           -> one control cycle per sample
//   hil.sensors.MocapPose          from nodes.mocap only         -> VehicleController::on_mocap
//   uavcan.equipment.esc.Status    from nodes.esc_base + 0..3    -> on_esc_status (by esc_index)
//   hil.interaction.Command        any source (the library rejects all but the ground station)
//   uavcan.protocol.NodeStatus     any node                      -> on_node_status
//   uavcan.protocol.GetNodeInfo    requests to this node         -> answered at once
//   uavcan.protocol.param.GetSet, uavcan.protocol.param.ExecuteOpcode, uavcan.protocol.RestartNode,
//   hil.control.Session            requests to this node         -> held as the pending request
//                                                                   (pending_request()); the shell
//                                                                   answers it before the next frame
// Samples, poses and ESC Status from any other source are rejected and counted (a second IMU on the
// bus would otherwise double the control rate). A NodeStatus carrying this node's own ID is counted
// as a node-ID conflict.
//
// One control cycle per IMU sample (the sample's timestamp is the only clock). Its frames, in order:
//   1. hil.interaction.State  when due (every state_period_us of sensor time, first at the first
//      cycle) or when mode, armed, failsafe reason or action changed since the last one sent;
//   2. uavcan.protocol.NodeStatus  when due (every status_period_us of sensor time, first at the first
//      cycle); health and vendor code from the library (see convert.hpp);
//   3. uavcan.equipment.esc.RawCommand, always, always last: 4 values, zeros while disarmed.
// So in lockstep the bus log is a function of the input frames alone.
//
// Interaction commands from the ground station carry a sequence number; a command whose number
// equals that of the last accepted command is a repeat and is not applied again (counted
// `cmd_repeated`), so a failsafe mode is never undone by a periodic repeat of an old command.
// A rejected command is evaluated again when it is repeated (e.g. "arm" sent before the ESCs were
// heard arms once they are).
//
// Services the shell answers. A request of the four configuration services is decoded and held
// (pending_request()); the shell, which owns the parameter table, the file and the process, works
// out the answer and sends respond(...)'s frames before it feeds the next frame. Parameter changes
// reach the library through apply_config() there, so they take effect between two control cycles,
// never inside one. start_session() resets everything a new scenario needs reset (see below).
//
// Lockstep recovery (hil-plant retransmits a sample whose answer did not come within its reply
// timeout, frame for frame, transfer ID included: a DroneCAN duplicate): a duplicate of the sample
// the last RawCommand answered makes the node send that RawCommand again, frame for frame with its
// transfer ID, and nothing else (counted `imu_resends_answered`). A receiver that got the first copy
// drops the second as a duplicate, one that lost it takes this one. A sample the node never got
// whole (its first copy lost) is not a duplicate: its cycle runs as usual. Either way the plant gets
// the answer of the lossless run. (A new transfer carrying the timestamp of the last sample is
// another matter: the library rejects it and the cycle answers with the last command, as always.)
//
// IMU-silence watchdog: while armed, a mocap pose captured more than fs.imu_timeout after the last
// IMU sample disarms (VehicleController::check_imu_silence) and sends the state and one zero
// RawCommand at once: the only RawCommand that does not answer an IMU sample.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "hil/bus/can_frame.hpp"
#include "hil/bus/transport.hpp"
#include "hil/control/vehicle_controller.hpp"
#include "hil/dronecan/build_info.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/preset/nodes.hpp"

namespace hil::controller_node {

/// Node-level counters (the library, the reassembler, the decoder and the transport have their own).
enum class NodeCounter : uint8_t {
  kImuCycles = 0,           ///< control cycles run (IMU samples from the IMU node)
  kRawCommandsSent,         ///< RawCommand transfers produced (cycles, watchdog, final)
  kStatesSent,              ///< hil.interaction.State transfers produced
  kNodeStatusSent,          ///< NodeStatus on sensor time (in cycles)
  kHeartbeatsSent,          ///< NodeStatus on wall-clock time (start-up and heartbeat)
  kNodeInfoAnswered,        ///< GetNodeInfo requests answered
  kCommandsApplied,         ///< ground-station commands accepted by the library
  kCmdRepeated,             ///< repeats of the last accepted command (same sequence), not re-applied
  kCmdFvNanZeroed,          ///< commands whose NaN f_v component was read as 0 (wire rule)
  kImuForeignSource,        ///< rejected: IMU sample from a node other than nodes.imu
  kMocapForeignSource,      ///< rejected: mocap pose from a node other than nodes.mocap
  kEscStatusForeignSource,  ///< rejected: ESC Status from a node outside nodes.esc_base + 0..3
  kNodeIdConflict,          ///< rejected: a NodeStatus with this node's own ID
  kIgnoredMessage,          ///< a decoded message of a type the controller does not consume
  kWatchdogDisarm,          ///< disarmed by the IMU-silence watchdog (mocap time)
  kEncodeFailed,            ///< an outgoing transfer could not be encoded (never expected)
  kServiceRequests,         ///< GetSet, ExecuteOpcode, RestartNode and Session requests answered
  kConfigApplied,           ///< parameter sets applied to the library (apply_config)
  kSessionsStarted,         ///< start_session() calls
  kImuResendsAnswered,      ///< a duplicate of the sample just answered (lockstep resend): answer repeated
  kCount
};
inline constexpr std::size_t kNodeCounterCount = static_cast<std::size_t>(NodeCounter::kCount);
[[nodiscard]] std::string_view counter_name(NodeCounter c) noexcept;
[[nodiscard]] bool is_rejection(NodeCounter c) noexcept;

/// Library counters that count rejected input or output (the others count events, e.g. a clamp).
[[nodiscard]] bool is_rejection(control::Counter c) noexcept;
/// Transport counters that count a rejected or lost frame.
[[nodiscard]] bool is_rejection(bus::Counter c) noexcept;
/// snake_case names of the DroneCAN receive and decode reasons, for reports.
[[nodiscard]] std::string_view key_of(dronecan::RxStatus s) noexcept;
[[nodiscard]] std::string_view key_of(dronecan::DecodeStatus s) noexcept;

struct NodeOptions {
  uint8_t node_id = preset::kControllerNode;  ///< this node, 1..127
  dronecan::Transport transport = dronecan::Transport::kClassic;
  dronecan::DataTypeIds ids{};
  int64_t state_period_us = 20'000;      ///< State every 20 ms of sensor time (50 Hz); 0 = on change only
  int64_t status_period_us = 1'000'000;  ///< NodeStatus every 1 s of sensor time
  /// GetNodeInfo software version (major, minor, VCS commit): this build's by default.
  dronecan::SoftwareVersion software = dronecan::software_version_of(dronecan::this_build());
};

/// The controller's side of the vehicle-bus schedule (dronecan::vehicle_schedule): its node ID, the
/// State rate (1 / state_period_us; 0, on changes only, counts none), its NodeStatus rate, and the
/// node IDs it listens to (`nodes`, the nodes.* parameters: the vehicle's ground station, IMU, mocap
/// bridge and ESCs). RawCommand needs no field of its own: one answers each IMU sample. The plant's
/// rates in `rates` are left as they are.
void set_controller_rates(const NodeOptions& options, const control::NodesConfig& nodes,
                          dronecan::VehicleRates& rates);

/// A request to this node that the shell answers (see "Services the shell answers").
struct ServiceRequest {
  dronecan::CanId can_id;  ///< the request's identifier (source = the client)
  uint8_t transfer_id = 0;
  std::variant<std::monostate, dronecan::GetSetRequest, dronecan::ExecuteOpcodeRequest,
               dronecan::RestartNodeRequest, dronecan::SessionRequest>
      request;
};

class ControllerNode {
 public:
  /// Frames one call can return at most (a GetNodeInfo response on classic CAN is the largest).
  static constexpr std::size_t kMaxOutFrames = 64;

  /// Throws std::invalid_argument naming the field: node ID outside 1..127 or equal to one of the
  /// required nodes, negative periods, bad DTIDs; and whatever VehicleController throws.
  ControllerNode(const NodeOptions& options, const control::ControllerConfig& config);

  /// The start-up NodeStatus (uptime 0), to send as soon as the endpoint is open.
  std::span<const bus::CanFrame> start() noexcept;
  /// Feeds one received frame (rx time = frame.timestamp_us); returns the frames to send, in
  /// order, valid until the next call. Empty for most frames; a control cycle's frames end with
  /// the RawCommand (then cycle_ran() is true).
  std::span<const bus::CanFrame> on_frame(const bus::CanFrame& frame) noexcept;
  /// The wall-clock NodeStatus heartbeat (the shell sends it at 1 Hz while no IMU sample arrives).
  std::span<const bus::CanFrame> heartbeat(uint32_t uptime_s) noexcept;
  /// One zero RawCommand (disarm), for the shell's shutdown.
  std::span<const bus::CanFrame> final_command() noexcept;

  /// The service request the last on_frame() completed, if any (valid until the next on_frame()).
  [[nodiscard]] const ServiceRequest* pending_request() const noexcept {
    return pending_.request.index() != 0 ? &pending_ : nullptr;
  }
  /// The frames of the answer to the pending request (which must be of the matching service; else
  /// nothing is sent and encode_failed is counted); the request is then no longer pending.
  std::span<const bus::CanFrame> respond(const dronecan::GetSetResponse& r) noexcept;
  std::span<const bus::CanFrame> respond(const dronecan::ExecuteOpcodeResponse& r) noexcept;
  std::span<const bus::CanFrame> respond(const dronecan::RestartNodeResponse& r) noexcept;
  /// The Session answer, followed by a NodeStatus (see hil.control.Session).
  std::span<const bus::CanFrame> respond(const dronecan::SessionResponse& r) noexcept;

  /// A new parameter set for the library, between two control cycles. state_kept: only parameters
  /// that are safe in flight changed (VehicleController::retune keeps the state; false if it
  /// refuses); otherwise the library is built anew from `config` (estimator, virtual mass, failsafe
  /// latches start afresh; the node's schedule and the sensor clock go on). Returns true if applied.
  /// `config` must come from control::make_config() and keep this node's ID clear of nodes.*.
  bool apply_config(const control::ControllerConfig& config, bool state_kept) noexcept;
  /// A new session (hil.control.Session START): the library anew with its current config, the
  /// receive state of every sender forgotten (a new plant restarts its transfer IDs), the last
  /// accepted command sequence forgotten, the State and NodeStatus schedules restarted at the next
  /// sample, which is the session's first whatever its timestamp. NodeStatus uptime goes on (it
  /// never goes back within a process). Counters are kept.
  void start_session() noexcept;
  [[nodiscard]] uint32_t sessions() const noexcept { return sessions_; }
  /// Control cycles since the session started (since start-up before the first session).
  [[nodiscard]] uint64_t session_cycles() const noexcept { return session_cycles_; }

  /// True if the last on_frame() ran a control cycle.
  [[nodiscard]] bool cycle_ran() const noexcept { return cycle_ran_; }
  /// True if the last on_frame() completed a transfer (the other frames only add to one).
  [[nodiscard]] bool transfer_completed() const noexcept { return transfer_completed_; }
  /// Incremented whenever a State was sent because mode, armed or failsafe changed.
  [[nodiscard]] uint64_t state_changes() const noexcept { return state_changes_; }
  [[nodiscard]] const control::InteractionStateOut& last_state() const noexcept { return last_sent_; }

  /// The shell's transport counters, added to the rejection count of the NodeStatus vendor code.
  void attach_transport_stats(const bus::TransportStats* stats) noexcept { transport_stats_ = stats; }

  [[nodiscard]] uint64_t count(NodeCounter c) const noexcept {
    return counters_[static_cast<std::size_t>(c)];
  }
  [[nodiscard]] const std::array<uint64_t, kNodeCounterCount>& counters() const noexcept { return counters_; }
  [[nodiscard]] const control::VehicleController& controller() const noexcept { return ctl_; }
  [[nodiscard]] const dronecan::Receiver& receiver() const noexcept { return rx_; }
  [[nodiscard]] const NodeOptions& options() const noexcept { return opt_; }
  /// Every rejection counted so far: reassembly, decoding, library, node, and (if attached) transport.
  [[nodiscard]] uint64_t total_rejections() const noexcept;

 private:
  void bump(NodeCounter c) noexcept { ++counters_[static_cast<std::size_t>(c)]; }
  void run_cycle(const dronecan::ImuSample& sample) noexcept;
  void on_command(const dronecan::InteractionCommand& cmd, uint8_t source) noexcept;
  void on_mocap(const dronecan::MocapPose& pose) noexcept;
  void emit_state(const control::InteractionStateOut& s) noexcept;
  void emit_node_status(uint32_t uptime_s, bool sensor_time) noexcept;
  void emit_raw_command(const std::array<int16_t, 4>& cmd) noexcept;
  template <class T>
  std::span<const bus::CanFrame> respond_pending(const T& r, std::size_t request_index) noexcept;
  void append(const dronecan::EncodeResult& r) noexcept;
  [[nodiscard]] std::span<bus::CanFrame> room() noexcept {
    return {out_.data() + n_out_, out_.size() - n_out_};
  }
  [[nodiscard]] std::span<const bus::CanFrame> output() const noexcept { return {out_.data(), n_out_}; }
  [[nodiscard]] bool state_changed(const control::InteractionStateOut& s) const noexcept;

  NodeOptions opt_;
  control::VehicleController ctl_;
  dronecan::Receiver rx_;
  dronecan::Publisher<dronecan::RawCommand> raw_pub_;
  dronecan::Publisher<dronecan::InteractionState> state_pub_;
  dronecan::Publisher<dronecan::NodeStatus> status_pub_;
  dronecan::GetNodeInfoServer info_server_;
  dronecan::NodeStatus status_{};
  const bus::TransportStats* transport_stats_ = nullptr;

  std::array<bus::CanFrame, kMaxOutFrames> out_{};
  std::size_t n_out_ = 0;
  bool cycle_ran_ = false;
  bool transfer_completed_ = false;

  bool have_cycle_ = false;
  int64_t first_cycle_t_us_ = 0;
  int64_t next_state_due_us_ = 0;
  int64_t next_status_due_us_ = 0;
  uint32_t uptime_offset_s_ = 0;
  uint32_t last_uptime_s_ = 0;
  uint64_t rejections_at_last_status_ = 0;

  bool have_sent_state_ = false;
  control::InteractionStateOut last_sent_{};
  uint64_t state_changes_ = 0;

  bool have_last_seq_ = false;
  uint8_t last_seq_ = 0;

  ServiceRequest pending_{};
  uint32_t sessions_ = 0;
  uint64_t session_cycles_ = 0;

  // The last cycle's RawCommand, for a resent sample (see the top): valid while it is the last
  // RawCommand sent.
  static constexpr std::size_t kMaxAnswerFrames = dronecan::Publisher<dronecan::RawCommand>::kMaxFrames;
  std::array<bus::CanFrame, kMaxAnswerFrames> answer_{};
  std::size_t answer_frames_ = 0;
  bool have_answer_ = false;

  std::array<uint64_t, kNodeCounterCount> counters_{};
};

}  // namespace hil::controller_node
