// candump log writer and reader; the format is described in candump.hpp.
#include "hil/bus/candump.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "sys_error.hpp"

namespace hil::bus {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr uint32_t kErrFlag = 0x20000000U;

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool valid_iface(std::string_view s) noexcept {
  if (s.empty() || s.size() > kCandumpMaxIfname) return false;
  for (char c : s)
    if (c <= ' ' || c == 0x7F) return false;
  return true;
}

// A tiny cursor over the line, for the parser.
struct Cur {
  std::string_view s;
  std::size_t i = 0;
  [[nodiscard]] bool end() const noexcept { return i >= s.size(); }
  [[nodiscard]] char peek() const noexcept { return end() ? '\0' : s[i]; }
};

}  // namespace

std::size_t format_candump_line(const CanFrame& f, std::string_view iface, std::span<char> buf) noexcept {
  if (!valid_iface(iface) || f.timestamp_us < 0 || buf.size() < kCandumpLineBuf) return 0;
  if (f.error() ? (f.fd() || f.rtr() || f.len > CanFrame::kMaxClassicLen || f.id > CanFrame::kMaxExtId)
                : validate(f) != FrameError::kNone)
    return 0;
  char* p = buf.data();
  int n = std::snprintf(p, buf.size(), "(%010lld.%06lld) ", static_cast<long long>(f.timestamp_us / 1000000),
                        static_cast<long long>(f.timestamp_us % 1000000));
  if (n <= 0) return 0;
  std::size_t k = static_cast<std::size_t>(n);
  std::memcpy(p + k, iface.data(), iface.size());
  k += iface.size();
  p[k++] = ' ';
  const uint32_t id = f.error() ? (f.id | kErrFlag) : f.id;
  const int digits = (f.error() || f.extended()) ? 8 : 3;
  for (int d = digits - 1; d >= 0; --d) p[k++] = kHex[(id >> (4 * d)) & 0xF];
  p[k++] = '#';
  if (f.fd()) {
    p[k++] = '#';
    p[k++] = kHex[((f.flags & CanFrame::kBrs) ? 1 : 0) | ((f.flags & CanFrame::kEsi) ? 2 : 0)];
  }
  if (f.rtr()) {
    p[k++] = 'R';
    if (f.len > 0) p[k++] = kHex[f.len];
  } else {
    for (std::size_t i = 0; i < f.len; ++i) {
      p[k++] = kHex[f.data[i] >> 4];
      p[k++] = kHex[f.data[i] & 0xF];
    }
  }
  p[k++] = '\n';
  return k;
}

const char* to_string(CandumpError e) noexcept {
  switch (e) {
    case CandumpError::kNone: return "valid";
    case CandumpError::kBadTimestamp:
      return "bad timestamp (expected '(seconds.microseconds) ' with 6 fraction digits)";
    case CandumpError::kBadInterface: return "bad interface name (1..15 characters, then a space)";
    case CandumpError::kBadId:
      return "bad identifier (3 hex digits <= 7FF, or 8 hex digits <= 1FFFFFFF or an error frame)";
    case CandumpError::kOddHex: return "odd number of hex digits in the data";
    case CandumpError::kBadHex: return "a data character that is not a hex digit";
    case CandumpError::kClassicTooLong: return "DLC > 8 on a classic frame";
    case CandumpError::kBadFdLength: return "bad FD length (not 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes)";
    case CandumpError::kBadFdFlags: return "bad FD flags (one hex digit 0..7 after '##'; no FD error frames)";
    case CandumpError::kBadRtr: return "RTR on an error frame";
    case CandumpError::kLineTooLong: return "line too long";
    case CandumpError::kGarbage: return "garbage (not a candump frame line, or trailing characters)";
    case CandumpError::kCount: break;
  }
  return "unknown candump error";
}

