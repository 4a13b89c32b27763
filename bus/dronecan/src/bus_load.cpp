#include "hil/dronecan/bus_load.hpp"

#include <algorithm>
#include <array>

#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/standard_types.hpp"

namespace hil::dronecan {

double frame_time_us(std::size_t data_len, bool fd, bool brs, const BusTiming& timing,
                     bool extended) noexcept {
  const double nominal_us = 1e6 / timing.bitrate;
  if (!fd)
    return static_cast<double>(classic_frame_bits(std::min<std::size_t>(data_len, 8), extended)) * nominal_us;
  const FdFrameBits b = fd_frame_bits(bus::fd_round_up_len(std::min<std::size_t>(data_len, 64)), extended);
  const double data_us = brs ? 1e6 / timing.data_rate() : nominal_us;
  return static_cast<double>(b.nominal) * nominal_us + static_cast<double>(b.data) * data_us;
}

double frame_time_us(const bus::CanFrame& frame, const BusTiming& timing) noexcept {
  return frame_time_us(frame.len, frame.fd(), (frame.flags & bus::CanFrame::kBrs) != 0, timing,
                       frame.extended());
}

std::vector<std::size_t> transfer_frame_lengths(std::size_t payload_len, Transport t) {
  const std::size_t n = frames_for_payload(payload_len, t);
  const std::size_t per = frame_capacity(t) - 1;
  std::vector<std::size_t> lens;
  if (n == 1) {
    lens.push_back(payload_len + 1);
  } else {
    std::size_t left = payload_len + 2;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t chunk = std::min(per, left);
      left -= chunk;
      lens.push_back(chunk + 1);
    }
  }
  if (t == Transport::kFd)
    for (auto& l : lens) l = bus::fd_round_up_len(l);
  return lens;
}

double transfer_time_us(std::size_t payload_len, Transport t, const BusTiming& timing) {
  double us = 0;
  const bool fd = t == Transport::kFd;
  for (std::size_t len : transfer_frame_lengths(payload_len, t))
    us += frame_time_us(len, fd, fd && timing.data_rate() != timing.bitrate, timing);
  return us;
}

LoadReport compute_load(std::span<const ScheduleEntry> schedule, Transport t, const BusTiming& timing) {
  LoadReport r;
  for (const auto& e : schedule) {
    LoadLine l;
    l.entry = e;
    l.frames = frames_for_payload(e.payload_bytes, t);
    const double us = transfer_time_us(e.payload_bytes, t, timing);
    l.bits_per_transfer = us * 1e-6 * timing.bitrate;
    l.bits_per_second = l.bits_per_transfer * e.rate_hz;
    l.utilisation = l.bits_per_second / timing.bitrate;
    r.bits_per_second += l.bits_per_second;
    r.lines.push_back(l);
  }
  r.utilisation = r.bits_per_second / timing.bitrate;
  return r;
}

namespace {
template <class T>
std::size_t size_of(const T& m, Transport t) {
  std::array<uint8_t, T::kMaxBytesFd> buf{};
  return encode(m, buf, t);
}
}  // namespace

std::vector<ScheduleEntry> default_vehicle_schedule(Transport t) {
  RawCommand cmd;
  cmd.count = 4;
  const std::size_t raw = size_of(cmd, t);
  std::vector<ScheduleEntry> s = {
      {RawCommand::kFullName, 10, 500, raw},
      {InteractionState::kFullName, 10, 50, size_of(InteractionState{}, t)},
      {ImuSample::kFullName, 30, 500, size_of(ImuSample{}, t)},
      {MocapPose::kFullName, 31, 100, size_of(MocapPose{}, t)},
      {InteractionCommand::kFullName, 40, 10, size_of(InteractionCommand{}, t)},
  };
  for (uint8_t esc = 20; esc <= 23; ++esc)
    s.push_back({EscStatus::kFullName, esc, 20, size_of(EscStatus{}, t)});
  for (uint8_t node : {10, 20, 21, 22, 23, 30, 31, 40})
    s.push_back({NodeStatus::kFullName, node, 1, size_of(NodeStatus{}, t)});
  return s;
}

}  // namespace hil::dronecan
