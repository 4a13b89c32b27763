// The one suite of transport semantics (transport_suite.cpp), instantiated for simbus
// (suite_simbus.cpp) and for SocketCAN (suite_socketcan.cpp): on vcan0/vcan1, or on the buses that
// HIL_SOCKETCAN_BUSES names, each as its interfaces joined by '+': "can0+can1,can2+can3" are two
// buses of two real CAN controllers each (the realcan VM tier). A bus's endpoints are spread over
// its interfaces in turn, so a frame goes from one controller to another over the wire as well as
// to the sockets of its own interface (the driver's echo).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "hil/bus/transport.hpp"

namespace hil::bus::test {

enum class Kind { kSimbus, kSocketcan };
inline void PrintTo(Kind k, std::ostream* os) {
  *os << (k == Kind::kSimbus ? "simbus" : "socketcan");
}

class TransportSuite : public ::testing::TestWithParam<Kind> {
 protected:
  void SetUp() override;
  void TearDown() override;

  [[nodiscard]] bool simbus() const { return GetParam() == Kind::kSimbus; }
  /// URI of bus 0 or 1 of this test (simbus: fresh buses per test; SocketCAN: its first interface).
  [[nodiscard]] std::string uri(int bus = 0) const;
  /// An endpoint on bus `bus` (SocketCAN: on the bus's next interface, in turn).
  [[nodiscard]] std::unique_ptr<Transport> open(int bus = 0, BusOptions options = {}) const;
  /// SocketCAN: the interfaces of bus `bus`.
  [[nodiscard]] const std::vector<std::string>& interfaces(int bus = 0) const {
    return buses_.at(static_cast<std::size_t>(bus));
  }
  /// Every interface of the test's buses carries CAN FD frames (simbus: always).
  [[nodiscard]] bool fd_capable() const { return fd_capable_; }
  /// The buses are real CAN controllers (link kind "can"), not vcan.
  [[nodiscard]] bool controllers() const { return controllers_; }

 private:
  std::vector<std::string> simbus_names_;
  std::vector<std::vector<std::string>> buses_;
  bool fd_capable_ = true;
  bool controllers_ = false;
  mutable std::vector<std::size_t> next_{0, 0};
};

/// Frame `id` carrying `n` as 4 big-endian bytes (what bus_peer sends).
CanFrame numbered(uint32_t id, uint32_t n);
uint32_t number_of(const CanFrame& f);

/// Receives until `n` data frames have arrived or one receive waits longer than `timeout_us`.
std::vector<CanFrame> receive_n(Transport& t, std::size_t n, int64_t timeout_us = 5'000'000);

/// The name of a Kind, for test names.
std::string kind_name(const ::testing::TestParamInfo<Kind>& info);

}  // namespace hil::bus::test
