// The standard DroneCAN services that configure a running node, as typed structs with encode/decode:
// uavcan.protocol.param.GetSet (11), uavcan.protocol.param.ExecuteOpcode (10) and
// uavcan.protocol.RestartNode (5), with the nested unions uavcan.protocol.param.Value and
// NumericValue. The definitions are in bus/dronecan/dsdl/ (copies of the standard files); a test
// computes every signature and size below from them and checks each layout field by field.
//
// Same contract as standard_types.hpp: encode() saturates every field and returns the payload size
// (kEncodeFailed if `out` is smaller than kMaxBytesFd); decode() is bounds-checked and names its
// error (a union tag the type does not define is kInvalidValue). Neither allocates nor throws.
//
// Layout notes (classic CAN; CAN FD has no tail-array optimisation, so the last array keeps its
// length prefix there):
//   Value         3-bit tag: 0 empty, 1 int64, 2 float32, 3 uint8 boolean, 4 uint8[<=128] string
//                 (8-bit length prefix: Value is never the last field of GetSet)
//   NumericValue  2-bit tag: 0 empty, 1 int64, 2 float32
//   GetSet req    uint13 index, Value value, uint8[<=92] name (TAO)
//   GetSet resp   void5, Value value, void5, Value default_value, void6, NumericValue max_value,
//                 void6, NumericValue min_value, uint8[<=92] name (TAO)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hil/dronecan/codec_status.hpp"
#include "hil/dronecan/transfer.hpp"

namespace hil::dronecan {

/// uavcan.protocol.param.Value: one parameter value (a union).
struct ParamValue {
  enum class Tag : uint8_t { kEmpty = 0, kInteger = 1, kReal = 2, kBoolean = 3, kString = 4 };
  static constexpr std::size_t kMaxString = 128;

  Tag tag = Tag::kEmpty;
  int64_t integer_value = 0;
  float real_value = 0.0F;
  uint8_t boolean_value = 0;  ///< 0 false, anything else true (the standard's uint8)
  uint8_t string_len = 0;     ///< 0..128
  std::array<uint8_t, kMaxString> string_value{};

  [[nodiscard]] static ParamValue integer(int64_t v) noexcept;
  [[nodiscard]] static ParamValue real(float v) noexcept;
  [[nodiscard]] static ParamValue boolean(bool v) noexcept;
  /// s cut at 128 bytes.
  [[nodiscard]] static ParamValue string(std::string_view s) noexcept;
  [[nodiscard]] std::string_view string_view() const noexcept {
    return {reinterpret_cast<const char*>(string_value.data()), string_len};
  }
  [[nodiscard]] bool empty() const noexcept { return tag == Tag::kEmpty; }
  /// Equal tags and equal values of the member the tag selects (real: bit patterns, so NaN == NaN).
  friend bool operator==(const ParamValue& a, const ParamValue& b) noexcept;
};

/// uavcan.protocol.param.NumericValue: a number or nothing (a union).
struct ParamNumericValue {
  enum class Tag : uint8_t { kEmpty = 0, kInteger = 1, kReal = 2 };
  Tag tag = Tag::kEmpty;
  int64_t integer_value = 0;
  float real_value = 0.0F;

  [[nodiscard]] static ParamNumericValue integer(int64_t v) noexcept;
  [[nodiscard]] static ParamNumericValue real(float v) noexcept;
  [[nodiscard]] bool empty() const noexcept { return tag == Tag::kEmpty; }
  friend bool operator==(const ParamNumericValue& a, const ParamNumericValue& b) noexcept;
};

/// uavcan.protocol.param.GetSet (service 11) request: by name (preferred when non-empty) or by index;
/// a non-empty value asks the server to set it.
struct GetSetRequest {
  static constexpr std::string_view kFullName = "uavcan.protocol.param.GetSet";
  static constexpr uint16_t kDefaultDtid = 11;
  static constexpr uint64_t kSignature = 0xA7B622F939D1A4D5ULL;
  static constexpr std::size_t kMaxName = 92;
  static constexpr uint16_t kMaxIndex = 8191;  ///< uint13
  static constexpr std::size_t kMaxBytesClassic = 223;
  static constexpr std::size_t kMaxBytesFd = 224;

  uint16_t index = 0;  ///< uint13 (encode saturates to 8191); ignored by the server if name is set
  ParamValue value;    ///< empty: get; otherwise set to this
  uint8_t name_len = 0;
  std::array<char, kMaxName> name{};

