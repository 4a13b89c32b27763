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
[[nodiscard]] std::string fields_json(const Message& m);

/// JSON string literal of s (quotes included, control characters escaped).
[[nodiscard]] std::string json_string(std::string_view s);
/// A JSON number, or "NaN"/"Infinity"/"-Infinity" as strings.
[[nodiscard]] std::string json_number(double v);

}  // namespace hil::dronecan
