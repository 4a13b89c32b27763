// A small DroneCAN node runtime shared by hil-controller, hil-plant (which plays many nodes) and the
// harness. Nothing here reads a clock, allocates per frame, throws after construction or logs: time
// comes in as an argument [µs], frames go into caller-provided buffers.
//
//   using namespace hil::dronecan;
//   DataTypeIds ids;                                   // or loaded from parameters
//   Publisher<ImuSample> imu_pub(30, dtid_of<ImuSample>(ids), kPriorityHigh, Transport::kClassic);
//   std::array<bus::CanFrame, Publisher<ImuSample>::kMaxFrames> frames;
//   EncodeResult r = imu_pub.publish(sample, frames);  // r.frames frames to send, in order
//
//   Receiver rx({.local_node_id = 10, .transport = Transport::kClassic, .ids = ids});
//   const Receiver::Event& ev = rx.on_frame(frame, frame.timestamp_us);
//   if (const auto* s = std::get_if<ImuSample>(&ev.message)) control_update(*s,
//   ev.transfer.can_id.source_node_id);
//
// A Publisher is one transfer descriptor (message type, source node) and owns its transfer-ID counter.
// Publishers for many nodes in one process (the plant) are simply many Publisher objects; such a
// process receives with one Receiver in monitor mode (local_node_id 0, which accepts service requests
// to every node) and answers GetNodeInfo with one GetNodeInfoServer per node it plays (each answers
// only requests addressed to its own node ID).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/bus/can_frame.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/reassembler.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan {

/// Publishes one message type from one node: typed message -> frames, with its own transfer-ID state.
template <class T>
class Publisher {
 public:
  /// Frames one transfer can take at most (classic CAN is the worst case).
  static constexpr std::size_t kMaxFrames = frames_for_payload(T::kMaxBytesClassic, Transport::kClassic);

  /// Throws std::invalid_argument if node_id is outside 1..127 or priority above 31.
  Publisher(uint8_t node_id, uint16_t data_type_id, uint8_t priority, Transport transport);

  /// Encodes `msg` into out[0..frames). Consumes a transfer ID only on success.
  EncodeResult publish(const T& msg, std::span<bus::CanFrame> out) noexcept {
    std::array<uint8_t, T::kMaxBytesFd> payload{};
    const std::size_t n = encode(msg, payload, transport_);
    if (n == kEncodeFailed) return {EncodeStatus::kBufferTooSmall, 0};
    const TransferHeader h{id_, tid_.peek()};
    const EncodeResult r =
        encode_transfer(h, T::kSignature, std::span<const uint8_t>(payload.data(), n), transport_, out);
    if (r.ok()) (void)tid_.next();
    return r;
  }

  [[nodiscard]] uint8_t next_transfer_id() const noexcept { return tid_.peek(); }
  [[nodiscard]] const CanId& can_id() const noexcept { return id_; }

 private:
  CanId id_;
  Transport transport_;
  TransferIdCounter tid_;
};

/// Receives every catalog type: frames -> reassembly -> typed messages, with counters per reason.
class Receiver {
 public:
  struct Config {
    uint8_t local_node_id = 0;  ///< this node (services addressed to others are rejected); 0 = monitor
    Transport transport = Transport::kClassic;
    DataTypeIds ids{};
    std::size_t slots = 32;  ///< descriptor table capacity
  };

  /// The outcome of one frame. message holds a value only when rx == kComplete and decode == kOk.
  struct Event {
    RxStatus rx = RxStatus::kAccepted;
    DecodeStatus decode = DecodeStatus::kOk;
    RxTransfer transfer;  ///< valid when rx == kComplete (payload until the next on_frame)
    Message message;
    [[nodiscard]] bool has_message() const noexcept { return message.index() != 0; }
  };

  /// Throws std::invalid_argument on a bad config (names the field).
  explicit Receiver(const Config& config);

  /// Feeds one frame received at rx_time_us. The returned event lives until the next call.
  const Event& on_frame(const bus::CanFrame& frame, int64_t rx_time_us) noexcept;

  /// Reassembler::reset(): every sender's transfers start afresh (counters stay).
  void reset() noexcept { reassembler_.reset(); }
  [[nodiscard]] const RxCounters& rx_counters() const noexcept { return reassembler_.counters(); }
  /// Completed transfers per DecodeStatus (kOk = delivered messages).
  [[nodiscard]] const std::array<uint64_t, kDecodeStatusCount>& decode_counters() const noexcept {
    return decode_counters_;
  }
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  [[nodiscard]] const Reassembler& reassembler() const noexcept { return reassembler_; }

 private:
  Config config_;
  Reassembler reassembler_;
  Event event_;
  std::array<uint64_t, kDecodeStatusCount> decode_counters_{};
};

/// NodeStatus at a fixed period (default 1 Hz, the spec's maximum period). The owner edits `status`
/// (health, mode, vendor code); uptime_sec is filled in from start_time_us.
class NodeStatusPublisher {
 public:
  NodeStatusPublisher(uint8_t node_id, Transport transport, int64_t start_time_us,
                      int64_t period_us = NodeStatus::kMaxBroadcastingPeriodUs,
                      uint8_t priority = kPriorityLow);

  /// If a NodeStatus is due at now_us (the first one at start_time_us), writes it into out and returns
  /// the frame count (1); otherwise 0. A late call sends one status, not a burst.
  std::size_t poll(int64_t now_us, std::span<bus::CanFrame> out) noexcept;

