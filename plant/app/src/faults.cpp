#include "hil/plant_app/faults.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hil/bus/simbus.hpp"
#include "hil/dronecan/can_id.hpp"
#include "hil/dronecan/crc.hpp"
#include "hil/json/json.hpp"

namespace hil::plant_app {
namespace {

namespace dc = hil::dronecan;
using bus::CanFrame;
using bus::Status;

constexpr std::size_t kHeldFramesPerTransfer = 8;
// The generator of the fault layer is the run's seed mixed with a constant, so adding a fault never
// changes the plant's own noise stream (and the plant's never changes the faults').
constexpr uint64_t kSeedMix = 0x6661756c74735f31ULL;  // "faults_1"

FaultMessage message_of(TxKind k) {
  switch (k) {
    case TxKind::kNodeStatus: return FaultMessage::kNodeStatus;
    case TxKind::kEscStatus: return FaultMessage::kEscStatus;
    case TxKind::kImuSample: return FaultMessage::kImu;
    case TxKind::kMocapPose: return FaultMessage::kMocap;
    case TxKind::kInteractionCommand: return FaultMessage::kInteractionCommand;
    case TxKind::kWrench: return FaultMessage::kWrench;
    case TxKind::kGetNodeInfoResponse: return FaultMessage::kGetNodeInfo;
    default: return FaultMessage::kAny;
  }
}

FaultMessage message_of(const CanFrame& f) {
  if (!f.extended()) return FaultMessage::kAny;
  const dc::CanId id = dc::parse_can_id(f.id);
  if (id.kind == dc::TransferKind::kMessage) {
    if (id.data_type_id == dc::RawCommand::kDefaultDtid) return FaultMessage::kRawCommand;
    if (id.data_type_id == dc::NodeStatus::kDefaultDtid) return FaultMessage::kNodeStatus;
    return FaultMessage::kAny;
  }
  if (id.data_type_id == dc::GetNodeInfoRequest::kDefaultDtid) return FaultMessage::kGetNodeInfo;
  return FaultMessage::kAny;
}

int source_of(const CanFrame& f) {
  return f.extended() ? static_cast<int>(f.id & 0x7Fu) : -1;
}

dc::TailByte tail_of(const CanFrame& f) {
  return dc::parse_tail_byte(f.data[f.len - 1U]);
}

void bump(std::array<uint64_t, kPredictedCount>& a, Predicted p, uint64_t n = 1) {
  a[static_cast<std::size_t>(p)] += n;
}

Eigen::Quaterniond small_rotation(const std::array<double, 3>& r) {
  const plant::Vec3 v(r[0], r[1], r[2]);
  const double a = v.norm();
  if (a < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, v / a));
}

}  // namespace

const char* to_string(Predicted p) noexcept {
  switch (p) {
    case Predicted::kCrcMismatch: return "crc_mismatch";
    case Predicted::kWrongToggle: return "wrong_toggle";
    case Predicted::kDuplicate: return "duplicate";
    case Predicted::kMissedStart: return "missed_start";
    case Predicted::kCount: break;
  }
  return "?";
}

const char* to_string(PredictedCtl p) noexcept {
  switch (p) {
    case PredictedCtl::kCmdForeignSource: return "cmd_foreign_source";
    case PredictedCtl::kImuTimeNotIncreasing: return "imu_time_not_increasing";
    case PredictedCtl::kMocapOutOfOrder: return "mocap_out_of_order";
    case PredictedCtl::kCount: break;
  }
  return "?";
}

