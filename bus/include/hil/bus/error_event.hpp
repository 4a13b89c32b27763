// Error events: what a CAN controller reports in a SocketCAN error frame (linux/can/error.h),
// decoded into named classes and fields.
//
// An error frame is a CanFrame with kError set, `id` holding the class bits (CAN_ERR_* of
// linux/can/error.h, without CAN_ERR_FLAG) and 8 data bytes:
//   data[0] lost-arbitration bit, data[1] controller status, data[2] protocol violation type,
//   data[3] protocol violation location, data[4] transceiver status, data[6] tx error counter,
//   data[7] rx error counter (both valid when class kErrCounters is set, or on bus-off/passive/
//   warning from drivers that fill them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/bus/can_frame.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {

/// Class bits of an error frame's identifier (values of linux/can/error.h).
enum ErrorClass : uint32_t {
  kErrClassTxTimeout = 0x001,        ///< TX timeout (by the netdevice driver)
  kErrClassLostArbitration = 0x002,  ///< lost arbitration, bit in data[0]
  kErrClassController = 0x004,       ///< controller problems, data[1]
  kErrClassProtocol = 0x008,         ///< protocol violation, data[2..3]
  kErrClassTransceiver = 0x010,      ///< transceiver status, data[4]
  kErrClassNoAck = 0x020,            ///< no ACK on transmission
  kErrClassBusOff = 0x040,           ///< bus off
  kErrClassBusError = 0x080,         ///< bus error (may flood)
  kErrClassRestarted = 0x100,        ///< controller restarted
  kErrClassCounters = 0x200,         ///< data[6..7] hold the tx/rx error counters
};

/// Bits of data[1] (controller status).
enum ControllerStatus : uint8_t {
  kCtrlRxOverflow = 0x01,
  kCtrlTxOverflow = 0x02,
  kCtrlRxWarning = 0x04,
  kCtrlTxWarning = 0x08,
  kCtrlRxPassive = 0x10,
  kCtrlTxPassive = 0x20,
  kCtrlActive = 0x40,  ///< recovered to error-active
};

struct ErrorEvent {
  uint32_t classes = 0;              ///< ErrorClass bits
  uint8_t lost_arbitration_bit = 0;  ///< data[0], 0 = unspecified
  uint8_t controller = 0;            ///< ControllerStatus bits (data[1])
  uint8_t protocol_type = 0;         ///< CAN_ERR_PROT_* type bits (data[2])
  uint8_t protocol_location = 0;     ///< CAN_ERR_PROT_LOC_* (data[3])
  uint8_t transceiver = 0;           ///< CAN_ERR_TRX_* (data[4])
  bool counters_valid = false;       ///< tx_errors/rx_errors are known
  uint8_t tx_errors = 0;             ///< transmit error counter (TEC)
  uint8_t rx_errors = 0;             ///< receive error counter (REC)
  int64_t timestamp_us = 0;

  [[nodiscard]] bool has(ErrorClass c) const noexcept { return (classes & c) != 0; }
  [[nodiscard]] bool bus_off() const noexcept { return has(kErrClassBusOff); }
  [[nodiscard]] bool error_passive() const noexcept {
    return (controller & (kCtrlRxPassive | kCtrlTxPassive)) != 0;
  }
  [[nodiscard]] bool error_warning() const noexcept {
    return (controller & (kCtrlRxWarning | kCtrlTxWarning)) != 0;
  }
};

/// Decodes an error frame (precondition: f.error()). Never fails; unknown bits are kept.
[[nodiscard]] ErrorEvent to_error_event(const CanFrame& f) noexcept;

/// Adds one to every error-class counter the event belongs to.
void count_error_event(const ErrorEvent& e, TransportStats& stats) noexcept;

/// A one-line description ("bus-off, tx_errors=255 rx_errors=0") into `buf` (always terminated);
/// returns the length written.
std::size_t describe(const ErrorEvent& e, std::span<char> buf) noexcept;

}  // namespace hil::bus
