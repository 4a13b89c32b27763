// DroneCAN (UAVCAN v0) 29-bit CAN identifier and tail byte (spec 4.1 "CAN ID structure", "Payload
// decomposition").
//
//   message:    prio[28:24] dtid[23:8]                 0[7] src[6:0]        (src 1..127)
//   anonymous:  prio[28:24] disc[23:10] dtid&3[9:8]    0[7] 0[6:0]          (single frame only)
//   service:    prio[28:24] dtid[23:16] req[15] dst[14:8] 1[7] src[6:0]
//   tail byte:  SOT[7] EOT[6] toggle[5] transfer_id[4:0]; always the last data byte of a frame.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::dronecan {

enum class TransferKind : uint8_t {
  kMessage = 0,   ///< broadcast (source 0 = anonymous)
  kRequest = 1,   ///< service request, unicast
  kResponse = 2,  ///< service response, unicast
};

[[nodiscard]] const char* to_string(TransferKind k) noexcept;

inline constexpr uint8_t kPriorityHighest = 0;
inline constexpr uint8_t kPriorityHigh = 8;
inline constexpr uint8_t kPriorityMedium = 16;
inline constexpr uint8_t kPriorityLow = 24;
inline constexpr uint8_t kPriorityLowest = 31;
inline constexpr uint8_t kMaxNodeId = 127;
inline constexpr uint8_t kTransferIdMask = 31;
inline constexpr uint16_t kMaxServiceDtid = 255;

/// The fields of a DroneCAN CAN ID.
struct CanId {
  uint8_t priority = kPriorityLowest;  ///< 0 (highest) .. 31 (lowest)
  TransferKind kind = TransferKind::kMessage;
  uint16_t data_type_id = 0;   ///< message 0..65535 (anonymous: only the low 2 bits are sent); service 0..255
  uint8_t source_node_id = 0;  ///< 1..127; 0 = anonymous message
  uint8_t destination_node_id = 0;  ///< services only, 1..127; 0 for messages
  uint16_t discriminator = 0;       ///< anonymous messages only, 14 bits

  [[nodiscard]] bool anonymous() const noexcept {
    return kind == TransferKind::kMessage && source_node_id == 0;
  }
  [[nodiscard]] bool service() const noexcept { return kind != TransferKind::kMessage; }
  friend bool operator==(const CanId&, const CanId&) = default;
};

/// Composes the 29-bit identifier (no flag bits). Out-of-range fields are masked to their width;
/// callers validate them first (Publisher does at construction).
[[nodiscard]] uint32_t compose_can_id(const CanId& id) noexcept;

/// Splits a 29-bit identifier. Anonymous messages: data_type_id = the 2 bits carried, discriminator set.
[[nodiscard]] CanId parse_can_id(uint32_t id29) noexcept;

/// The anonymous-frame discriminator rule of libcanard: 14 bits of the plain CRC-16 (seed 0xFFFF, no
/// signature) of the payload, (crc >> 1) & 0x3FFF.
[[nodiscard]] uint16_t anonymous_discriminator(const uint8_t* payload, std::size_t len) noexcept;

struct TailByte {
  bool start_of_transfer = false;
  bool end_of_transfer = false;
  bool toggle = false;
  uint8_t transfer_id = 0;  ///< 0..31
};

[[nodiscard]] constexpr uint8_t make_tail_byte(bool sot, bool eot, bool toggle, uint8_t tid) noexcept {
  return static_cast<uint8_t>((sot ? 0x80U : 0U) | (eot ? 0x40U : 0U) | (toggle ? 0x20U : 0U) |
                              (tid & kTransferIdMask));
}
[[nodiscard]] constexpr TailByte parse_tail_byte(uint8_t b) noexcept {
  return TailByte{(b & 0x80U) != 0, (b & 0x40U) != 0, (b & 0x20U) != 0,
                  static_cast<uint8_t>(b & kTransferIdMask)};
}

/// Transfer-ID forward distance (spec 4.1 "Transfer ID comparison"): increments from a to reach b, 0..31.
[[nodiscard]] constexpr uint8_t tid_forward_distance(uint8_t a, uint8_t b) noexcept {
  return static_cast<uint8_t>((b - a) & kTransferIdMask);
}

}  // namespace hil::dronecan