CandumpError parse_candump_line(std::string_view line, CandumpRecord& out) noexcept {
  if (line.size() > kCandumpMaxLine) return CandumpError::kLineTooLong;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.find('\0') != std::string_view::npos) return CandumpError::kGarbage;
  Cur c{line};
  out.frame = CanFrame{};
  out.direction = 0;

  // (seconds.micros)
  if (c.peek() != '(') return CandumpError::kBadTimestamp;
  ++c.i;
  int64_t sec = 0, usec = 0;
  std::size_t nd = 0;
  while (!c.end() && c.peek() >= '0' && c.peek() <= '9' && nd < 13) sec = sec * 10 + (c.s[c.i++] - '0'), ++nd;
  if (nd == 0 || nd > 12 || c.peek() != '.') return CandumpError::kBadTimestamp;
  ++c.i;
  nd = 0;
  while (!c.end() && c.peek() >= '0' && c.peek() <= '9' && nd < 7)
    usec = usec * 10 + (c.s[c.i++] - '0'), ++nd;
  if (nd != 6 || c.peek() != ')') return CandumpError::kBadTimestamp;
  ++c.i;
  if (c.peek() != ' ') return CandumpError::kBadTimestamp;
  ++c.i;
  out.frame.timestamp_us = sec * 1000000 + usec;

  // interface
  const std::size_t if0 = c.i;
  while (!c.end() && c.peek() != ' ') ++c.i;
  const std::string_view iface = line.substr(if0, c.i - if0);
  if (!valid_iface(iface) || c.peek() != ' ') return CandumpError::kBadInterface;
  std::memcpy(out.iface_buf.data(), iface.data(), iface.size());
  out.iface_buf[iface.size()] = '\0';
  out.iface_len = static_cast<uint8_t>(iface.size());
  ++c.i;

  // identifier
  const std::size_t id0 = c.i;
  uint32_t id = 0;
  while (!c.end() && hex_value(c.peek()) >= 0 && c.i - id0 < 9)
    id = (id << 4) | static_cast<uint32_t>(hex_value(c.s[c.i++]));
  const std::size_t digits = c.i - id0;
  if (c.peek() != '#' || (digits != 3 && digits != 8))
    return digits == 0 && c.peek() != '#' ? CandumpError::kGarbage : CandumpError::kBadId;
  ++c.i;
  CanFrame& f = out.frame;
  if (digits == 3) {
    if (id > CanFrame::kMaxStdId) return CandumpError::kBadId;
    f.id = id;
  } else if ((id & kErrFlag) != 0) {
    if ((id & 0xC0000000U) != 0) return CandumpError::kBadId;
    f.id = id & CanFrame::kMaxExtId;
    f.flags = CanFrame::kError;
  } else {
    if (id > CanFrame::kMaxExtId) return CandumpError::kBadId;
    f.id = id;
    f.flags = CanFrame::kExtended;
  }

  std::size_t max_len = CanFrame::kMaxClassicLen;
  if (c.peek() == '#') {  // FD
    ++c.i;
    const int fl = hex_value(c.peek());
    if (f.error() || fl < 0 || fl > 7) return CandumpError::kBadFdFlags;
    ++c.i;
    f.flags |= static_cast<uint8_t>(CanFrame::kFd | ((fl & 1) ? CanFrame::kBrs : 0) |
                                    ((fl & 2) ? CanFrame::kEsi : 0));
    max_len = CanFrame::kMaxFdLen;
  } else if (c.peek() == 'R' || c.peek() == 'r') {
    if (f.error()) return CandumpError::kBadRtr;
    ++c.i;
    f.flags |= CanFrame::kRtr;
    const int dlc = hex_value(c.peek());
    if (dlc >= 0) {
      if (dlc > 8) return CandumpError::kClassicTooLong;
      f.len = static_cast<uint8_t>(dlc);
      ++c.i;
    }
  }

  if (!f.rtr()) {
    std::size_t len = 0;
    while (!c.end() && c.peek() != ' ') {
      if (c.peek() == '.') {
        ++c.i;
        continue;
      }
      const int hi = hex_value(c.peek());
      if (hi < 0) return CandumpError::kBadHex;
      ++c.i;
      if (c.end() || c.peek() == ' ' || c.peek() == '.') return CandumpError::kOddHex;
      const int lo = hex_value(c.peek());
      if (lo < 0) return CandumpError::kBadHex;
      ++c.i;
      if (len >= max_len) return f.fd() ? CandumpError::kBadFdLength : CandumpError::kClassicTooLong;
      f.data[len++] = static_cast<uint8_t>(hi << 4 | lo);
    }
    if (f.fd() && !is_valid_fd_len(len)) return CandumpError::kBadFdLength;
    f.len = static_cast<uint8_t>(len);
  }

  // optional direction token
  if (!c.end()) {
    if (c.peek() != ' ') return CandumpError::kGarbage;
    ++c.i;
    if (c.i + 1 != line.size() || (c.peek() != 'R' && c.peek() != 'T')) return CandumpError::kGarbage;
    out.direction = c.peek();
  }
  return CandumpError::kNone;
}

CandumpWriter::CandumpWriter(const std::string& path)
    : fd_(open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
  if (fd_ < 0) throw std::runtime_error("candump log " + path + ": cannot create: " + errno_text(errno));
}

CandumpWriter::~CandumpWriter() {
  if (owns_fd_ && fd_ >= 0) close(fd_);
}