FaultInjector::FaultInjector(const FaultPlan& plan, const plant::World& world, const NodesConfig& nodes,
                             uint64_t seed, Ports ports)
    : plan_(plan),
      counts_(plan.entries.size()),
      seen_(plan.entries.size(), 0),
      emitted_(plan.entries.size(), 0),
      was_active_(plan.entries.size(), false),
      reorder_held_(plan.entries.size(), -1),
      ports_(ports),
      nodes_(nodes),
      catalog_(dc::catalog(nodes.dtids)),
      rng_(seed ^ kSeedMix),
      stuck_captured_(plan.entries.size(), false),
      stuck_(plan.entries.size()),
      held_frames_(kMaxHeldTransfers * kHeldFramesPerTransfer),
      flood_tid_(plan.entries.size(), 0) {
  if (ports_.vehicle == nullptr) throw std::invalid_argument("FaultInjector: no vehicle port");
  WorldShape shape;
  shape.walls = static_cast<int>(world.walls.size());
  for (const auto& w : world.walls) shape.wall_has_sensor.push_back(w.ft_sensor.has_value());
  shape.hand_sensor = world.hand_ft.has_value();
  shape.dt_us = world.dt_us;
  try {
    check_against_world(plan_, shape);
  } catch (const FaultSpecError& e) {
    throw std::invalid_argument(e.what());
  }
  if (const std::string why = fault_node_clash(plan_, world, nodes.ids); !why.empty())
    throw std::invalid_argument(why);
  foreign_pub_.reserve(plan_.entries.size());
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    FaultEntry& e = plan_.entries[i];
    // The ground station is 40 by default; a foreign command must come from anyone else.
    const uint8_t pub_node = e.kind == FaultKind::kForeignCommand ? static_cast<uint8_t>(e.foreign.node) : 1;
    foreign_pub_.emplace_back(pub_node, dc::dtid_of<dc::InteractionCommand>(nodes.dtids), dc::kPriorityMedium,
                              nodes.transport);
    if (e.kind == FaultKind::kSensor && e.sensor.device == SensorDevice::kWallFt && e.sensor.wall < 0)
      for (std::size_t w = 0; w < world.walls.size(); ++w)
        if (world.walls[w].ft_sensor) {
          e.sensor.wall = static_cast<int>(w);
          break;
        }
  }
}

std::string fault_node_clash(const FaultPlan& plan, const plant::World& world, const NodeIds& ids) {
  // Every node the run may have (the F/T nodes as if there were an instrument bus).
  std::array<bool, 256> used{};
  used[ids.controller] = true;
  for (const PlantNodeId& n : plant_node_ids(world, ids, true)) used[n.id] = true;
  used[ids.hand_ft] = true;
  for (std::size_t i = 0; i < plan.entries.size(); ++i) {
    const FaultEntry& e = plan.entries[i];
    const int node = e.kind == FaultKind::kFlood            ? e.flood.node
                     : e.kind == FaultKind::kForeignCommand ? e.foreign.node
                                                            : 0;
    if (node > 0 && node < 256 && used[static_cast<std::size_t>(node)])
      return e.where + ": faults[" + std::to_string(i) + "]: node " + std::to_string(node) +
             " is already a node of the run (controller " + std::to_string(ids.controller) + ", ESCs " +
             std::to_string(ids.esc_first) + ".." + std::to_string(ids.esc_first + plant::kNumRotors - 1) +
             ", IMU " + std::to_string(ids.imu) + ", mocap " + std::to_string(ids.mocap) +
             ", ground station " + std::to_string(ids.ground_station) + ", F/T " +
             std::to_string(ids.wall_ft_first) + "..)";
  }
  return "";
}

int FaultInjector::bus_index(const BusPort& port) const noexcept {
  return &port == ports_.vehicle ? 0 : 1;
}

bool FaultInjector::bus_off(const BusPort& port) const noexcept {
  return bus_off_[static_cast<std::size_t>(bus_index(port))];
}

void FaultInjector::note(std::size_t entry, uint64_t frames) noexcept {
  FaultEntryCounts& c = counts_[entry];
  ++c.applied;
  c.frames += frames;
  if (c.first_applied_us < 0) c.first_applied_us = now_us_;
  c.last_applied_us = now_us_;
}

bool FaultInjector::fires(std::size_t entry) noexcept {
  const FaultTrigger& t = plan_.entries[entry].frames.trigger;
  const uint64_t k = seen_[entry]++;
  ++counts_[entry].matched;
  if (t.probability < 1.0) return rng_.uniform() < t.probability;
  return k % t.every == t.every - 1;
}

bool FaultInjector::matches(const FaultEntry& e, FaultMessage m, int source, bool rx) const noexcept {
  if (e.kind != FaultKind::kFrames || !e.active(now_us_)) return false;
  const FrameFault& f = e.frames;
  if ((f.direction == FaultDirection::kRx) != rx) return false;
  if (f.message != FaultMessage::kAny && f.message != m) return false;
  return f.node < 0 || f.node == source;
}

