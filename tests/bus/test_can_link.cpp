// can_link.hpp: the RTM_NEWLINK parser on messages built here byte by byte (from the uapi layout,
// not from the parser's code), the judgement of a link before a run, the bus-off monitor driven by
// a scripted reader (states the qemu emulation cannot produce), and one real netlink query (the
// loopback interface exists on every host).
#include <gtest/gtest.h>
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>

#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "hil/bus/can_link.hpp"
#include "hil/json/json.hpp"

namespace hil::bus {
namespace {

// A netlink attribute writer: type, payload, 4-byte alignment; nests patch their length.
class Msg {
 public:
  Msg() {
    bytes_.resize(NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(ifinfomsg)));
    nlmsghdr h{};
    h.nlmsg_type = RTM_NEWLINK;
    std::memcpy(bytes_.data(), &h, sizeof h);
  }
  void ifinfo(int index, unsigned flags) {
    ifinfomsg i{};
    i.ifi_index = index;
    i.ifi_flags = flags;
    std::memcpy(bytes_.data() + NLMSG_HDRLEN, &i, sizeof i);
  }
  void attr(uint16_t type, const void* data, std::size_t n) {
    rtattr a{};
    a.rta_type = type;
    a.rta_len = static_cast<unsigned short>(sizeof a + n);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + ((a.rta_len + 3U) & ~3U), 0);
    std::memcpy(bytes_.data() + at, &a, sizeof a);
    std::memcpy(bytes_.data() + at + sizeof a, data, n);
  }
  void str(uint16_t type, const std::string& s) { attr(type, s.c_str(), s.size() + 1); }
  template <class T>
  void val(uint16_t type, const T& v) {
    attr(type, &v, sizeof v);
  }
  std::size_t begin(uint16_t type) {
    const std::size_t at = bytes_.size();
    rtattr a{};
    a.rta_type = static_cast<unsigned short>(type | NLA_F_NESTED);
    bytes_.resize(at + sizeof a);
    std::memcpy(bytes_.data() + at, &a, sizeof a);
    return at;
  }
  void end(std::size_t at) {
    rtattr a{};
    std::memcpy(&a, bytes_.data() + at, sizeof a);
    a.rta_len = static_cast<unsigned short>(bytes_.size() - at);
    std::memcpy(bytes_.data() + at, &a, sizeof a);
  }
  std::vector<uint8_t> done() {
    nlmsghdr h{};
    std::memcpy(&h, bytes_.data(), sizeof h);
    h.nlmsg_len = static_cast<uint32_t>(bytes_.size());
    std::memcpy(bytes_.data(), &h, sizeof h);
    return bytes_;
  }

 private:
  std::vector<uint8_t> bytes_;
};

// can1: an SJA1000-like controller, BUS-OFF, 500 kbit/s at 87.5 %, restart-ms 0, FD supported.
std::vector<uint8_t> controller_message(uint32_t state = CAN_STATE_BUS_OFF) {
  Msg m;
  m.ifinfo(7, IFF_UP);  // up, no carrier (bus-off)
  m.str(IFLA_IFNAME, "can1");
  m.val<uint32_t>(IFLA_MTU, 16);
  m.val<uint32_t>(IFLA_TXQLEN, 10);
  rtnl_link_stats64 st{};
  st.rx_packets = 1000;
  st.tx_packets = 900;
  st.rx_errors = 12;
  st.rx_over_errors = 5;
  st.rx_fifo_errors = 1;
  st.tx_errors = 3;
  m.val(IFLA_STATS64, st);
  const std::size_t li = m.begin(IFLA_LINKINFO);
  m.str(IFLA_INFO_KIND, "can");
  const std::size_t data = m.begin(IFLA_INFO_DATA);
  can_bittiming bt{};
  bt.bitrate = 500000;
  bt.sample_point = 875;
  m.val(IFLA_CAN_BITTIMING, bt);
  m.val<uint32_t>(IFLA_CAN_STATE, state);
  can_ctrlmode cm{};
  cm.flags = CAN_CTRLMODE_BERR_REPORTING;
  m.val(IFLA_CAN_CTRLMODE, cm);
  m.val<uint32_t>(IFLA_CAN_RESTART_MS, 0);
  can_berr_counter be{};
  be.txerr = 255;
  be.rxerr = 3;
  m.val(IFLA_CAN_BERR_COUNTER, be);
  const std::size_t ext = m.begin(IFLA_CAN_CTRLMODE_EXT);
  m.val<uint32_t>(IFLA_CAN_CTRLMODE_SUPPORTED, CAN_CTRLMODE_FD | CAN_CTRLMODE_LOOPBACK);
  m.end(ext);
  m.end(data);
  can_device_stats ds{};
  ds.bus_off = 2;
  ds.restarts = 1;
  ds.error_passive = 4;
  m.val(IFLA_INFO_XSTATS, ds);
  m.end(li);
  return m.done();
}

