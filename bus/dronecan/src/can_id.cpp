#include "hil/dronecan/can_id.hpp"

#include <span>

#include "hil/dronecan/crc.hpp"

namespace hil::dronecan {

const char* to_string(TransferKind k) noexcept {
  switch (k) {
    case TransferKind::kMessage: return "message";
    case TransferKind::kRequest: return "request";
    case TransferKind::kResponse: return "response";
  }
  return "unknown";
}

uint32_t compose_can_id(const CanId& id) noexcept {
  const uint32_t prio = static_cast<uint32_t>(id.priority & 0x1FU) << 24;
  const uint32_t src = id.source_node_id & 0x7FU;
  if (id.kind == TransferKind::kMessage) {
    if (src == 0)
      return prio | (static_cast<uint32_t>(id.discriminator & 0x3FFFU) << 10) |
             (static_cast<uint32_t>(id.data_type_id & 0x3U) << 8);
    return prio | (static_cast<uint32_t>(id.data_type_id) << 8) | src;
  }
  const uint32_t req = id.kind == TransferKind::kRequest ? 1U : 0U;
  return prio | (static_cast<uint32_t>(id.data_type_id & 0xFFU) << 16) | (req << 15) |
         (static_cast<uint32_t>(id.destination_node_id & 0x7FU) << 8) | 0x80U | src;
}

CanId parse_can_id(uint32_t id29) noexcept {
  CanId id;
  id.priority = static_cast<uint8_t>((id29 >> 24) & 0x1FU);
  id.source_node_id = static_cast<uint8_t>(id29 & 0x7FU);
  if ((id29 & 0x80U) == 0) {
    id.kind = TransferKind::kMessage;
    if (id.source_node_id == 0) {
      id.data_type_id = static_cast<uint16_t>((id29 >> 8) & 0x3U);
      id.discriminator = static_cast<uint16_t>((id29 >> 10) & 0x3FFFU);
    } else {
      id.data_type_id = static_cast<uint16_t>((id29 >> 8) & 0xFFFFU);
    }
  } else {
    id.kind = (id29 & 0x8000U) ? TransferKind::kRequest : TransferKind::kResponse;
    id.data_type_id = static_cast<uint16_t>((id29 >> 16) & 0xFFU);
    id.destination_node_id = static_cast<uint8_t>((id29 >> 8) & 0x7FU);
  }
  return id;
}

uint16_t anonymous_discriminator(const uint8_t* payload, std::size_t len) noexcept {
  const uint16_t crc = crc16_add(kCrc16Init, std::span<const uint8_t>(payload, len));
  return static_cast<uint16_t>((crc >> 1) & 0x3FFFU);
}

}  // namespace hil::dronecan