  [[nodiscard]] std::string_view name_view() const noexcept { return {name.data(), name_len}; }
  /// Copies s (cut at 92 characters) into name.
  void set_name(std::string_view s) noexcept;
  friend bool operator==(const GetSetRequest& a, const GetSetRequest& b) noexcept {
    return a.index == b.index && a.value == b.value && a.name_view() == b.name_view();
  }
};

/// uavcan.protocol.param.GetSet response: the value after the request was executed, the default,
/// the bounds (empty where they do not apply) and the name. An empty name (and/or empty value) means
/// "no such parameter".
struct GetSetResponse {
  static constexpr std::string_view kFullName = "uavcan.protocol.param.GetSet";
  static constexpr uint16_t kDefaultDtid = 11;
  static constexpr uint64_t kSignature = GetSetRequest::kSignature;
  static constexpr std::size_t kMaxName = 92;
  static constexpr std::size_t kMaxBytesClassic = 370;
  static constexpr std::size_t kMaxBytesFd = 371;

  ParamValue value;
  ParamValue default_value;
  ParamNumericValue max_value;
  ParamNumericValue min_value;
  uint8_t name_len = 0;
  std::array<char, kMaxName> name{};

  [[nodiscard]] std::string_view name_view() const noexcept { return {name.data(), name_len}; }
  void set_name(std::string_view s) noexcept;
  friend bool operator==(const GetSetResponse& a, const GetSetResponse& b) noexcept {
    return a.value == b.value && a.default_value == b.default_value && a.max_value == b.max_value &&
           a.min_value == b.min_value && a.name_view() == b.name_view();
  }
};

/// uavcan.protocol.param.ExecuteOpcode (service 10): save the parameters to non-volatile storage, or
/// erase it (parameters back to their defaults).
struct ExecuteOpcodeRequest {
  static constexpr std::string_view kFullName = "uavcan.protocol.param.ExecuteOpcode";
  static constexpr uint16_t kDefaultDtid = 10;
  static constexpr uint64_t kSignature = 0x3B131AC5EB69D2CDULL;
  static constexpr std::size_t kMaxBytesClassic = 7;
  static constexpr std::size_t kMaxBytesFd = 7;
  static constexpr uint8_t kOpcodeSave = 0;
  static constexpr uint8_t kOpcodeErase = 1;

  uint8_t opcode = kOpcodeSave;
  int64_t argument = 0;  ///< int48, reserved: keep zero (encode saturates)
  friend bool operator==(const ExecuteOpcodeRequest&, const ExecuteOpcodeRequest&) = default;
};

struct ExecuteOpcodeResponse {
  static constexpr std::string_view kFullName = "uavcan.protocol.param.ExecuteOpcode";
  static constexpr uint16_t kDefaultDtid = 10;
  static constexpr uint64_t kSignature = ExecuteOpcodeRequest::kSignature;
  static constexpr std::size_t kMaxBytesClassic = 7;
  static constexpr std::size_t kMaxBytesFd = 7;

  int64_t argument = 0;  ///< int48; zero when ok, else an error code
  bool ok = false;
  friend bool operator==(const ExecuteOpcodeResponse&, const ExecuteOpcodeResponse&) = default;
};

/// uavcan.protocol.RestartNode (service 5): restart, if magic_number is the standard's MAGIC_NUMBER.
struct RestartNodeRequest {
  static constexpr std::string_view kFullName = "uavcan.protocol.RestartNode";
  static constexpr uint16_t kDefaultDtid = 5;
  static constexpr uint64_t kSignature = 0x569E05394A3017F0ULL;
  static constexpr std::size_t kMaxBytesClassic = 5;
  static constexpr std::size_t kMaxBytesFd = 5;
  static constexpr uint64_t kMagicNumber = 0xACCE551B1EULL;

  uint64_t magic_number = 0;  ///< uint40 (encode saturates)
  friend bool operator==(const RestartNodeRequest&, const RestartNodeRequest&) = default;
};

struct RestartNodeResponse {
  static constexpr std::string_view kFullName = "uavcan.protocol.RestartNode";
  static constexpr uint16_t kDefaultDtid = 5;
  static constexpr uint64_t kSignature = RestartNodeRequest::kSignature;
  static constexpr std::size_t kMaxBytesClassic = 1;
  static constexpr std::size_t kMaxBytesFd = 1;

  bool ok = false;
  friend bool operator==(const RestartNodeResponse&, const RestartNodeResponse&) = default;
};

[[nodiscard]] std::size_t encode(const GetSetRequest& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const GetSetResponse& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const ExecuteOpcodeRequest& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const ExecuteOpcodeResponse& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const RestartNodeRequest& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;
[[nodiscard]] std::size_t encode(const RestartNodeResponse& m, std::span<uint8_t> out,
                                 Transport t = Transport::kClassic) noexcept;

[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, GetSetRequest& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, GetSetResponse& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, ExecuteOpcodeRequest& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, ExecuteOpcodeResponse& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, RestartNodeRequest& m,
                                  Transport t = Transport::kClassic) noexcept;
[[nodiscard]] DecodeStatus decode(std::span<const uint8_t> in, RestartNodeResponse& m,
                                  Transport t = Transport::kClassic) noexcept;

}  // namespace hil::dronecan