TEST(CanLink, ParsesAControllersStateCountersAndTiming) {
  const std::vector<uint8_t> msg = controller_message();
  CanLinkInfo l;
  ASSERT_TRUE(parse_can_link(msg, l));
  EXPECT_EQ(l.name_view(), "can1");
  EXPECT_EQ(l.kind_view(), "can");
  EXPECT_TRUE(l.controller());
  EXPECT_EQ(l.ifindex, 7);
  EXPECT_TRUE(l.up);
  EXPECT_FALSE(l.running);
  EXPECT_EQ(l.mtu, 16U);
  EXPECT_EQ(l.txqueuelen, 10U);
  ASSERT_TRUE(l.has_state);
  EXPECT_EQ(l.state, CanState::kBusOff);
  ASSERT_TRUE(l.has_berr);
  EXPECT_EQ(l.tx_error_count, 255);
  EXPECT_EQ(l.rx_error_count, 3);
  EXPECT_EQ(l.bitrate, 500000U);
  EXPECT_EQ(l.sample_point_permille, 875U);
  EXPECT_EQ(l.data_bitrate, 0U);
  ASSERT_TRUE(l.has_restart_ms);
  EXPECT_EQ(l.restart_ms, 0U);
  EXPECT_EQ(l.ctrlmode, static_cast<uint32_t>(CAN_CTRLMODE_BERR_REPORTING));
  ASSERT_TRUE(l.has_ctrlmode_supported);
  EXPECT_NE(l.ctrlmode_supported & CanLinkInfo::kCtrlModeFd, 0U);
  EXPECT_EQ(l.counters.rx_packets, 1000U);
  EXPECT_EQ(l.counters.rx_errors, 12U);
  EXPECT_EQ(l.counters.rx_over_errors, 5U);
  EXPECT_EQ(l.counters.rx_fifo_errors, 1U);
  EXPECT_EQ(l.counters.tx_errors, 3U);
  ASSERT_TRUE(l.has_device_counters);
  EXPECT_EQ(l.device.bus_off, 2U);
  EXPECT_EQ(l.device.restarts, 1U);
  EXPECT_EQ(l.device.error_passive, 4U);
  EXPECT_EQ(describe(l),
            "can1 (can): BUS-OFF (berr tx 255 rx 3), bitrate 500000 sample-point 0.875, restart-ms 0, mtu 16 "
            "(classic CAN), txqueuelen 10");
}

TEST(CanLink, ParsesVcanWithoutControllerFacts) {
  Msg m;
  m.ifinfo(3, IFF_UP | IFF_RUNNING);
  m.str(IFLA_IFNAME, "vcan0");
  m.val<uint32_t>(IFLA_MTU, 72);
  m.val<uint32_t>(IFLA_TXQLEN, 0);
  const std::size_t li = m.begin(IFLA_LINKINFO);
  m.str(IFLA_INFO_KIND, "vcan");
  m.end(li);
  CanLinkInfo l;
  ASSERT_TRUE(parse_can_link(m.done(), l));
  EXPECT_EQ(l.kind_view(), "vcan");
  EXPECT_FALSE(l.controller());
  EXPECT_FALSE(l.has_state);
  EXPECT_TRUE(l.fd_capable_mtu());
  EXPECT_TRUE(check_can_link(l, 1000000).empty()) << "vcan has no bit rate to compare";
}

TEST(CanLink, MalformedMessagesAreRefusedOrCutShortWithoutReadingPastTheEnd) {
  std::vector<uint8_t> msg = controller_message();
  CanLinkInfo l;
  // Not RTM_NEWLINK.
  std::vector<uint8_t> other = msg;
  other[4] = RTM_DELADDR;
  EXPECT_FALSE(parse_can_link(other, l));
  // Shorter than its header says.
  EXPECT_FALSE(parse_can_link(std::span<const uint8_t>(msg.data(), msg.size() - 4), l));
  EXPECT_FALSE(parse_can_link(std::span<const uint8_t>(msg.data(), 10), l));
  // Every cut of the attribute area with the length patched: parses what is whole, never crashes.
  for (std::size_t n = NLMSG_HDRLEN + sizeof(ifinfomsg); n < msg.size(); ++n) {
    std::vector<uint8_t> cut(msg.begin(), msg.begin() + static_cast<std::ptrdiff_t>(n));
    const uint32_t len = static_cast<uint32_t>(n);
    std::memcpy(cut.data(), &len, sizeof len);
    EXPECT_TRUE(parse_can_link(cut, l));
  }
  // An attribute claiming more than there is: ignored with the rest.
  std::vector<uint8_t> bad = msg;
  const std::size_t first_attr = NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(ifinfomsg));
  const uint16_t huge = 0xFFF0;
  std::memcpy(bad.data() + first_attr, &huge, sizeof huge);
  ASSERT_TRUE(parse_can_link(bad, l));
  EXPECT_EQ(l.name_view(), "");
  EXPECT_FALSE(l.has_state);
}

