// libFuzzer target: DroneCAN frame reassembly and decoding of every catalog type.
//
// Input = a sequence of frame records, each
//   [flags:1][len:1][id:4 LE][data:len][dt_us:2 LE]
// (flags/len/id taken as they come, so invalid frames are fed too; len is cut to 64 and to what is
// left). Every frame goes to a classic and an FD receiver (monitor mode and as node 10) and a
// 3-slot reassembler (table-full and eviction paths); every decoded message is formatted and
// re-encoded. The whole input is also decoded directly as a payload of every type on both transports.
// Invariants (trap on violation): one status per frame; a re-encoded message decodes again.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <variant>

#include "hil/dronecan/format.hpp"
#include "hil/dronecan/node.hpp"

namespace {

using namespace hil::dronecan;

template <class T>
void reencode(const T& m, Transport t) {
  std::array<uint8_t, T::kMaxBytesFd> buf{};
  const std::size_t n = encode(m, buf, t);
  if (n == kEncodeFailed) __builtin_trap();
  T back;
  if (decode(std::span<const uint8_t>(buf.data(), n), back, t) != DecodeStatus::kOk) __builtin_trap();
}

void check_message(const Message& msg, Transport t) {
  std::visit(
      [t](const auto& m) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(m)>, std::monostate>) reencode(m, t);
      },
      msg);
  const std::string a = fields_text(msg);
  const std::string b = fields_json(msg);
  if (msg.index() != 0 && message_type_name(msg).empty()) __builtin_trap();
  (void)a;
  (void)b;
}

template <class T>
void decode_as(std::span<const uint8_t> in, Transport t) {
  T m;
  if (decode(in, m, t) == DecodeStatus::kOk) check_message(Message{m}, t);
}

uint64_t total(const RxCounters& c) {
  uint64_t s = 0;
  for (uint64_t v : c.by_status) s += v;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const DataTypeIds ids;
  Receiver classic({0, Transport::kClassic, ids, 8});
  Receiver fd({0, Transport::kFd, ids, 8});
  Receiver node({10, Transport::kClassic, ids, 8});
  Reassembler tiny({10, Transport::kClassic, 3, GetNodeInfoResponse::kMaxBytesFd});
  register_catalog(tiny, ids);

  std::size_t pos = 0;
  int64_t t_us = 0;
  uint64_t frames = 0;
  while (pos + 6 <= size) {
    hil::bus::CanFrame f;
    f.flags = data[pos];
    const std::size_t want = data[pos + 1];
    std::memcpy(&f.id, data + pos + 2, 4);
    pos += 6;
    // The length field is taken as given (up to 64: invalid classic/FD lengths are fed too); the bytes
    // present in the input fill the data, the rest stays zero.
    f.len = static_cast<uint8_t>(std::min<std::size_t>(want, 64));
    const std::size_t len = std::min<std::size_t>(f.len, size - pos);
    std::memcpy(f.data.data(), data + pos, len);
    pos += len;
    if (pos + 2 <= size) {
      t_us += static_cast<int64_t>(data[pos] | (data[pos + 1] << 8)) * 64;  // up to ~4 s steps
      pos += 2;
    }
    f.timestamp_us = t_us;
    ++frames;
    for (Receiver* rx : {&classic, &fd, &node}) {
      const Receiver::Event& ev = rx->on_frame(f, t_us);
      if (ev.has_message()) check_message(ev.message, ev.transfer.transport);
      if (ev.rx == RxStatus::kComplete && ev.transfer.payload.size() > GetNodeInfoResponse::kMaxBytesFd + 15)
        __builtin_trap();
    }
    RxTransfer t;
    if (tiny.accept(f, t_us, t) == RxStatus::kComplete) {
      Message m;
      if (decode_message(t, ids, m) == DecodeStatus::kOk) check_message(m, t.transport);
    }
  }
  for (const Receiver* rx : {&classic, &fd, &node})
    if (total(rx->rx_counters()) != frames) __builtin_trap();
  if (total(tiny.counters()) != frames) __builtin_trap();
  (void)classic.reassembler().pending();

  const std::span<const uint8_t> whole(data, size);
  for (Transport tr : {Transport::kClassic, Transport::kFd}) {
    decode_as<NodeStatus>(whole, tr);
    decode_as<RawCommand>(whole, tr);
    decode_as<EscStatus>(whole, tr);
    decode_as<GetNodeInfoRequest>(whole, tr);
    decode_as<GetNodeInfoResponse>(whole, tr);
    decode_as<ImuSample>(whole, tr);
    decode_as<MocapPose>(whole, tr);
    decode_as<Wrench>(whole, tr);
    decode_as<InteractionCommand>(whole, tr);
    decode_as<InteractionState>(whole, tr);
    decode_as<GetSetRequest>(whole, tr);
    decode_as<GetSetResponse>(whole, tr);
    decode_as<ExecuteOpcodeRequest>(whole, tr);
    decode_as<ExecuteOpcodeResponse>(whole, tr);
    decode_as<RestartNodeRequest>(whole, tr);
    decode_as<RestartNodeResponse>(whole, tr);
    decode_as<SessionRequest>(whole, tr);
    decode_as<SessionResponse>(whole, tr);
  }
  return 0;
}
