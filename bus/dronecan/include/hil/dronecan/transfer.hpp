// Transfer encoding: a serialized payload -> the CAN frames of one transfer (spec 4.1 "Transfer
// payload decomposition"; CAN FD: spec 4.4).
//
// Classic CAN (8-byte frames): payload <= 7 bytes is a single frame (payload + tail, no CRC). Longer
// payloads are multi-frame: buf = [crc LE] ++ payload, cut into 7-byte chunks, each + tail byte; the
// first frame has SOT, the last EOT, toggle starts at 0 and alternates, every frame carries the same
// transfer ID and CAN ID. Frame count = ceil((N + 2) / 7).
// CAN FD (64-byte frames): the same with 63-byte chunks; a frame's data length is rounded up to a valid
// FD length by zero padding placed before the tail byte, and on multi-frame transfers those padding
// bytes are fed into the transfer CRC after the payload (libcanard's rule). TAO is never used on FD;
// that is the serializer's business (see bits.hpp), not this layer's.
//
// No allocation, no clock: the caller owns the frame buffer and the transfer-ID state.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/bus/can_frame.hpp"
#include "hil/dronecan/can_id.hpp"

namespace hil::dronecan {

/// The transport variant of a bus; decides frame size and whether TAO applies.
enum class Transport : uint8_t { kClassic = 0, kFd = 1 };

[[nodiscard]] constexpr std::size_t frame_capacity(Transport t) noexcept {
  return t == Transport::kFd ? 64 : 8;
}

/// Number of frames a payload of n bytes takes.
[[nodiscard]] constexpr std::size_t frames_for_payload(std::size_t n, Transport t) noexcept {
  const std::size_t per_frame = frame_capacity(t) - 1;
  if (n <= per_frame) return 1;
  return (n + 2 + per_frame - 1) / per_frame;
}

/// Everything but the payload that identifies a transfer on the wire.
struct TransferHeader {
  CanId can_id;
  uint8_t transfer_id = 0;  ///< 0..31
};

enum class EncodeStatus : uint8_t {
  kOk = 0,
  kBufferTooSmall,    ///< `out` has fewer frames than frames_for_payload()
  kAnonymousTooLong,  ///< anonymous transfers must be single-frame
  kBadNodeId,         ///< source or destination outside 0..127, or 0 where not allowed
  kBadDataTypeId,     ///< service DTID > 255
  kBadPriority,       ///< priority > 31
};

[[nodiscard]] const char* to_string(EncodeStatus s) noexcept;

struct EncodeResult {
  EncodeStatus status = EncodeStatus::kOk;
  std::size_t frames = 0;  ///< frames written to out (0 on error)
  [[nodiscard]] bool ok() const noexcept { return status == EncodeStatus::kOk; }
};

/// Cuts `payload` into frames in `out` (extended data frames; FD frames when t == kFd).
/// `signature` is the data type signature (seeds the multi-frame CRC). Frames' timestamp_us = 0.
/// For anonymous messages the discriminator is computed from the payload here.
[[nodiscard]] EncodeResult encode_transfer(const TransferHeader& header, uint64_t signature,
                                           std::span<const uint8_t> payload, Transport t,
                                           std::span<bus::CanFrame> out) noexcept;

/// The transmit-side transfer-ID counter of one transfer descriptor (kind, DTID, source, destination):
/// starts at 0, +1 mod 32 per transfer.
class TransferIdCounter {
 public:
  /// Returns the ID for the next transfer and advances.
  uint8_t next() noexcept {
    const uint8_t t = tid_;
    tid_ = static_cast<uint8_t>((tid_ + 1) & kTransferIdMask);
    return t;
  }
  [[nodiscard]] uint8_t peek() const noexcept { return tid_; }

 private:
  uint8_t tid_ = 0;
};

}  // namespace hil::dronecan