CanLinkInfo good_controller() {
  CanLinkInfo l;
  std::strcpy(l.name.data(), "can0");
  std::strcpy(l.kind.data(), "can");
  l.up = l.running = true;
  l.mtu = 16;
  l.txqueuelen = 10;
  l.has_state = l.has_berr = l.has_restart_ms = true;
  l.state = CanState::kErrorActive;
  l.bitrate = 1000000;
  l.sample_point_permille = 750;
  l.restart_ms = 100;
  return l;
}

bool refused_with(const std::vector<LinkFinding>& f, const std::string& text) {
  for (const auto& x : f)
    if (x.refuse && x.what.find(text) != std::string::npos) return true;
  return false;
}

TEST(CanLink, CheckRefusesBusOffPassiveDownAndAnotherBitRate) {
  EXPECT_TRUE(check_can_link(good_controller(), 1000000).empty());
  EXPECT_TRUE(check_can_link(good_controller(), 0).empty());

  CanLinkInfo l = good_controller();
  l.state = CanState::kBusOff;
  l.tx_error_count = 256 - 1;
  auto f = check_can_link(l, 1000000);
  EXPECT_TRUE(refused_with(f, "can0 is BUS-OFF (berr tx 255 rx 0)")) << f.at(0).what;
  EXPECT_TRUE(refused_with(f, "ip link set can0 type can restart (or wait: restart-ms 100)"));

  l = good_controller();
  l.state = CanState::kErrorPassive;
  l.rx_error_count = 130;
  f = check_can_link(l, 1000000);
  EXPECT_TRUE(refused_with(f, "can0 is ERROR-PASSIVE (berr tx 0 rx 130)"));

  l = good_controller();
  l.state = CanState::kErrorWarning;
  f = check_can_link(l, 1000000);
  ASSERT_EQ(f.size(), 1U);
  EXPECT_FALSE(f[0].refuse);
  EXPECT_NE(f[0].what.find("ERROR-WARNING"), std::string::npos);

  l = good_controller();
  l.bitrate = 500000;
  f = check_can_link(l, 1000000);
  EXPECT_TRUE(refused_with(f, "can0 runs at 500000 bit/s, the configuration says 1000000 bit/s"));
  EXPECT_TRUE(refused_with(f, "type can bitrate 1000000"));
  EXPECT_TRUE(check_can_link(l, 0).empty()) << "no configured bit rate: any";

  l = good_controller();
  l.bitrate = 0;
  EXPECT_TRUE(refused_with(check_can_link(l, 0), "can0: no bit rate set"));

  l = good_controller();
  l.up = false;
  l.state = CanState::kStopped;
  f = check_can_link(l, 1000000);
  ASSERT_EQ(f.size(), 1U);
  EXPECT_TRUE(
      refused_with(f, "can0 is down; as root: ip link set can0 type can bitrate 1000000 restart-ms 100"));

  l = good_controller();
  l.restart_ms = 0;
  f = check_can_link(l, 1000000);
  ASSERT_EQ(f.size(), 1U);
  EXPECT_FALSE(f[0].refuse);
  EXPECT_NE(f[0].what.find("restart-ms 0"), std::string::npos);
}

TEST(CanLink, JsonHasTheFactsAndHowTheDriverCountersMoved) {
  CanLinkInfo a = good_controller(), b = good_controller();
  a.has_device_counters = b.has_device_counters = true;
  a.counters.rx_errors = 10;
  b.counters.rx_errors = 17;
  a.counters.rx_over_errors = 2;
  b.counters.rx_over_errors = 2;
  a.counters.rx_packets = 100;
  b.counters.rx_packets = 10100;
  b.device.restarts = 3;
  b.state = CanState::kErrorWarning;
  const hil::json::Json j = can_link_json(a, &b);
  EXPECT_EQ(j["interface"], "can0") << j;
  EXPECT_EQ(j["state"], "ERROR-ACTIVE") << j;
  EXPECT_EQ(j["end_state"], "ERROR-WARNING") << j;
  EXPECT_EQ(j["bitrate"], 1000000) << j;
  EXPECT_EQ(j["sample_point"], 0.75) << j;
  EXPECT_EQ(j["restart_ms"], 100) << j;
  EXPECT_EQ(j["during_run"]["rx_errors"], 7) << j;
  EXPECT_EQ(j["during_run"]["rx_over_errors"], 0) << j;
  EXPECT_EQ(j["during_run"]["rx_packets"], 10000) << j;
  EXPECT_EQ(j["during_run"]["restarts"], 3) << j;
  // The report's key order: the start's facts, then the end's, then how the counters moved.
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys.front(), "interface");
  EXPECT_EQ(keys.back(), "during_run");
}

