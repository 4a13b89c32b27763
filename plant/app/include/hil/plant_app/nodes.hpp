// The DroneCAN nodes hil-plant plays, each with its own node ID, NodeStatus (1 Hz of simulated
// time, from t = 0) and GetNodeInfo responder (docs/architecture.md, "Node IDs"):
//
//   vehicle bus     ESC i (i = 0..3)  20 + i   esc.Status at the world's esc.status_rate_hz, esc_index i;
//                                              consumes esc.RawCommand cmd[i] (through the loop)
//                   IMU               30       hil.sensors.ImuSample at imu.rate_hz
//                   mocap bridge      31       hil.sensors.MocapPose at mocap.rate_hz, latency later
//                   ground station    40       hil.interaction.Command (GroundStationScript)
//   instrument bus  wall F/T          50       hil.sensors.Wrench, first wall with a sensor; further
//                                              walls with sensors take 52, 53, ...
//                   hand-tool F/T     51       hil.sensors.Wrench
//
// Without an instrument bus the F/T nodes do not exist (no frames, no NodeStatus, no GetNodeInfo).
//
// Order of the frames of one step boundary (fixed, so lockstep logs are reproducible): instrument
// bus first (wall F/T sensors in wall order, hand F/T, their NodeStatus), then the vehicle bus
// (NodeStatus of ESC 0..3, IMU, mocap, ground station; esc.Status 0..3; interaction commands;
// MocapPose; the ImuSample LAST, since it starts the controller's cycle). The frames of one bus and
// boundary go out as one burst (Transport::send_burst): on simbus the controller is woken once per
// boundary, not once per frame, which is most of the bus cost of a lockstep cycle (docs/plant.md, "Cost").
//
// Nothing here allocates, throws or logs after construction: every Publisher encodes into a fixed
// frame buffer and BusPort sends from it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hil/bus/transport.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant_app/ground_station.hpp"
#include "hil/preset/nodes.hpp"

namespace hil::plant_app {

/// Node IDs (hil/preset/nodes.hpp; docs/architecture.md, "Node IDs").
struct NodeIds {
  uint8_t controller = preset::kControllerNode;
  uint8_t esc_first = preset::kEscFirstNode;
  uint8_t imu = preset::kImuNode;
  uint8_t mocap = preset::kMocapNode;
  uint8_t ground_station = preset::kGroundStationNode;
  uint8_t wall_ft_first = preset::kWallFtFirstNode;
  uint8_t hand_ft = preset::kHandFtNode;
};

/// One node the plant plays: its ID, its GetNodeInfo name, what it is, and its bus.
struct PlantNodeId {
  enum class Role { kWallFt, kHandFt, kEsc, kImu, kMocap, kGroundStation };
  uint8_t id = 0;
  std::string name;
  Role role = Role::kEsc;
  int index = 0;  ///< the wall of a wall F/T node, the ESC of an ESC node
  [[nodiscard]] bool instrument() const { return role == Role::kWallFt || role == Role::kHandFt; }
};

/// The nodes the plant plays for `world`, in the order PlantNodes creates them (F/T nodes only
/// with an instrument bus): the one definition of the ID rule of the table above, used by
/// PlantNodes, FaultInjector and the harness's check.
[[nodiscard]] std::vector<PlantNodeId> plant_node_ids(const plant::World& world, const NodeIds& ids,
                                                      bool instrument_bus);
/// The plant's side of the vehicle-bus schedule (dronecan::vehicle_schedule): the rates of what the
/// vehicle-bus nodes above send for `world` (ImuSample at imu.rate_hz, MocapPose at mocap.rate_hz,
/// esc.Status at esc.status_rate_hz per ESC, NodeStatus of each node at the DroneCAN period, the
/// ground station's Command at its heartbeat `gs_repeat_hz`, hil-plant --gs-repeat-hz), and the node
/// IDs `ids`. The controller's fields of `rates` are left as they are.
void set_plant_rates(const plant::World& world, const NodeIds& ids, double gs_repeat_hz,
                     dronecan::VehicleRates& rates);

/// The first node ID that two of them share, or with ids.controller; 0 when all are distinct.
[[nodiscard]] uint8_t duplicate_node_id(const std::vector<PlantNodeId>& nodes, const NodeIds& ids);

/// The transfers the plant sends, for counters.
enum class TxKind : uint8_t {
  kNodeStatus,
  kEscStatus,
  kImuSample,
  kMocapPose,
  kInteractionCommand,
  kWrench,
  kGetNodeInfoResponse,
  kFaultFlood,  ///< frames of a flooding node (fault layer, faults.hpp)
  kCount
};
inline constexpr std::size_t kTxKindCount = static_cast<std::size_t>(TxKind::kCount);
/// DroneCAN full name of the type, e.g. "uavcan.protocol.NodeStatus".
const char* to_string(TxKind k) noexcept;

/// What the plant receives, by DroneCAN type (frames past the endpoint's filters).
enum class RxKind : uint8_t { kRawCommand, kNodeStatus, kGetNodeInfoRequest, kOther, kCount };
inline constexpr std::size_t kRxKindCount = static_cast<std::size_t>(RxKind::kCount);
const char* to_string(RxKind k) noexcept;

class BusPort;

/// A hook on every transfer a BusPort sends: the fault layer (faults.hpp). It passes a transfer on
/// with BusPort::queue_direct / send_direct, changed, repeated, later or not at all.
class TxFaultHook {
 public:
  virtual ~TxFaultHook() = default;
  virtual bus::Status on_queue(BusPort& port, TxKind kind,
                               std::span<const bus::CanFrame> frames) noexcept = 0;
  virtual bus::Status on_send(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames) noexcept = 0;
};

/// One bus endpoint as the plant uses it: sends transfers and counts them by kind; counts what it
/// receives; holds the DroneCAN receiver of that bus.
class BusPort {
 public:
  BusPort(bus::Transport& transport, const dronecan::Receiver::Config& rx_config);

