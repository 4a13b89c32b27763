#include "hil/plant_app/nodes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <variant>

namespace hil::plant_app {
namespace {

using bus::CanFilter;
using bus::CanFrame;
using bus::Status;
namespace dc = hil::dronecan;

// Priorities: the sensor that starts the control cycle and the pose it uses are high, the
// periodic device reports medium, NodeStatus low (its Publisher's default).
constexpr uint8_t kImuPriority = dc::kPriorityHigh;
constexpr uint8_t kMocapPriority = dc::kPriorityHigh + 1;
constexpr uint8_t kDevicePriority = dc::kPriorityMedium;

std::array<float, 3> f3(const plant::Vec3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

dc::Wrench to_wire(const plant::WrenchSample& s) {
  dc::Wrench w;
  w.timestamp_us = s.t_us;
  w.force_S = f3(s.force_N);
  w.torque_S = f3(s.torque_N_m);
  return w;
}

std::array<dc::Publisher<dc::EscStatus>, plant::kNumRotors> make_esc_pubs(const NodesConfig& c) {
  auto p = [&](int i) {
    return dc::Publisher<dc::EscStatus>(static_cast<uint8_t>(c.ids.esc_first + i),
                                        dc::EscStatus::kDefaultDtid, kDevicePriority, c.transport);
  };
  return {p(0), p(1), p(2), p(3)};
}

// Filter for message type `dtid` from `source` (0 = any source).
CanFilter message_filter(uint16_t dtid, uint8_t source) {
  const uint32_t id = (uint32_t{dtid} << 8) | source;
  const uint32_t mask = (0xFFFFu << 8) | 0x80u | (source != 0 ? 0x7Fu : 0u);
  return CanFilter::extended(id, mask);
}

// Filter for service requests of `dtid` addressed to `dest`.
CanFilter request_filter(uint16_t dtid, uint8_t dest) {
  const uint32_t id = (uint32_t{dtid} << 16) | (1u << 15) | (uint32_t{dest} << 8) | 0x80u;
  const uint32_t mask = (0xFFu << 16) | (1u << 15) | (0x7Fu << 8) | 0x80u;
  return CanFilter::extended(id, mask);
}

}  // namespace

const char* to_string(TxKind k) noexcept {
  switch (k) {
    case TxKind::kNodeStatus: return "uavcan.protocol.NodeStatus";
    case TxKind::kEscStatus: return "uavcan.equipment.esc.Status";
    case TxKind::kImuSample: return "hil.sensors.ImuSample";
    case TxKind::kMocapPose: return "hil.sensors.MocapPose";
    case TxKind::kInteractionCommand: return "hil.interaction.Command";
    case TxKind::kWrench: return "hil.sensors.Wrench";
    case TxKind::kGetNodeInfoResponse: return "uavcan.protocol.GetNodeInfo.Response";
    case TxKind::kFaultFlood: return "fault.flood";
    case TxKind::kCount: break;
  }
  return "?";
}

const char* to_string(RxKind k) noexcept {
  switch (k) {
    case RxKind::kRawCommand: return "uavcan.equipment.esc.RawCommand";
    case RxKind::kNodeStatus: return "uavcan.protocol.NodeStatus";
    case RxKind::kGetNodeInfoRequest: return "uavcan.protocol.GetNodeInfo.Request";
    case RxKind::kOther: return "other";
    case RxKind::kCount: break;
  }
  return "?";
}

BusPort::BusPort(bus::Transport& transport, const dc::Receiver::Config& rx_config)
    : transport_(&transport), receiver_(rx_config) {}

Status BusPort::send(TxKind kind, std::span<const CanFrame> frames) noexcept {
  return hook_ != nullptr ? hook_->on_send(*this, kind, frames) : send_direct(kind, frames);
}

Status BusPort::queue(TxKind kind, std::span<const CanFrame> frames) noexcept {
  return hook_ != nullptr ? hook_->on_queue(*this, kind, frames) : queue_direct(kind, frames);
}

Status BusPort::send_direct(TxKind kind, std::span<const CanFrame> frames) noexcept {
  const auto k = static_cast<std::size_t>(kind);
  for (const CanFrame& f : frames) {
    const Status s = transport_->send(f);
    if (s != Status::kOk) {
      ++counters.tx_failed_transfers[k];
      counters.last_tx_failure = s;
      return s;
    }
    ++counters.tx_frames[k];
  }
  ++counters.tx_transfers[k];
  return Status::kOk;
}

Status BusPort::queue_direct(TxKind kind, std::span<const CanFrame> frames) noexcept {
  Status s = Status::kOk;
  if (n_frames_ + frames.size() > kBurstFrames || n_transfers_ == kBurstTransfers) s = flush();
  if (frames.size() > kBurstFrames)
    return send_direct(kind, frames);  // cannot happen: kBurstFrames > any transfer
  std::copy(frames.begin(), frames.end(), burst_.begin() + static_cast<std::ptrdiff_t>(n_frames_));
  n_frames_ += frames.size();
  queued_[n_transfers_++] = {kind, static_cast<uint16_t>(frames.size())};
  return s;
}

Status BusPort::flush() noexcept {
  if (n_frames_ == 0) return Status::kOk;
  std::size_t sent = 0;
  const Status s = transport_->send_burst(std::span<const CanFrame>(burst_.data(), n_frames_), sent);
  std::size_t first = 0;
  for (std::size_t i = 0; i < n_transfers_; ++i) {
    const auto k = static_cast<std::size_t>(queued_[i].kind);
    const std::size_t n = queued_[i].frames;
    if (first + n <= sent) {
      ++counters.tx_transfers[k];
      counters.tx_frames[k] += n;
    } else {
      ++counters.tx_failed_transfers[k];  // not (or partly) sent: receivers drop a partial transfer
      if (sent > first) counters.tx_frames[k] += sent - first;
    }
    first += n;
  }
  if (s != Status::kOk) counters.last_tx_failure = s;
  n_frames_ = 0;
  n_transfers_ = 0;
  return s;
}

std::vector<CanFilter> vehicle_filters(const NodeIds& ids, std::span<const uint8_t> local_nodes) {
  std::vector<CanFilter> f;
  f.push_back(message_filter(dc::RawCommand::kDefaultDtid, 0));
  f.push_back(message_filter(dc::NodeStatus::kDefaultDtid, ids.controller));
  for (uint8_t n : local_nodes) f.push_back(request_filter(dc::GetNodeInfoRequest::kDefaultDtid, n));
  return f;
}

std::vector<CanFilter> instrument_filters(std::span<const uint8_t> local_nodes) {
  std::vector<CanFilter> f;
  for (uint8_t n : local_nodes) f.push_back(request_filter(dc::GetNodeInfoRequest::kDefaultDtid, n));
  return f;
}

PlantNodes::PlantNodes(const plant::World& world, const NodesConfig& config, BusPort& vehicle,
                       BusPort* instrument)
    : config_(config),
      vehicle_(&vehicle),
      instrument_(instrument),
      esc_pub_(make_esc_pubs(config)),
      imu_pub_(config.ids.imu, dc::dtid_of<dc::ImuSample>(config.dtids), kImuPriority, config.transport),
      mocap_pub_(config.ids.mocap, dc::dtid_of<dc::MocapPose>(config.dtids), kMocapPriority,
                 config.transport),
      gs_pub_(config.ids.ground_station, dc::dtid_of<dc::InteractionCommand>(config.dtids), kDevicePriority,
              config.transport),
      gs_(world, config.gs_repeat_period_us) {
  const NodeIds& ids = config.ids;
  wall_sensor_node_.assign(world.walls.size(), -1);
  const std::vector<PlantNodeId> plan = plant_node_ids(world, ids, instrument_ != nullptr);
  if (instrument_ != nullptr) {
    for (std::size_t w = 0; w < world.walls.size(); ++w) {
      // Walls without a sensor get a publisher too (never used), with the ID of their slot.
      uint8_t id = ids.wall_ft_first;
      for (const PlantNodeId& n : plan)
        if (n.role == PlantNodeId::Role::kWallFt && n.index == static_cast<int>(w)) id = n.id;
      wall_pub_.emplace_back(id, dc::dtid_of<dc::Wrench>(config.dtids), kDevicePriority, config.transport);
    }
  }
  using Role = PlantNodeId::Role;
  for (const PlantNodeId& n : plan) {
    Node& node = add_node(n.id, n.instrument() ? instrument_ : vehicle_, n.name);
    const int at = static_cast<int>(nodes_.size() - 1);
    switch (n.role) {
      case Role::kWallFt: wall_sensor_node_[static_cast<std::size_t>(n.index)] = at; break;
      case Role::kHandFt:
        hand_pub_.emplace(n.id, dc::dtid_of<dc::Wrench>(config.dtids), kDevicePriority, config.transport);
        hand_node_ = at;
        break;
      case Role::kEsc: esc_nodes_[static_cast<std::size_t>(n.index)] = &node; break;
      case Role::kImu: imu_node_ = &node; break;
      case Role::kMocap: mocap_node_ = &node; break;
      case Role::kGroundStation: gs_node_ = &node; break;
    }
  }
  for (const auto& [id, health] : config.health) {
    bool found = false;
    for (auto& n : nodes_)
      if (n->id == id) {
        n->status.status.health = health;
        found = true;
      }
    if (!found)
      throw std::invalid_argument("--node-health: node " + std::to_string(id) + " is not played here");
  }
  for (const uint8_t id : config.disabled) {
    bool found = false;
    for (auto& n : nodes_)
      if (n->id == id) {
        n->enabled = false;
        found = true;
      }
    if (!found)
      throw std::invalid_argument("--disable-node: node " + std::to_string(id) + " is not played here");
  }

  // Node IDs must be unique on each bus (a shared bus counts as one).
  if (const uint8_t dup = duplicate_node_id(plan, ids); dup != 0)
    throw std::invalid_argument("node ID " + std::to_string(dup) + " used twice");
  for (const auto& n : nodes_)
    if (n->enabled) (n->port == vehicle_ ? vehicle_nodes_ : instrument_nodes_).push_back(n->id);
}

std::vector<PlantNodeId> plant_node_ids(const plant::World& world, const NodeIds& ids, bool instrument_bus) {
  std::vector<PlantNodeId> out;
  if (instrument_bus) {
    // The first wall with a sensor is wall_ft_first, further ones wall_ft_first + 2, + 3, ... (the
    // hand sensor has wall_ft_first + 1).
    int k = 0;
    for (std::size_t w = 0; w < world.walls.size(); ++w) {
      if (!world.walls[w].ft_sensor) continue;
      const auto id = static_cast<uint8_t>(k == 0 ? ids.wall_ft_first : ids.wall_ft_first + 1 + k);
      out.push_back(
          {id, "org.hil.plant.wall_ft" + std::to_string(w), PlantNodeId::Role::kWallFt, static_cast<int>(w)});
      ++k;
    }
    if (world.hand_ft) out.push_back({ids.hand_ft, "org.hil.plant.hand_ft", PlantNodeId::Role::kHandFt, 0});
  }
  for (int i = 0; i < plant::kNumRotors; ++i)
    out.push_back({static_cast<uint8_t>(ids.esc_first + i), "org.hil.plant.esc" + std::to_string(i),
                   PlantNodeId::Role::kEsc, i});
  out.push_back({ids.imu, "org.hil.plant.imu", PlantNodeId::Role::kImu, 0});
  out.push_back({ids.mocap, "org.hil.plant.mocap", PlantNodeId::Role::kMocap, 0});
  out.push_back({ids.ground_station, "org.hil.plant.ground_station", PlantNodeId::Role::kGroundStation, 0});
  return out;
}

uint8_t duplicate_node_id(const std::vector<PlantNodeId>& nodes, const NodeIds& ids) {
  std::array<bool, 256> used{};
  used[ids.controller] = true;
  for (const PlantNodeId& n : nodes) {
    if (used[n.id]) return n.id;
    used[n.id] = true;
  }
  return 0;
}

void set_plant_rates(const plant::World& world, const NodeIds& ids, double gs_repeat_hz,
                     dronecan::VehicleRates& r) {
  r.imu_hz = world.imu.rate_hz;
  r.mocap_hz = world.mocap.rate_hz;
  r.esc_status_hz = world.esc.status_rate_hz;
  r.command_hz = gs_repeat_hz;
  r.node_status_hz = 1e6 / static_cast<double>(dc::NodeStatus::kMaxBroadcastingPeriodUs);
  r.esc_first = ids.esc_first;
  r.imu = ids.imu;
  r.mocap = ids.mocap;
  r.ground_station = ids.ground_station;
  r.esc_count = plant::kNumRotors;
}

PlantNodes::Node& PlantNodes::add_node(uint8_t id, BusPort* port, std::string_view name) {
  dc::GetNodeInfoResponse info;
  info.software_version.major = 0;
  info.software_version.minor = 1;
  info.set_name(name);
  nodes_.push_back(
      std::unique_ptr<Node>(new Node{id, true, port, dc::NodeStatusPublisher(id, config_.transport, 0),
                                     dc::GetNodeInfoServer(id, config_.transport, info)}));
  return *nodes_.back();
}

void PlantNodes::send_status(Node& n, int64_t t_us, Status& worst) noexcept {
  if (!n.enabled) return;
  const std::size_t k = n.status.poll(t_us, frames_);
  if (k == 0) return;
  const Status s = n.port->queue(TxKind::kNodeStatus, std::span<const CanFrame>(frames_.data(), k));
  if (s != Status::kOk && worst == Status::kOk) worst = s;
}

PlantNodes::EmitResult PlantNodes::emit_due(const plant::Samples& s, int64_t t) noexcept {
  EmitResult r;
  // ImuSample transfers that reach the wire in this call (queue() may flush early; a fault layer
  // may have queued a held sample before this call, or hold this one back).
  const uint64_t imu_before = vehicle_->counters.tx_transfers[static_cast<std::size_t>(TxKind::kImuSample)];
  auto imu_out = [&] {
    const uint64_t n =
        vehicle_->counters.tx_transfers[static_cast<std::size_t>(TxKind::kImuSample)] - imu_before;
    r.imu_count = static_cast<uint32_t>(n);
    r.imu_sent = n != 0;
  };
  auto note = [&](Status st) {
    if (st != Status::kOk && r.worst == Status::kOk) r.worst = st;
  };
  auto send = [&](BusPort& port, TxKind kind, const dc::EncodeResult& e) {
    if (!e.ok()) return;  // cannot happen with the fixed buffers; counted by the absence of the transfer
    note(port.queue(kind, std::span<const CanFrame>(frames_.data(), e.frames)));
  };

  // Instrument bus.
  if (instrument_ != nullptr) {
    for (std::size_t w = 0; w < wall_sensor_node_.size(); ++w) {
      if (wall_sensor_node_[w] < 0 || !s.wall_ft_due[w] || !nodes_[wall_sensor_node_[w]]->enabled) continue;
      send(*instrument_, TxKind::kWrench, wall_pub_[w].publish(to_wire(s.wall_ft[w]), frames_));
    }
    if (hand_pub_ && s.hand_ft_due && nodes_[hand_node_]->enabled)
      send(*instrument_, TxKind::kWrench, hand_pub_->publish(to_wire(s.hand_ft), frames_));
    for (auto& n : nodes_)
      if (n->port == instrument_ && instrument_ != vehicle_) send_status(*n, t, r.worst);
  }

  // Vehicle bus.
  for (auto& n : nodes_)
    if (n->port == vehicle_) send_status(*n, t, r.worst);
  for (int i = 0; i < plant::kNumRotors; ++i) {
    if (!s.esc_status_due[i] || !esc_nodes_[i]->enabled) continue;
    const plant::EscStatusSample& e = s.esc_status[i];
    dc::EscStatus m;
    m.error_count = e.error_count;
    m.voltage = e.voltage_V;
    m.current = e.current_A;
    m.temperature = e.temperature_K;
    m.rpm = e.rpm;
    m.power_rating_pct = e.power_rating_pct;
    m.esc_index = e.esc_index;
    send(*vehicle_, TxKind::kEscStatus, esc_pub_[i].publish(m, frames_));
  }
  if (gs_node_->enabled)
    for (const dc::InteractionCommand& c : gs_.due(t))
      send(*vehicle_, TxKind::kInteractionCommand, gs_pub_.publish(c, frames_));
  if (s.mocap_due && mocap_node_->enabled) {
    dc::MocapPose m;
    m.timestamp_us = s.mocap.t_measured_us;
    m.p_WB_W = f3(s.mocap.p_WB_W_m);
    m.q_WB = {static_cast<float>(s.mocap.q_WB.w()), static_cast<float>(s.mocap.q_WB.x()),
              static_cast<float>(s.mocap.q_WB.y()), static_cast<float>(s.mocap.q_WB.z())};
    send(*vehicle_, TxKind::kMocapPose, mocap_pub_.publish(m, frames_));
  }
  if (s.imu_due && imu_node_->enabled) {
    dc::ImuSample m;
    m.timestamp_us = s.imu.t_us;
    m.angular_velocity_B = f3(s.imu.gyro_B_rad_s);
    m.specific_force_B = f3(s.imu.accel_B_m_s2);
    const dc::EncodeResult e = imu_pub_.publish(m, frames_);
    if (e.ok() && e.frames <= last_imu_.size()) {
      std::copy_n(frames_.begin(), e.frames, last_imu_.begin());
      last_imu_frames_ = e.frames;
    }
    send(*vehicle_, TxKind::kImuSample, e);
  }
  if (instrument_ != nullptr && instrument_ != vehicle_) note(instrument_->flush());
  note(vehicle_->flush());
  imu_out();
  return r;
}

Status PlantNodes::resend_imu() noexcept {
  if (last_imu_frames_ == 0 || !imu_node_->enabled) return Status::kOk;
  return vehicle_->send(TxKind::kImuSample, std::span<const CanFrame>(last_imu_.data(), last_imu_frames_));
}

PlantNodes::RxEvent PlantNodes::on_frame(BusPort& port, const CanFrame& frame, int64_t now_us) noexcept {
  RxEvent out;
  const dc::Receiver::Event& ev = port.receiver().on_frame(frame, frame.timestamp_us);
  // Classify the frame by its CAN ID (what got past the filters).
  RxKind kind = RxKind::kOther;
  if (frame.extended()) {
    const dc::CanId id = dc::parse_can_id(frame.id);
    if (id.kind == dc::TransferKind::kMessage && id.data_type_id == dc::RawCommand::kDefaultDtid)
      kind = RxKind::kRawCommand;
    else if (id.kind == dc::TransferKind::kMessage && id.data_type_id == dc::NodeStatus::kDefaultDtid)
      kind = RxKind::kNodeStatus;
    else if (id.kind == dc::TransferKind::kRequest && id.data_type_id == dc::GetNodeInfoRequest::kDefaultDtid)
      kind = RxKind::kGetNodeInfoRequest;
  }
  ++port.counters.rx_frames[static_cast<std::size_t>(kind)];
  if (!ev.has_message()) return out;
  ++port.counters.rx_transfers[static_cast<std::size_t>(kind)];
  out.source_node = ev.transfer.can_id.source_node_id;
  if (const auto* cmd = std::get_if<dc::RawCommand>(&ev.message)) {
    out.raw_command = true;
    out.command = *cmd;
  } else if (std::holds_alternative<dc::NodeStatus>(ev.message)) {
    out.controller_status = out.source_node == config_.ids.controller;
  } else if (std::holds_alternative<dc::GetNodeInfoRequest>(ev.message)) {
    const uint8_t dest = ev.transfer.can_id.destination_node_id;
    for (auto& n : nodes_) {
      if (n->id != dest || n->port != &port || !n->enabled) continue;
      dc::NodeStatus st = n->status.status;
      st.uptime_sec = static_cast<uint32_t>(now_us < 0 ? 0 : now_us / 1'000'000);
      const dc::EncodeResult e = n->info.respond(ev, st, frames_);
      if (e.ok() && e.frames > 0) {
        out.reply_status =
            port.send(TxKind::kGetNodeInfoResponse, std::span<const CanFrame>(frames_.data(), e.frames));
        ++gni_answered_;
      }
      break;
    }
  }
  return out;
}

}  // namespace hil::plant_app
