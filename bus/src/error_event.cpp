#include "hil/bus/error_event.hpp"

#include <cstdio>

namespace hil::bus {

ErrorEvent to_error_event(const CanFrame& f) noexcept {
  ErrorEvent e;
  e.classes = f.id;
  e.timestamp_us = f.timestamp_us;
  auto byte = [&f](std::size_t i) -> uint8_t { return i < f.len ? f.data[i] : 0; };
  e.lost_arbitration_bit = byte(0);
  e.controller = byte(1);
  e.protocol_type = byte(2);
  e.protocol_location = byte(3);
  e.transceiver = byte(4);
  e.tx_errors = byte(6);
  e.rx_errors = byte(7);
  e.counters_valid = (f.id & kErrClassCounters) != 0;
  return e;
}

void count_error_event(const ErrorEvent& e, TransportStats& s) noexcept {
  if (e.has(kErrClassTxTimeout)) s.add(Counter::kErrTxTimeout);
  if (e.has(kErrClassLostArbitration)) s.add(Counter::kErrLostArbitration);
  if (e.has(kErrClassController)) {
    s.add(Counter::kErrController);
    if (e.error_warning()) s.add(Counter::kErrWarning);
    if (e.error_passive()) s.add(Counter::kErrPassive);
    if ((e.controller & kCtrlRxOverflow) != 0) s.add(Counter::kErrRxOverflow);
    if ((e.controller & kCtrlTxOverflow) != 0) s.add(Counter::kErrTxOverflow);
  }
  if (e.has(kErrClassProtocol)) s.add(Counter::kErrProtocol);
  if (e.has(kErrClassTransceiver)) s.add(Counter::kErrTransceiver);
  if (e.has(kErrClassNoAck)) s.add(Counter::kErrNoAck);
  if (e.has(kErrClassBusOff)) s.add(Counter::kErrBusOff);
  if (e.has(kErrClassBusError)) s.add(Counter::kErrBusError);
  if (e.has(kErrClassRestarted)) s.add(Counter::kErrRestarted);
}

std::size_t describe(const ErrorEvent& e, std::span<char> buf) noexcept {
  if (buf.empty()) return 0;
  std::size_t n = 0;
  auto put = [&](const char* s) {
    const int w = std::snprintf(buf.data() + n, buf.size() - n, "%s%s", n == 0 ? "" : ", ", s);
    if (w > 0) n = std::min(buf.size() - 1, n + static_cast<std::size_t>(w));
  };
  if (e.has(kErrClassTxTimeout)) put("tx timeout");
  if (e.has(kErrClassLostArbitration)) put("lost arbitration");
  if (e.has(kErrClassController)) {
    if (e.error_passive()) put("error-passive");
    if (e.error_warning()) put("error-warning");
    if (e.controller & kCtrlRxOverflow) put("controller rx overflow");
    if (e.controller & kCtrlTxOverflow) put("controller tx overflow");
    if (e.controller & kCtrlActive) put("back to error-active");
    if ((e.controller & 0x7F) == 0) put("controller problem");
  }
  if (e.has(kErrClassProtocol)) put("protocol violation");
  if (e.has(kErrClassTransceiver)) put("transceiver problem");
  if (e.has(kErrClassNoAck)) put("no ack");
  if (e.has(kErrClassBusOff)) put("bus-off");
  if (e.has(kErrClassBusError)) put("bus error");
  if (e.has(kErrClassRestarted)) put("restarted");
  if (n == 0) put("error frame without class");
  if (e.counters_valid) {
    const int w = std::snprintf(buf.data() + n, buf.size() - n, "; tx_errors=%u rx_errors=%u",
                                unsigned{e.tx_errors}, unsigned{e.rx_errors});
    if (w > 0) n = std::min(buf.size() - 1, n + static_cast<std::size_t>(w));
  }
  return n;
}

}  // namespace hil::bus
