// candump log files: the text format of can-utils' `candump -L`, read by canplayer, log2asc,
// log2long and every CAN tool:
//
//   (1436509052.249713) vcan0 1F334455#1122334455667788     extended data frame
//   (1436509052.249714) vcan0 123#DEAD                      base data frame
//   (1436509052.249715) vcan1 123##1AABB                    FD frame: '##', one hex digit of FD
//                                                           flags (1 = BRS, 2 = ESI), then data
//   (1436509052.249716) vcan0 123#R   /  123#R3             RTR, with an optional DLC digit 0..8
//   (1436509052.249717) vcan0 20000040#0000000000000000     error frame: CAN_ERR_FLAG | classes
//
// The timestamp is seconds.microseconds (CanFrame::timestamp_us, exactly 6 fraction digits); base
// identifiers have 3 hex digits, extended (and error frames) 8. Lines of several interfaces are
// mixed in one file in the order they were written. The reader also accepts '.' between data
// bytes, lowercase hex, a trailing "\r", and one trailing direction token " R" / " T" (as
// asc2log and `candump -x` write); anything else is an error with a named reason.
//
// Simulated time. A bus stamped with simulated time (simbus) is logged at kSimulatedEpochUs + t,
// not at t: candump tools take a timestamp of 0 seconds for "no time yet" (log2asc prints its header
// again for every frame of the first second and shifts every later time by 1 s). The simulated
// epoch is 10^9 s (2001-09-09T01:46:40Z), so the simulated seconds are the timestamp's last digits:
// (1000000012.345678) is t = 12.345678 s. CandumpReader gives back simulated time: a log whose first
// record lies within kSimulatedEpochSpanUs of the epoch (no real capture does) has the epoch
// subtracted from every record (time_base_us() says which).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hil/bus/can_frame.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {

/// Longest line the reader accepts, without its newline. The longest valid line is ~175 chars.
inline constexpr std::size_t kCandumpMaxLine = 256;
/// Longest interface name (IFNAMSIZ - 1).
inline constexpr std::size_t kCandumpMaxIfname = 15;
/// Buffer size that holds any line format_candump_line writes.
inline constexpr std::size_t kCandumpLineBuf = 200;

/// Writes one line, '\n' included, into `buf`; returns its length, or 0 if the frame cannot be
/// written (invalid frame, negative timestamp, interface name empty/too long/with spaces, buffer
/// too small). Never allocates.
[[nodiscard]] std::size_t format_candump_line(const CanFrame& f, std::string_view iface,
                                              std::span<char> buf) noexcept;

/// Why a line is not a candump line.
enum class CandumpError : uint8_t {
  kNone = 0,
  kBadTimestamp,    ///< not "(seconds.micros)" with 1..12 + 6 digits, or no space after it
  kBadInterface,    ///< missing, longer than 15 characters, or not followed by a space
  kBadId,           ///< not 3 or 8 hex digits before '#', or out of range
  kOddHex,          ///< data with an odd number of hex digits
  kBadHex,          ///< a character in the data that is not a hex digit or '.'
  kClassicTooLong,  ///< classic (or error) frame with more than 8 data bytes, or RTR DLC > 8
  kBadFdLength,     ///< FD frame whose byte count is not 0..8, 12, 16, 20, 24, 32, 48, 64
  kBadFdFlags,      ///< FD flags digit missing or not in 0..7, or FD on an error frame
  kBadRtr,          ///< RTR on an error frame
  kLineTooLong,     ///< more than kCandumpMaxLine characters
  kGarbage,         ///< trailing characters, NUL bytes, or a line that is not a frame at all
  kCount
};
inline constexpr std::size_t kCandumpErrorCount = static_cast<std::size_t>(CandumpError::kCount);
[[nodiscard]] const char* to_string(CandumpError e) noexcept;

struct CandumpRecord {
  CanFrame frame;  ///< timestamp_us from the line
  std::array<char, kCandumpMaxIfname + 1> iface_buf{};
  uint8_t iface_len = 0;
  char direction = 0;  ///< 'R', 'T', or 0 when the line has none
  uint64_t line = 0;   ///< 1-based line number (set by CandumpReader)
  [[nodiscard]] std::string_view iface() const noexcept { return {iface_buf.data(), iface_len}; }
};

/// Parses one line (without its '\n'). Never allocates, never throws.
[[nodiscard]] CandumpError parse_candump_line(std::string_view line, CandumpRecord& out) noexcept;

