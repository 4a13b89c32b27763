#include "hil/dronecan/node.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "hil/dronecan/build_info.hpp"

namespace hil::dronecan {

std::string version_text(const SoftwareVersion& v) {
  std::string s = std::to_string(v.major) + "." + std::to_string(v.minor);
  if ((v.optional_field_flags & SoftwareVersion::kFlagVcsCommit) != 0) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(v.vcs_commit));
    s += std::string(" (commit ") + buf + ")";
  }
  return s;
}

void check_publisher_args(uint8_t node_id, uint8_t priority) {
  if (node_id < 1 || node_id > kMaxNodeId)
    throw std::invalid_argument("node_id " + std::to_string(node_id) + " is outside 1..127");
  if (priority > kPriorityLowest)
    throw std::invalid_argument("priority " + std::to_string(priority) + " is above 31");
}

namespace {
Reassembler::Config reassembler_config(const Receiver::Config& c) {
  c.ids.validate();
  return Reassembler::Config{c.local_node_id, c.transport, c.slots, GetNodeInfoResponse::kMaxBytesFd};
}
}  // namespace

Receiver::Receiver(const Config& config) : config_(config), reassembler_(reassembler_config(config)) {
  register_catalog(reassembler_, config.ids);
}

const Receiver::Event& Receiver::on_frame(const bus::CanFrame& frame, int64_t rx_time_us) noexcept {
  if (event_.message.index() != 0) event_.message.emplace<std::monostate>();
  event_.decode = DecodeStatus::kOk;
  event_.rx = reassembler_.accept(frame, rx_time_us, event_.transfer);
  if (event_.rx == RxStatus::kComplete) {
    event_.decode = decode_message(event_.transfer, config_.ids, event_.message);
    ++decode_counters_[static_cast<std::size_t>(event_.decode)];
  }
  return event_;
}

NodeStatusPublisher::NodeStatusPublisher(uint8_t node_id, Transport transport, int64_t start_time_us,
                                         int64_t period_us, uint8_t priority)
    : pub_(node_id, NodeStatus::kDefaultDtid, priority, transport),
      start_us_(start_time_us),
      period_us_(period_us),
      next_due_us_(start_time_us) {
  if (period_us <= 0) throw std::invalid_argument("NodeStatusPublisher: period_us must be > 0");
}

std::size_t NodeStatusPublisher::poll(int64_t now_us, std::span<bus::CanFrame> out) noexcept {
  if (now_us < next_due_us_) return 0;
  const int64_t up = (now_us - start_us_) / 1'000'000;
  status.uptime_sec = static_cast<uint32_t>(up < 0 ? 0 : up);
  const EncodeResult r = pub_.publish(status, out);
  if (!r.ok()) return 0;
  // Next due one period after the last due time; if we are more than a period late, skip ahead.
  next_due_us_ += period_us_;
  if (next_due_us_ <= now_us) next_due_us_ = now_us + period_us_;
  return r.frames;
}

GetNodeInfoServer::GetNodeInfoServer(uint8_t node_id, Transport transport, const GetNodeInfoResponse& info)
    : node_id_(node_id), transport_(transport), info_(info) {
  check_publisher_args(node_id, 0);
}

EncodeResult GetNodeInfoServer::respond(const Receiver::Event& ev, const NodeStatus& current,
                                        std::span<bus::CanFrame> out) noexcept {
  if (ev.rx != RxStatus::kComplete || ev.decode != DecodeStatus::kOk) return {};
  const CanId& rq = ev.transfer.can_id;
  if (rq.kind != TransferKind::kRequest || rq.data_type_id != GetNodeInfoRequest::kDefaultDtid ||
      rq.destination_node_id != node_id_)
    return {};
  info_.status = current;
  std::array<uint8_t, GetNodeInfoResponse::kMaxBytesFd> payload{};
  const std::size_t n = encode(info_, payload, transport_);
  if (n == kEncodeFailed) return {EncodeStatus::kBufferTooSmall, 0};
  TransferHeader h;
  h.can_id.priority = rq.priority;
  h.can_id.kind = TransferKind::kResponse;
  h.can_id.data_type_id = rq.data_type_id;
  h.can_id.source_node_id = node_id_;
  h.can_id.destination_node_id = rq.source_node_id;
  h.transfer_id = ev.transfer.transfer_id;
  return encode_transfer(h, GetNodeInfoResponse::kSignature, std::span<const uint8_t>(payload.data(), n),
                         transport_, out);
}

ServiceClient::ServiceClient(uint8_t node_id, Transport transport, uint8_t priority)
    : node_id_(node_id), transport_(transport), priority_(priority) {
  check_publisher_args(node_id, priority);
}

GetNodeInfoClient::GetNodeInfoClient(uint8_t node_id, Transport transport, uint8_t priority)
    : node_id_(node_id), transport_(transport), priority_(priority) {
  check_publisher_args(node_id, priority);
}

EncodeResult GetNodeInfoClient::request(uint8_t server, std::span<bus::CanFrame> out) noexcept {
  if (server < 1 || server > kMaxNodeId) return {EncodeStatus::kBadNodeId, 0};
  TransferHeader h;
  h.can_id.priority = priority_;
  h.can_id.kind = TransferKind::kRequest;
  h.can_id.data_type_id = GetNodeInfoRequest::kDefaultDtid;
  h.can_id.source_node_id = node_id_;
  h.can_id.destination_node_id = server;
  h.transfer_id = tids_[server].peek();
  const EncodeResult r = encode_transfer(h, GetNodeInfoRequest::kSignature, {}, transport_, out);
  if (r.ok()) (void)tids_[server].next();
  return r;
}

}  // namespace hil::dronecan
