// Numbers as the project's input files and command lines write them: decimal only.
//
//   real:     [+-]? ( digits [. digits?] | . digits ) ( [eE] [+-]? digits )?     e.g. 1, -0.5, .5, 2e-3
//   integer:  [+-]? digits                                                       e.g. 42, -7, +3
//   unsigned: [+]? digits (a seed: 0 .. 18446744073709551615)
//
// No hexadecimal (0x10, 0x1p1), octal (0o17), binary, digit separators, inf, nan or YAML's .inf,
// no surrounding spaces. A real must be finite once parsed (1e999 is out of range); an integer
// outside its type is out of range, never wrapped (-1 is not a seed).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace hil::input {

enum class NumberError {
  kNone,
  kSyntax,  ///< not a decimal number of the expected kind
  kRange,   ///< a valid number that its type cannot hold (or a real that overflows)
};

[[nodiscard]] NumberError parse_real(std::string_view text, double& out) noexcept;
[[nodiscard]] NumberError parse_int64(std::string_view text, int64_t& out) noexcept;
[[nodiscard]] NumberError parse_uint64(std::string_view text, uint64_t& out) noexcept;

/// The message for a refused number: "expected a number, got '0x1p1' (decimal numbers only)",
/// "-1 is out of range (0 .. 18446744073709551615)", ... `kind` is "a number", "an integer",
/// "a non-negative integer".
[[nodiscard]] std::string number_error_text(NumberError e, std::string_view text, std::string_view kind,
                                            std::string_view range = {});

/// A seed given on a command line or in a file: an unsigned 64-bit decimal integer. Throws
/// std::invalid_argument with the message ("--seed: -1 is not ..." with `what` first).
[[nodiscard]] uint64_t parse_seed(std::string_view text, std::string_view what);

}  // namespace hil::input
