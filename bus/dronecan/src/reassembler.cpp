#include "hil/dronecan/reassembler.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "hil/dronecan/crc.hpp"

namespace hil::dronecan {

namespace {
// Slack per slot: the FD padding of a last frame (at most 15 bytes) plus one frame of data that is
// copied before the length check.
constexpr std::size_t kSlotSlack = 64;
// On FD a reassembled payload may end in up to 15 padding bytes (a 49-byte frame padded to 64).
constexpr std::size_t kFdPaddingAllowance = 15;
}  // namespace

const char* to_string(RxStatus s) noexcept {
  switch (s) {
    case RxStatus::kAccepted: return "accepted";
    case RxStatus::kComplete: return "complete";
    case RxStatus::kIncompatibleFrame: return "incompatible frame";
    case RxStatus::kFdNotEnabled: return "FD frame on a classic bus";
    case RxStatus::kTransportMismatch: return "FD and classic frames mixed in one transfer";
    case RxStatus::kNotForThisNode: return "service frame for another node";
    case RxStatus::kUnknownType: return "unknown data type";
    case RxStatus::kAnonymousMultiFrame: return "anonymous multi-frame transfer";
    case RxStatus::kMissedStart: return "missed start of transfer";
    case RxStatus::kWrongToggle: return "wrong toggle bit";
    case RxStatus::kUnexpectedTransferId: return "unexpected transfer ID";
    case RxStatus::kDuplicate: return "duplicate transfer";
    case RxStatus::kShortFirstFrame: return "short first frame";
    case RxStatus::kCrcMismatch: return "CRC mismatch";
    case RxStatus::kTooLong: return "transfer too long";
    case RxStatus::kTableFull: return "receiver table full";
    case RxStatus::kCount: break;
  }
  return "unknown";
}

Reassembler::Reassembler(const Config& config) : config_(config) {
  if (config.local_node_id > kMaxNodeId)
    throw std::invalid_argument("Reassembler: local_node_id " + std::to_string(config.local_node_id) +
                                " is outside 0..127");
  if (config.slots == 0 || config.slots > 4096)
    throw std::invalid_argument("Reassembler: slots must be in 1..4096, got " + std::to_string(config.slots));
  if (config.max_payload == 0 || config.max_payload > 65535)
    throw std::invalid_argument("Reassembler: max_payload must be in 1..65535, got " +
                                std::to_string(config.max_payload));
  slots_.resize(config.slots);
  buffers_.resize(config.slots * (config.max_payload + kSlotSlack));
}

void Reassembler::add_type(TransferKind kind, uint16_t data_type_id, uint64_t signature,
                           std::size_t max_payload) {
  if (max_payload > config_.max_payload)
    throw std::invalid_argument("Reassembler::add_type: data type " + std::to_string(data_type_id) +
                                " needs " + std::to_string(max_payload) + " bytes, slots hold max_payload " +
                                std::to_string(config_.max_payload));
  if (kind != TransferKind::kMessage && data_type_id > kMaxServiceDtid)
    throw std::invalid_argument("Reassembler::add_type: service data type ID " +
                                std::to_string(data_type_id) + " above 255");
  for (std::size_t i = 0; i < n_types_; ++i)
    if (types_[i].kind == kind && types_[i].dtid == data_type_id) {
      types_[i] = TypeEntry{kind, data_type_id, signature, max_payload};
      return;
    }
  if (n_types_ == types_.size())
    throw std::invalid_argument("Reassembler::add_type: more than 32 data types");
  types_[n_types_++] = TypeEntry{kind, data_type_id, signature, max_payload};
}

void Reassembler::reset() noexcept {
  for (Slot& s : slots_) s = Slot{};
}

std::size_t Reassembler::slots_in_use() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.used; }));
}

std::vector<RxPending> Reassembler::pending() const {
  std::vector<RxPending> out;
  for (const Slot& s : slots_) {
    if (!s.used || !s.in_progress) continue;
    CanId id;
    id.priority = s.priority;
    id.kind = s.kind;
    id.data_type_id = s.dtid;
    id.source_node_id = s.source;
    id.destination_node_id = s.destination;
    out.push_back(RxPending{id, s.tid, s.transfer_ts_us, s.len});
  }
  return out;
}

RxStatus Reassembler::finish(RxStatus s) noexcept {
  ++counters_.by_status[static_cast<std::size_t>(s)];
  return s;
}

const Reassembler::TypeEntry* Reassembler::find_type(TransferKind kind, uint16_t dtid) const noexcept {
  for (std::size_t i = 0; i < n_types_; ++i)
    if (types_[i].kind == kind && types_[i].dtid == dtid) return &types_[i];
  return nullptr;
}

Reassembler::Slot* Reassembler::find_or_claim_slot(const CanId& id, int64_t now_us,
                                                   bool& table_full) noexcept {
  table_full = false;
  Slot* free_slot = nullptr;
  Slot* stale = nullptr;
  for (Slot& s : slots_) {
    if (!s.used) {
      if (free_slot == nullptr) free_slot = &s;
      continue;
    }
    if (s.source == id.source_node_id && s.dtid == id.data_type_id && s.kind == id.kind &&
        s.destination == id.destination_node_id)
      return &s;
    if (stale == nullptr && now_us - s.transfer_ts_us > kTransferIdTimeoutUs) stale = &s;
  }
  Slot* s = free_slot;
  if (s == nullptr && stale != nullptr) {
    s = stale;
    if (s->in_progress) ++counters_.abandoned;
    ++counters_.evicted;
  }
  if (s == nullptr) {
    table_full = true;
    return nullptr;
  }
  *s = Slot{};
  s->used = true;
  s->kind = id.kind;
  s->dtid = id.data_type_id;
  s->source = id.source_node_id;
  s->destination = id.destination_node_id;
  return s;  // uninitialized: the state update below restarts it
}

