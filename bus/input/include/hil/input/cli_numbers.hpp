// Numbers on the command lines of the three binaries: decimal only, as in the input files.
//
// CLI11 converts a numeric flag with strtoll/strtold, which also take hexadecimal (--node-id 0x10),
// octal (010), hexadecimal floats (0x1p1), inf and nan, and leading spaces. require_decimal_numbers
// adds to every numeric option of an App (CLI11's type name INT, UINT or FLOAT, also for lists) a
// check that each value is a decimal number of its kind (hil/input/numbers.hpp); CLI11's own
// conversion and range checks run after it, on the value written canonically (CLI11 reads 010 as
// octal; here it is ten). Header-only: for the binaries, which link CLI11.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "hil/input/numbers.hpp"

namespace hil::input {

inline void require_decimal_numbers(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string t = o->get_type_name();
    const bool is_uint = t.find("UINT") != std::string::npos;
    const bool is_int = !is_uint && t.find("INT") != std::string::npos;
    const bool is_float = t.find("FLOAT") != std::string::npos;
    if (!is_uint && !is_int && !is_float) continue;
    o->check(CLI::Validator(
        [is_float, is_uint](std::string& s) -> std::string {
          if (is_float) {
            double v = 0.0;
            const NumberError e = parse_real(s, v);
            return e == NumberError::kNone ? std::string() : number_error_text(e, s, "a number");
          }
          if (is_uint) {
            uint64_t v = 0;
            const NumberError e = parse_uint64(s, v);
            return e == NumberError::kNone ? std::string()
                                           : number_error_text(e, s, "a non-negative integer");
          }
          int64_t v = 0;
          const NumberError e = parse_int64(s, v);
          if (e != NumberError::kNone) return number_error_text(e, s, "an integer");
          s = std::to_string(v);
          return std::string();
        },
        std::string(), "decimal number"));
  }
}

}  // namespace hil::input
