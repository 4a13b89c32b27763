#include "hil/dronecan/hil_types.hpp"

#include <cmath>
#include <limits>

#include "codec_util.hpp"

namespace hil::dronecan {

using namespace detail;

const char* to_string(InteractionMode m) noexcept {
  switch (m) {
    case InteractionMode::kIdle: return "idle";
    case InteractionMode::kHold: return "hold";
    case InteractionMode::kInteraction: return "interaction";
    case InteractionMode::kLand: return "land";
  }
  return "invalid";
}

const char* to_string(InteractionCommand::Action a) noexcept {
  switch (a) {
    case InteractionCommand::Action::kNone: return "none";
    case InteractionCommand::Action::kArm: return "arm";
    case InteractionCommand::Action::kDisarm: return "disarm";
  }
  return "invalid";
}

const char* to_string(InteractionState::FailsafeAction a) noexcept {
  // The table's names are literals: data() is NUL-terminated.
  const FailsafeActionInfo* i = failsafe_action_info(static_cast<unsigned>(a));
  return i ? i->name.data() : "invalid";
}

const char* to_string(InteractionState::FailsafeReason r) noexcept {
  if (r == InteractionState::FailsafeReason::kNone) return "none";
  const FailsafeReasonInfo* i = failsafe_reason_info(static_cast<unsigned>(r));
  return i ? i->name.data() : "reserved";
}

// --- ImuSample ---------------------------------------------------------------------------------

std::size_t encode(const ImuSample& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < ImuSample::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_timestamp(w, m.timestamp_us);
  write_f16s(w, m.angular_velocity_B);
  write_f16s(w, m.specific_force_B);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, ImuSample& m, Transport t) noexcept {
  BitReader r(in);
  m.timestamp_us = read_timestamp(r);
  read_f16s(r, m.angular_velocity_B);
  read_f16s(r, m.specific_force_B);
  return finish_decode(r, t);
}

// --- MocapPose ---------------------------------------------------------------------------------

std::size_t encode(const MocapPose& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < MocapPose::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_timestamp(w, m.timestamp_us);
  write_f32s(w, m.p_WB_W);
  double q[4];
  double n2 = 0;
  for (int i = 0; i < 4; ++i) {
    q[i] = m.q_WB[static_cast<std::size_t>(i)];
    n2 += q[i] * q[i];
  }
  if (!std::isfinite(n2) || n2 < 1e-12) {
    w.write(0, 2);
    for (int i = 0; i < 3; ++i) w.write_int(MocapPose::kQuatInvalid, 15);
  } else {
    const double inv = 1.0 / std::sqrt(n2);
    int largest = 0;
    for (int i = 1; i < 4; ++i)
      if (std::fabs(q[i]) > std::fabs(q[largest])) largest = i;
    const double sign = q[largest] < 0 ? -1.0 : 1.0;  // q and -q are the same rotation
    w.write(static_cast<uint64_t>(largest), 2);
    for (int i = 0; i < 4; ++i) {
      if (i == largest) continue;
      const double c = sign * q[i] * inv;
      const long v = std::lround(c * MocapPose::kQuatScale);
      w.write_int(std::clamp<long>(v, -16383, 16383), 15);
    }
  }
  w.write_void(1);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, MocapPose& m, Transport t) noexcept {
  BitReader r(in);
  m.timestamp_us = read_timestamp(r);
  read_f32s(r, m.p_WB_W);
  const int largest = static_cast<int>(r.read(2));
  int32_t v[3];
  for (int32_t& x : v) x = static_cast<int32_t>(r.read_int(15));
  r.skip(1);
  const DecodeStatus st = finish_decode(r, t);
  if (st != DecodeStatus::kOk) return st;
  const int invalid = (v[0] == MocapPose::kQuatInvalid) + (v[1] == MocapPose::kQuatInvalid) +
                      (v[2] == MocapPose::kQuatInvalid);
  if (invalid == 3) {
    m.q_WB.fill(std::numeric_limits<float>::quiet_NaN());
    return DecodeStatus::kOk;
  }
  if (invalid != 0) return DecodeStatus::kInvalidValue;
  double c[3];
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    c[i] = v[i] / MocapPose::kQuatScale;
    s += c[i] * c[i];
  }
  if (s > 1.0) return DecodeStatus::kInvalidValue;  // no unit quaternion has such smallest three
  double q[4];
  for (int i = 0, k = 0; i < 4; ++i) q[i] = i == largest ? std::sqrt(1.0 - s) : c[k++];
  for (int i = 0; i < 4; ++i) m.q_WB[static_cast<std::size_t>(i)] = static_cast<float>(q[i]);
  return DecodeStatus::kOk;
}