RxStatus Reassembler::accept(const bus::CanFrame& frame, int64_t now_us, RxTransfer& out) noexcept {
  if (!frame.extended() || frame.rtr() || frame.error() || frame.len < 1 ||
      bus::validate(frame) != bus::FrameError::kNone)
    return finish(RxStatus::kIncompatibleFrame);
  if (frame.fd() && config_.transport != Transport::kFd) return finish(RxStatus::kFdNotEnabled);

  const CanId id = parse_can_id(frame.id);
  if (id.service()) {
    if (id.source_node_id == 0) return finish(RxStatus::kIncompatibleFrame);  // services are never anonymous
    if (config_.local_node_id != 0 && id.destination_node_id != config_.local_node_id)
      return finish(RxStatus::kNotForThisNode);
  }
  const TailByte tail = parse_tail_byte(frame.data[frame.len - 1]);
  const std::size_t data_len = frame.len - 1U;
  const TypeEntry* type = find_type(id.kind, id.data_type_id);
  if (type == nullptr) return finish(RxStatus::kUnknownType);

  const Transport frame_transport = frame.fd() ? Transport::kFd : Transport::kClassic;
  const std::size_t allowance = frame.fd() ? kFdPaddingAllowance : 0;

  if (id.anonymous()) {
    if (!tail.start_of_transfer || !tail.end_of_transfer || tail.toggle)
      return finish(RxStatus::kAnonymousMultiFrame);
    if (data_len > type->max_payload + allowance) return finish(RxStatus::kTooLong);
    std::copy_n(frame.data.begin(), data_len, anon_buffer_.begin());
    out = RxTransfer{id, tail.transfer_id, now_us, frame_transport, {anon_buffer_.data(), data_len}};
    return finish(RxStatus::kComplete);
  }

  if (tail.start_of_transfer && !tail.end_of_transfer && data_len <= 2)
    return finish(RxStatus::kShortFirstFrame);

  bool table_full = false;
  Slot* s = find_or_claim_slot(id, now_us, table_full);
  if (s == nullptr) return finish(RxStatus::kTableFull);
  uint8_t* buf =
      buffers_.data() + static_cast<std::size_t>(s - slots_.data()) * (config_.max_payload + kSlotSlack);

  // The spec's state flags (4.1 "State update in a non-redundant interface configuration").
  const bool timed_out = now_us - s->transfer_ts_us > kTransferIdTimeoutUs;
  const bool not_previous_tid = tid_forward_distance(tail.transfer_id, s->tid) > 1;
  const bool need_restart = !s->initialized || timed_out || (tail.start_of_transfer && not_previous_tid);
  if (need_restart) {
    if (s->in_progress) ++counters_.abandoned;
    s->initialized = true;
    s->tid = tail.transfer_id;
    s->len = 0;
    s->toggle = false;
    s->in_progress = false;
    if (!tail.start_of_transfer) {
      s->tid = static_cast<uint8_t>((s->tid + 1) & kTransferIdMask);
      return finish(RxStatus::kMissedStart);
    }
  }
  if (!tail.start_of_transfer && !s->in_progress) return finish(RxStatus::kMissedStart);
  if (tail.toggle != s->toggle) return finish(RxStatus::kWrongToggle);
  if (tail.transfer_id != s->tid) {
    if (tail.start_of_transfer && tid_forward_distance(tail.transfer_id, s->tid) == 1)
      return finish(RxStatus::kDuplicate);
    return finish(RxStatus::kUnexpectedTransferId);
  }
  if (!tail.start_of_transfer && s->fd != frame.fd()) return finish(RxStatus::kTransportMismatch);

  const uint8_t* data = frame.data.data();
  std::size_t n = data_len;
  if (tail.start_of_transfer) {
    if (s->in_progress) ++counters_.abandoned;  // a repeated first frame restarts the assembly
    s->transfer_ts_us = now_us;
    s->in_progress = true;
    s->len = 0;
    s->fd = frame.fd();
    s->priority = id.priority;
    s->multi = !tail.end_of_transfer;
    if (s->multi) {
      s->crc = static_cast<uint16_t>(data[0] | (data[1] << 8));
      data += 2;
      n -= 2;
    }
  }
  if (s->len + n > type->max_payload + allowance) {
    s->in_progress = false;
    s->len = 0;
    s->toggle = false;
    s->tid = static_cast<uint8_t>((s->tid + 1) & kTransferIdMask);
    ++counters_.abandoned;
    return finish(RxStatus::kTooLong);
  }
  std::copy_n(data, n, buf + s->len);
  s->len += n;
  s->toggle = !s->toggle;
  if (!tail.end_of_transfer) return finish(RxStatus::kAccepted);

  // Transfer complete: the next one is expected with the following transfer ID.
  s->tid = static_cast<uint8_t>((s->tid + 1) & kTransferIdMask);
  s->toggle = false;
  s->in_progress = false;
  const std::size_t len = s->len;
  s->len = 0;
  if (s->multi) {
    const uint16_t crc = crc16_add(signature_crc_seed(type->signature), std::span<const uint8_t>(buf, len));
    if (crc != s->crc) return finish(RxStatus::kCrcMismatch);
  }
  CanId cid = id;
  cid.priority = s->priority;
  out = RxTransfer{
      cid, tail.transfer_id, s->transfer_ts_us, s->fd ? Transport::kFd : Transport::kClassic, {buf, len}};
  return finish(RxStatus::kComplete);
}

}  // namespace hil::dronecan
