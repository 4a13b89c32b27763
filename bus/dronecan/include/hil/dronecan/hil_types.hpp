// The project's own DroneCAN types (namespace `hil`, DSDL in bus/dsdl/hil/...), as typed structs.
//
// Same contract as standard_types.hpp: encode() saturates every field and returns the payload size
// (kEncodeFailed if `out` is smaller than kMaxBytesFd); decode() is bounds-checked and names its error.
// The DTIDs are defaults; every node takes them from DataTypeIds (catalog.hpp) so they can be changed
// at run time, as the spec requires of vendor types. kSignature is computed from the .uavcan file by
// the spec's rule; a test recomputes it from the file, so the two cannot drift apart.
//
// Conventions: world frame NED, body frame FRD, Hamilton quaternions stored (w, x, y, z), SI units,
// time as int64 microseconds (sent as saturated uint56: negative times go out as 0).
// float16 fields: finite values beyond ±65504 are sent as ±65504, ±inf and NaN are sent as they are.
// float32 fields carry the float's bits unchanged (inf and NaN included).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hil/dronecan/codec_status.hpp"
#include "hil/dronecan/failsafe_codes.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan {

inline constexpr uint64_t kMaxTimestampUs = (uint64_t{1} << 56) - 1;

/// hil.sensors.ImuSample (20600): IMU node -> controller at 500 Hz. 19 bytes, 3 frames.
/// The controller's only clock: one control update per sample, at timestamp_us.
struct ImuSample {
  static constexpr std::string_view kFullName = "hil.sensors.ImuSample";
  static constexpr uint16_t kDefaultDtid = 20600;
  static constexpr uint64_t kSignature = 0x972373BD382CB7B5ULL;
  static constexpr std::size_t kMaxBytesClassic = 19;
  static constexpr std::size_t kMaxBytesFd = 19;

  int64_t timestamp_us = 0;  ///< sample time [µs], plant time base; uint56 on the wire (clamped to 0..2^56-1)
  std::array<float, 3>
      angular_velocity_B{};  ///< ω of the body in body FRD [rad/s], float16; NaN = axis failed
  std::array<float, 3> specific_force_B{};  ///< a - g in body FRD [m/s²], float16 (level, at rest: 0, 0, -g)
  friend bool operator==(const ImuSample&, const ImuSample&) = default;
};

/// hil.sensors.MocapPose (20601): mocap bridge -> controller at 100 Hz. 25 bytes, 4 frames.
struct MocapPose {
  static constexpr std::string_view kFullName = "hil.sensors.MocapPose";
  static constexpr uint16_t kDefaultDtid = 20601;
  static constexpr uint64_t kSignature = 0x355895C1DB727EAAULL;
  static constexpr std::size_t kMaxBytesClassic = 25;
  static constexpr std::size_t kMaxBytesFd = 25;
  /// Scale of the "smallest three" components: c * 16383 * sqrt(2) into int15.
  static constexpr double kQuatScale = 16383.0 * 1.41421356237309504880;
  static constexpr int32_t kQuatInvalid = -16384;

  int64_t timestamp_us = 0;       ///< capture time [µs], plant time base (not the send time)
  std::array<float, 3> p_WB_W{};  ///< body origin in world NED [m], float32; NaN = lost
  /// q_WB (body -> world) Hamilton (w, x, y, z), unit norm. Sent as "smallest three" (resolution
  /// 4.3e-5 per component); encode normalises it; a zero-norm or non-finite quaternion is sent as the
  /// invalid marker and decodes as all-NaN. Decoded: unit norm, largest component positive.
  std::array<float, 4> q_WB{1, 0, 0, 0};
  friend bool operator==(const MocapPose&, const MocapPose&) = default;
};

/// hil.sensors.Wrench (20602): F/T sensor -> instrument bus. 19 bytes, 3 frames.
struct Wrench {
  static constexpr std::string_view kFullName = "hil.sensors.Wrench";
  static constexpr uint16_t kDefaultDtid = 20602;
  static constexpr uint64_t kSignature = 0xC3738C3D347384F6ULL;
  static constexpr std::size_t kMaxBytesClassic = 19;
  static constexpr std::size_t kMaxBytesFd = 19;

  int64_t timestamp_us = 0;         ///< measurement time [µs], plant time base
  std::array<float, 3> force_S{};   ///< force on the sensor, sensor frame [N], float16; NaN = channel failed
  std::array<float, 3> torque_S{};  ///< torque about the sensor origin, sensor frame [N·m], float16
  friend bool operator==(const Wrench&, const Wrench&) = default;
};

/// Flight modes of hil.interaction.Command / State (uint3; codes 4..7 are rejected on decode).
enum class InteractionMode : uint8_t {
  kIdle = 0,         ///< motors stopped
  kHold = 1,         ///< hold position at the reference, yaw at yaw
  kInteraction = 2,  ///< virtual mass impedance control driven by f_v (paper eq. 18, 20)
  kLand = 3,         ///< descend and disarm
};
[[nodiscard]] const char* to_string(InteractionMode m) noexcept;

