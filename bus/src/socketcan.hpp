// SocketCAN transport (internal header; use open_bus).
#pragma once

#include <memory>
#include <string_view>

#include "hil/bus/transport.hpp"

namespace hil::bus {

/// Opens a CAN_RAW socket bound to interface `ifname`. Throws std::runtime_error with the cause
/// and the way out (no CAN in the kernel, no such interface, not a CAN interface, no FD MTU, ...).
std::unique_ptr<Transport> open_socketcan(std::string_view ifname, const BusOptions& options);

}  // namespace hil::bus
