// The YAML world-file loader (library hil_plant_world). Every key is documented in docs/plant.md's
// "Plant" section; plant/worlds/ holds an example.
//
// Errors name the file, line, column and key path, e.g.
//   wall.yaml:12:5: walls[0].stiffness_N_per_m: must be in (0, 1e+09], got -3
// Unknown keys, wrong types, out-of-range values and broken cross-field rules are all errors;
// nothing is half-filled: the function returns a complete World or throws.
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hil/plant/world.hpp"

namespace hil::plant {

class WorldFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The file is read as input (hil/input): a regular file of at most 1 MiB holding one YAML document;
// numbers are decimal. A push CSV is a regular file of at most 4 MiB and kMaxPushSamples rows.
struct WorldFileOptions {
  /// Folder that relative paths (push CSV files) resolve against; empty: the world file's folder.
  std::string base_dir;
  /// Top-level keys that belong to another reader of the same file (a scenario's harness keys):
  /// skipped, neither read nor refused.
  std::vector<std::string> foreign_keys;
};

// Reads and validates a world file.
World load_world_file(const std::string& path, const WorldFileOptions& options = {});

// The same from text; `name` is used in error messages, `base_dir` to resolve relative paths.
World parse_world(const std::string& text, const std::string& name, const std::string& base_dir,
                  std::span<const std::string_view> foreign_keys = {});

}  // namespace hil::plant
