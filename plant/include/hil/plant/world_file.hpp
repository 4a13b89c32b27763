// The YAML world-file loader (library hil_plant_world). Every key is documented in docs/plant.md's
// "Plant" section; plant/worlds/ holds an example.
//
// Errors name the file, line, column and key path, e.g.
//   wall.yaml:12:5: walls[0].stiffness_N_per_m: must be in (0, 1e+09], got -3
// Unknown keys, wrong types, out-of-range values and broken cross-field rules are all errors;
// nothing is half-filled: the function returns a complete World or throws.
#pragma once

#include <stdexcept>
#include <string>

#include "hil/plant/world.hpp"

namespace hil::plant {

class WorldFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and validates a world file. Relative paths inside it (push CSV files) are resolved against the
// file's directory.
World load_world_file(const std::string& path);

// The same from text; `name` is used in error messages, `base_dir` to resolve relative paths.
World parse_world(const std::string& text, const std::string& name, const std::string& base_dir);

}  // namespace hil::plant
