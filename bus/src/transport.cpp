// The transport-independent parts: names of statuses and counters, filter matching, and open_bus.
#include "hil/bus/transport.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "hil/bus/simbus.hpp"
#include "socketcan.hpp"
#include "sys_error.hpp"

namespace hil::bus {

std::string errno_text(int err) {
  const char* desc = strerrordesc_np(err);
  const char* name = strerrorname_np(err);
  std::string s = desc != nullptr ? desc : "unknown error " + std::to_string(err);
  if (name != nullptr) s += std::string(" (") + name + ")";
  return s;
}

const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kErrorFrame: return "error frame received";
    case Status::kTimeout: return "timeout";
    case Status::kInterrupted: return "interrupted by a signal";
    case Status::kInvalidFrame: return "invalid frame";
    case Status::kFdNotEnabled: return "FD frame on an endpoint without FD";
    case Status::kTxBufferFull: return "transmit queue full";
    case Status::kNetworkDown: return "network interface down";
    case Status::kBusBroken: return "bus lock unrecoverable";
    case Status::kUnsupported: return "not supported by this transport";
    case Status::kIoError: return "I/O error";
  }
  return "unknown status";
}

const char* to_string(Counter c) noexcept {
  switch (c) {
    case Counter::kTxFrames: return "tx_frames";
    case Counter::kRxFrames: return "rx_frames";
    case Counter::kRxErrorFrames: return "rx_error_frames";
    case Counter::kTxInvalidFrame: return "tx_invalid_frame";
    case Counter::kTxFdNotEnabled: return "tx_fd_not_enabled";
    case Counter::kTxBufferFull: return "tx_buffer_full";
    case Counter::kTxNetworkDown: return "tx_network_down";
    case Counter::kTxIoError: return "tx_io_error";
    case Counter::kRxOverrun: return "rx_overrun";
    case Counter::kRxTruncated: return "rx_truncated";
    case Counter::kRxFdOnClassic: return "rx_fd_on_classic";
    case Counter::kRxInvalidFrame: return "rx_invalid_frame";
    case Counter::kRxIoError: return "rx_io_error";
    case Counter::kRxInterrupted: return "rx_interrupted";
    case Counter::kLockRecovered: return "lock_recovered";
    case Counter::kBusBroken: return "bus_broken";
    case Counter::kErrTxTimeout: return "err_tx_timeout";
    case Counter::kErrLostArbitration: return "err_lost_arbitration";
    case Counter::kErrController: return "err_controller";
    case Counter::kErrWarning: return "err_warning";
    case Counter::kErrPassive: return "err_passive";
    case Counter::kErrProtocol: return "err_protocol";
    case Counter::kErrTransceiver: return "err_transceiver";
    case Counter::kErrNoAck: return "err_no_ack";
    case Counter::kErrBusOff: return "err_bus_off";
    case Counter::kErrBusError: return "err_bus_error";
    case Counter::kErrRestarted: return "err_restarted";
    case Counter::kRxWaits: return "rx_waits";
    case Counter::kRxSpins: return "rx_spins";
    case Counter::kRxSpinHits: return "rx_spin_hits";
    case Counter::kRxSleeps: return "rx_sleeps";
    case Counter::kTxWakeups: return "tx_wakeups";
    case Counter::kTxHeld: return "tx_held";
    case Counter::kTxHoldTimeouts: return "tx_hold_timeouts";
    case Counter::kTxQueueWaits: return "tx_queue_waits";
    case Counter::kTxQueueWaitUs: return "tx_queue_wait_us";
    case Counter::kErrRxOverflow: return "err_rx_overflow";
    case Counter::kErrTxOverflow: return "err_tx_overflow";
    case Counter::kCount: break;
  }
  return "unknown_counter";
}

CanFilter normalize_filter(CanFilter f) {
  constexpr uint32_t kErrFlag = 0x20000000U;
  constexpr uint32_t kSffMask = 0x7FF;
  if ((f.mask & kErrFlag) != 0)
    throw std::invalid_argument(
        "CAN filter with the error flag in its mask: error frames are selected with "
        "BusOptions::error_frames");
  const bool inv = (f.id & CanFilter::kInvFlag) != 0;
  uint32_t id = f.id & ~CanFilter::kInvFlag;
  uint32_t mask = f.mask;
  // As the kernel does (af_can.c): a base-frame-only filter compares the 11 identifier bits only.
  if ((mask & CanFilter::kEffFlag) != 0 && (id & CanFilter::kEffFlag) == 0)
    mask &= kSffMask | CanFilter::kEffFlag | CanFilter::kRtrFlag;
  id &= mask;
  return {id | (inv ? CanFilter::kInvFlag : 0U), mask};
}

bool filters_accept(std::span<const CanFilter> filters, const CanFrame& f) noexcept {
  const uint32_t w = filter_word(f);
  for (const CanFilter& flt : filters) {
    const bool inv = (flt.id & CanFilter::kInvFlag) != 0;
    const bool eq = (w & flt.mask) == (flt.id & ~CanFilter::kInvFlag);
    if (eq != inv) return true;
  }
  return false;
}

namespace {

bool valid_ifname(std::string_view n) {
  if (n.empty() || n.size() > 15 || n == "." || n == "..") return false;
  for (char c : n)
    if (c == '/' || c == ':' || c <= ' ' || c == 0x7F) return false;
  return true;
}

}  // namespace

void check_bus_uri(std::string_view uri) {
  if (uri.empty()) return;
  constexpr std::string_view kSimbus = "simbus:";
  constexpr std::string_view kSocketcan = "socketcan:";
  if (uri.starts_with(kSimbus)) {
    validate_simbus_name(uri.substr(kSimbus.size()));
    return;
  }
  std::string_view ifname = uri;
  if (uri.starts_with(kSocketcan)) {
    ifname = uri.substr(kSocketcan.size());
  } else if (uri.find(':') != std::string_view::npos) {
    throw std::invalid_argument("bus URI '" + std::string(uri) +
                                "': unknown scheme; use socketcan:IFNAME, an interface name (vcan0, can0) or "
                                "simbus:NAME");
  }
  if (!valid_ifname(ifname))
    throw std::invalid_argument(
        "bus URI '" + std::string(uri) + "': '" + std::string(ifname) +
        "' is not a network interface name (1..15 characters, no '/', ':' or spaces)");
}

std::unique_ptr<Transport> open_bus(std::string_view uri, const BusOptions& options) {
  if (uri.empty()) return open_simbus("default", options);
  constexpr std::string_view kSimbus = "simbus:";
  constexpr std::string_view kSocketcan = "socketcan:";
  if (uri.starts_with(kSimbus)) return open_simbus(uri.substr(kSimbus.size()), options);
  std::string_view ifname = uri;
  if (uri.starts_with(kSocketcan)) {
    ifname = uri.substr(kSocketcan.size());
  } else if (uri.find(':') != std::string_view::npos) {
    throw std::invalid_argument("bus URI '" + std::string(uri) +
                                "': unknown scheme; use socketcan:IFNAME, an interface name (vcan0, can0) or "
                                "simbus:NAME");
  }
  if (!valid_ifname(ifname))
    throw std::invalid_argument(
        "bus URI '" + std::string(uri) + "': '" + std::string(ifname) +
        "' is not a network interface name (1..15 characters, no '/', ':' or spaces)");
  return open_socketcan(ifname, options);
}

}  // namespace hil::bus