void FaultInjector::begin_boundary(int64_t t_us) noexcept {
  now_us_ = t_us;
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    const bool active = e.active(t_us);
    if (active == was_active_[i]) continue;
    was_active_[i] = active;
    if (e.kind == FaultKind::kBusOff) {
      BusPort* port =
          e.bus_off.instrument && ports_.instrument != nullptr ? ports_.instrument : ports_.vehicle;
      bus_off_[static_cast<std::size_t>(bus_index(*port))] = active;
      // On simbus the medium itself refuses the endpoint and tells the others; elsewhere the
      // adapter's silence (on_queue/on_rx) is the whole fault.
      (void)bus::simbus_set_bus_off(port->transport(), active);
      if (active) note(i, 0);
    }
    if (!active && e.kind == FaultKind::kFrames && reorder_held_[i] >= 0) {
      held_[static_cast<std::size_t>(reorder_held_[i])].release_us =
          t_us;  // no next transfer came: send it now
      reorder_held_[i] = -1;
    }
    if (!active) stuck_captured_[i] = false;
  }
}

Status FaultInjector::transfer(BusPort& port, TxKind kind, std::span<const CanFrame> frames,
                               bool send_now) noexcept {
  return send_now ? port.send_direct(kind, frames) : port.queue_direct(kind, frames);
}

Status FaultInjector::hold(BusPort& port, TxKind kind, std::span<const CanFrame> frames, int64_t release_us,
                           std::size_t entry) noexcept {
  if (frames.size() > kHeldFramesPerTransfer || n_held_ == kMaxHeldTransfers) {
    ++counts_[entry].pool_full;
    return Status::kOk;  // dropped: counted
  }
  std::size_t slot = 0;
  while (held_[slot].used) ++slot;
  Held& h = held_[slot];
  h.used = true;
  h.port = &port;
  h.kind = kind;
  h.first = static_cast<uint16_t>(slot * kHeldFramesPerTransfer);
  h.frames = static_cast<uint16_t>(frames.size());
  h.release_us = release_us;
  h.entry = static_cast<int>(entry);
  std::copy(frames.begin(), frames.end(), held_frames_.begin() + h.first);
  ++n_held_;
  note(entry, 0);
  if (release_us == INT64_MAX) reorder_held_[entry] = static_cast<int>(slot);
  return Status::kOk;
}

Status FaultInjector::release(std::size_t slot) noexcept {
  Held& h = held_[slot];
  h.used = false;
  --n_held_;
  const std::span<const CanFrame> frames(held_frames_.data() + h.first, h.frames);
  FaultEntryCounts& c = counts_[static_cast<std::size_t>(h.entry)];
  if (bus_off(*h.port)) return Status::kOk;
  c.frames += h.frames;
  return h.port->queue_direct(h.kind, frames);
}

void FaultInjector::before_emit() noexcept {
  // Held transfers that are due, oldest release time first (ties: slot order, which is hold order
  // for transfers held at different boundaries of one entry).
  while (n_held_ > 0) {
    std::size_t best = kMaxHeldTransfers;
    for (std::size_t s = 0; s < kMaxHeldTransfers; ++s) {
      if (!held_[s].used || held_[s].release_us > now_us_) continue;
      if (best == kMaxHeldTransfers || held_[s].release_us < held_[best].release_us) best = s;
    }
    if (best == kMaxHeldTransfers) break;
    (void)release(best);
  }
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (!e.active(now_us_)) continue;
    if (e.kind == FaultKind::kFlood) {
      BusPort* port = e.flood.instrument && ports_.instrument != nullptr ? ports_.instrument : ports_.vehicle;
      const auto due =
          static_cast<uint64_t>(std::floor(static_cast<double>(now_us_ - e.at_us) * e.flood.rate_hz / 1e6)) +
          1;
      dc::CanId id;
      id.priority = static_cast<uint8_t>(e.flood.priority);
      id.kind = dc::TransferKind::kMessage;
      id.data_type_id = kFloodDtid;
      id.source_node_id = static_cast<uint8_t>(e.flood.node);
      while (emitted_[i] < due) {
        CanFrame f;
        f.id = dc::compose_can_id(id);
        f.flags = CanFrame::kExtended;
        f.len = 8;
        const uint64_t k = emitted_[i]++;
        for (int b = 0; b < 7; ++b) f.data[static_cast<std::size_t>(b)] = static_cast<uint8_t>(k >> (8 * b));
        f.data[7] = dc::make_tail_byte(true, true, false, flood_tid_[i]);
        flood_tid_[i] = static_cast<uint8_t>((flood_tid_[i] + 1) & dc::kTransferIdMask);
        ++counts_[i].matched;
        if (bus_off(*port)) continue;
        note(i, 1);
        (void)port->queue_direct(TxKind::kFaultFlood, std::span<const CanFrame>(&f, 1));
      }
    } else if (e.kind == FaultKind::kForeignCommand) {
      const auto due = static_cast<uint64_t>(
                           std::floor(static_cast<double>(now_us_ - e.at_us) * e.foreign.rate_hz / 1e6)) +
                       1;
      while (emitted_[i] < due) {
        dc::InteractionCommand c;
        c.sequence = static_cast<uint8_t>(++emitted_[i]);
        c.action =
            e.foreign.arm ? dc::InteractionCommand::Action::kArm : dc::InteractionCommand::Action::kDisarm;
        c.mode = static_cast<dc::InteractionMode>(e.foreign.mode);
        ++counts_[i].matched;
        if (bus_off(*ports_.vehicle)) continue;
        const dc::EncodeResult r = foreign_pub_[i].publish(c, scratch_);
        if (!r.ok()) continue;
        note(i, r.frames);
        ++expected_ctl_[static_cast<std::size_t>(PredictedCtl::kCmdForeignSource)];
        (void)ports_.vehicle->queue_direct(TxKind::kInteractionCommand,
                                           std::span<const CanFrame>(scratch_.data(), r.frames));
      }
    }
  }
}

