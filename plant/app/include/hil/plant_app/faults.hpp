// FaultInjector: the plant's fault layer (fault_spec.hpp has the schedule; docs/faults.md, "Faults and bad
// input" the table of what each fault does and what the system is expected to do).
//
// Where it acts (all in simulated time, from one generator seeded by the run's seed):
//   - sensors():     the readings the sensor nodes publish (stuck, noise, bias, dropout), per device;
//   - on_queue():    every transfer a plant node sends, before it reaches the bus (BusPort's
//                    TxFaultHook): drop, delay, duplicate, reorder, corrupt; an ESC's silence; bus-off;
//   - on_rx():       every frame the plant receives, before its DroneCAN receiver: drop, delay,
//                    duplicate, corrupt; bus-off;
//   - on_command():  the RawCommand values an ESC latches (a dead or weak motor);
//   - before_emit(): what the fault layer itself sends at a step boundary (held transfers that are
//                    due, a flooding node, a node with a foreign node ID), ahead of the nodes' own.
// So a fault behaves the same on simbus, vcan and a real bus: it happens in the plant's devices
// and its bus adapter, not in the medium (bus-off on simbus is also mirrored by the bus itself).
//
// At most one frame fault acts on a transfer: the first entry (in file order) whose selection matches
// and whose trigger fires. Corruption damages the transfer's last frame so each corrupted transfer
// makes one rejection at every receiver (fault_spec.hpp, CorruptMode); the injector counts what it
// did per entry and predicts what receivers will count (expected()), which a scenario compares with
// the processes' own counters.
//
// Nothing here allocates, throws or logs after construction: held transfers live in fixed pools
// (kMaxHeldTransfers, kMaxHeldFrames); a full pool drops the transfer and counts it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hil/bus/can_frame.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/json/json_fwd.hpp"
#include "hil/plant/noise.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant_app/fault_spec.hpp"
#include "hil/plant_app/nodes.hpp"

namespace hil::plant_app {

/// Receive-side rejections a fault makes, by DroneCAN reason (the keys of the processes' reports).
enum class Predicted : uint8_t { kCrcMismatch, kWrongToggle, kDuplicate, kMissedStart, kCount };
inline constexpr std::size_t kPredictedCount = static_cast<std::size_t>(Predicted::kCount);
const char* to_string(Predicted p) noexcept;  ///< "crc_mismatch", "wrong_toggle", ...

/// What the controller's own counters will show (its library and node counters).
enum class PredictedCtl : uint8_t { kCmdForeignSource, kImuTimeNotIncreasing, kMocapOutOfOrder, kCount };
inline constexpr std::size_t kPredictedCtlCount = static_cast<std::size_t>(PredictedCtl::kCount);
const char* to_string(PredictedCtl p) noexcept;

/// Per-entry counts (the report's faults.entries[i]).
struct FaultEntryCounts {
  uint64_t matched = 0;    ///< transfers/frames/samples/commands the entry selected in its window
  uint64_t applied = 0;    ///< ... on which it acted (dropped, corrupted, repeated, changed, sent)
  uint64_t frames = 0;     ///< frames it put on a bus or took off one
  uint64_t skipped = 0;    ///< selected but left alone (e.g. a CRC-less single frame for bit_flip)
  uint64_t pool_full = 0;  ///< delay/reorder: no room to hold the transfer, dropped instead
  int64_t first_applied_us = -1;
  int64_t last_applied_us = -1;
};

/// The first fault whose flood or foreign-command node is a node of the run (the controller, a node
/// the plant plays for `world`): its message "file:line:col: faults[i]: node N is already ...", or ""
/// when none is. FaultInjector refuses such a plan; the harness's check applies the same rule.
[[nodiscard]] std::string fault_node_clash(const FaultPlan& plan, const plant::World& world,
                                           const NodeIds& ids);

class FaultInjector final : public TxFaultHook {
 public:
  static constexpr std::size_t kMaxHeldTransfers = 512;

  struct Ports {
    BusPort* vehicle = nullptr;
    BusPort* instrument = nullptr;  ///< null, or == vehicle when shared
  };

  /// `plan` must have passed check_against_world(); throws std::invalid_argument otherwise (or on a
  /// node ID that clashes with a plant node). The generator is seeded from `seed`.
  FaultInjector(const FaultPlan& plan, const plant::World& world, const NodesConfig& nodes, uint64_t seed,
                Ports ports);

  /// Start of the step boundary at t: windows open and close (bus-off enters/leaves here).
  void begin_boundary(int64_t t_us) noexcept;
  /// Queues, ahead of the nodes' own transfers of this boundary: held transfers that are due, the
  /// flood's frames, the foreign node's commands.
  void before_emit() noexcept;
  /// The readings to publish at this boundary: `in` itself when no sensor fault is active, else a
  /// modified copy (valid until the next call).
  const plant::Samples& sensors(const plant::Samples& in) noexcept;
  /// Applies the motor faults to a RawCommand the ESCs are about to latch.
  void on_command(dronecan::RawCommand& cmd) noexcept;

