#include "hil/controller_node/node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <variant>

#include "hil/controller_node/convert.hpp"

namespace hil::controller_node {

namespace dc = hil::dronecan;
using bus::CanFrame;

std::string_view counter_name(NodeCounter c) noexcept {
  switch (c) {
    case NodeCounter::kImuCycles: return "imu_cycles";
    case NodeCounter::kRawCommandsSent: return "raw_commands_sent";
    case NodeCounter::kStatesSent: return "states_sent";
    case NodeCounter::kNodeStatusSent: return "node_status_sent";
    case NodeCounter::kHeartbeatsSent: return "heartbeats_sent";
    case NodeCounter::kNodeInfoAnswered: return "node_info_answered";
    case NodeCounter::kCommandsApplied: return "commands_applied";
    case NodeCounter::kCmdRepeated: return "cmd_repeated";
    case NodeCounter::kCmdFvNanZeroed: return "cmd_f_v_nan_zeroed";
    case NodeCounter::kImuForeignSource: return "imu_foreign_source";
    case NodeCounter::kMocapForeignSource: return "mocap_foreign_source";
    case NodeCounter::kEscStatusForeignSource: return "esc_status_foreign_source";
    case NodeCounter::kNodeIdConflict: return "node_id_conflict";
    case NodeCounter::kIgnoredMessage: return "ignored_message";
    case NodeCounter::kWatchdogDisarm: return "watchdog_disarm";
    case NodeCounter::kEncodeFailed: return "encode_failed";
    case NodeCounter::kServiceRequests: return "service_requests";
    case NodeCounter::kConfigApplied: return "config_applied";
    case NodeCounter::kSessionsStarted: return "sessions_started";
    case NodeCounter::kImuResendsAnswered: return "imu_resends_answered";
    case NodeCounter::kCount: break;
  }
  return "unknown";
}

bool is_rejection(NodeCounter c) noexcept {
  switch (c) {
    case NodeCounter::kImuForeignSource:
    case NodeCounter::kMocapForeignSource:
    case NodeCounter::kEscStatusForeignSource:
    case NodeCounter::kNodeIdConflict:
    case NodeCounter::kEncodeFailed: return true;
    default: return false;
  }
}

bool is_rejection(control::Counter c) noexcept {
  switch (c) {
    case control::Counter::kImuGap:     // a failsafe event, not a rejected input
    case control::Counter::kFvClamped:  // clamps and saturations shape an accepted input
    case control::Counter::kThrustLimited:
    case control::Counter::kMixerSaturated:
    case control::Counter::kCount: return false;
    default: return true;
  }
}

bool is_rejection(bus::Counter c) noexcept {
  switch (c) {
    case bus::Counter::kTxInvalidFrame:
    case bus::Counter::kTxFdNotEnabled:
    case bus::Counter::kTxBufferFull:
    case bus::Counter::kTxNetworkDown:
    case bus::Counter::kTxIoError:
    case bus::Counter::kRxOverrun:
    case bus::Counter::kRxTruncated:
    case bus::Counter::kRxFdOnClassic:
    case bus::Counter::kRxInvalidFrame:
    case bus::Counter::kRxIoError:
    case bus::Counter::kErrRxOverflow:  // the controller's RX FIFO overran: frames lost in hardware
    case bus::Counter::kBusBroken: return true;
    default: return false;
  }
}

std::string_view key_of(dc::RxStatus s) noexcept {
  switch (s) {
    case dc::RxStatus::kAccepted: return "accepted";
    case dc::RxStatus::kComplete: return "complete";
    case dc::RxStatus::kIncompatibleFrame: return "incompatible_frame";
    case dc::RxStatus::kFdNotEnabled: return "fd_not_enabled";
    case dc::RxStatus::kTransportMismatch: return "transport_mismatch";
    case dc::RxStatus::kNotForThisNode: return "not_for_this_node";
    case dc::RxStatus::kUnknownType: return "unknown_type";
    case dc::RxStatus::kAnonymousMultiFrame: return "anonymous_multi_frame";
    case dc::RxStatus::kMissedStart: return "missed_start";
    case dc::RxStatus::kWrongToggle: return "wrong_toggle";
    case dc::RxStatus::kUnexpectedTransferId: return "unexpected_transfer_id";
    case dc::RxStatus::kDuplicate: return "duplicate";
    case dc::RxStatus::kShortFirstFrame: return "short_first_frame";
    case dc::RxStatus::kCrcMismatch: return "crc_mismatch";
    case dc::RxStatus::kTooLong: return "too_long";
    case dc::RxStatus::kTableFull: return "table_full";
    case dc::RxStatus::kCount: break;
  }
  return "unknown";
}

std::string_view key_of(dc::DecodeStatus s) noexcept {
  switch (s) {
    case dc::DecodeStatus::kOk: return "ok";
    case dc::DecodeStatus::kTruncated: return "truncated";
    case dc::DecodeStatus::kTrailingBytes: return "trailing_bytes";
    case dc::DecodeStatus::kArrayTooLong: return "array_too_long";
    case dc::DecodeStatus::kInvalidValue: return "invalid_value";
    case dc::DecodeStatus::kUnknownType: return "unknown_type";
    case dc::DecodeStatus::kCount: break;
  }
  return "unknown";
}

void set_controller_rates(const NodeOptions& o, const control::NodesConfig& nodes, dc::VehicleRates& r) {
  r.controller = o.node_id;
  r.state_hz = o.state_period_us > 0 ? 1e6 / static_cast<double>(o.state_period_us) : 0.0;
  r.controller_status_hz = 1e6 / static_cast<double>(o.status_period_us);
  r.ground_station = nodes.ground_station;
  r.imu = nodes.imu;
  r.mocap = nodes.mocap;
  r.esc_first = nodes.esc_base;
}

namespace {

const NodeOptions& checked(const NodeOptions& o, const control::ControllerConfig& c) {
  if (o.node_id < 1 || o.node_id > dc::kMaxNodeId)
    throw std::invalid_argument("node-id " + std::to_string(o.node_id) + " is outside 1..127");
  const auto& n = c.nodes;
  auto clash = [&](uint8_t id, const char* what) {
    if (o.node_id == id)
      throw std::invalid_argument("node-id " + std::to_string(o.node_id) + " is the node ID of the " + what);
  };
  clash(n.ground_station, "ground station (nodes.ground_station)");
  clash(n.imu, "IMU (nodes.imu)");
  clash(n.mocap, "mocap bridge (nodes.mocap)");
  if (o.node_id >= n.esc_base && o.node_id < n.esc_base + 4)
    throw std::invalid_argument("node-id " + std::to_string(o.node_id) +
                                " is the node ID of an ESC (nodes.esc_base + 0..3)");
  if (o.state_period_us < 0) throw std::invalid_argument("state period must be >= 0");
  if (o.status_period_us <= 0) throw std::invalid_argument("NodeStatus period must be > 0");
  o.ids.validate();
  return o;
}

dc::GetNodeInfoResponse node_info(const NodeOptions& o) {
  dc::GetNodeInfoResponse info;
  info.set_name("org.hil.controller");
  info.software_version = o.software;
  return info;
}

}  // namespace

ControllerNode::ControllerNode(const NodeOptions& options, const control::ControllerConfig& config)
    : opt_(checked(options, config)),
      ctl_(config),
      rx_({.local_node_id = opt_.node_id, .transport = opt_.transport, .ids = opt_.ids}),
      raw_pub_(opt_.node_id, dc::RawCommand::kDefaultDtid, dc::kPriorityHigh, opt_.transport),
      state_pub_(opt_.node_id, dc::dtid_of<dc::InteractionState>(opt_.ids), dc::kPriorityMedium,
                 opt_.transport),
      status_pub_(opt_.node_id, dc::NodeStatus::kDefaultDtid, dc::kPriorityLow, opt_.transport),
      info_server_(opt_.node_id, opt_.transport, node_info(opt_)) {
  status_.mode = dc::NodeStatus::kModeInitialization;
  status_.health = to_node_health(ctl_.last_output().health);
}

void ControllerNode::append(const dc::EncodeResult& r) noexcept {
  if (!r.ok()) {
    bump(NodeCounter::kEncodeFailed);
    return;
  }
  n_out_ += r.frames;
}

uint64_t ControllerNode::total_rejections() const noexcept {
  uint64_t n = 0;
  const auto& rc = rx_.rx_counters();
  for (std::size_t i = 0; i < dc::kRxStatusCount; ++i)
    if (dc::is_rejection(static_cast<dc::RxStatus>(i))) n += rc.by_status[i];
  const auto& dcnt = rx_.decode_counters();
  for (std::size_t i = 1; i < dc::kDecodeStatusCount; ++i) n += dcnt[i];
  const auto& lc = ctl_.counters();
  for (std::size_t i = 0; i < lc.size(); ++i)
    if (is_rejection(static_cast<control::Counter>(i))) n += lc[i];
  for (std::size_t i = 0; i < kNodeCounterCount; ++i)
    if (is_rejection(static_cast<NodeCounter>(i))) n += counters_[i];
  if (transport_stats_ != nullptr)
    for (std::size_t i = 0; i < bus::kCounterCount; ++i)
      if (is_rejection(static_cast<bus::Counter>(i))) n += transport_stats_->value[i];
  return n;
}

std::span<const CanFrame> ControllerNode::start() noexcept {
  n_out_ = 0;
  cycle_ran_ = false;
  transfer_completed_ = false;
  emit_node_status(0, false);
  return output();
}

std::span<const CanFrame> ControllerNode::heartbeat(uint32_t uptime_s) noexcept {
  n_out_ = 0;
  cycle_ran_ = false;
  transfer_completed_ = false;
  emit_node_status(uptime_s > last_uptime_s_ ? uptime_s : last_uptime_s_, false);
  return output();
}

std::span<const CanFrame> ControllerNode::final_command() noexcept {
  n_out_ = 0;
  cycle_ran_ = false;
  transfer_completed_ = false;
  emit_raw_command({0, 0, 0, 0});
  return output();
}

std::span<const CanFrame> ControllerNode::on_frame(const CanFrame& frame) noexcept {
  n_out_ = 0;
  cycle_ran_ = false;
  if (pending_.request.index() != 0) pending_.request.emplace<std::monostate>();
  const dc::Receiver::Event& ev = rx_.on_frame(frame, frame.timestamp_us);
  transfer_completed_ = ev.rx == dc::RxStatus::kComplete;
  if (ev.rx == dc::RxStatus::kDuplicate && have_answer_ && frame.extended()) {
    // A repeated transfer: if it is the IMU's sample just answered, the same answer (see node.hpp).
    const dc::CanId id = dc::parse_can_id(frame.id);
    if (id.kind == dc::TransferKind::kMessage && id.source_node_id == ctl_.config().nodes.imu &&
        id.data_type_id == dc::dtid_of<dc::ImuSample>(opt_.ids)) {
      std::copy_n(answer_.begin(), answer_frames_, out_.begin());
      n_out_ = answer_frames_;
      bump(NodeCounter::kImuResendsAnswered);
      cycle_ran_ = true;
      return output();
    }
  }
  if (!transfer_completed_ || ev.decode != dc::DecodeStatus::kOk) return {};
  const uint8_t src = ev.transfer.can_id.source_node_id;
  const auto& nodes = ctl_.config().nodes;
  if (const auto* imu = std::get_if<dc::ImuSample>(&ev.message)) {
    if (src != nodes.imu) {
      bump(NodeCounter::kImuForeignSource);
      return {};
    }
    run_cycle(*imu);
  } else if (const auto* pose = std::get_if<dc::MocapPose>(&ev.message)) {
    if (src != nodes.mocap) {
      bump(NodeCounter::kMocapForeignSource);
      return {};
    }
    on_mocap(*pose);
  } else if (const auto* esc = std::get_if<dc::EscStatus>(&ev.message)) {
    if (src < nodes.esc_base || src >= nodes.esc_base + 4) {
      bump(NodeCounter::kEscStatusForeignSource);
      return {};
    }
    ctl_.on_esc_status(to_control(*esc));
  } else if (const auto* ns = std::get_if<dc::NodeStatus>(&ev.message)) {
    if (src == opt_.node_id) {
      bump(NodeCounter::kNodeIdConflict);
      return {};
    }
    ctl_.on_node_status(to_control(*ns, src));
  } else if (const auto* cmd = std::get_if<dc::InteractionCommand>(&ev.message)) {
    on_command(*cmd, src);
  } else if (std::holds_alternative<dc::GetNodeInfoRequest>(ev.message)) {
    const dc::EncodeResult r = info_server_.respond(ev, status_, room());
    if (r.frames > 0) bump(NodeCounter::kNodeInfoAnswered);
    append(r);
  } else if (ev.transfer.can_id.kind == dc::TransferKind::kRequest) {
    pending_.can_id = ev.transfer.can_id;
    pending_.transfer_id = ev.transfer.transfer_id;
    if (const auto* gs = std::get_if<dc::GetSetRequest>(&ev.message))
      pending_.request = *gs;
    else if (const auto* op = std::get_if<dc::ExecuteOpcodeRequest>(&ev.message))
      pending_.request = *op;
    else if (const auto* rs = std::get_if<dc::RestartNodeRequest>(&ev.message))
      pending_.request = *rs;
    else if (const auto* se = std::get_if<dc::SessionRequest>(&ev.message))
      pending_.request = *se;
    else
      bump(NodeCounter::kIgnoredMessage);
  } else {
    bump(NodeCounter::kIgnoredMessage);
  }
  return output();
}

template <class T>
std::span<const CanFrame> ControllerNode::respond_pending(const T& r, std::size_t request_index) noexcept {
  n_out_ = 0;
  cycle_ran_ = false;
  if (pending_.request.index() != request_index) {
    bump(NodeCounter::kEncodeFailed);
    return {};
  }
  append(dc::encode_service(r, dc::TransferKind::kResponse, pending_.can_id.data_type_id, opt_.node_id,
                            pending_.can_id.source_node_id, pending_.transfer_id, pending_.can_id.priority,
                            opt_.transport, room()));
  bump(NodeCounter::kServiceRequests);
  pending_.request.emplace<std::monostate>();
  return output();
}

std::span<const CanFrame> ControllerNode::respond(const dc::GetSetResponse& r) noexcept {
  return respond_pending(r, 1);
}
std::span<const CanFrame> ControllerNode::respond(const dc::ExecuteOpcodeResponse& r) noexcept {
  return respond_pending(r, 2);
}
std::span<const CanFrame> ControllerNode::respond(const dc::RestartNodeResponse& r) noexcept {
  return respond_pending(r, 3);
}
std::span<const CanFrame> ControllerNode::respond(const dc::SessionResponse& r) noexcept {
  const bool was_session = pending_.request.index() == 4;
  (void)respond_pending(r, 4);
  if (was_session) emit_node_status(last_uptime_s_, false);  // a waiting plant starts now
  return output();
}

bool ControllerNode::apply_config(const control::ControllerConfig& config, bool state_kept) noexcept {
  if (state_kept) {
    if (!ctl_.retune(config)) return false;
  } else {
    ctl_ = control::VehicleController(config);
  }
  bump(NodeCounter::kConfigApplied);
  return true;
}

void ControllerNode::start_session() noexcept {
  ctl_ = control::VehicleController(control::ControllerConfig(ctl_.config()));
  rx_.reset();
  have_cycle_ = false;
  have_sent_state_ = false;
  last_sent_ = control::InteractionStateOut{};
  have_last_seq_ = false;
  have_answer_ = false;
  answer_frames_ = 0;
  session_cycles_ = 0;
  ++sessions_;
  status_.mode = dc::NodeStatus::kModeInitialization;
  status_.health = to_node_health(ctl_.last_output().health);
  bump(NodeCounter::kSessionsStarted);
}

void ControllerNode::on_command(const dc::InteractionCommand& m, uint8_t source) noexcept {
  const bool from_gs = source == ctl_.config().nodes.ground_station;
  if (from_gs && have_last_seq_ && m.sequence == last_seq_) {
    bump(NodeCounter::kCmdRepeated);
    return;
  }
  const CommandConversion c = to_control(m, source, ctl_.armed());
  // Counted only for commands that are acted on; a foreign command is rejected by the library.
  if (from_gs && c.f_v_nan_zeroed) bump(NodeCounter::kCmdFvNanZeroed);
  if (ctl_.on_command(c.cmd) == control::CommandResult::kAccepted) {
    have_last_seq_ = true;
    last_seq_ = m.sequence;
    bump(NodeCounter::kCommandsApplied);
  }
}

void ControllerNode::on_mocap(const dc::MocapPose& pose) noexcept {
  const control::MocapPose p = to_control(pose);
  ctl_.on_mocap(p);
  if (!ctl_.armed()) return;
  if (const control::ControlOutput* o = ctl_.check_imu_silence(p.t_capture_us)) {
    bump(NodeCounter::kWatchdogDisarm);
    // Stamped with the sensor time of the decision (the pose's capture time), not with the last IMU
    // sample's: the State then says when the watchdog disarmed (scenarios/faults/imu_loss.yaml).
    control::InteractionStateOut st = o->state;
    st.t_us = std::max(st.t_us, p.t_capture_us);
    emit_state(st);
    emit_raw_command(o->esc_cmd);
  }
}

bool ControllerNode::state_changed(const control::InteractionStateOut& s) const noexcept {
  return !have_sent_state_ || s.mode != last_sent_.mode || s.armed != last_sent_.armed ||
         s.failsafe_reason != last_sent_.failsafe_reason || s.failsafe_action != last_sent_.failsafe_action;
}

void ControllerNode::emit_state(const control::InteractionStateOut& s) noexcept {
  if (have_sent_state_ && state_changed(s)) ++state_changes_;
  append(state_pub_.publish(to_dronecan(s), room()));
  bump(NodeCounter::kStatesSent);
  have_sent_state_ = true;
  last_sent_ = s;
}

void ControllerNode::emit_node_status(uint32_t uptime_s, bool sensor_time) noexcept {
  const control::ControlOutput& out = ctl_.last_output();
  const uint64_t rejections = total_rejections();
  status_.uptime_sec = uptime_s;
  status_.health = to_node_health(out.health);
  status_.mode = have_cycle_ && ctl_.estimate().valid ? dc::NodeStatus::kModeOperational
                                                      : dc::NodeStatus::kModeInitialization;
  status_.sub_mode = 0;
  status_.vendor_specific_status_code = vendor_status_code(
      out.state.mode, out.state.armed, out.state.active_reasons, rejections - rejections_at_last_status_);
  rejections_at_last_status_ = rejections;
  last_uptime_s_ = uptime_s;
  append(status_pub_.publish(status_, room()));
  bump(sensor_time ? NodeCounter::kNodeStatusSent : NodeCounter::kHeartbeatsSent);
}

void ControllerNode::emit_raw_command(const std::array<int16_t, 4>& cmd) noexcept {
  have_answer_ = false;  // run_cycle keeps it as the answer; any other RawCommand supersedes it
  append(raw_pub_.publish(to_raw_command(cmd), room()));
  bump(NodeCounter::kRawCommandsSent);
}

void ControllerNode::run_cycle(const dc::ImuSample& sample) noexcept {
  const control::ControlOutput& out = ctl_.step(to_control(sample));
  bump(NodeCounter::kImuCycles);
  ++session_cycles_;
  // The schedule runs on the library's clock (the newest accepted sample time), which never goes
  // back even when a sample is rejected.
  const int64_t t = out.state.t_us;
  if (!have_cycle_) {
    have_cycle_ = true;
    first_cycle_t_us_ = t;
    uptime_offset_s_ = last_uptime_s_;
    next_state_due_us_ = t;
    next_status_due_us_ = t;
  }
  const bool state_due = opt_.state_period_us > 0 && t >= next_state_due_us_;
  if (state_due || state_changed(out.state)) {
    emit_state(out.state);
    if (state_due) {
      next_state_due_us_ += opt_.state_period_us;
      if (next_state_due_us_ <= t) next_state_due_us_ = t + opt_.state_period_us;
    }
  }
  if (t >= next_status_due_us_) {
    const int64_t up = (t - first_cycle_t_us_) / 1'000'000 + uptime_offset_s_;
    const auto up_s = static_cast<uint32_t>(up < 0 ? 0 : up);
    emit_node_status(up_s > last_uptime_s_ ? up_s : last_uptime_s_, true);
    next_status_due_us_ += opt_.status_period_us;
    if (next_status_due_us_ <= t) next_status_due_us_ = t + opt_.status_period_us;
  }
  const std::size_t first = n_out_;
  emit_raw_command(out.esc_cmd);
  if (n_out_ > first && n_out_ - first <= answer_.size()) {
    std::copy(out_.begin() + static_cast<std::ptrdiff_t>(first),
              out_.begin() + static_cast<std::ptrdiff_t>(n_out_), answer_.begin());
    answer_frames_ = n_out_ - first;
    have_answer_ = true;
  }
  cycle_ran_ = true;
}

}  // namespace hil::controller_node