/// Appends frames to a candump log. Each line goes out with one write(2) as soon as it is
/// formatted (no user-space buffer), so a process killed at any point leaves every line it
/// wrote complete in the file. Never allocates after construction.
class CandumpWriter {
 public:
  /// Creates (or truncates) `path`. Throws std::runtime_error naming the path and the cause.
  explicit CandumpWriter(const std::string& path);
  /// Writes to an open descriptor (not closed by the writer), e.g. STDOUT_FILENO.
  explicit CandumpWriter(int fd) noexcept : fd_(fd), owns_fd_(false) {}
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  /// One line. kOk, kInvalidFrame (frame/iface/timestamp cannot be written; counted in
  /// rejected()), or kIoError (write failed; last_errno()).
  [[nodiscard]] Status write(const CanFrame& f, std::string_view iface) noexcept;

  [[nodiscard]] uint64_t lines() const noexcept { return lines_; }
  [[nodiscard]] uint64_t rejected() const noexcept { return rejected_; }
  [[nodiscard]] uint64_t write_errors() const noexcept { return write_errors_; }
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }

 private:
  int fd_ = -1;
  bool owns_fd_ = true;
  uint64_t lines_ = 0, rejected_ = 0, write_errors_ = 0;
  int last_errno_ = 0;
  std::array<char, kCandumpLineBuf> buf_{};
};

/// A malformed line in strict mode: what() is "file:line: reason".
class CandumpParseError : public std::runtime_error {
 public:
  CandumpParseError(const std::string& file, uint64_t line, CandumpError reason);
  [[nodiscard]] uint64_t line() const noexcept { return line_; }
  [[nodiscard]] CandumpError reason() const noexcept { return reason_; }

 private:
  uint64_t line_;
  CandumpError reason_;
};

inline constexpr int64_t kSimulatedEpochUs = 1'000'000'000'000'000;    ///< 10^9 s
inline constexpr int64_t kSimulatedEpochSpanUs = 100'000'000'000'000;  ///< 10^8 s, about three years
/// True if a log whose first record is stamped `first_us` is in simulated time (see the top).
[[nodiscard]] constexpr bool in_simulated_epoch(int64_t first_us) noexcept {
  return first_us >= kSimulatedEpochUs && first_us - kSimulatedEpochUs < kSimulatedEpochSpanUs;
}

/// Reads a candump log line by line. Blank lines are skipped. Timestamps of a log in simulated time
/// come back as simulated time (the epoch subtracted; see the top).
class CandumpReader {
 public:
  enum class Mode { kStrict, kLenient };
  /// Opens `path`, a regular file (a FIFO or a device is refused: throws std::runtime_error naming
  /// it; lines are read in bounded pieces, kCandumpMaxLine each). kStrict: next() throws CandumpParseError
  /// at the first bad line. kLenient: bad lines are skipped and counted by reason; the first
  /// kKeptMessages messages ("file:line: reason") are kept.
  explicit CandumpReader(const std::string& path, Mode mode = Mode::kStrict);
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  /// The next frame; false at the end of the file. Throws std::runtime_error on a read error.
  bool next(CandumpRecord& out);
  /// The next non-blank line, good or bad: true with `error` kNone and `out` filled, or with the
  /// reason the line is not a candump line (line() is its number); false at the end of the file.
  /// Neither mode's counting nor throwing applies; simulated time is given back as by next().
  bool next_line_record(CandumpRecord& out, CandumpError& error);

  static constexpr std::size_t kKeptMessages = 100;
  [[nodiscard]] uint64_t errors() const noexcept { return errors_; }
  [[nodiscard]] uint64_t errors(CandumpError reason) const noexcept {
    return by_reason_[static_cast<std::size_t>(reason)];
  }
  [[nodiscard]] const std::vector<std::string>& messages() const noexcept { return messages_; }
  [[nodiscard]] uint64_t line() const noexcept { return line_; }
  /// What is subtracted from every timestamp: kSimulatedEpochUs for a log in simulated time, else 0
  /// (decided at the first record; 0 before it).
  [[nodiscard]] int64_t time_base_us() const noexcept { return time_base_us_ < 0 ? 0 : time_base_us_; }

 private:
  // Reads the next line into [line, line + n), true at its end; false at the end of the file.
  // too_long: the line did not fit kCandumpMaxLine (its text is then cut).
  bool next_line(const char*& line, std::size_t& n, bool& too_long);

  static constexpr std::size_t kBufferBytes = 64 * 1024;
  std::string path_;
  int fd_ = -1;
  std::vector<char> buf_ = std::vector<char>(kBufferBytes);
  std::size_t pos_ = 0, end_ = 0;  // unread bytes: buf_[pos_, end_)
  bool eof_ = false;
  Mode mode_;
  uint64_t line_ = 0;
  uint64_t errors_ = 0;
  int64_t time_base_us_ = -1;  // -1: no record read yet
  std::array<uint64_t, kCandumpErrorCount> by_reason_{};
  std::vector<std::string> messages_;
};

/// Reads a whole log (strict mode) into a vector.
[[nodiscard]] std::vector<CandumpRecord> read_candump_file(const std::string& path);

}  // namespace hil::bus