// A reader that plays back a list of links (the states a real bus would go through).
class Scripted : public CanLinkReader {
 public:
  std::deque<CanLinkInfo> next;
  bool read(std::string_view, CanLinkInfo& out, std::string& error) override {
    if (next.empty()) {
      error = "gone";
      return false;
    }
    out = next.front();
    next.pop_front();
    return true;
  }
};

TEST(CanLinkMonitor, ReportsBusOffTheRestartAndHowLongItLasted) {
  Scripted r;
  CanLinkInfo ok = good_controller();
  ok.has_device_counters = true;
  CanLinkInfo off = ok;
  off.state = CanState::kBusOff;
  off.tx_error_count = 255;
  off.running = false;
  CanLinkInfo back = ok;
  back.device.restarts = 1;
  r.next = {ok, ok, off, off, back};
  CanLinkMonitor m(r, "can0");
  EXPECT_EQ(m.poll(0), "") << "ERROR-ACTIVE at the start is not news";
  EXPECT_EQ(m.poll(1000), "");
  const std::string entered = m.poll(2000);
  EXPECT_NE(entered.find("can0 is BUS-OFF (berr tx 255 rx 0)"), std::string::npos) << entered;
  EXPECT_NE(entered.find("the driver restarts it after restart-ms 100"), std::string::npos) << entered;
  EXPECT_TRUE(m.bus_off());
  EXPECT_EQ(m.poll(50'000), "") << "still bus-off: nothing new";
  const std::string left = m.poll(102'000);
  EXPECT_NE(left.find("can0 is back from BUS-OFF after 0.100 s (1 restart): ERROR-ACTIVE"), std::string::npos)
      << left;
  EXPECT_FALSE(m.bus_off());
  EXPECT_EQ(m.stats().bus_off_entries, 1U);
  EXPECT_EQ(m.stats().recoveries, 1U);
  EXPECT_EQ(m.stats().bus_off_us, 100'000);
  EXPECT_EQ(m.stats().polls, 5U);
  // The reader fails: said once, then quiet.
  EXPECT_NE(m.poll(200'000).find("cannot read the state of can0: gone"), std::string::npos);
  EXPECT_EQ(m.poll(300'000), "");
  EXPECT_EQ(m.stats().read_failures, 2U);
}

TEST(CanLinkMonitor, WithoutRestartMsItSaysOnlyAManualRestartHelps) {
  Scripted r;
  CanLinkInfo off = good_controller();
  off.restart_ms = 0;
  off.state = CanState::kBusOff;
  CanLinkInfo passive = good_controller();
  passive.state = CanState::kErrorPassive;
  passive.rx_error_count = 128;
  r.next = {off, passive};
  CanLinkMonitor m(r, "can0");
  const std::string first = m.poll(0);
  EXPECT_NE(first.find("can0 is BUS-OFF"), std::string::npos) << first;
  EXPECT_NE(
      first.find("restart-ms is 0: only a manual restart brings it back (ip link set can0 type can restart)"),
      std::string::npos)
      << first;
  const std::string next = m.poll(5'000'000);
  EXPECT_NE(next.find("back from BUS-OFF after 5.000 s"), std::string::npos) << next;
  EXPECT_NE(next.find("ERROR-PASSIVE (berr tx 0 rx 128)"), std::string::npos) << next;
}

TEST(CanLink, TheKernelAnswersForTheLoopbackInterface) {
  CanLinkQuery q;
  CanLinkInfo l;
  int err = -1;
  ASSERT_TRUE(q.read(0, "lo", l, err)) << err;
  EXPECT_EQ(err, 0);
  EXPECT_EQ(l.name_view(), "lo");
  EXPECT_TRUE(l.up);
  EXPECT_GT(l.mtu, 0U);
  EXPECT_FALSE(l.controller());
  const int index = l.ifindex;
  ASSERT_TRUE(q.read(index, "", l, err));  // by index
  EXPECT_EQ(l.name_view(), "lo");
  EXPECT_FALSE(q.read(0, "no-such-if0", l, err));
  EXPECT_EQ(err, ENODEV);
  std::string why;
  EXPECT_FALSE(netlink_can_link_reader().read("no-such-if0", l, why));
  EXPECT_NE(why.find("no-such-if0: there is no network interface of that name"), std::string::npos) << why;
}

TEST(CanLink, SocketcanInterfaceOfAUri) {
  EXPECT_EQ(socketcan_interface("socketcan:can0"), "can0");
  EXPECT_EQ(socketcan_interface("vcan1"), "vcan1");
  EXPECT_EQ(socketcan_interface("simbus:vehicle"), "");
  EXPECT_EQ(socketcan_interface(""), "");
}

}  // namespace
}  // namespace hil::bus