  NodeStatus status;

 private:
  Publisher<NodeStatus> pub_;
  int64_t start_us_;
  int64_t period_us_;
  int64_t next_due_us_;
};

/// Answers uavcan.protocol.GetNodeInfo requests so standard bus monitors list the node.
class GetNodeInfoServer {
 public:
  static constexpr std::size_t kMaxFrames =
      frames_for_payload(GetNodeInfoResponse::kMaxBytesClassic, Transport::kClassic);

  /// `info.status` is replaced by the current status at each answer. Throws on a bad node ID.
  GetNodeInfoServer(uint8_t node_id, Transport transport, const GetNodeInfoResponse& info);

  /// If `ev` is a complete GetNodeInfo request addressed to this node, writes the response (same
  /// transfer ID and priority, to the requester) and returns its frames; otherwise frames == 0, kOk.
  EncodeResult respond(const Receiver::Event& ev, const NodeStatus& current,
                       std::span<bus::CanFrame> out) noexcept;

 private:
  uint8_t node_id_;
  Transport transport_;
  GetNodeInfoResponse info_;
};

/// Sends GetNodeInfo requests; one transfer-ID counter per server node.
class GetNodeInfoClient {
 public:
  GetNodeInfoClient(uint8_t node_id, Transport transport, uint8_t priority = kPriorityLowest);
  /// One frame (the empty request) to `server` (1..127).
  EncodeResult request(uint8_t server, std::span<bus::CanFrame> out) noexcept;

 private:
  uint8_t node_id_;
  Transport transport_;
  uint8_t priority_;
  std::array<TransferIdCounter, 128> tids_{};
};

/// Frames a service transfer of type T takes at most (classic CAN is the worst case).
template <class T>
inline constexpr std::size_t kServiceMaxFrames = frames_for_payload(T::kMaxBytesClassic, Transport::kClassic);

/// Encodes one service transfer (a request or a response) of type T into out[0..frames).
template <class T>
EncodeResult encode_service(const T& msg, TransferKind kind, uint16_t dtid, uint8_t source,
                            uint8_t destination, uint8_t transfer_id, uint8_t priority, Transport t,
                            std::span<bus::CanFrame> out) noexcept {
  std::array<uint8_t, T::kMaxBytesFd> payload{};
  const std::size_t n = encode(msg, payload, t);
  if (n == kEncodeFailed) return {EncodeStatus::kBufferTooSmall, 0};
  TransferHeader h;
  h.can_id.priority = priority;
  h.can_id.kind = kind;
  h.can_id.data_type_id = dtid;
  h.can_id.source_node_id = source;
  h.can_id.destination_node_id = destination;
  h.transfer_id = transfer_id;
  return encode_transfer(h, T::kSignature, std::span<const uint8_t>(payload.data(), n), t, out);
}

/// The response `resp` to the complete request `rq` received by node `self`: same data type ID,
/// transfer ID and priority, sent back to the requester (the spec's rule).
template <class T>
EncodeResult respond_to(const RxTransfer& rq, uint8_t self, const T& resp, Transport t,
                        std::span<bus::CanFrame> out) noexcept {
  return encode_service(resp, TransferKind::kResponse, rq.can_id.data_type_id, self, rq.can_id.source_node_id,
                        rq.transfer_id, rq.can_id.priority, t, out);
}

/// Sends service requests of any type: one transfer-ID counter per (service DTID, server node).
class ServiceClient {
 public:
  ServiceClient(uint8_t node_id, Transport transport, uint8_t priority = kPriorityLowest);
  /// The request `rq` of service `dtid` to `server` (1..127); its transfer ID is last_transfer_id().
  template <class T>
  EncodeResult request(uint8_t server, uint16_t dtid, const T& rq, std::span<bus::CanFrame> out) noexcept {
    if (server < 1 || server > kMaxNodeId) return {EncodeStatus::kBadNodeId, 0};
    if (dtid > kMaxServiceDtid) return {EncodeStatus::kBadDataTypeId, 0};
    TransferIdCounter& c = tids_[dtid][server];
    const EncodeResult r = encode_service(rq, TransferKind::kRequest, dtid, node_id_, server, c.peek(),
                                          priority_, transport_, out);
    if (r.ok()) last_tid_ = c.next();
    return r;
  }
  /// The transfer ID of the last request sent (its response carries the same).
  [[nodiscard]] uint8_t last_transfer_id() const noexcept { return last_tid_; }
  [[nodiscard]] uint8_t node_id() const noexcept { return node_id_; }

 private:
  uint8_t node_id_;
  Transport transport_;
  uint8_t priority_;
  uint8_t last_tid_ = 0;
  std::array<std::array<TransferIdCounter, 128>, 256> tids_{};
};

// ---- implementation of the template ------------------------------------------------------------

void check_publisher_args(uint8_t node_id, uint8_t priority);  // throws std::invalid_argument

template <class T>
Publisher<T>::Publisher(uint8_t node_id, uint16_t data_type_id, uint8_t priority, Transport transport)
    : transport_(transport) {
  check_publisher_args(node_id, priority);
  id_.priority = priority;
  id_.kind = TransferKind::kMessage;
  id_.data_type_id = data_type_id;
  id_.source_node_id = node_id;
}

}  // namespace hil::dronecan