const plant::Samples& FaultInjector::sensors(const plant::Samples& in) noexcept {
  bool any = false;
  for (const FaultEntry& e : plan_.entries) any = any || (e.kind == FaultKind::kSensor && e.active(now_us_));
  if (!any) return in;
  samples_ = in;
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (e.kind != FaultKind::kSensor || !e.active(now_us_)) continue;
    const SensorFault& f = e.sensor;
    plant::Samples& frozen = stuck_[i];
    auto noise3 = [&](const std::array<double, 3>& sd) {
      return plant::Vec3(sd[0] * rng_.normal(), sd[1] * rng_.normal(), sd[2] * rng_.normal());
    };
    auto v3 = [](const std::array<double, 3>& a) { return plant::Vec3(a[0], a[1], a[2]); };
    bool due = false;
    switch (f.device) {
      case SensorDevice::kImu: {
        due = samples_.imu_due;
        if (!due) break;
        plant::ImuSample& s = samples_.imu;
        if (f.mode == SensorMode::kDropout) samples_.imu_due = false;
        if (f.mode == SensorMode::kStuck) {
          if (!stuck_captured_[i]) frozen.imu = s;
          s.gyro_B_rad_s = frozen.imu.gyro_B_rad_s;
          s.accel_B_m_s2 = frozen.imu.accel_B_m_s2;
        }
        if (f.mode == SensorMode::kNoise) {
          s.gyro_B_rad_s += noise3(f.gyro_rad_s);
          s.accel_B_m_s2 += noise3(f.accel_m_s2);
        }
        if (f.mode == SensorMode::kBias) {
          s.gyro_B_rad_s += v3(f.gyro_rad_s);
          s.accel_B_m_s2 += v3(f.accel_m_s2);
        }
        break;
      }
      case SensorDevice::kMocap: {
        due = samples_.mocap_due;
        if (!due) break;
        plant::MocapSample& s = samples_.mocap;
        if (f.mode == SensorMode::kDropout) samples_.mocap_due = false;
        if (f.mode == SensorMode::kStuck) {
          if (!stuck_captured_[i]) frozen.mocap = s;
          s.p_WB_W_m = frozen.mocap.p_WB_W_m;
          s.q_WB = frozen.mocap.q_WB;
        }
        if (f.mode == SensorMode::kNoise) {
          s.p_WB_W_m += noise3(f.position_m);
          const plant::Vec3 r = noise3(f.attitude_rad);
          s.q_WB = (small_rotation({r.x(), r.y(), r.z()}) * s.q_WB).normalized();
        }
        if (f.mode == SensorMode::kBias) {
          s.p_WB_W_m += v3(f.position_m);
          s.q_WB = (small_rotation(f.attitude_rad) * s.q_WB).normalized();
        }
        break;
      }
      case SensorDevice::kWallFt:
      case SensorDevice::kHandFt: {
        const bool wall = f.device == SensorDevice::kWallFt;
        const auto w = static_cast<std::size_t>(wall ? f.wall : 0);
        bool& due_flag = wall ? samples_.wall_ft_due[w] : samples_.hand_ft_due;
        plant::WrenchSample& s = wall ? samples_.wall_ft[w] : samples_.hand_ft;
        plant::WrenchSample& z = wall ? frozen.wall_ft[w] : frozen.hand_ft;
        due = due_flag;
        if (!due) break;
        if (f.mode == SensorMode::kDropout) due_flag = false;
        if (f.mode == SensorMode::kStuck) {
          if (!stuck_captured_[i]) z = s;
          s.force_N = z.force_N;
          s.torque_N_m = z.torque_N_m;
        }
        if (f.mode == SensorMode::kNoise) {
          s.force_N += noise3(f.force_N);
          s.torque_N_m += noise3(f.torque_N_m);
        }
        if (f.mode == SensorMode::kBias) {
          s.force_N += v3(f.force_N);
          s.torque_N_m += v3(f.torque_N_m);
        }
        break;
      }
    }
    if (!due) continue;
    ++counts_[i].matched;
    if (f.mode == SensorMode::kStuck) stuck_captured_[i] = true;
    note(i, 0);
  }
  return samples_;
}

