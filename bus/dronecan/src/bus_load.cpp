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

std::vector<ScheduleEntry> vehicle_schedule(const VehicleRates& r, Transport t) {
  RawCommand cmd;
  cmd.count = 4;
  std::vector<ScheduleEntry> s;
  auto add = [&](std::string_view name, int node, double hz, std::size_t bytes) {
    if (hz > 0) s.push_back({name, static_cast<uint8_t>(node), hz, bytes});
  };
  add(RawCommand::kFullName, r.controller, r.imu_hz, size_of(cmd, t));
  add(InteractionState::kFullName, r.controller, r.state_hz, size_of(InteractionState{}, t));
  add(ImuSample::kFullName, r.imu, r.imu_hz, size_of(ImuSample{}, t));
  add(MocapPose::kFullName, r.mocap, r.mocap_hz, size_of(MocapPose{}, t));
  add(InteractionCommand::kFullName, r.ground_station, r.command_hz, size_of(InteractionCommand{}, t));
  for (int i = 0; i < r.esc_count; ++i)
    add(EscStatus::kFullName, r.esc_first + i, r.esc_status_hz, size_of(EscStatus{}, t));
  const std::size_t status = size_of(NodeStatus{}, t);
  add(NodeStatus::kFullName, r.controller, r.controller_status_hz, status);
  for (int i = 0; i < r.esc_count; ++i) add(NodeStatus::kFullName, r.esc_first + i, r.node_status_hz, status);
  for (int node : {r.imu, r.mocap, r.ground_station})
    add(NodeStatus::kFullName, node, r.node_status_hz, status);
  return s;
}

}  // namespace hil::dronecan
