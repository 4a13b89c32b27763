#include "vehicle/controller_link.hpp"

#include <time.h>

#include <stdexcept>
#include <variant>

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// Responses to `client`, the server's NodeStatus, and every ImuSample (the plant's clock).
std::vector<bus::CanFilter> filters(const LinkOptions& o, const dc::DataTypeIds& ids) {
  std::vector<bus::CanFilter> f;
  const uint32_t resp = (0U << 15) | (static_cast<uint32_t>(o.client) << 8) | 0x80U;
  f.push_back(bus::CanFilter::extended(resp, (1U << 15) | (0x7FU << 8) | 0x80U));
  const uint32_t ns = (static_cast<uint32_t>(dc::NodeStatus::kDefaultDtid) << 8) | o.server;
  f.push_back(bus::CanFilter::extended(ns, (0xFFFFU << 8) | 0x80U | 0x7FU));
  const uint32_t imu = static_cast<uint32_t>(dc::dtid_of<dc::ImuSample>(ids)) << 8;
  f.push_back(bus::CanFilter::extended(imu, (0xFFFFU << 8) | 0x80U));
  return f;
}

bool is_imu_frame(const bus::CanFrame& f, const dc::DataTypeIds& ids) {
  if (!f.extended()) return false;
  const dc::CanId id = dc::parse_can_id(f.id);
  return id.kind == dc::TransferKind::kMessage && id.data_type_id == dc::dtid_of<dc::ImuSample>(ids);
}

}  // namespace

ControllerLink::ControllerLink(const LinkOptions& o)
    : o_(o),
      rx_({.local_node_id = o.client,
           .transport = o.fd ? dc::Transport::kFd : dc::Transport::kClassic,
           .ids = {}}),
      client_(o.client, o.fd ? dc::Transport::kFd : dc::Transport::kClassic, dc::kPriorityLow) {
  if (o.server < 1 || o.server > dc::kMaxNodeId || o.client < 1 || o.client > dc::kMaxNodeId ||
      o.server == o.client)
    throw std::runtime_error("controller link: node IDs must be in 1..127 and differ (server " +
                             std::to_string(o.server) + ", this tool " + std::to_string(o.client) + ")");
  bus::BusOptions bo;
  bo.fd = o.fd;
  bo.filters = filters(o, ids_);
  try {
    bus_ = bus::open_bus(o.bus, bo);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot open bus '" + o.bus + "': " + e.what());
  }
}

const dc::Receiver::Event* ControllerLink::take(const bus::CanFrame& f) {
  if (is_imu_frame(f, ids_)) return nullptr;
  const dc::Receiver::Event& ev = rx_.on_frame(f, monotonic_us());
  if (!ev.has_message()) return nullptr;
  const dc::CanId& id = ev.transfer.can_id;
  if (id.source_node_id != o_.server) return nullptr;
  if (const auto* ns = std::get_if<dc::NodeStatus>(&ev.message)) {
    note_status(*ns);
    return nullptr;
  }
  // A GetNodeInfo answer carries the server's NodeStatus too.
  if (const auto* info = std::get_if<dc::GetNodeInfoResponse>(&ev.message)) note_status(info->status);
  return id.kind == dc::TransferKind::kResponse ? &ev : nullptr;
}

void ControllerLink::note_status(const dc::NodeStatus& ns) {
  if (live_.seen && ns.uptime_sec < live_.last.uptime_sec) {
    live_.went_back = true;
    live_.uptime_before = live_.last.uptime_sec;
    live_.uptime_after = ns.uptime_sec;
  }
  live_.seen = true;
  live_.last = ns;
  live_.last_wall_us = monotonic_us();
}

