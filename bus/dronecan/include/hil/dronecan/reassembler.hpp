// Receive side of the DroneCAN transport: CAN frames -> complete transfers (spec 4.1 "Reception").
//
// State is kept per transfer descriptor (source node, data type ID, transfer kind, destination node
// for services) in a fixed-capacity table allocated at construction; accept() never allocates, throws
// or reads a clock: the receive time comes in as an argument [µs].
//
// The state update is the spec's non-redundant-interface pseudocode (transfer-ID timeout 2 s, restart
// on a first frame whose transfer ID is not the previous one), with three additions that close holes
// of the pseudocode: a non-first frame with no transfer in progress is a missed start; a first frame
// always clears what was assembled (a duplicated first frame cannot splice two copies together); a
// first frame carrying the transfer ID just completed is counted as a duplicate.
//
// Every frame gets exactly one RxStatus; every rejection has its own counter. A transfer is delivered
// once: duplicates, replays and retransmissions of a delivered transfer ID are rejected until the
// transfer-ID timeout (2 s) has passed.
//
// Table full: a new descriptor takes a free slot, else the slot whose transfer-ID timeout has expired
// (the spec allows removing those); if none, the frame is rejected with kTableFull.
//
// Monitor mode (local_node_id == 0): service frames to any destination are accepted (a bus monitor
// such as `hil decode`); otherwise service frames for other nodes are kNotForThisNode.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hil/bus/can_frame.hpp"
#include "hil/dronecan/can_id.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan {

inline constexpr int64_t kTransferIdTimeoutUs = 2'000'000;

/// What happened to one received frame.
enum class RxStatus : uint8_t {
  kAccepted = 0,          ///< frame taken; its transfer is not complete yet
  kComplete,              ///< frame completed a transfer (the RxTransfer is filled)
  kIncompatibleFrame,     ///< not a DroneCAN frame: 11-bit ID, RTR, error frame, no tail byte, invalid frame
  kFdNotEnabled,          ///< FD frame on a reassembler configured for classic CAN
  kTransportMismatch,     ///< FD and classic frames mixed within one transfer
  kNotForThisNode,        ///< service frame addressed to another node
  kUnknownType,           ///< (kind, data type ID) not registered: signature unknown, not wanted
  kAnonymousMultiFrame,   ///< anonymous frame that is not a single-frame transfer
  kMissedStart,           ///< non-first frame without a transfer in progress (start missed)
  kWrongToggle,           ///< toggle bit differs from the expected one (lost, reordered or repeated frame)
  kUnexpectedTransferId,  ///< transfer ID differs from the one in progress
  kDuplicate,             ///< first frame of the transfer ID just delivered (a repeated transfer)
  kShortFirstFrame,       ///< first frame of a multi-frame transfer with <= 2 data bytes before the tail
  kCrcMismatch,           ///< multi-frame transfer whose CRC does not match
  kTooLong,               ///< transfer longer than its type's maximum payload
  kTableFull,             ///< no free descriptor slot and none timed out
  kCount
};

inline constexpr std::size_t kRxStatusCount = static_cast<std::size_t>(RxStatus::kCount);

[[nodiscard]] const char* to_string(RxStatus s) noexcept;
[[nodiscard]] constexpr bool is_rejection(RxStatus s) noexcept {
  return s != RxStatus::kAccepted && s != RxStatus::kComplete;
}

/// A complete transfer. `payload` points into the reassembler and stays valid until the next accept().
struct RxTransfer {
  CanId can_id;  ///< priority, kind, data type ID, source, destination
  uint8_t transfer_id = 0;
  int64_t timestamp_us = 0;                   ///< receive time of the first frame [µs]
  Transport transport = Transport::kClassic;  ///< FD when the frames were FD frames (then no TAO)
  std::span<const uint8_t> payload;           ///< without CRC; on FD it may end in zero padding
};

struct RxCounters {
  std::array<uint64_t, kRxStatusCount> by_status{};  ///< frames per RxStatus
  uint64_t abandoned = 0;  ///< transfers in progress dropped by a restart (new first frame, timeout)
  uint64_t evicted = 0;    ///< timed-out slots reused for a new descriptor
  [[nodiscard]] uint64_t operator[](RxStatus s) const noexcept {
    return by_status[static_cast<std::size_t>(s)];
  }
};

/// A transfer whose first frames arrived and whose last has not (yet).
struct RxPending {
  CanId can_id;
  uint8_t transfer_id = 0;
  int64_t timestamp_us = 0;  ///< first frame
  std::size_t bytes = 0;     ///< payload bytes assembled so far
};

class Reassembler {
 public:
  struct Config {
    uint8_t local_node_id = 0;                  ///< 1..127; 0 = monitor mode (accept services to anyone)
    Transport transport = Transport::kClassic;  ///< kFd also accepts classic frames
    std::size_t slots = 32;                     ///< descriptor table capacity (>= 1)
    std::size_t max_payload = 400;              ///< bytes per slot; every registered type must fit
  };

  /// Throws std::invalid_argument naming the field if the config is out of range.
  explicit Reassembler(const Config& config);

  /// Registers a data type to receive. max_payload: the type's largest serialized size [bytes] on this
  /// transport. Throws std::invalid_argument if it does not fit the slots or the table of types is full.
  void add_type(TransferKind kind, uint16_t data_type_id, uint64_t signature, std::size_t max_payload);

  /// Feeds one frame received at rx_time_us. Returns kComplete and fills `out` when a transfer completed.
  RxStatus accept(const bus::CanFrame& frame, int64_t rx_time_us, RxTransfer& out) noexcept;

  [[nodiscard]] const RxCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  /// Forgets every transfer in progress and every descriptor's transfer-ID state (registered types
  /// and counters stay), e.g. when every sender starts again; the next first frame of any descriptor
  /// is new. Never allocates.
  void reset() noexcept;
  /// Transfers in progress, e.g. to report incomplete transfers at the end of a log. Allocates.
  [[nodiscard]] std::vector<RxPending> pending() const;
  /// Slots in use (descriptors seen and not evicted).
  [[nodiscard]] std::size_t slots_in_use() const noexcept;

 private:
  struct TypeEntry {
    TransferKind kind;
    uint16_t dtid;
    uint64_t signature;
    std::size_t max_payload;
  };
  struct Slot {
    bool used = false;
    bool initialized = false;
    bool in_progress = false;
    bool toggle = false;
    bool fd = false;
    TransferKind kind = TransferKind::kMessage;
    uint16_t dtid = 0;
    uint8_t source = 0;
    uint8_t destination = 0;
    uint8_t priority = 0;
    uint8_t tid = 0;
    uint16_t crc = 0;
    bool multi = false;
    std::size_t len = 0;
    int64_t transfer_ts_us = 0;
  };

  RxStatus finish(RxStatus s) noexcept;
  const TypeEntry* find_type(TransferKind kind, uint16_t dtid) const noexcept;
  Slot* find_or_claim_slot(const CanId& id, int64_t now_us, bool& table_full) noexcept;

  Config config_;
  std::array<TypeEntry, 32> types_{};
  std::size_t n_types_ = 0;
  std::vector<Slot> slots_;
  std::vector<uint8_t> buffers_;  // slots * (max_payload + 64)
  std::array<uint8_t, 64> anon_buffer_{};
  RxCounters counters_;
};

}  // namespace hil::dronecan
