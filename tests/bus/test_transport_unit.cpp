// Transport pieces that need no bus: filter semantics, URIs and their errors, error-frame decoding.
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <cstring>

#include "hil/bus/error_event.hpp"
#include "hil/bus/transport.hpp"

namespace hil::bus {
namespace {

CanFrame frame(uint32_t id, bool ext, bool rtr = false) {
  CanFrame f;
  f.id = id;
  f.flags = static_cast<uint8_t>((ext ? CanFrame::kExtended : 0) | (rtr ? CanFrame::kRtr : 0));
  return f;
}

bool accepts(CanFilter flt, const CanFrame& f) {
  const CanFilter n[] = {normalize_filter(flt)};
  return filters_accept(n, f);
}

// Cases worked out by hand from the kernel's rule (af_can.c): accept iff
// (can_id & mask) == (id & mask), inverted with CAN_INV_FILTER; an SFF-only filter compares 11 bits.
TEST(CanFilter, MatchesLikeTheKernel) {
  EXPECT_TRUE(accepts(CanFilter::all(), frame(0x123, false)));
  EXPECT_TRUE(accepts(CanFilter::all(), frame(0x1ABCDEF, true)));
  // Mask without the EFF bit: base and extended frames with those low bits both match.
  const CanFilter low{0x123, 0x7FF};
  EXPECT_TRUE(accepts(low, frame(0x123, false)));
  EXPECT_TRUE(accepts(low, frame(0x123, true)));
  EXPECT_TRUE(accepts(low, frame(0x1000123, true)));
  EXPECT_FALSE(accepts(low, frame(0x124, false)));
  // standard(): base frames only.
  EXPECT_TRUE(accepts(CanFilter::standard(0x123), frame(0x123, false)));
  EXPECT_FALSE(accepts(CanFilter::standard(0x123), frame(0x123, true)));
  EXPECT_TRUE(accepts(CanFilter::standard(0x123), frame(0x123, false, true)));  // RTR not in the mask
  // extended() with a mask.
  EXPECT_TRUE(accepts(CanFilter::extended(0x18000000, 0x1F000000), frame(0x18FFFFFF, true)));
  EXPECT_FALSE(accepts(CanFilter::extended(0x18000000, 0x1F000000), frame(0x19000000, true)));
  EXPECT_FALSE(accepts(CanFilter::extended(0x123), frame(0x123, false)));
  // RTR in the mask.
  const CanFilter rtr{0x123 | CanFilter::kRtrFlag, 0x7FF | CanFilter::kRtrFlag | CanFilter::kEffFlag};
  EXPECT_TRUE(accepts(rtr, frame(0x123, false, true)));
  EXPECT_FALSE(accepts(rtr, frame(0x123, false, false)));
  // Inverted.
  EXPECT_FALSE(accepts(CanFilter::standard(0x123).inverted(), frame(0x123, false)));
  EXPECT_TRUE(accepts(CanFilter::standard(0x123).inverted(), frame(0x124, false)));
  EXPECT_TRUE(accepts(CanFilter::standard(0x123).inverted(), frame(0x123, true)));
  // SFF-only filter whose id has bits above 11: the kernel reduces the mask to 11 bits.
  EXPECT_TRUE(accepts({0x7123, 0x1FFFFFFF | CanFilter::kEffFlag}, frame(0x123, false)));
  // An empty set accepts nothing; several filters accept the union.
  EXPECT_FALSE(filters_accept({}, frame(0x123, false)));
  const CanFilter two[] = {normalize_filter(CanFilter::standard(0x1)),
                           normalize_filter(CanFilter::standard(0x2))};
  EXPECT_TRUE(filters_accept(two, frame(0x2, false)));
  EXPECT_FALSE(filters_accept(two, frame(0x3, false)));
  // Filters on error frames are not supported (error_frames selects them).
  EXPECT_THROW((void)normalize_filter({0, 0x20000000}), std::invalid_argument);
}

TEST(OpenBus, RejectsMalformedUris) {
  EXPECT_THROW((void)open_bus("tcp:localhost"), std::invalid_argument);
  EXPECT_THROW((void)open_bus("socketcan:"), std::invalid_argument);
  EXPECT_THROW((void)open_bus("a/b"), std::invalid_argument);
  EXPECT_THROW((void)open_bus("averyveryverylongname0"), std::invalid_argument);
  EXPECT_THROW((void)open_bus("simbus:"), std::invalid_argument);
  BusOptions neg;
  neg.spin_us = -1;
  EXPECT_THROW((void)open_bus("simbus:spin-check", neg), std::invalid_argument);
}

TEST(OpenBus, MissingSocketCanNamesTheCauseAndTheWaysOut) {
  // Whether this kernel has CAN or not, the interface does not exist: either way the message must
  // say what is wrong and how to get on.
  try {
    (void)open_bus("socketcan:hilnone9");
    FAIL() << "opened a non-existent interface";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("no CAN support") != std::string::npos ||
                m.find("no network interface named 'hilnone9'") != std::string::npos)
        << m;
    EXPECT_NE(m.find("simbus:NAME"), std::string::npos) << m;
    EXPECT_NE(m.find("./hil test"), std::string::npos) << m;
    EXPECT_NE(m.find("modprobe vcan && ip link add dev vcan0 type vcan && ip link set up vcan0"),
              std::string::npos)
        << m;
  }
}

TEST(ErrorEvent, DecodesClassesAndCounters) {
  CanFrame f;
  f.flags = CanFrame::kError;
  f.id = kErrClassController | kErrClassCounters | kErrClassBusOff;
  f.len = 8;
  const uint8_t data[8] = {0, kCtrlTxPassive | kCtrlRxWarning, 0, 0, 0, 0, 137, 99};
  std::memcpy(f.data.data(), data, 8);
  const ErrorEvent e = to_error_event(f);
  EXPECT_TRUE(e.bus_off());
  EXPECT_TRUE(e.error_passive());
  EXPECT_TRUE(e.error_warning());
  EXPECT_TRUE(e.counters_valid);
  EXPECT_EQ(e.tx_errors, 137);
  EXPECT_EQ(e.rx_errors, 99);
  TransportStats s;
  count_error_event(e, s);
  EXPECT_EQ(s[Counter::kErrBusOff], 1U);
  EXPECT_EQ(s[Counter::kErrPassive], 1U);
  EXPECT_EQ(s[Counter::kErrWarning], 1U);
  EXPECT_EQ(s[Counter::kErrController], 1U);
  EXPECT_EQ(s[Counter::kErrNoAck], 0U);
  char buf[128];
  describe(e, buf);
  EXPECT_STREQ(buf, "error-passive, error-warning, bus-off; tx_errors=137 rx_errors=99");
  f.id =
      kErrClassNoAck | kErrClassLostArbitration | kErrClassRestarted | kErrClassProtocol | kErrClassTxTimeout;
  const ErrorEvent e2 = to_error_event(f);
  EXPECT_FALSE(e2.counters_valid);
  describe(e2, buf);
  EXPECT_STREQ(buf, "tx timeout, lost arbitration, protocol violation, no ack, restarted");
}

// The controller's FIFO overran (an SJA1000's data overrun): the driver's error frame carries
// CAN_ERR_CRTL with CAN_ERR_CRTL_RX_OVERFLOW in data[1]; the kernel's values, not the library's.
TEST(ErrorEvent, ARxFifoOverrunIsCountedAsLostFrames) {
  CanFrame f;
  f.flags = CanFrame::kError;
  f.id = CAN_ERR_CRTL;
  f.len = CAN_ERR_DLC;
  f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  TransportStats s;
  count_error_event(to_error_event(f), s);
  EXPECT_EQ(s[Counter::kErrController], 1U);
  EXPECT_EQ(s[Counter::kErrRxOverflow], 1U);
  EXPECT_EQ(s[Counter::kErrTxOverflow], 0U);
  EXPECT_EQ(s[Counter::kErrWarning] + s[Counter::kErrPassive], 0U);
  f.data[1] = CAN_ERR_CRTL_TX_OVERFLOW;
  count_error_event(to_error_event(f), s);
  EXPECT_EQ(s[Counter::kErrRxOverflow], 1U);
  EXPECT_EQ(s[Counter::kErrTxOverflow], 1U);
  EXPECT_STREQ(to_string(Counter::kErrRxOverflow), "err_rx_overflow");
}

TEST(Counters, EveryCounterAndStatusHasAName) {
  for (std::size_t i = 0; i < kCounterCount; ++i)
    EXPECT_STRNE(to_string(static_cast<Counter>(i)), "unknown_counter") << i;
  for (int s = 0; s <= static_cast<int>(Status::kIoError); ++s)
    EXPECT_STRNE(to_string(static_cast<Status>(s)), "unknown status") << s;
}

}  // namespace
}  // namespace hil::bus