// --- Wrench ------------------------------------------------------------------------------------

std::size_t encode(const Wrench& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < Wrench::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_timestamp(w, m.timestamp_us);
  write_f16s(w, m.force_S);
  write_f16s(w, m.torque_S);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, Wrench& m, Transport t) noexcept {
  BitReader r(in);
  m.timestamp_us = read_timestamp(r);
  read_f16s(r, m.force_S);
  read_f16s(r, m.torque_S);
  return finish_decode(r, t);
}

// --- InteractionCommand ------------------------------------------------------------------------

std::size_t encode(const InteractionCommand& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < InteractionCommand::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.sequence, 8);
  w.write_uint(static_cast<uint8_t>(m.action), 2);
  w.write_uint(static_cast<uint8_t>(m.mode), 3);
  w.write_void(3);
  write_f16s(w, m.f_v_W);
  write_f32s(w, m.p_ref_W);
  w.write_f16(m.yaw_ref);
  w.write_f16(m.contact_force_limit);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, InteractionCommand& m, Transport t) noexcept {
  BitReader r(in);
  m.sequence = static_cast<uint8_t>(r.read(8));
  const auto action = static_cast<uint8_t>(r.read(2));
  const auto mode = static_cast<uint8_t>(r.read(3));
  r.skip(3);
  read_f16s(r, m.f_v_W);
  read_f32s(r, m.p_ref_W);
  m.yaw_ref = r.read_f16();
  m.contact_force_limit = r.read_f16();
  const DecodeStatus st = finish_decode(r, t);
  if (st != DecodeStatus::kOk) return st;
  if (action > 2 || mode > 3) return DecodeStatus::kInvalidValue;
  m.action = static_cast<InteractionCommand::Action>(action);
  m.mode = static_cast<InteractionMode>(mode);
  return DecodeStatus::kOk;
}

// --- InteractionState --------------------------------------------------------------------------

std::size_t encode(const InteractionState& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < InteractionState::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_timestamp(w, m.timestamp_us);
  w.write_uint(static_cast<uint8_t>(m.mode), 3);
  w.write_bool(m.armed);
  w.write_uint(static_cast<uint8_t>(m.failsafe_action), 2);
  w.write_uint(static_cast<uint8_t>(m.failsafe_reason), 6);
  w.write_void(4);
  write_f32s(w, m.p_v_W);
  write_f16s(w, m.v_v_W);
  write_f16s(w, m.f_ext_W);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, InteractionState& m, Transport t) noexcept {
  BitReader r(in);
  m.timestamp_us = read_timestamp(r);
  const auto mode = static_cast<uint8_t>(r.read(3));
  m.armed = r.read_bool();
  m.failsafe_action = static_cast<InteractionState::FailsafeAction>(r.read(2));
  m.failsafe_reason = static_cast<InteractionState::FailsafeReason>(r.read(6));
  r.skip(4);
  read_f32s(r, m.p_v_W);
  read_f16s(r, m.v_v_W);
  read_f16s(r, m.f_ext_W);
  const DecodeStatus st = finish_decode(r, t);
  if (st != DecodeStatus::kOk) return st;
  if (mode > 3) return DecodeStatus::kInvalidValue;
  m.mode = static_cast<InteractionMode>(mode);
  return DecodeStatus::kOk;
}

// --- Session (service) -----------------------------------------------------------------------

std::size_t encode(const SessionRequest& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < SessionRequest::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.opcode, 8);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, SessionRequest& m, Transport t) noexcept {
  BitReader r(in);
  m.opcode = static_cast<uint8_t>(r.read(8));
  return finish_decode(r, t);
}

std::size_t encode(const SessionResponse& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < SessionResponse::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.status, 8);
  w.write_bool(m.armed);
  w.write_void(7);
  w.write_uint(m.session, 32);
  w.write_uint(m.cycles, 32);
  w.write_uint(m.params_fingerprint, 64);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, SessionResponse& m, Transport t) noexcept {
  BitReader r(in);
  m.status = static_cast<uint8_t>(r.read(8));
  m.armed = r.read_bool();
  r.skip(7);
  m.session = static_cast<uint32_t>(r.read(32));
  m.cycles = static_cast<uint32_t>(r.read(32));
  m.params_fingerprint = r.read(64);
  return finish_decode(r, t);
}

}  // namespace hil::dronecan
