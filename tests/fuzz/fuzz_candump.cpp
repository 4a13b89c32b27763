// libFuzzer target: the candump log reader.
//
// The input is a log file: every line goes to parse_candump_line, and the whole input to a
// CandumpReader in lenient mode (through a memfd, so the reader's own line splitting, long-line and
// NUL handling run too). Invariants (trap on violation): a line that parses is a valid frame whose
// formatted line parses back to the same frame and interface; the reader counts every bad line by
// exactly one reason; strict mode throws exactly when lenient mode counted an error.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "hil/bus/candump.hpp"

namespace {

using namespace hil::bus;

bool same(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.flags == b.flags && a.len == b.len && a.timestamp_us == b.timestamp_us &&
         std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

void check_line(std::string_view line) {
  CandumpRecord r;
  if (parse_candump_line(line, r) != CandumpError::kNone) return;
  if (validate(r.frame) != FrameError::kNone && !r.frame.error()) __builtin_trap();
  char buf[kCandumpLineBuf];
  const std::size_t n = format_candump_line(r.frame, r.iface(), buf);
  if (n == 0) __builtin_trap();  // whatever parses can be written again
  CandumpRecord back;
  if (parse_candump_line(std::string_view(buf, n - 1), back) != CandumpError::kNone) __builtin_trap();
  if (!same(r.frame, back.frame) || r.iface() != back.iface()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t lines = 0;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    if (!(nl == std::string_view::npos && line.empty())) ++lines;
    check_line(line);
    if (nl == std::string_view::npos) break;
    pos = nl + 1;
  }

  static const int fd = memfd_create("fuzz_candump", 0);
  if (fd < 0) return 0;
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) return 0;
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  uint64_t frames = 0, errors = 0;
  {
    CandumpReader lenient(path, CandumpReader::Mode::kLenient);
    CandumpRecord r;
    while (lenient.next(r)) {
      ++frames;
      if (r.line == 0 || r.line > lenient.line()) __builtin_trap();
    }
    errors = lenient.errors();
    uint64_t by_reason = 0;
    for (std::size_t i = 1; i < kCandumpErrorCount; ++i)
      by_reason += lenient.errors(static_cast<CandumpError>(i));
    if (by_reason != errors) __builtin_trap();
    if (frames + errors > lenient.line()) __builtin_trap();
  }
  bool threw = false;
  try {
    CandumpReader strict(path, CandumpReader::Mode::kStrict);
    CandumpRecord r;
    while (strict.next(r)) {
    }
  } catch (const CandumpParseError&) {
    threw = true;
  }
  if (threw != (errors > 0)) __builtin_trap();
  (void)lines;
  return 0;
}
