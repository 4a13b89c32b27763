// The standard DroneCAN types the vehicle bus uses, as typed structs with encode/decode.
//
// Each struct carries its wire identity (kFullName, kDefaultDtid, kSignature, maximum payload sizes per
// transport). encode() clamps every value into its field (spec saturation: integers to their N-bit
// range, finite floats to the float16 range, inf/NaN kept) and returns the payload size, or
// kEncodeFailed if `out` is smaller than kMaxBytesFd. decode() bounds-checks, sign-extends and returns a
// named DecodeStatus; on error the struct content is unspecified. Neither allocates nor throws.
// Transport::kFd disables the tail-array optimisation (TAO), as the spec's CAN FD layer requires.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hil/dronecan/codec_status.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan {

/// uavcan.protocol.NodeStatus (341): every node, 1 Hz. 7 bytes, single frame.
struct NodeStatus {
  static constexpr std::string_view kFullName = "uavcan.protocol.NodeStatus";
  static constexpr uint16_t kDefaultDtid = 341;
  static constexpr uint64_t kSignature = 0x0F0868D0C1A7C6F1ULL;
  static constexpr std::size_t kMaxBytesClassic = 7;
  static constexpr std::size_t kMaxBytesFd = 7;
  static constexpr int64_t kMaxBroadcastingPeriodUs = 1'000'000;
  static constexpr int64_t kOfflineTimeoutUs = 3'000'000;

  enum Health : uint8_t { kHealthOk = 0, kHealthWarning = 1, kHealthError = 2, kHealthCritical = 3 };
  enum Mode : uint8_t {
    kModeOperational = 0,
    kModeInitialization = 1,
    kModeMaintenance = 2,
    kModeSoftwareUpdate = 3,
    kModeOffline = 7
  };

  uint32_t uptime_sec = 0;          ///< [s] since the node started; never overflows in practice
  uint8_t health = kHealthOk;       ///< uint2, saturated to 3
  uint8_t mode = kModeOperational;  ///< uint3, saturated to 7; reserved codes 4..6 are decoded as they are
  uint8_t sub_mode = 0;             ///< uint3; keep 0
  uint16_t vendor_specific_status_code = 0;
  friend bool operator==(const NodeStatus&, const NodeStatus&) = default;
};

/// uavcan.equipment.esc.RawCommand (1030): controller -> ESCs, one per IMU sample.
/// int14[<=20] cmd; TAO on classic CAN (no length prefix): 4 ESCs = 7 bytes = one frame.
struct RawCommand {
  static constexpr std::string_view kFullName = "uavcan.equipment.esc.RawCommand";
  static constexpr uint16_t kDefaultDtid = 1030;
  static constexpr uint64_t kSignature = 0x217F5C87D7EC951DULL;
  static constexpr std::size_t kMaxCmd = 20;
  static constexpr std::size_t kMaxBytesClassic = 35;
  static constexpr std::size_t kMaxBytesFd = 36;
  static constexpr int32_t kCmdMin = -8192;
  static constexpr int32_t kCmdMax = 8191;

  uint8_t count = 0;  ///< number of ESCs commanded, 0..20 (encode clamps to 20)
  /// Normalised setpoint per ESC index, [-8192, 8191] (encode saturates); 0 = stop, positive = forward.
  std::array<int32_t, kMaxCmd> cmd{};
  [[nodiscard]] std::span<const int32_t> values() const noexcept { return {cmd.data(), count}; }
  friend bool operator==(const RawCommand& a, const RawCommand& b) noexcept {
    if (a.count != b.count) return false;
    for (std::size_t i = 0; i < a.count && i < kMaxCmd; ++i)
      if (a.cmd[i] != b.cmd[i]) return false;
    return true;
  }
};

/// uavcan.equipment.esc.Status (1034): each ESC, 20 Hz. 14 bytes, 3 frames.
/// Unknown float fields are NaN (spec); inf is sent as inf (saturation keeps it).
struct EscStatus {
  static constexpr std::string_view kFullName = "uavcan.equipment.esc.Status";
  static constexpr uint16_t kDefaultDtid = 1034;
  static constexpr uint64_t kSignature = 0xA9AF28AEA2FBB254ULL;
  static constexpr std::size_t kMaxBytesClassic = 14;
  static constexpr std::size_t kMaxBytesFd = 14;