bool ControllerLink::wait_for_server(int64_t timeout_us) {
  const int64_t end = monotonic_us() + timeout_us;
  const bool had = live_.seen;
  const int64_t since = live_.last_wall_us;
  bus::CanFrame f;
  for (;;) {
    if (live_.seen && (!had || live_.last_wall_us != since)) return true;
    const int64_t left = end - monotonic_us();
    if (left <= 0) return false;
    const bus::Status s = bus_->receive(f, std::min<int64_t>(left, 50'000));
    if (s == bus::Status::kOk) (void)take(f);
  }
}

void ControllerLink::poll() {
  bus::CanFrame f;
  for (int n = 0; n < 100'000; ++n) {
    if (bus_->receive(f, 0) != bus::Status::kOk) return;
    (void)take(f);
  }
}

std::optional<int64_t> ControllerLink::wait_for_imu_sample(int64_t timeout_us) {
  const int64_t end = monotonic_us() + timeout_us;
  bus::CanFrame f;
  for (;;) {
    const int64_t left = end - monotonic_us();
    if (left <= 0) return std::nullopt;
    const bus::Status s = bus_->receive(f, std::min<int64_t>(left, 50'000));
    if (s != bus::Status::kOk) continue;
    if (is_imu_frame(f, ids_)) return monotonic_us();
    (void)take(f);
  }
}

template <class Rs, class Rq>
std::optional<Rs> ControllerLink::call(uint16_t dtid, const Rq& rq) {
  std::array<bus::CanFrame, dc::kServiceMaxFrames<dc::GetSetRequest>> frames{};
  for (int attempt = 0; attempt < std::max(1, o_.attempts); ++attempt) {
    const dc::EncodeResult r = client_.request(o_.server, dtid, rq, frames);
    if (!r.ok()) throw std::runtime_error(std::string("cannot encode a request: ") + dc::to_string(r.status));
    const uint8_t tid = client_.last_transfer_id();
    const int64_t t0 = monotonic_us();
    std::size_t sent = 0;
    const bus::Status st = bus_->send_burst(std::span<const bus::CanFrame>(frames.data(), r.frames), sent);
    if (st != bus::Status::kOk && sent < r.frames)
      throw std::runtime_error("cannot send on '" + o_.bus + "': " + std::string(bus::to_string(st)));
    const int64_t end = t0 + o_.timeout_us;
    bus::CanFrame f;
    for (;;) {
      const int64_t left = end - monotonic_us();
      if (left <= 0) break;
      if (bus_->receive(f, std::min<int64_t>(left, 50'000)) != bus::Status::kOk) continue;
      const dc::Receiver::Event* ev = take(f);
      if (ev == nullptr || ev->transfer.can_id.data_type_id != dtid || ev->transfer.transfer_id != tid)
        continue;
      if (const auto* rs = std::get_if<Rs>(&ev->message)) {
        rtt_us_.push_back(static_cast<double>(monotonic_us() - t0));
        return *rs;
      }
    }
  }
  return std::nullopt;
}

std::optional<dc::GetNodeInfoResponse> ControllerLink::node_info() {
  return call<dc::GetNodeInfoResponse>(dc::GetNodeInfoRequest::kDefaultDtid, dc::GetNodeInfoRequest{});
}

std::optional<dc::GetSetResponse> ControllerLink::get(std::string_view name) {
  dc::GetSetRequest rq;
  rq.set_name(name);
  return call<dc::GetSetResponse>(dc::GetSetRequest::kDefaultDtid, rq);
}

std::optional<dc::GetSetResponse> ControllerLink::get_index(uint16_t index) {
  dc::GetSetRequest rq;
  rq.index = index;
  return call<dc::GetSetResponse>(dc::GetSetRequest::kDefaultDtid, rq);
}

std::optional<dc::GetSetResponse> ControllerLink::set(std::string_view name, const dc::ParamValue& v) {
  dc::GetSetRequest rq;
  rq.set_name(name);
  rq.value = v;
  return call<dc::GetSetResponse>(dc::GetSetRequest::kDefaultDtid, rq);
}

std::optional<dc::ExecuteOpcodeResponse> ControllerLink::execute(uint8_t opcode) {
  return call<dc::ExecuteOpcodeResponse>(dc::ExecuteOpcodeRequest::kDefaultDtid,
                                         dc::ExecuteOpcodeRequest{opcode, 0});
}

std::optional<dc::RestartNodeResponse> ControllerLink::restart(uint64_t magic_number) {
  return call<dc::RestartNodeResponse>(dc::RestartNodeRequest::kDefaultDtid,
                                       dc::RestartNodeRequest{magic_number});
}

std::optional<dc::SessionResponse> ControllerLink::session(uint8_t opcode) {
  return call<dc::SessionResponse>(dc::dtid_of<dc::SessionRequest>(ids_), dc::SessionRequest{opcode});
}

}  // namespace hil::harness