void FaultInjector::on_command(dc::RawCommand& cmd) noexcept {
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (e.kind != FaultKind::kMotor || !e.active(now_us_)) continue;
    const auto k = static_cast<std::size_t>(e.motor.index);
    ++counts_[i].matched;
    if (k >= cmd.count) continue;
    int32_t& c = cmd.cmd[k];
    if (c <= 0) continue;  // stopped or reversed: nothing to weaken
    c = e.motor.thrust_scale == 0.0
            ? 0
            : static_cast<int32_t>(std::lround(static_cast<double>(c) * std::sqrt(e.motor.thrust_scale)));
    note(i, 0);
  }
}

FaultInjector::RxVerdict FaultInjector::on_rx(const BusPort& port, const CanFrame& f) noexcept {
  RxVerdict v;
  v.out[0] = f;
  if (bus_off(port)) {
    for (std::size_t i = 0; i < plan_.entries.size(); ++i)
      if (plan_.entries[i].kind == FaultKind::kBusOff && plan_.entries[i].active(now_us_))
        ++counts_[i].frames;
    v.count = 0;
    v.damaged = true;
    return v;
  }
  if (f.len < 1 || f.error()) return v;
  const FaultMessage m = message_of(f);
  const int src = source_of(f);
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (!matches(e, m, src, true) || !fires(i)) continue;
    const dc::TailByte t = tail_of(f);
    const bool single = t.start_of_transfer && t.end_of_transfer;
    auto& plant_expected = expected_[2];
    switch (e.frames.action) {
      case FrameAction::kDrop:
        v.count = 0;
        v.damaged = true;
        note(i, 1);
        return v;
      case FrameAction::kDuplicate:
        if (!single) {
          ++counts_[i].skipped;
          return v;
        }
        v.count = 2;
        v.out[1] = f;
        bump(plant_expected, Predicted::kDuplicate);
        note(i, 1);
        return v;
      case FrameAction::kDelay:
        v.delay_us = e.frames.delay_us;
        note(i, 0);
        return v;
      case FrameAction::kCorrupt: {
        if (!t.end_of_transfer || (e.frames.mode != CorruptMode::kTail && single)) {
          ++counts_[i].skipped;  // only a transfer's last frame is damaged; bit_flip/dlc need a CRC
          return v;
        }
        if (e.frames.mode == CorruptMode::kTail) {
          v.out[0].data[f.len - 1U] ^= 0x20;  // the toggle bit
          bump(plant_expected, Predicted::kWrongToggle);
        } else {
          // Multi-frame receive transfers do not occur on the plant's buses (every request and
          // command it consumes is one frame); counted as skipped rather than guessed.
          ++counts_[i].skipped;
          return v;
        }
        v.damaged = true;
        note(i, 1);
        return v;
      }
      case FrameAction::kLose:  // like a drop, but the loop is not told (v.damaged stays false)
        v.count = 0;
        note(i, 1);
        return v;
      case FrameAction::kReorder: break;  // refused by the parser on rx
    }
  }
  return v;
}

