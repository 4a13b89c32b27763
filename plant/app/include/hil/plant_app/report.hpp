// hil-plant's JSON report (--report FILE): what the run did and every counter, written atomically
// (a temporary file in the same folder, then rename(2)), so a reader sees the whole file or none.
// The fields are listed in docs/plant.md ("Report").
#pragma once

#include <string>

#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/options.hpp"

namespace hil::plant_app {

/// The report as JSON text (one object, two-space indented, keys in a fixed order).
std::string report_json(const Options& options, const RunConfig& config, const PlantLoop& loop,
                        const RunResult& result, int exit_code);

/// Writes `text` to `path` atomically. Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

/// The exit code of a result (options.hpp: kExit*).
int exit_code_of(const RunResult& r) noexcept;

}  // namespace hil::plant_app