  uint32_t error_count = 0;      ///< resets when the motor restarts
  float voltage = 0;             ///< [V], float16
  float current = 0;             ///< [A], float16; negative = regenerative braking
  float temperature = 0;         ///< [K], float16
  int32_t rpm = 0;               ///< [rev/min], int18 (saturated to [-131072, 131071]); negative = reverse
  uint8_t power_rating_pct = 0;  ///< [%] of maximum power, uint7 (0..127)
  uint8_t esc_index = 0;         ///< index into RawCommand::cmd, uint5 (0..31)
  friend bool operator==(const EscStatus&, const EscStatus&) = default;
};

/// uavcan.protocol.SoftwareVersion (nested in GetNodeInfo).
struct SoftwareVersion {
  static constexpr uint8_t kFlagVcsCommit = 1;
  static constexpr uint8_t kFlagImageCrc = 2;
  uint8_t major = 0;
  uint8_t minor = 0;
  uint8_t optional_field_flags = 0;
  uint32_t vcs_commit = 0;
  uint64_t image_crc = 0;
  friend bool operator==(const SoftwareVersion&, const SoftwareVersion&) = default;
};

/// uavcan.protocol.HardwareVersion (nested in GetNodeInfo).
struct HardwareVersion {
  static constexpr std::size_t kMaxCoa = 255;
  uint8_t major = 0;
  uint8_t minor = 0;
  std::array<uint8_t, 16> unique_id{};  ///< all zeros = undefined
  uint8_t coa_len = 0;                  ///< certificate of authenticity length, 0..255
  std::array<uint8_t, kMaxCoa> coa{};
  friend bool operator==(const HardwareVersion& a, const HardwareVersion& b) noexcept {
    if (a.major != b.major || a.minor != b.minor || a.unique_id != b.unique_id || a.coa_len != b.coa_len)
      return false;
    for (std::size_t i = 0; i < a.coa_len; ++i)
      if (a.coa[i] != b.coa[i]) return false;
    return true;
  }
};

/// uavcan.protocol.GetNodeInfo (service 1) request: empty (a frame with only the tail byte).
struct GetNodeInfoRequest {
  static constexpr std::string_view kFullName = "uavcan.protocol.GetNodeInfo";
  static constexpr uint16_t kDefaultDtid = 1;
  static constexpr uint64_t kSignature = 0xEE468A8121C46A9EULL;
  static constexpr std::size_t kMaxBytesClassic = 0;
  static constexpr std::size_t kMaxBytesFd = 0;
  friend bool operator==(const GetNodeInfoRequest&, const GetNodeInfoRequest&) = default;
};

/// uavcan.protocol.GetNodeInfo (service 1) response. 41..376 bytes (classic), up to 54 frames.
struct GetNodeInfoResponse {
  static constexpr std::string_view kFullName = "uavcan.protocol.GetNodeInfo";
  static constexpr uint16_t kDefaultDtid = 1;
  static constexpr uint64_t kSignature = 0xEE468A8121C46A9EULL;
  static constexpr std::size_t kMaxName = 80;
  static constexpr std::size_t kMaxBytesClassic = 376;
  static constexpr std::size_t kMaxBytesFd = 377;

  NodeStatus status;
  SoftwareVersion software_version;
  HardwareVersion hardware_version;
  uint8_t name_len = 0;  ///< 0..80 (the spec forbids an empty name; decode accepts it, encode sends it)
  std::array<char, kMaxName> name{};  ///< ASCII a-z 0-9 . - _ , reversed domain, e.g. "org.hil.controller"
  [[nodiscard]] std::string_view name_view() const noexcept { return {name.data(), name_len}; }
  /// Copies s (cut at 80 characters) into name.
  void set_name(std::string_view s) noexcept;
  friend bool operator==(const GetNodeInfoResponse& a, const GetNodeInfoResponse& b) noexcept {
    return a.status == b.status && a.software_version == b.software_version &&
           a.hardware_version == b.hardware_version && a.name_view() == b.name_view();
  }
};

[[nodiscard]] std::size_t encode(const NodeStatus& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const RawCommand& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const EscStatus& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const GetNodeInfoRequest& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const GetNodeInfoResponse& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;

[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, NodeStatus& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, RawCommand& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, EscStatus& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, GetNodeInfoRequest& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, GetNodeInfoResponse& m,
                                  Transport t = Transport::kClassic) noexcept;

}  // namespace hil::dronecan
