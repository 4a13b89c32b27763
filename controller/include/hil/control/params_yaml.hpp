// YAML loader of the controller parameters (library hil_control_params; the pure hil_control has no
// YAML dependency). The file is a nested map whose leaves are the keys of the parameter table
// (params.hpp): `vehicle: {mass: 1.6}` sets "vehicle.mass". Keys not in the file keep their defaults.
// Errors — unknown key, duplicate key, a map or list where a number belongs, a value that is not a
// number (or a choice name), out of range, not an integer, YAML syntax — throw ParamsError whose
// message is "FILE:LINE:COLUMN: key 'a.b': reason" (1-based line and column).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "hil/control/params.hpp"

namespace hil::control {

class ParamsError : public std::runtime_error {
 public:
  ParamsError(std::string file, int line, int column, std::string key, const std::string& reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
};

/// Reads and validates a parameter file. Also runs make_config() so that cross-parameter errors
/// are reported at load time (with the file name).
ParamValues load_params_file(const std::string& path);
/// The same from text; `name` stands for the file name in messages.
ParamValues load_params_text(std::string_view text, const std::string& name);

/// A parameter file holding every parameter (nested maps in table order; reals with 17 significant
/// digits, so the file reads back to the same doubles), after one comment line "# <comment>".
[[nodiscard]] std::string params_yaml_text(const ParamValues& values, std::string_view comment);

}  // namespace hil::control
