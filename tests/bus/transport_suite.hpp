// The one suite of transport semantics (transport_suite.cpp), instantiated for simbus
// (suite_simbus.cpp) and for SocketCAN on vcan0/vcan1 (suite_socketcan.cpp).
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
  /// URI of bus 0 or 1 of this test (simbus: fresh buses per test; SocketCAN: vcan0, vcan1).
  [[nodiscard]] std::string uri(int bus = 0) const;
  /// An endpoint on bus `bus`.
  [[nodiscard]] std::unique_ptr<Transport> open(int bus = 0, BusOptions options = {}) const;

 private:
  std::vector<std::string> simbus_names_;
};

/// Frame `id` carrying `n` as 4 big-endian bytes (what bus_peer sends).
CanFrame numbered(uint32_t id, uint32_t n);
uint32_t number_of(const CanFrame& f);

/// Receives until `n` data frames have arrived or one receive waits longer than `timeout_us`.
std::vector<CanFrame> receive_n(Transport& t, std::size_t n, int64_t timeout_us = 5'000'000);

/// The name of a Kind, for test names.
std::string kind_name(const ::testing::TestParamInfo<Kind>& info);

}  // namespace hil::bus::test
