// Human- and machine-readable forms of decoded messages (for `hil decode`, logs and telemetry).
// These allocate: use them off the per-frame path.
//
// Text: "name=value" pairs separated by spaces, arrays as [a,b,c], enums by name.
// JSON: one object {"name": value, ...}; enums as strings; NaN as "NaN" and infinities as "Infinity" /
// "-Infinity" (JSON has no number for them); floats with 9 significant digits (round-trip exact for
// float32, hence for float16).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "hil/dronecan/catalog.hpp"
#include "hil/json/json_fwd.hpp"

namespace hil::dronecan {

/// Receives the fields of a message in declaration order.
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void u(std::string_view name, uint64_t v) = 0;
  virtual void i(std::string_view name, int64_t v) = 0;
  virtual void f(std::string_view name, double v) = 0;
  virtual void b(std::string_view name, bool v) = 0;
  virtual void text(std::string_view name, std::string_view v) = 0;  ///< a string field or enum name
  virtual void floats(std::string_view name, std::span<const float> v) = 0;
  virtual void ints(std::string_view name, std::span<const int32_t> v) = 0;
  virtual void bytes(std::string_view name, std::span<const uint8_t> v) = 0;
};

/// Calls the visitor for every field of the message held (nothing for monostate).
void visit_fields(const Message& m, FieldVisitor& v);

/// Full type name of the message held ("" for monostate).
[[nodiscard]] std::string_view message_type_name(const Message& m) noexcept;

[[nodiscard]] std::string fields_text(const Message& m);
/// The fields as a JSON object (keys in the order of the message's fields), and as one line of text
/// with every character outside printable ASCII written \uXXXX (`hil decode --json`).
[[nodiscard]] json::Json fields_json_value(const Message& m);
[[nodiscard]] std::string fields_json(const Message& m);

/// A string of bytes (a node name from the bus, an interface name from a log) as a JSON string: each
/// byte is one character, U+0000..U+00FF, so that any bytes survive (0xE9 is written "\u00e9").
[[nodiscard]] json::Json json_bytes(std::string_view s);
/// A field's number as `hil decode` writes it: 9 significant digits (a float's precision, "%.9g"
/// read back), a whole number as an integer; NaN and the infinities, which JSON numbers cannot be,
/// as the strings "NaN", "Infinity", "-Infinity".
[[nodiscard]] json::Json json_number(double v);

}  // namespace hil::dronecan
