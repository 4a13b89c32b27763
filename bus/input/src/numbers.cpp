#include "hil/input/numbers.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace hil::input {
namespace {

bool digit(char c) {
  return c >= '0' && c <= '9';
}

// Length of the run of digits at s[i...].
std::size_t digits(std::string_view s, std::size_t i) {
  std::size_t n = 0;
  while (i + n < s.size() && digit(s[i + n])) ++n;
  return n;
}

// The grammar of a decimal real (see numbers.hpp); true when all of `s` matches it.
bool is_decimal_real(std::string_view s) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  const std::size_t whole = digits(s, i);
  i += whole;
  std::size_t frac = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    frac = digits(s, i);
    i += frac;
  }
  if (whole == 0 && frac == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    const std::size_t ex = digits(s, i);
    if (ex == 0) return false;
    i += ex;
  }
  return i == s.size();
}

bool is_decimal_integer(std::string_view s, bool allow_minus) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || (allow_minus && s[i] == '-'))) ++i;
  const std::size_t n = digits(s, i);
  return n > 0 && i + n == s.size();
}

}  // namespace

NumberError parse_real(std::string_view text, double& out) noexcept {
  if (!is_decimal_real(text)) return NumberError::kSyntax;
  std::string_view s = text;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    // Overflow is an error; underflow to a subnormal or zero is a tiny number, which it is.
    // from_chars reports both as out of range: tell them apart by the exponent's sign.
    const auto e = s.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-') {
      out = s.front() == '-' ? -0.0 : 0.0;
      return NumberError::kNone;
    }
    return NumberError::kRange;
  }
  if (ec != std::errc() || end != s.data() + s.size()) return NumberError::kSyntax;
  if (!std::isfinite(v)) return NumberError::kRange;
  out = v;
  return NumberError::kNone;
}

NumberError parse_int64(std::string_view text, int64_t& out) noexcept {
  if (!is_decimal_integer(text, true)) return NumberError::kSyntax;
  std::string_view s = text;
  if (s.front() == '+') s.remove_prefix(1);
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return NumberError::kRange;
  if (ec != std::errc() || end != s.data() + s.size()) return NumberError::kSyntax;
  out = v;
  return NumberError::kNone;
}

NumberError parse_uint64(std::string_view text, uint64_t& out) noexcept {
  if (is_decimal_integer(text, true) && text.front() == '-') {
    // "-0" is zero; any other negative number is out of range (never wrapped).
    return text.find_first_not_of('0', 1) == std::string_view::npos ? (out = 0, NumberError::kNone)
                                                                    : NumberError::kRange;
  }
  if (!is_decimal_integer(text, false)) return NumberError::kSyntax;
  std::string_view s = text;
  if (s.front() == '+') s.remove_prefix(1);
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return NumberError::kRange;
  if (ec != std::errc() || end != s.data() + s.size()) return NumberError::kSyntax;
  out = v;
  return NumberError::kNone;
}

std::string number_error_text(NumberError e, std::string_view text, std::string_view kind,
                              std::string_view range) {
  const std::string t(text);
  if (e == NumberError::kRange)
    return "'" + t + "' is out of range" + (range.empty() ? std::string() : " (" + std::string(range) + ")");
  return "expected " + std::string(kind) + ", got '" + t + "' (decimal numbers only)";
}

uint64_t parse_seed(std::string_view text, std::string_view what) {
  uint64_t v = 0;
  const NumberError e = parse_uint64(text, v);
  if (e != NumberError::kNone)
    throw std::invalid_argument(std::string(what) + ": " +
                                number_error_text(e, text, "a seed (a non-negative decimal integer)",
                                                  "a seed is 0 .. 18446744073709551615"));
  return v;
}

}  // namespace hil::input
