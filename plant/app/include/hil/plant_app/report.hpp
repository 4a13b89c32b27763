// hil-plant's JSON report (--report FILE): what the run did and every counter, written atomically
// (a temporary file in the same folder, then rename(2)), so a reader sees the whole file or none.
// The fields are listed in docs/plant.md ("Report").
#pragma once

#include <optional>
#include <string>

#include "hil/bus/can_link.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/options.hpp"

namespace hil::plant_app {

/// SocketCAN: each bus's interface as the driver reported it at the start and at the end of the run
/// (buses.<bus>.link in the report).
struct LinkSnapshots {
  std::optional<bus::CanLinkInfo> vehicle_start, vehicle_end, instrument_start, instrument_end;
};

/// The report as JSON text (one object, two-space indented, keys in a fixed order).
std::string report_json(const Options& options, const RunConfig& config, const PlantLoop& loop,
                        const RunResult& result, int exit_code, const LinkSnapshots& links = {});

/// Writes `text` to `path` atomically. Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

/// The exit code of a result (options.hpp: kExit*).
int exit_code_of(const RunResult& r) noexcept;

}  // namespace hil::plant_app