bool FaultInjector::corrupt_last(std::span<CanFrame> frames, const FrameFault& f) noexcept {
  CanFrame& last = frames[frames.size() - 1];
  const std::size_t n = frames.size();
  switch (f.mode) {
    case CorruptMode::kTail: last.data[last.len - 1U] ^= 0x20; return true;
    case CorruptMode::kBitFlip: {
      if (n == 1) return false;
      const std::size_t bits = (last.len - 1U) * 8U;
      std::array<std::size_t, 3> chosen{};
      for (int k = 0; k < f.bits; ++k) {
        std::size_t b = 0;
        bool fresh = false;
        while (!fresh) {
          b = std::min(bits - 1, static_cast<std::size_t>(rng_.uniform() * static_cast<double>(bits)));
          fresh = true;
          for (int j = 0; j < k; ++j) fresh = fresh && chosen[static_cast<std::size_t>(j)] != b;
          if (static_cast<std::size_t>(f.bits) > bits) break;  // fewer bits than asked: repeats allowed
        }
        chosen[static_cast<std::size_t>(k)] = b;
        last.data[b / 8] ^= static_cast<uint8_t>(1U << (b % 8));
      }
      return true;
    }
    case CorruptMode::kDlc: {
      if (n == 1 || last.len > 8 || last.len < 2) return false;
      // The payload as the receiver will assemble it: first frame without its CRC bytes.
      std::array<uint8_t, 512> payload{};
      std::size_t len = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const CanFrame& fr = frames[k];
        std::size_t from = k == 0 ? 2 : 0;
        std::size_t to = fr.len - 1U;
        if (k == n - 1) to -= 1;  // the byte the truncation removes
        if (len + (to - from) > payload.size()) return false;
        for (std::size_t b = from; b < to; ++b) payload[len++] = fr.data[b];
      }
      const dc::CanId id = dc::parse_can_id(frames[0].id);
      const dc::CatalogEntry* cat = dc::find_entry(catalog_, id.kind, id.data_type_id);
      if (cat == nullptr) return false;
      const uint16_t crc = dc::crc16_add(dc::signature_crc_seed(cat->signature),
                                         std::span<const uint8_t>(payload.data(), len));
      const uint16_t sent = static_cast<uint16_t>(frames[0].data[0] | (frames[0].data[1] << 8));
      if (crc == sent) return false;  // the damage would go unnoticed: leave this one alone
      last.data[last.len - 2U] = last.data[last.len - 1U];
      last.data[last.len - 1U] = 0;
      last.len = static_cast<uint8_t>(last.len - 1U);
      return true;
    }
  }
  return false;
}

Status FaultInjector::corrupt_and_queue(BusPort& port, TxKind kind, std::span<const CanFrame> frames,
                                        std::size_t entry, bool send_now) noexcept {
  if (frames.size() > scratch_.size()) {
    ++counts_[entry].skipped;
    return transfer(port, kind, frames, send_now);
  }
  std::copy(frames.begin(), frames.end(), scratch_.begin());
  const std::span<CanFrame> copy(scratch_.data(), frames.size());
  const FrameFault& f = plan_.entries[entry].frames;
  if (!corrupt_last(copy, f)) {
    ++counts_[entry].skipped;
    return transfer(port, kind, frames, send_now);
  }
  auto& exp = expected_[static_cast<std::size_t>(bus_index(port))];
  bump(exp, f.mode == CorruptMode::kTail ? Predicted::kWrongToggle : Predicted::kCrcMismatch);
  if (kind == TxKind::kImuSample) ++unanswerable_imu_;
  note(entry, 1);
  return transfer(port, kind, copy, send_now);
}

Status FaultInjector::on_queue(BusPort& port, TxKind kind, std::span<const CanFrame> frames) noexcept {
  return on_send_or_queue(port, kind, frames, false);
}

Status FaultInjector::on_send(BusPort& port, TxKind kind, std::span<const CanFrame> frames) noexcept {
  return on_send_or_queue(port, kind, frames, true);
}

