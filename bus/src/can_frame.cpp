#include "hil/bus/can_frame.hpp"

#include <algorithm>
#include <cstdio>

namespace hil::bus {

CanFrame CanFrame::make_ext(uint32_t id, std::span<const uint8_t> bytes, bool fd) noexcept {
  CanFrame f;
  f.id = id & kMaxExtId;
  f.flags = kExtended | (fd ? kFd : 0);
  f.len = static_cast<uint8_t>(std::min(bytes.size(), fd ? kMaxFdLen : kMaxClassicLen));
  std::copy_n(bytes.begin(), f.len, f.data.begin());
  return f;
}

const char* to_string(FrameError e) noexcept {
  switch (e) {
    case FrameError::kNone: return "valid";
    case FrameError::kStdIdTooLarge: return "base frame identifier above 0x7FF";
    case FrameError::kExtIdTooLarge: return "extended frame identifier above 0x1FFFFFFF";
    case FrameError::kClassicTooLong: return "classic frame with more than 8 data bytes";
    case FrameError::kFdBadLength: return "FD frame length is not one of 0..8,12,16,20,24,32,48,64";
    case FrameError::kFdWithRtr: return "RTR flag on an FD frame";
    case FrameError::kFdFlagsOnClassic: return "BRS/ESI flag on a classic frame";
    case FrameError::kUnknownFlags: return "undefined flag bits set";
  }
  return "unknown frame error";
}

FrameError validate(const CanFrame& f) noexcept {
  constexpr uint8_t kKnown = CanFrame::kExtended | CanFrame::kRtr | CanFrame::kError | CanFrame::kFd |
                             CanFrame::kBrs | CanFrame::kEsi;
  if ((f.flags & ~kKnown) != 0) return FrameError::kUnknownFlags;
  if (f.extended() ? f.id > CanFrame::kMaxExtId : f.id > CanFrame::kMaxStdId)
    return f.extended() ? FrameError::kExtIdTooLarge : FrameError::kStdIdTooLarge;
  if (f.fd()) {
    if (f.rtr()) return FrameError::kFdWithRtr;
    if (!is_valid_fd_len(f.len)) return FrameError::kFdBadLength;
  } else {
    if ((f.flags & (CanFrame::kBrs | CanFrame::kEsi)) != 0) return FrameError::kFdFlagsOnClassic;
    if (f.len > CanFrame::kMaxClassicLen) return FrameError::kClassicTooLong;
  }
  return FrameError::kNone;
}

std::size_t fd_round_up_len(std::size_t n) noexcept {
  constexpr std::size_t kLens[] = {12, 16, 20, 24, 32, 48, 64};
  if (n <= 8) return n;
  for (std::size_t l : kLens)
    if (n <= l) return l;
  return 64;
}

uint8_t fd_len_to_dlc(std::size_t n) noexcept {
  if (n <= 8) return static_cast<uint8_t>(n);
  if (n <= 12) return 9;
  if (n <= 16) return 10;
  if (n <= 20) return 11;
  if (n <= 24) return 12;
  if (n <= 32) return 13;
  if (n <= 48) return 14;
  return 15;
}

std::size_t fd_dlc_to_len(uint8_t dlc) noexcept {
  constexpr std::size_t kLen[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return kLen[dlc & 0x0F];
}

bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
  return a.id == b.id && a.flags == b.flags && a.len == b.len &&
         std::equal(a.data.begin(), a.data.begin() + std::min<std::size_t>(a.len, CanFrame::kMaxFdLen),
                    b.data.begin());
}

std::string to_string(const CanFrame& f) {
  char buf[8 + 3 + 2 * CanFrame::kMaxFdLen + 1];
  int n = f.extended() ? std::snprintf(buf, sizeof buf, "%08X", f.id) : std::snprintf(buf, sizeof buf, "%03X", f.id);
  std::string s(buf, static_cast<std::size_t>(n));
  s += f.fd() ? "##" : "#";
  if (f.fd()) {
    const unsigned fl = ((f.flags & CanFrame::kBrs) ? 1U : 0U) | ((f.flags & CanFrame::kEsi) ? 2U : 0U);
    s += "0123456789ABCDEF"[fl];
  }
  if (f.rtr()) {
    s += 'R';
    return s;
  }
  for (std::size_t i = 0; i < std::min<std::size_t>(f.len, CanFrame::kMaxFdLen); ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

}  // namespace hil::bus
