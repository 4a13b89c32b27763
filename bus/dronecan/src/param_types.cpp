#include "hil/dronecan/param_types.hpp"

#include <algorithm>
#include <bit>

#include "codec_util.hpp"

namespace hil::dronecan {

using detail::finish_decode;
using detail::finish_encode;

ParamValue ParamValue::integer(int64_t v) noexcept {
  ParamValue p;
  p.tag = Tag::kInteger;
  p.integer_value = v;
  return p;
}
ParamValue ParamValue::real(float v) noexcept {
  ParamValue p;
  p.tag = Tag::kReal;
  p.real_value = v;
  return p;
}
ParamValue ParamValue::boolean(bool v) noexcept {
  ParamValue p;
  p.tag = Tag::kBoolean;
  p.boolean_value = v ? 1 : 0;
  return p;
}
ParamValue ParamValue::string(std::string_view s) noexcept {
  ParamValue p;
  p.tag = Tag::kString;
  p.string_len = static_cast<uint8_t>(std::min(s.size(), kMaxString));
  std::copy_n(s.begin(), p.string_len, p.string_value.begin());
  return p;
}

bool operator==(const ParamValue& a, const ParamValue& b) noexcept {
  if (a.tag != b.tag) return false;
  switch (a.tag) {
    case ParamValue::Tag::kEmpty: return true;
    case ParamValue::Tag::kInteger: return a.integer_value == b.integer_value;
    case ParamValue::Tag::kReal:
      return std::bit_cast<uint32_t>(a.real_value) == std::bit_cast<uint32_t>(b.real_value);
    case ParamValue::Tag::kBoolean: return a.boolean_value == b.boolean_value;
    case ParamValue::Tag::kString: return a.string_view() == b.string_view();
  }
  return false;
}

ParamNumericValue ParamNumericValue::integer(int64_t v) noexcept {
  ParamNumericValue p;
  p.tag = Tag::kInteger;
  p.integer_value = v;
  return p;
}
ParamNumericValue ParamNumericValue::real(float v) noexcept {
  ParamNumericValue p;
  p.tag = Tag::kReal;
  p.real_value = v;
  return p;
}

bool operator==(const ParamNumericValue& a, const ParamNumericValue& b) noexcept {
  if (a.tag != b.tag) return false;
  switch (a.tag) {
    case ParamNumericValue::Tag::kEmpty: return true;
    case ParamNumericValue::Tag::kInteger: return a.integer_value == b.integer_value;
    case ParamNumericValue::Tag::kReal:
      return std::bit_cast<uint32_t>(a.real_value) == std::bit_cast<uint32_t>(b.real_value);
  }
  return false;
}

void GetSetRequest::set_name(std::string_view s) noexcept {
  name_len = static_cast<uint8_t>(std::min(s.size(), kMaxName));
  std::copy_n(s.begin(), name_len, name.begin());
}
void GetSetResponse::set_name(std::string_view s) noexcept {
  name_len = static_cast<uint8_t>(std::min(s.size(), kMaxName));
  std::copy_n(s.begin(), name_len, name.begin());
}

namespace {

constexpr unsigned kValueTagBits = 3;    // 5 fields
constexpr unsigned kNumericTagBits = 2;  // 3 fields
constexpr unsigned kNamePrefixBits = 7;  // uint8[<=92] without TAO (CAN FD)

void write_value(BitWriter& w, const ParamValue& v) noexcept {
  w.write(static_cast<uint64_t>(v.tag), kValueTagBits);
  switch (v.tag) {
    case ParamValue::Tag::kEmpty: break;
    case ParamValue::Tag::kInteger: w.write_int(v.integer_value, 64); break;
    case ParamValue::Tag::kReal: w.write_f32(v.real_value); break;
    case ParamValue::Tag::kBoolean: w.write_uint(v.boolean_value, 8); break;
    case ParamValue::Tag::kString: {
      const std::size_t n = std::min<std::size_t>(v.string_len, ParamValue::kMaxString);
      w.write(n, 8);  // uint8[<=128] inside a union that is never last: always prefixed
      for (std::size_t i = 0; i < n; ++i) w.write_uint(v.string_value[i], 8);
      break;
    }
  }
}

bool read_value(BitReader& r, ParamValue& v) noexcept {
  const auto tag = static_cast<uint8_t>(r.read(kValueTagBits));
  if (tag > static_cast<uint8_t>(ParamValue::Tag::kString)) return false;
  v = ParamValue{};
  v.tag = static_cast<ParamValue::Tag>(tag);
  switch (v.tag) {
    case ParamValue::Tag::kEmpty: break;
    case ParamValue::Tag::kInteger: v.integer_value = r.read_int(64); break;
    case ParamValue::Tag::kReal: v.real_value = r.read_f32(); break;
    case ParamValue::Tag::kBoolean: v.boolean_value = static_cast<uint8_t>(r.read(8)); break;
    case ParamValue::Tag::kString: {
      const std::size_t n = static_cast<std::size_t>(r.read(8));
      if (n > ParamValue::kMaxString) return false;
      v.string_len = static_cast<uint8_t>(n);
      for (std::size_t i = 0; i < n; ++i) v.string_value[i] = static_cast<uint8_t>(r.read(8));
      break;
    }
  }
  return true;
}

void write_numeric(BitWriter& w, const ParamNumericValue& v) noexcept {
  w.write(static_cast<uint64_t>(v.tag), kNumericTagBits);
  if (v.tag == ParamNumericValue::Tag::kInteger) w.write_int(v.integer_value, 64);
  if (v.tag == ParamNumericValue::Tag::kReal) w.write_f32(v.real_value);
}

bool read_numeric(BitReader& r, ParamNumericValue& v) noexcept {
  const auto tag = static_cast<uint8_t>(r.read(kNumericTagBits));
  if (tag > static_cast<uint8_t>(ParamNumericValue::Tag::kReal)) return false;
  v = ParamNumericValue{};
  v.tag = static_cast<ParamNumericValue::Tag>(tag);
  if (v.tag == ParamNumericValue::Tag::kInteger) v.integer_value = r.read_int(64);
  if (v.tag == ParamNumericValue::Tag::kReal) v.real_value = r.read_f32();
  return true;
}

// The name: the last field, uint8[<=92]; TAO on classic CAN (no prefix), a 7-bit prefix on FD.
void write_name(BitWriter& w, const std::array<char, 92>& name, uint8_t len, Transport t) noexcept {
  const std::size_t n = std::min<std::size_t>(len, 92);
  if (t == Transport::kFd) w.write(n, kNamePrefixBits);
  for (std::size_t i = 0; i < n; ++i) w.write_uint(static_cast<uint8_t>(name[i]), 8);
}

DecodeStatus read_name(BitReader& r, std::array<char, 92>& name, uint8_t& len, Transport t) noexcept {
  if (r.error()) return DecodeStatus::kTruncated;
  const std::size_t n =
      t == Transport::kFd ? static_cast<std::size_t>(r.read(kNamePrefixBits)) : r.bits_left() / 8;
  if (r.error()) return DecodeStatus::kTruncated;
  if (n > 92) return DecodeStatus::kArrayTooLong;
  len = static_cast<uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) name[i] = static_cast<char>(r.read(8));
  return DecodeStatus::kOk;
}

}  // namespace

