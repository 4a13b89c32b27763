#include "hil/dronecan/standard_types.hpp"

#include <algorithm>

#include "codec_util.hpp"

namespace hil::dronecan {

using detail::finish_decode;
using detail::finish_encode;

void GetNodeInfoResponse::set_name(std::string_view s) noexcept {
  name_len = static_cast<uint8_t>(std::min(s.size(), kMaxName));
  std::copy_n(s.begin(), name_len, name.begin());
}

namespace {

void write_node_status(BitWriter& w, const NodeStatus& m) noexcept {
  w.write_uint(m.uptime_sec, 32);
  w.write_uint(m.health, 2);
  w.write_uint(m.mode, 3);
  w.write_uint(m.sub_mode, 3);
  w.write_uint(m.vendor_specific_status_code, 16);
}

void read_node_status(BitReader& r, NodeStatus& m) noexcept {
  m.uptime_sec = static_cast<uint32_t>(r.read(32));
  m.health = static_cast<uint8_t>(r.read(2));
  m.mode = static_cast<uint8_t>(r.read(3));
  m.sub_mode = static_cast<uint8_t>(r.read(3));
  m.vendor_specific_status_code = static_cast<uint16_t>(r.read(16));
}

}  // namespace

std::size_t encode(const NodeStatus& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < NodeStatus::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_node_status(w, m);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, NodeStatus& m, Transport t) noexcept {
  BitReader r(in);
  read_node_status(r, m);
  return finish_decode(r, t);
}

std::size_t encode(const RawCommand& m, std::span<uint8_t> out, Transport t) noexcept {
  if (out.size() < RawCommand::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  const std::size_t n = std::min<std::size_t>(m.count, RawCommand::kMaxCmd);
  if (t == Transport::kFd) w.write(n, 5);  // no TAO on FD: 5-bit length prefix (20 -> 5 bits)
  for (std::size_t i = 0; i < n; ++i) w.write_int(m.cmd[i], 14);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, RawCommand& m, Transport t) noexcept {
  BitReader r(in);
  std::size_t n = 0;
  if (t == Transport::kFd) {
    n = static_cast<std::size_t>(r.read(5));
  } else {
    n = r.bits_left() / 14;  // TAO: the count follows from the length; padding is < 8 bits
  }
  if (r.error()) return DecodeStatus::kTruncated;
  if (n > RawCommand::kMaxCmd) return DecodeStatus::kArrayTooLong;
  m.count = static_cast<uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) m.cmd[i] = static_cast<int32_t>(r.read_int(14));
  for (std::size_t i = n; i < RawCommand::kMaxCmd; ++i) m.cmd[i] = 0;
  return finish_decode(r, t);
}

std::size_t encode(const EscStatus& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < EscStatus::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.error_count, 32);
  w.write_f16(m.voltage);
  w.write_f16(m.current);
  w.write_f16(m.temperature);
  w.write_int(m.rpm, 18);
  w.write_uint(m.power_rating_pct, 7);
  w.write_uint(m.esc_index, 5);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, EscStatus& m, Transport t) noexcept {
  BitReader r(in);
  m.error_count = static_cast<uint32_t>(r.read(32));
  m.voltage = r.read_f16();
  m.current = r.read_f16();
  m.temperature = r.read_f16();
  m.rpm = static_cast<int32_t>(r.read_int(18));
  m.power_rating_pct = static_cast<uint8_t>(r.read(7));
  m.esc_index = static_cast<uint8_t>(r.read(5));
  return finish_decode(r, t);
}

std::size_t encode(const GetNodeInfoRequest&, std::span<uint8_t>, Transport) noexcept {
  return 0;
}

DecodeStatus decode(std::span<const uint8_t> in, GetNodeInfoRequest&, Transport t) noexcept {
  if (t == Transport::kClassic && !in.empty()) return DecodeStatus::kTrailingBytes;
  return DecodeStatus::kOk;
}

std::size_t encode(const GetNodeInfoResponse& m, std::span<uint8_t> out, Transport t) noexcept {
  if (out.size() < GetNodeInfoResponse::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  write_node_status(w, m.status);
  const SoftwareVersion& sw = m.software_version;
  w.write_uint(sw.major, 8);
  w.write_uint(sw.minor, 8);
  w.write_uint(sw.optional_field_flags, 8);
  w.write_uint(sw.vcs_commit, 32);
  w.write_uint(sw.image_crc, 64);
  const HardwareVersion& hw = m.hardware_version;
  w.write_uint(hw.major, 8);
  w.write_uint(hw.minor, 8);
  for (uint8_t b : hw.unique_id) w.write_uint(b, 8);
  w.write(hw.coa_len, 8);  // not the last field: always prefixed (uint8[<=255] -> 8 bits)
  for (std::size_t i = 0; i < hw.coa_len; ++i) w.write_uint(hw.coa[i], 8);
  const std::size_t n = std::min<std::size_t>(m.name_len, GetNodeInfoResponse::kMaxName);
  if (t == Transport::kFd) w.write(n, 7);  // uint8[<=80]: 7-bit prefix when TAO is off
  for (std::size_t i = 0; i < n; ++i) w.write_uint(static_cast<uint8_t>(m.name[i]), 8);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, GetNodeInfoResponse& m, Transport t) noexcept {
  BitReader r(in);
  read_node_status(r, m.status);
  SoftwareVersion& sw = m.software_version;
  sw.major = static_cast<uint8_t>(r.read(8));
  sw.minor = static_cast<uint8_t>(r.read(8));
  sw.optional_field_flags = static_cast<uint8_t>(r.read(8));
  sw.vcs_commit = static_cast<uint32_t>(r.read(32));
  sw.image_crc = r.read(64);
  HardwareVersion& hw = m.hardware_version;
  hw.major = static_cast<uint8_t>(r.read(8));
  hw.minor = static_cast<uint8_t>(r.read(8));
  for (uint8_t& b : hw.unique_id) b = static_cast<uint8_t>(r.read(8));
  hw.coa_len = static_cast<uint8_t>(r.read(8));
  for (std::size_t i = 0; i < hw.coa_len; ++i) hw.coa[i] = static_cast<uint8_t>(r.read(8));
  if (r.error()) return DecodeStatus::kTruncated;
  const std::size_t n = t == Transport::kFd ? static_cast<std::size_t>(r.read(7)) : r.bits_left() / 8;
  if (r.error()) return DecodeStatus::kTruncated;
  if (n > GetNodeInfoResponse::kMaxName) return DecodeStatus::kArrayTooLong;
  m.name_len = static_cast<uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) m.name[i] = static_cast<char>(r.read(8));
  return finish_decode(r, t);
}

}  // namespace hil::dronecan