Status FaultInjector::on_send_or_queue(BusPort& port, TxKind kind, std::span<const CanFrame> frames,
                                       bool send_now) noexcept {
  if (frames.empty()) return Status::kOk;
  const std::size_t b = static_cast<std::size_t>(bus_index(port));
  if (bus_off_[b]) {
    for (std::size_t i = 0; i < plan_.entries.size(); ++i)
      if (plan_.entries[i].kind == FaultKind::kBusOff && plan_.entries[i].active(now_us_))
        counts_[i].frames += frames.size();
    return Status::kOk;
  }
  const FaultMessage m = message_of(kind);
  const int src = source_of(frames[0]);
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (e.kind != FaultKind::kEsc || !e.active(now_us_)) continue;
    if (src != nodes_.ids.esc_first + e.esc.index) continue;
    ++counts_[i].matched;
    note(i, frames.size());
    return Status::kOk;  // the ESC's node is silent
  }
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    if (!matches(e, m, src, false)) continue;
    const FrameFault& f = e.frames;
    if (f.action == FrameAction::kReorder && reorder_held_[i] >= 0) {
      // The next transfer of a reordered pair: it goes first, the held one right after it.
      const auto slot = static_cast<std::size_t>(reorder_held_[i]);
      reorder_held_[i] = -1;
      ++counts_[i].matched;
      ++seen_[i];
      const bool same_type = held_[slot].kind == kind;
      const Status s = transfer(port, kind, frames, send_now);
      held_[slot].release_us = now_us_;
      const Status s2 = release(slot);
      if (same_type && kind == TxKind::kImuSample)
        ++expected_ctl_[static_cast<std::size_t>(PredictedCtl::kImuTimeNotIncreasing)];
      if (same_type && kind == TxKind::kMocapPose)
        ++expected_ctl_[static_cast<std::size_t>(PredictedCtl::kMocapOutOfOrder)];
      return s != Status::kOk ? s : s2;
    }
    if (!fires(i)) continue;
    switch (f.action) {
      case FrameAction::kDrop: note(i, frames.size()); return Status::kOk;
      case FrameAction::kLose:
        if (kind == TxKind::kImuSample) ++silently_lost_imu_;
        note(i, frames.size());
        return Status::kOk;
      case FrameAction::kDelay: return hold(port, kind, frames, now_us_ + f.delay_us, i);
      case FrameAction::kReorder: return hold(port, kind, frames, INT64_MAX, i);
      case FrameAction::kDuplicate: {
        const Status s = transfer(port, kind, frames, send_now);
        const Status s2 = transfer(port, kind, frames, send_now);
        auto& exp = expected_[b];
        bump(exp, Predicted::kDuplicate);
        bump(exp, Predicted::kMissedStart, frames.size() - 1);
        if (kind == TxKind::kImuSample) ++unanswerable_imu_;
        note(i, frames.size());
        return s != Status::kOk ? s : s2;
      }
      case FrameAction::kCorrupt: return corrupt_and_queue(port, kind, frames, i, send_now);
    }
  }
  return transfer(port, kind, frames, send_now);
}

json::Json FaultInjector::report_json() const {
  json::Json j = json::Json::object();
  json::Json& entries = j["entries"] = json::Json::array();
  for (std::size_t i = 0; i < plan_.entries.size(); ++i) {
    const FaultEntry& e = plan_.entries[i];
    const FaultEntryCounts& c = counts_[i];
    json::Json o = json::Json::object();
    o["index"] = i;
    o["kind"] = to_string(e.kind);
    o["label"] = e.label;
    o["at_us"] = e.at_us;
    o["until_us"] = e.until_us;
    o["matched"] = c.matched;
    o["applied"] = c.applied;
    o["frames"] = c.frames;
    o["skipped"] = c.skipped;
    o["pool_full"] = c.pool_full;
    o["first_applied_us"] = c.first_applied_us;
    o["last_applied_us"] = c.last_applied_us;
    entries.push_back(std::move(o));
  }
  const char* buses[3] = {"vehicle", "instrument", "plant"};
  json::Json& rej = j["expected_rejections"] = json::Json::object();
  for (std::size_t b = 0; b < 3; ++b) {
    json::Json& bus = rej[buses[b]] = json::Json::object();
    for (std::size_t k = 0; k < kPredictedCount; ++k)
      bus[to_string(static_cast<Predicted>(k))] = expected_[b][k];
  }
  json::Json& ctl = j["expected_controller"] = json::Json::object();
  for (std::size_t k = 0; k < kPredictedCtlCount; ++k)
    ctl[to_string(static_cast<PredictedCtl>(k))] = expected_ctl_[k];
  j["held_at_end"] = n_held_;
  return j;
}

}  // namespace hil::plant_app