Status CandumpWriter::write(const CanFrame& f, std::string_view iface) noexcept {
  const std::size_t n = format_candump_line(f, iface, buf_);
  if (n == 0) {
    ++rejected_;
    return Status::kInvalidFrame;
  }
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, buf_.data() + done, n - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      last_errno_ = errno;
      ++write_errors_;
      return Status::kIoError;
    }
    done += static_cast<std::size_t>(w);
  }
  ++lines_;
  return Status::kOk;
}

CandumpParseError::CandumpParseError(const std::string& file, uint64_t line, CandumpError reason)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + to_string(reason)),
      line_(line),
      reason_(reason) {}

CandumpReader::CandumpReader(const std::string& path, Mode mode) : path_(path), mode_(mode) {
  // O_NONBLOCK: opening a FIFO does not wait for a writer; fstat on the descriptor then refuses
  // anything but a regular file (a FIFO never ends, nor does /dev/zero).
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("candump log " + path + ": cannot open: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("candump log " + path + ": not a regular file (a FIFO, a device or a folder)");
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) (void)::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
}

bool CandumpReader::next_line_record(CandumpRecord& out, CandumpError& error) {
  for (;;) {
    const char* p = nullptr;
    std::size_t n = 0;
    bool too_long = false;
    if (!next_line(p, n, too_long)) return false;
    ++line_;
    std::string_view text(p, too_long ? std::min(n, kCandumpMaxLine) : n);
    if (text.find_first_not_of(" \t\r") == std::string_view::npos && !too_long) continue;  // blank line
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    error = too_long ? CandumpError::kLineTooLong : parse_candump_line(text, out);
    out.line = line_;
    if (error == CandumpError::kNone) {
      if (time_base_us_ < 0)
        time_base_us_ = in_simulated_epoch(out.frame.timestamp_us) ? kSimulatedEpochUs : 0;
      out.frame.timestamp_us -= time_base_us_;
    }
    return true;
  }
}

CandumpReader::~CandumpReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool CandumpReader::next_line(const char*& line, std::size_t& n, bool& too_long) {
  too_long = false;
  bool skipping = false;  // inside a line longer than the buffer: drop bytes up to its newline
  for (;;) {
    const char* base = buf_.data();
    if (const void* nl = pos_ < end_ ? std::memchr(base + pos_, '\n', end_ - pos_) : nullptr) {
      const std::size_t at = static_cast<std::size_t>(static_cast<const char*>(nl) - base);
      line = base + pos_;
      n = skipping ? 0 : at - pos_;
      too_long = too_long || n > kCandumpMaxLine;
      pos_ = at + 1;
      return true;
    }
    if (eof_) {
      if (pos_ == end_ && !skipping) return false;
      line = base + pos_;  // the last line has no newline
      n = skipping ? 0 : end_ - pos_;
      too_long = too_long || n > kCandumpMaxLine;
      pos_ = end_;
      return true;
    }
    if (pos_ == 0 && end_ == buf_.size()) {  // no newline in a full buffer: a very long line
      skipping = too_long = true;
      end_ = 0;
    } else if (pos_ > 0) {
      std::memmove(buf_.data(), base + pos_, end_ - pos_);
      end_ -= pos_;
      pos_ = 0;
    }
    const ssize_t got = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("candump log " + path_ + ":" + std::to_string(line_ + 1) +
                               ": read error: " + errno_text(errno));
    }
    if (got == 0) eof_ = true;
    end_ += static_cast<std::size_t>(got);
  }
}

bool CandumpReader::next(CandumpRecord& out) {
  for (;;) {
    const char* p = nullptr;
    std::size_t n = 0;
    bool too_long = false;
    if (!next_line(p, n, too_long)) return false;
    ++line_;
    std::string_view text(p, too_long ? std::min(n, kCandumpMaxLine) : n);
    if (text.find_first_not_of(" \t\r") == std::string_view::npos && !too_long) continue;  // blank line
    const CandumpError e = too_long ? CandumpError::kLineTooLong : parse_candump_line(text, out);
    if (e == CandumpError::kNone) {
      out.line = line_;
      if (time_base_us_ < 0)
        time_base_us_ = in_simulated_epoch(out.frame.timestamp_us) ? kSimulatedEpochUs : 0;
      out.frame.timestamp_us -= time_base_us_;
      return true;
    }
    if (mode_ == Mode::kStrict) throw CandumpParseError(path_, line_, e);
    ++errors_;
    ++by_reason_[static_cast<std::size_t>(e)];
    if (messages_.size() < kKeptMessages) messages_.push_back(CandumpParseError(path_, line_, e).what());
  }
}

std::vector<CandumpRecord> read_candump_file(const std::string& path) {
  CandumpReader r(path);
  std::vector<CandumpRecord> v;
  CandumpRecord rec;
  while (r.next(rec)) v.push_back(rec);
  return v;
}

}  // namespace hil::bus