  /// Sends the frames of one transfer in order now; stops at the first failure (the receivers drop
  /// a partial transfer) and returns its status. Counted per kind.
  bus::Status send(TxKind kind, std::span<const bus::CanFrame> frames) noexcept;
  /// Queues the frames of one transfer for the burst of the current boundary (sent by flush(); a
  /// full queue is flushed first). Returns the status of such an early flush.
  bus::Status queue(TxKind kind, std::span<const bus::CanFrame> frames) noexcept;
  /// Sends the queued frames as one Transport::send_burst (on simbus: one lock, one wake-up of the
  /// sleeping readers, instead of one per frame) and counts them per kind. Returns the first failure.
  bus::Status flush() noexcept;
  /// send()/queue() without the fault hook (what the hook itself uses).
  bus::Status send_direct(TxKind kind, std::span<const bus::CanFrame> frames) noexcept;
  bus::Status queue_direct(TxKind kind, std::span<const bus::CanFrame> frames) noexcept;
  /// Routes every send()/queue() through `hook` (null: none).
  void set_tx_hook(TxFaultHook* hook) noexcept { hook_ = hook; }

  static constexpr std::size_t kBurstFrames = 128;
  static constexpr std::size_t kBurstTransfers = 64;

  bus::Transport& transport() noexcept { return *transport_; }
  const bus::Transport& transport() const noexcept { return *transport_; }
  dronecan::Receiver& receiver() noexcept { return receiver_; }
  const dronecan::Receiver& receiver() const noexcept { return receiver_; }

  struct Counters {
    std::array<uint64_t, kTxKindCount> tx_transfers{};
    std::array<uint64_t, kTxKindCount> tx_frames{};
    std::array<uint64_t, kTxKindCount> tx_failed_transfers{};  // a frame of it was refused
    std::array<uint64_t, kRxKindCount> rx_frames{};
    std::array<uint64_t, kRxKindCount> rx_transfers{};
    uint64_t rx_error_frames = 0;
    bus::Status last_tx_failure = bus::Status::kOk;
  };
  Counters counters;

 private:
  bus::Transport* transport_;
  dronecan::Receiver receiver_;
  TxFaultHook* hook_ = nullptr;
  struct Queued {
    TxKind kind;
    uint16_t frames;
  };
  std::array<bus::CanFrame, kBurstFrames> burst_{};
  std::array<Queued, kBurstTransfers> queued_{};
  std::size_t n_frames_ = 0, n_transfers_ = 0;
};

struct NodesConfig {
  NodeIds ids;
  dronecan::Transport transport = dronecan::Transport::kClassic;
  dronecan::DataTypeIds dtids{};
  int64_t gs_repeat_period_us = 100'000;
  /// Nodes that do not exist (hil-plant --disable-node): they send nothing and answer nothing. A
  /// disabled IMU sends no samples (so a lockstep run stalls), a disabled ground station no commands.
  std::vector<uint8_t> disabled;
  /// NodeStatus health per node (hil-plant --node-health); others report OK.
  std::vector<std::pair<uint8_t, uint8_t>> health;
};

/// The receive filters of the plant's endpoints (CAN_RAW_FILTER semantics): RawCommand from any
/// node, NodeStatus from the controller, GetNodeInfo requests to the given nodes.
std::vector<bus::CanFilter> vehicle_filters(const NodeIds& ids, std::span<const uint8_t> local_nodes);
std::vector<bus::CanFilter> instrument_filters(std::span<const uint8_t> local_nodes);

class PlantNodes {
 public:
  /// `instrument` may be null (F/T nodes disabled) or the same port as `vehicle`. The world must be
  /// the plant's validated world (Plant::world()). Throws std::invalid_argument on a bad config.
  PlantNodes(const plant::World& world, const NodesConfig& config, BusPort& vehicle, BusPort* instrument);

