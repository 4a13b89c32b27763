// JSON as the project writes and reads it (nlohmann-json): the reports of hil-plant and
// hil-controller, result.json, sweep.json, bench.json, `hil judge --json`, `hil decode --json`.
//
// Writing:
//   - Json is nlohmann::ordered_json: keys stay in the order they are set, so a report's layout is
//     the order its writer sets its keys in.
//   - text() writes two spaces per level, `"key": value`, and a final newline; text_line() writes one
//     line without spaces (`hil decode --json`). Bytes that are not UTF-8 are replaced by U+FFFD
//     (never an exception at the end of a run).
//   - Numbers: an integer is written as an integer; a double as the shortest text that reads back
//     as the same double. The reports write a whole double as an integer, "2" (not "2.0"), as they
//     always have (printf's "%g"): their writers pass such doubles through number() or
//     integral_numbers(); a figure of a fixed number of decimals ("%.4f", rounded()) stays a double
//     ("0.0"). NaN and the infinities, which JSON cannot hold, are written as null (nlohmann's
//     rule; `hil decode` writes them as the strings "NaN", "Infinity", "-Infinity" instead, see
//     hil/dronecan/format.hpp).
//   - rounded(v, "%.4f"): v as printf prints it, read back: for a figure reported to a fixed
//     precision (a utilisation to 4 decimals, a time to the microsecond).
//
// Reading: parse() refuses what is not one JSON document, with a message naming the file, the line
// and the column (JsonError).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hil/json/json_fwd.hpp"

namespace hil::json {

/// A document that is not JSON, or not of the expected shape. what() is the whole message,
/// "result.json:3:14: not JSON: syntax error while parsing object key - ...".
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A double as the reports write it: a whole number as an integer when printf's shortest "%g" form
/// (at least 6 significant digits) has no exponent, i.e. below 10^6 or with more significant digits
/// than zeros ("1234567", but 1e+06 stays a double); any other double as it is.
[[nodiscard]] inline Json number(double v) {
  if (!std::isfinite(v) || v != std::trunc(v) || std::fabs(v) >= 1e17) return v;
  if (v == 0) return 0;
  const auto i = static_cast<int64_t>(v);
  int digits = 0, zeros = 0;  // of |i|: all digits, trailing zeros
  for (int64_t a = i < 0 ? -i : i; a > 0; a /= 10) {
    if (a % 10 == 0 && digits == zeros) ++zeros;
    ++digits;
  }
  const int significant = digits - zeros, exponent = digits - 1;
  if (exponent >= (significant > 6 ? significant : 6)) return v;
  return i;
}

/// Every double of `j` as number() writes it.
inline void integral_numbers(Json& j) {
  if (j.is_number_float()) {
    j = number(j.get<double>());
  } else if (j.is_structured()) {
    for (Json& v : j) integral_numbers(v);
  }
}

/// The document as the project's files hold it: indented by two spaces, a newline at the end.
[[nodiscard]] inline std::string text(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

/// One line, no spaces, no newline; `ascii`: every character outside printable ASCII as \uXXXX.
[[nodiscard]] inline std::string text_line(const Json& j, bool ascii = false) {
  return j.dump(-1, ' ', ascii, Json::error_handler_t::replace);
}

/// `v` as printf prints it with `format` (one double conversion, e.g. "%.4f", "%.9g"), read back.
[[nodiscard]] inline double rounded(double v, const char* format) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);  // NOLINT: the format is the caller's literal
  return std::strtod(b, nullptr);
}

/// The JSON document `text`; `name` (a file name) starts every message. Throws JsonError.
[[nodiscard]] inline Json parse(std::string_view text, std::string_view name) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    // nlohmann: "[json.exception.parse_error.101] parse error at line 3, column 14: syntax error ...".
    std::string what = e.what();
    std::string where;
    if (const auto at = what.find(" at line "); at != std::string::npos) {
      const auto colon = what.find(": ", at);
      unsigned line = 0, column = 0;
      if (std::sscanf(what.c_str() + at, " at line %u, column %u", &line, &column) == 2)
        where.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
      if (colon != std::string::npos) what = what.substr(colon + 2);
    } else if (const auto colon = what.find(": "); colon != std::string::npos) {
      what = what.substr(colon + 2);
    }
    // Appended, not operator+: GCC 12 warns falsely on "..." + std::string temporaries.
    std::string message(name);
    message.append(where).append(": not JSON: ").append(what);
    throw JsonError(message);
  }
}

}  // namespace hil::json
