// Reading an input file: only a regular file, only up to its size limit.
//
// Every file a binary reads because a user named it (scenario, world, parameter, fault schedule,
// sweep file, push CSV, candump log) goes through read_input_file or open_input_file. The path may
// be a symbolic link; what it names must be a regular file. The file is opened with O_NONBLOCK, so
// opening a FIFO never waits for a writer, and checked with fstat on the open descriptor (no race
// between the check and the read); a FIFO, a socket, a device (/dev/zero) or a folder is refused.
// A file larger than its limit is refused before a byte is read, and the read stops at the limit
// even when the file grows meanwhile. The limits are in docs/bad-input.md.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hil::input {

/// Size limits [bytes] of the project's input files.
inline constexpr std::size_t kYamlFileMaxBytes = 1u << 20;  ///< scenario, world, parameters, faults, sweep
inline constexpr std::size_t kCsvFileMaxBytes = 4u << 20;   ///< a push profile CSV
inline constexpr std::size_t kReportFileMaxBytes = 16u << 20;  ///< a run's result.json, sweep.json (hil report)

/// A file that cannot be read as input. what() is the whole message, e.g.
///   "pushes.csv: not a regular file (a FIFO): the push CSV must be a regular file"
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole content of `path`, a regular file of at most `max_bytes` bytes. `what` names the file
/// in messages ("scenario file", "push CSV"). Throws InputFileError.
[[nodiscard]] std::string read_input_file(const std::string& path, std::size_t max_bytes,
                                          std::string_view what);

/// Opens `path` for reading with the same checks (a regular file; no size limit: the caller reads
/// it in bounded pieces). Returns the descriptor (O_CLOEXEC, blocking again). Throws InputFileError.
[[nodiscard]] int open_input_file(const std::string& path, std::string_view what);

/// "a FIFO", "a folder", "a character device", ... for a stat mode (messages).
[[nodiscard]] const char* file_kind(unsigned mode);

}  // namespace hil::input