  /// The verdict on one received frame: feed out[0..count) to the receiver (0 = dropped, 2 = a
  /// duplicate); a RawCommand acts delay_us later.
  struct RxVerdict {
    std::size_t count = 1;
    std::array<bus::CanFrame, 2> out{};
    int64_t delay_us = 0;
    bool damaged = false;  ///< dropped or corrupted: the receiver will not get this transfer
  };
  RxVerdict on_rx(const BusPort& port, const bus::CanFrame& f) noexcept;

  // TxFaultHook.
  bus::Status on_queue(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames) noexcept override;
  bus::Status on_send(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames) noexcept override;

  /// ImuSample transfers put on the wire since the last call that the controller will not answer
  /// (corrupted ones, and the copies of duplicated ones): lockstep expects no reply for them.
  uint32_t take_unanswerable_imu() noexcept {
    const uint32_t n = unanswerable_imu_;
    unanswerable_imu_ = 0;
    return n;
  }
  /// ImuSample transfers lost by action `lose` since the last call: the loop waits for their
  /// answers as if they had gone out (a real bus tells nobody).
  uint32_t take_silently_lost_imu() noexcept {
    const uint32_t n = silently_lost_imu_;
    silently_lost_imu_ = 0;
    return n;
  }

  /// True while the plant's endpoint on that port is bus-off.
  [[nodiscard]] bool bus_off(const BusPort& port) const noexcept;

  [[nodiscard]] const FaultPlan& plan() const noexcept { return plan_; }
  [[nodiscard]] const std::vector<FaultEntryCounts>& counts() const noexcept { return counts_; }
  /// Predicted receiver rejections: [0] vehicle bus, [1] instrument bus, [2] the plant's own receiver.
  [[nodiscard]] const std::array<std::array<uint64_t, kPredictedCount>, 3>& expected() const noexcept {
    return expected_;
  }
  [[nodiscard]] const std::array<uint64_t, kPredictedCtlCount>& expected_controller() const noexcept {
    return expected_ctl_;
  }
  [[nodiscard]] uint64_t held_now() const noexcept { return n_held_; }

  /// The report's "faults" object. Allocates (at the end of a run only).
  [[nodiscard]] json::Json report_json() const;

 private:
  struct Held {
    BusPort* port;
    TxKind kind;
    uint16_t first;  // index into held_frames_
    uint16_t frames;
    int64_t release_us;  // delay: release time; reorder: INT64_MAX until released by the next transfer
    int entry;
    bool used;
  };
  bool matches(const FaultEntry& e, FaultMessage m, int source, bool rx) const noexcept;
  bool fires(std::size_t entry) noexcept;
  int bus_index(const BusPort& port) const noexcept;
  bus::Status hold(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames, int64_t release_us,
                   std::size_t entry) noexcept;
  bus::Status release(std::size_t h) noexcept;
  bus::Status corrupt_and_queue(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames,
                                std::size_t entry, bool send_now) noexcept;
  bool corrupt_last(std::span<bus::CanFrame> frames, const FrameFault& f) noexcept;
  void note(std::size_t entry, uint64_t frames) noexcept;
  bus::Status transfer(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames,
                       bool send_now) noexcept;
  bus::Status on_send_or_queue(BusPort& port, TxKind kind, std::span<const bus::CanFrame> frames,
                               bool send_now) noexcept;

  FaultPlan plan_;
  std::vector<FaultEntryCounts> counts_;
  std::vector<uint64_t> seen_;     // per entry: matching transfers so far (for `every`)
  std::vector<uint64_t> emitted_;  // per entry: flood frames / foreign commands sent so far
  std::vector<bool> was_active_;
  std::vector<int> reorder_held_;  // per entry: index into held_ of the transfer waiting, or -1
  Ports ports_;
  NodesConfig nodes_;
  std::array<dronecan::CatalogEntry, dronecan::kCatalogSize> catalog_;
  plant::NoiseSource rng_;
  int64_t now_us_ = 0;

  std::array<bool, 2> bus_off_{};  // vehicle, instrument
  uint32_t unanswerable_imu_ = 0;
  uint32_t silently_lost_imu_ = 0;

  // Sensor faults.
  plant::Samples samples_;
  std::vector<bool> stuck_captured_;
  std::vector<plant::Samples> stuck_;  // per entry: the values frozen at its start

  // Held transfers.
  std::array<Held, kMaxHeldTransfers> held_{};
  std::size_t n_held_ = 0;
  std::vector<bus::CanFrame> held_frames_;  // 8 frames per held slot, sized at construction

  std::array<bus::CanFrame, 16> scratch_{};
  std::vector<dronecan::Publisher<dronecan::InteractionCommand>> foreign_pub_;  // per entry (or unused)
  std::vector<uint8_t> flood_tid_;

  std::array<std::array<uint64_t, kPredictedCount>, 3> expected_{};
  std::array<uint64_t, kPredictedCtlCount> expected_ctl_{};
};

}  // namespace hil::plant_app