std::size_t encode(const GetSetRequest& m, std::span<uint8_t> out, Transport t) noexcept {
  if (out.size() < GetSetRequest::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.index, 13);
  write_value(w, m.value);
  write_name(w, m.name, m.name_len, t);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, GetSetRequest& m, Transport t) noexcept {
  BitReader r(in);
  m.index = static_cast<uint16_t>(r.read(13));
  if (!read_value(r, m.value)) return r.error() ? DecodeStatus::kTruncated : DecodeStatus::kInvalidValue;
  if (const DecodeStatus s = read_name(r, m.name, m.name_len, t); s != DecodeStatus::kOk) return s;
  return finish_decode(r, t);
}

std::size_t encode(const GetSetResponse& m, std::span<uint8_t> out, Transport t) noexcept {
  if (out.size() < GetSetResponse::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_void(5);
  write_value(w, m.value);
  w.write_void(5);
  write_value(w, m.default_value);
  w.write_void(6);
  write_numeric(w, m.max_value);
  w.write_void(6);
  write_numeric(w, m.min_value);
  write_name(w, m.name, m.name_len, t);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, GetSetResponse& m, Transport t) noexcept {
  BitReader r(in);
  auto bad = [&] { return r.error() ? DecodeStatus::kTruncated : DecodeStatus::kInvalidValue; };
  r.skip(5);
  if (!read_value(r, m.value)) return bad();
  r.skip(5);
  if (!read_value(r, m.default_value)) return bad();
  r.skip(6);
  if (!read_numeric(r, m.max_value)) return bad();
  r.skip(6);
  if (!read_numeric(r, m.min_value)) return bad();
  if (const DecodeStatus s = read_name(r, m.name, m.name_len, t); s != DecodeStatus::kOk) return s;
  return finish_decode(r, t);
}

std::size_t encode(const ExecuteOpcodeRequest& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < ExecuteOpcodeRequest::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.opcode, 8);
  w.write_int(m.argument, 48);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, ExecuteOpcodeRequest& m, Transport t) noexcept {
  BitReader r(in);
  m.opcode = static_cast<uint8_t>(r.read(8));
  m.argument = r.read_int(48);
  return finish_decode(r, t);
}

std::size_t encode(const ExecuteOpcodeResponse& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < ExecuteOpcodeResponse::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_int(m.argument, 48);
  w.write_bool(m.ok);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, ExecuteOpcodeResponse& m, Transport t) noexcept {
  BitReader r(in);
  m.argument = r.read_int(48);
  m.ok = r.read_bool();
  return finish_decode(r, t);
}

std::size_t encode(const RestartNodeRequest& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < RestartNodeRequest::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_uint(m.magic_number, 40);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, RestartNodeRequest& m, Transport t) noexcept {
  BitReader r(in);
  m.magic_number = r.read(40);
  return finish_decode(r, t);
}

std::size_t encode(const RestartNodeResponse& m, std::span<uint8_t> out, Transport) noexcept {
  if (out.size() < RestartNodeResponse::kMaxBytesFd) return kEncodeFailed;
  BitWriter w(out);
  w.write_bool(m.ok);
  return finish_encode(w);
}

DecodeStatus decode(std::span<const uint8_t> in, RestartNodeResponse& m, Transport t) noexcept {
  BitReader r(in);
  m.ok = r.read_bool();
  return finish_decode(r, t);
}

}  // namespace hil::dronecan
