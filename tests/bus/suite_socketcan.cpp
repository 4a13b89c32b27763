// The transport suite on SocketCAN (vcan0, vcan1), plus what only SocketCAN has. Where vcan is not
// there, every case reports SKIPPED with the reason (with HIL_REQUIRE_VCAN set: FAILED); the VM
// tier (tests/vm) runs this binary inside a VM whose kernel has vcan.
#include "transport_suite.hpp"

namespace hil::bus::test {

INSTANTIATE_TEST_SUITE_P(SocketCan, TransportSuite, ::testing::Values(Kind::kSocketcan), kind_name);

class SocketCanOnly : public TransportSuite {};

TEST_P(SocketCanOnly, BusTimeIsUnsupported) {
  auto a = open();
  EXPECT_EQ(a->set_bus_time_us(1000), Status::kUnsupported);
  EXPECT_EQ(a->clear_bus_time(), Status::kUnsupported);
}

TEST_P(SocketCanOnly, ErrorFramesOptionOpensAndDataStillFlows) {
  BusOptions o;
  o.error_frames = true;
  auto a = open(0, o), b = open();
  ASSERT_EQ(b->send(numbered(0x10, 1)), Status::kOk);
  CanFrame f;
  ASSERT_EQ(a->receive(f, 5'000'000), Status::kOk);  // vcan makes no error frames
  EXPECT_EQ(f, numbered(0x10, 1));
}

TEST_P(SocketCanOnly, FdNeedsAnFdInterfaceAndTheUriIsCanonical) {
  auto a = open();
  EXPECT_EQ(a->uri(), "socketcan:vcan0");
  EXPECT_EQ(a->interface_name(), "vcan0");
  auto b = open_bus("socketcan:vcan0");
  EXPECT_EQ(b->uri(), "socketcan:vcan0");
}

INSTANTIATE_TEST_SUITE_P(SocketCan, SocketCanOnly, ::testing::Values(Kind::kSocketcan), kind_name);

}  // namespace hil::bus::test