/// hil.interaction.Command (20603): ground station -> controller, 10 Hz. 24 bytes, 4 frames.
struct InteractionCommand {
  static constexpr std::string_view kFullName = "hil.interaction.Command";
  static constexpr uint16_t kDefaultDtid = 20603;
  static constexpr uint64_t kSignature = 0x190D05812895A74CULL;
  static constexpr std::size_t kMaxBytesClassic = 24;
  static constexpr std::size_t kMaxBytesFd = 24;

  enum class Action : uint8_t { kNone = 0, kArm = 1, kDisarm = 2 };  ///< uint2; 3 is rejected on decode

  uint8_t sequence = 0;  ///< +1 (mod 256) per new command content; repeats keep it
  Action action = Action::kNone;
  InteractionMode mode = InteractionMode::kIdle;
  std::array<float, 3>
      f_v_W{};  ///< operator force on the virtual mass, world NED [N], float16; NaN = treat as 0
  std::array<float, 3> p_ref_W{};  ///< reference position p_r, world NED [m], float32
  float yaw_ref = 0;               ///< yaw reference about world z (down) [rad], float16, in [-pi, pi]
  float contact_force_limit = 0;   ///< bound on |f_ext| [N], float16; 0 = no bound
  friend bool operator==(const InteractionCommand&, const InteractionCommand&) = default;
};

/// hil.interaction.State (20604): controller -> bus, 50 Hz. 33 bytes, 5 frames.
struct InteractionState {
  static constexpr std::string_view kFullName = "hil.interaction.State";
  static constexpr uint16_t kDefaultDtid = 20604;
  static constexpr uint64_t kSignature = 0xBD797EE7AEDDE5C2ULL;
  static constexpr std::size_t kMaxBytesClassic = 33;
  static constexpr std::size_t kMaxBytesFd = 33;

  /// uint2 and uint6 on the wire: the one table of failsafe_codes.hpp. Reason codes the table does
  /// not hold are decoded as they are (forward compatible).
  using FailsafeAction = dronecan::FailsafeAction;
  using FailsafeReason = dronecan::FailsafeReason;

  int64_t timestamp_us = 0;  ///< time of the IMU sample that produced this state [µs]
  InteractionMode mode = InteractionMode::kIdle;
  bool armed = false;
  FailsafeAction failsafe_action = FailsafeAction::kNone;
  FailsafeReason failsafe_reason = FailsafeReason::kNone;
  std::array<float, 3> p_v_W{};    ///< virtual mass position, world NED [m], float32
  std::array<float, 3> v_v_W{};    ///< virtual mass velocity, world NED [m/s], float16
  std::array<float, 3> f_ext_W{};  ///< estimated external force (paper eq. 19), world NED [N], float16
  friend bool operator==(const InteractionState&, const InteractionState&) = default;
};

/// hil.control.Session (service 230, vendor; bus/dsdl/hil/control/230.Session.uavcan): start a
/// session of a running hil-controller (reset everything but the parameters) or query it. Every
/// request is answered, and the answer is followed by the controller's NodeStatus.
struct SessionRequest {
  static constexpr std::string_view kFullName = "hil.control.Session";
  static constexpr uint16_t kDefaultDtid = 230;
  static constexpr uint64_t kSignature = 0x502DAC37E8AF1B5BULL;
  static constexpr std::size_t kMaxBytesClassic = 1;
  static constexpr std::size_t kMaxBytesFd = 1;
  static constexpr uint8_t kOpcodeQuery = 0;
  static constexpr uint8_t kOpcodeStart = 1;

  uint8_t opcode = kOpcodeQuery;
  friend bool operator==(const SessionRequest&, const SessionRequest&) = default;
};

struct SessionResponse {
  static constexpr std::string_view kFullName = "hil.control.Session";
  static constexpr uint16_t kDefaultDtid = 230;
  static constexpr uint64_t kSignature = SessionRequest::kSignature;
  static constexpr std::size_t kMaxBytesClassic = 18;
  static constexpr std::size_t kMaxBytesFd = 18;
  static constexpr uint8_t kStatusOk = 0;
  static constexpr uint8_t kStatusArmed = 1;
  static constexpr uint8_t kStatusBadOpcode = 2;

  uint8_t status = kStatusOk;
  bool armed = false;               ///< after the request was executed
  uint32_t session = 0;             ///< sessions started since the process started
  uint32_t cycles = 0;              ///< control cycles of the current session
  uint64_t params_fingerprint = 0;  ///< control::params_fingerprint() of the controller's build
  friend bool operator==(const SessionResponse&, const SessionResponse&) = default;
};

[[nodiscard]] const char* to_string(InteractionCommand::Action a) noexcept;
[[nodiscard]] const char* to_string(InteractionState::FailsafeAction a) noexcept;
[[nodiscard]] const char* to_string(InteractionState::FailsafeReason r) noexcept;

[[nodiscard]] std::size_t encode(const ImuSample& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const MocapPose& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const Wrench& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const InteractionCommand& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const InteractionState& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const SessionRequest& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const SessionResponse& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;

[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, ImuSample& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, MocapPose& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, Wrench& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, InteractionCommand& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, InteractionState& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, SessionRequest& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, SessionResponse& m,
                                  Transport t = Transport::kClassic) noexcept;

}  // namespace hil::dronecan