  struct EmitResult {
    bool imu_sent = false;   ///< an ImuSample went out (as the last transfer)
    uint32_t imu_count = 0;  ///< ImuSample transfers that went out (a fault may add or hold some)
    bus::Status worst = bus::Status::kOk;  ///< first failure of a send, if any
  };
  /// Sends every transfer due at step boundary t (see the order at the top). Never allocates.
  EmitResult emit_due(const plant::Samples& samples, int64_t t_us) noexcept;

  /// Sends the frames of the last ImuSample again, now, exactly (the same transfer ID: a DroneCAN
  /// duplicate): the lockstep recovery of a sample or reply lost on the bus (loop.hpp). kOk when
  /// there is none to resend.
  bus::Status resend_imu() noexcept;

  /// The outcome of one received frame for the loop.
  struct RxEvent {
    bool raw_command = false;  ///< a complete RawCommand (any source; see source_node)
    dronecan::RawCommand command;
    bool controller_status = false;  ///< a NodeStatus from the controller
    uint8_t source_node = 0;
    bus::Status reply_status = bus::Status::kOk;  ///< of a GetNodeInfo response we sent
  };
  /// Feeds one frame received on `port` (a frame of kOk status). Answers GetNodeInfo requests to
  /// the nodes on that bus at once (their NodeStatus uptime from now_us, simulated time).
  RxEvent on_frame(BusPort& port, const bus::CanFrame& frame, int64_t now_us) noexcept;

  /// Node IDs played on each bus (for filters, reports and tests).
  const std::vector<uint8_t>& vehicle_nodes() const noexcept { return vehicle_nodes_; }
  const std::vector<uint8_t>& instrument_nodes() const noexcept { return instrument_nodes_; }
  const GroundStationScript& ground_station() const noexcept { return gs_; }
  uint64_t get_node_info_answered() const noexcept { return gni_answered_; }

 private:
  struct Node {
    uint8_t id;
    bool enabled;
    BusPort* port;
    dronecan::NodeStatusPublisher status;
    dronecan::GetNodeInfoServer info;
  };
  Node& add_node(uint8_t id, BusPort* port, std::string_view name);
  void send_status(Node& n, int64_t t_us, bus::Status& worst) noexcept;

  NodesConfig config_;
  BusPort* vehicle_;
  BusPort* instrument_;
  std::vector<std::unique_ptr<Node>> nodes_;  // instrument nodes first, then vehicle nodes in ID order
  std::array<Node*, plant::kNumRotors> esc_nodes_{};
  Node* imu_node_ = nullptr;
  Node* mocap_node_ = nullptr;
  Node* gs_node_ = nullptr;
  std::vector<int> wall_sensor_node_;  // per wall: index into nodes_, or -1
  int hand_node_ = -1;
  std::vector<uint8_t> vehicle_nodes_, instrument_nodes_;

  std::array<dronecan::Publisher<dronecan::EscStatus>, plant::kNumRotors> esc_pub_;
  dronecan::Publisher<dronecan::ImuSample> imu_pub_;
  std::array<bus::CanFrame, dronecan::Publisher<dronecan::ImuSample>::kMaxFrames>
      last_imu_{};  ///< resend_imu
  std::size_t last_imu_frames_ = 0;
  dronecan::Publisher<dronecan::MocapPose> mocap_pub_;
  dronecan::Publisher<dronecan::InteractionCommand> gs_pub_;
  std::vector<dronecan::Publisher<dronecan::Wrench>> wall_pub_;  // per wall (unused where no sensor)
  std::optional<dronecan::Publisher<dronecan::Wrench>> hand_pub_;
  GroundStationScript gs_;
  uint64_t gni_answered_ = 0;

  std::array<bus::CanFrame, dronecan::GetNodeInfoServer::kMaxFrames> frames_{};  // encode buffer
};

}  // namespace hil::plant_app
