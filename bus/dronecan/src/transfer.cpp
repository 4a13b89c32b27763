#include "hil/dronecan/transfer.hpp"

#include <algorithm>

#include "hil/dronecan/crc.hpp"

namespace hil::dronecan {

const char* to_string(EncodeStatus s) noexcept {
  switch (s) {
    case EncodeStatus::kOk: return "ok";
    case EncodeStatus::kBufferTooSmall: return "frame buffer too small";
    case EncodeStatus::kAnonymousTooLong: return "anonymous transfer longer than one frame";
    case EncodeStatus::kBadNodeId: return "node ID out of range";
    case EncodeStatus::kBadDataTypeId: return "service data type ID above 255";
    case EncodeStatus::kBadPriority: return "priority above 31";
  }
  return "unknown";
}

namespace {

// Writes one frame: `chunk` bytes, zero padding up to a valid length (FD), tail byte.
// Returns the number of padding bytes.
std::size_t fill_frame(bus::CanFrame& f, uint32_t id, const uint8_t* chunk, std::size_t n, uint8_t tail,
                       Transport t) noexcept {
  f = bus::CanFrame{};
  f.id = id;
  f.flags = bus::CanFrame::kExtended | (t == Transport::kFd ? bus::CanFrame::kFd : 0);
  std::copy_n(chunk, n, f.data.begin());
  std::size_t len = n + 1;
  if (t == Transport::kFd) len = bus::fd_round_up_len(len);
  const std::size_t pad = len - (n + 1);  // data[] is zero-initialised, so the padding is zeros
  f.data[len - 1] = tail;
  f.len = static_cast<uint8_t>(len);
  return pad;
}

}  // namespace

EncodeResult encode_transfer(const TransferHeader& header, uint64_t signature,
                             std::span<const uint8_t> payload, Transport t,
                             std::span<bus::CanFrame> out) noexcept {
  const CanId& cid = header.can_id;
  if (cid.priority > kPriorityLowest) return {EncodeStatus::kBadPriority, 0};
  if (cid.source_node_id > kMaxNodeId) return {EncodeStatus::kBadNodeId, 0};
  if (cid.service()) {
    if (cid.source_node_id == 0 || cid.destination_node_id == 0 || cid.destination_node_id > kMaxNodeId)
      return {EncodeStatus::kBadNodeId, 0};
    if (cid.data_type_id > kMaxServiceDtid) return {EncodeStatus::kBadDataTypeId, 0};
  }
  const std::size_t per_frame = frame_capacity(t) - 1;
  const std::size_t n_frames = frames_for_payload(payload.size(), t);
  if (cid.anonymous() && n_frames > 1) return {EncodeStatus::kAnonymousTooLong, 0};
  if (out.size() < n_frames) return {EncodeStatus::kBufferTooSmall, 0};

  CanId id_fields = cid;
  if (cid.anonymous()) id_fields.discriminator = anonymous_discriminator(payload.data(), payload.size());
  const uint32_t id = compose_can_id(id_fields);
  const uint8_t tid = header.transfer_id & kTransferIdMask;

  if (n_frames == 1) {
    fill_frame(out[0], id, payload.data(), payload.size(), make_tail_byte(true, true, false, tid), t);
    return {EncodeStatus::kOk, 1};
  }

  // Multi-frame. The CRC covers signature (LE), payload and, on FD, the padding of the last frame.
  uint16_t crc = crc16_add(signature_crc_seed(signature), payload);
  if (t == Transport::kFd) {
    const std::size_t last_chunk = (payload.size() + 2) - (n_frames - 1) * per_frame;
    const std::size_t pad = bus::fd_round_up_len(last_chunk + 1) - (last_chunk + 1);
    for (std::size_t i = 0; i < pad; ++i) crc = crc16_add_byte(crc, 0);
  }

  std::size_t pos = 0;  // index into the virtual buffer [crc_lo, crc_hi, payload...]
  const std::size_t total = payload.size() + 2;
  uint8_t chunk[64];
  for (std::size_t k = 0; k < n_frames; ++k) {
    const std::size_t n = std::min(per_frame, total - pos);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t v = pos + i;
      chunk[i] = v == 0   ? static_cast<uint8_t>(crc & 0xFF)
                 : v == 1 ? static_cast<uint8_t>(crc >> 8)
                          : payload[v - 2];
    }
    pos += n;
    const uint8_t tail = make_tail_byte(k == 0, k + 1 == n_frames, (k & 1U) != 0, tid);
    fill_frame(out[k], id, chunk, n, tail, t);
  }
  return {EncodeStatus::kOk, n_frames};
}

}  // namespace hil::dronecan
