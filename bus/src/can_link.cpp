// rtnetlink link queries for CAN interfaces (RTM_GETLINK), written from the uapi headers
// (linux/rtnetlink.h, linux/if_link.h, linux/can/netlink.h): one request, one RTM_NEWLINK answer.
#include "hil/bus/can_link.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "hil/json/json.hpp"
#include "sys_error.hpp"

namespace hil::bus {
namespace {

constexpr std::size_t align4(std::size_t n) noexcept {
  return (n + 3U) & ~std::size_t{3};
}

// Walks the attributes of `data`; calls f(type, payload) for each well-formed one.
template <class F>
void for_each_attr(std::span<const uint8_t> data, F&& f) noexcept {
  std::size_t off = 0;
  while (off + sizeof(rtattr) <= data.size()) {
    rtattr a{};
    std::memcpy(&a, data.data() + off, sizeof a);
    if (a.rta_len < sizeof(rtattr) || off + a.rta_len > data.size()) return;
    f(static_cast<uint16_t>(a.rta_type & NLA_TYPE_MASK),
      data.subspan(off + sizeof(rtattr), a.rta_len - sizeof(rtattr)));
    off += align4(a.rta_len);
  }
}

template <class T>
bool get(std::span<const uint8_t> p, T& out) noexcept {
  if (p.size() < sizeof(T)) return false;
  std::memcpy(&out, p.data(), sizeof(T));
  return true;
}

void copy_name(std::span<const uint8_t> p, std::array<char, 16>& out) noexcept {
  out.fill(0);
  const std::size_t n = std::min<std::size_t>(p.size(), out.size() - 1);
  for (std::size_t i = 0; i < n && p[i] != 0; ++i) out[i] = static_cast<char>(p[i]);
}

void parse_can_data(std::span<const uint8_t> data, CanLinkInfo& out) noexcept {
  for_each_attr(data, [&](uint16_t type, std::span<const uint8_t> p) {
    switch (type) {
      case IFLA_CAN_BITTIMING: {
        can_bittiming bt{};
        if (get(p, bt)) {
          out.bitrate = bt.bitrate;
          out.sample_point_permille = bt.sample_point;  // tenths of a percent, as the kernel keeps it
        }
        break;
      }
      case IFLA_CAN_DATA_BITTIMING: {
        can_bittiming bt{};
        if (get(p, bt)) out.data_bitrate = bt.bitrate;
        break;
      }
      case IFLA_CAN_STATE: {
        uint32_t s = 0;
        if (get(p, s)) {
          out.has_state = true;
          out.state = s <= 5 ? static_cast<CanState>(s) : CanState::kUnknown;
        }
        break;
      }
      case IFLA_CAN_BERR_COUNTER: {
        can_berr_counter b{};
        if (get(p, b)) {
          out.has_berr = true;
          out.tx_error_count = b.txerr;
          out.rx_error_count = b.rxerr;
        }
        break;
      }
      case IFLA_CAN_RESTART_MS:
        if (get(p, out.restart_ms)) out.has_restart_ms = true;
        break;
      case IFLA_CAN_CTRLMODE: {
        can_ctrlmode cm{};
        if (get(p, cm)) out.ctrlmode = cm.flags;
        break;
      }
      case IFLA_CAN_CTRLMODE_EXT:
        for_each_attr(p, [&](uint16_t t2, std::span<const uint8_t> q) {
          if (t2 == IFLA_CAN_CTRLMODE_SUPPORTED && get(q, out.ctrlmode_supported))
            out.has_ctrlmode_supported = true;
        });
        break;
      default: break;
    }
  });
}

void parse_linkinfo(std::span<const uint8_t> data, CanLinkInfo& out) noexcept {
  for_each_attr(data, [&](uint16_t type, std::span<const uint8_t> p) {
    if (type == IFLA_INFO_KIND) copy_name(p, out.kind);
    if (type == IFLA_INFO_DATA) parse_can_data(p, out);
    if (type == IFLA_INFO_XSTATS) {
      can_device_stats d{};
      if (get(p, d)) {
        out.has_device_counters = true;
        out.device = {d.bus_error, d.error_warning,    d.error_passive,
                      d.bus_off,   d.arbitration_lost, d.restarts};
      }
    }
  });
}

std::string format(const char* fmt, auto... args) {
  char b[256];
  std::snprintf(b, sizeof b, fmt, args...);
  return b;
}

uint64_t moved(uint64_t a, uint64_t b) noexcept {
  return b >= a ? b - a : b;  // a reset counter (driver reloaded): what it counted since
}

}  // namespace

const char* to_string(CanState s) noexcept {
  switch (s) {
    case CanState::kErrorActive: return "ERROR-ACTIVE";
    case CanState::kErrorWarning: return "ERROR-WARNING";
    case CanState::kErrorPassive: return "ERROR-PASSIVE";
    case CanState::kBusOff: return "BUS-OFF";
    case CanState::kStopped: return "STOPPED";
    case CanState::kSleeping: return "SLEEPING";
    case CanState::kUnknown: break;
  }
  return "UNKNOWN";
}

bool parse_can_link(std::span<const uint8_t> message, CanLinkInfo& out) noexcept {
  out = CanLinkInfo{};
  nlmsghdr h{};
  if (!get(message, h) || h.nlmsg_type != RTM_NEWLINK || h.nlmsg_len > message.size() ||
      h.nlmsg_len < NLMSG_LENGTH(sizeof(ifinfomsg)))
    return false;
  ifinfomsg ifi{};
  std::memcpy(&ifi, message.data() + NLMSG_HDRLEN, sizeof ifi);
  out.ifindex = ifi.ifi_index;
  out.up = (ifi.ifi_flags & IFF_UP) != 0;
  out.running = (ifi.ifi_flags & IFF_RUNNING) != 0;
  const std::size_t attrs = NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(ifinfomsg));
  for_each_attr(message.subspan(attrs, h.nlmsg_len - attrs), [&](uint16_t type, std::span<const uint8_t> p) {
    switch (type) {
      case IFLA_IFNAME: copy_name(p, out.name); break;
      case IFLA_MTU: (void)get(p, out.mtu); break;
      case IFLA_TXQLEN: (void)get(p, out.txqueuelen); break;
      case IFLA_LINKINFO: parse_linkinfo(p, out); break;
      case IFLA_STATS64: {
        // Only the fields up to rx_missed_errors: every kernel since 2.6.35 has them.
        rtnl_link_stats64 s{};
        std::memcpy(&s, p.data(), std::min(p.size(), sizeof s));
        if (p.size() < offsetof(rtnl_link_stats64, rx_missed_errors) + sizeof(uint64_t)) break;
        out.counters = {s.rx_packets, s.tx_packets,     s.rx_errors,      s.tx_errors,       s.rx_dropped,
                        s.tx_dropped, s.rx_over_errors, s.rx_fifo_errors, s.rx_missed_errors};
        break;
      }
      default: break;
    }
  });
  return true;
}

CanLinkQuery::CanLinkQuery() {
  fd_ = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd_ < 0) throw std::runtime_error("netlink socket (NETLINK_ROUTE): " + errno_text(errno));
  timeval tv{1, 0};  // the kernel answers at once; never hang on a lost answer
  (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

CanLinkQuery::~CanLinkQuery() {
  if (fd_ >= 0) ::close(fd_);
}

bool CanLinkQuery::read(int ifindex, std::string_view name, CanLinkInfo& out, int& errno_out) noexcept {
  struct Request {
    nlmsghdr h;
    ifinfomsg i;
    alignas(4) uint8_t attr[4 + IFNAMSIZ];
  } req{};
  std::size_t len = NLMSG_LENGTH(sizeof(ifinfomsg));
  req.h.nlmsg_type = RTM_GETLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST;
  req.h.nlmsg_seq = ++seq_;
  req.i.ifi_family = AF_UNSPEC;
  req.i.ifi_index = ifindex;
  if (ifindex == 0) {
    if (name.empty() || name.size() >= IFNAMSIZ) {
      errno_out = ENODEV;
      return false;
    }
    rtattr a{};
    a.rta_type = IFLA_IFNAME;
    a.rta_len = static_cast<unsigned short>(sizeof(rtattr) + name.size() + 1);
    std::memcpy(req.attr, &a, sizeof a);
    std::memcpy(req.attr + sizeof a, name.data(), name.size());
    req.attr[sizeof a + name.size()] = 0;
    len += align4(a.rta_len);
  }
  req.h.nlmsg_len = static_cast<uint32_t>(len);
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  if (::sendto(fd_, &req, len, 0, reinterpret_cast<sockaddr*>(&kernel), sizeof kernel) < 0) {
    errno_out = errno;
    return false;
  }
  for (;;) {
    const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      errno_out = errno;
      return false;
    }
    const auto msg = std::span<const uint8_t>(buf_.data(), static_cast<std::size_t>(n));
    nlmsghdr h{};
    if (!get(msg, h)) continue;
    if (h.nlmsg_seq != seq_) continue;  // an answer to an earlier, timed-out request
    if (h.nlmsg_type == NLMSG_ERROR) {
      nlmsgerr e{};
      errno_out = msg.size() > NLMSG_HDRLEN && get(msg.subspan(NLMSG_HDRLEN), e) ? -e.error : EIO;
      if (errno_out == 0) errno_out = EIO;
      return false;
    }
    if (!parse_can_link(msg, out)) {
      errno_out = EPROTO;
      return false;
    }
    errno_out = 0;
    return true;
  }
}

namespace {

class NetlinkReader final : public CanLinkReader {
 public:
  bool read(std::string_view ifname, CanLinkInfo& out, std::string& error) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    try {
      if (!query_) query_ = std::make_unique<CanLinkQuery>();
    } catch (const std::exception& e) {
      error = e.what();
      return false;
    }
    int err = 0;
    if (query_->read(0, ifname, out, err)) return true;
    error = std::string(ifname) + ": " +
            (err == ENODEV ? std::string("there is no network interface of that name")
                           : "netlink RTM_GETLINK: " + errno_text(err));
    return false;
  }

 private:
  std::mutex mutex_;
  std::unique_ptr<CanLinkQuery> query_;
};

}  // namespace

CanLinkReader& netlink_can_link_reader() {
  static NetlinkReader reader;
  return reader;
}

CanLinkMonitor::CanLinkMonitor(CanLinkReader& reader, std::string ifname)
    : reader_(reader), ifname_(std::move(ifname)) {}

std::string CanLinkMonitor::poll(int64_t now_us) {
  ++stats_.polls;
  CanLinkInfo now;
  std::string error;
  if (!reader_.read(ifname_, now, error)) {
    ++stats_.read_failures;
    if (failing_) return "";
    failing_ = true;
    return "cannot read the state of " + ifname_ + ": " + error;
  }
  std::string msg;
  if (failing_) msg = ifname_ + ": its state can be read again; ";
  failing_ = false;
  const CanState before = have_ && last_.has_state ? last_.state : CanState::kErrorActive;
  const CanState after = now.has_state ? now.state : CanState::kErrorActive;
  const bool first = !have_;
  have_ = true;
  const CanLinkInfo prev = last_;
  last_ = now;
  if (!now.controller() || (before == after && !first)) return msg.empty() ? "" : msg + describe(now);
  if (first && after == CanState::kErrorActive) return msg;
  const std::string berr =
      now.has_berr ? format(" (berr tx %u rx %u)", unsigned{now.tx_error_count}, unsigned{now.rx_error_count})
                   : "";
  if (after == CanState::kBusOff) {
    ++stats_.bus_off_entries;
    bus_off_since_us_ = now_us;
    msg += ifname_ + " is BUS-OFF" + berr + ": frames are refused until the controller is restarted; " +
           (now.restart_ms > 0 ? format("the driver restarts it after restart-ms %u", now.restart_ms)
                               : "restart-ms is 0: only a manual restart brings it back (ip link set " +
                                     ifname_ + " type can restart)");
    return msg;
  }
  if (before == CanState::kBusOff && !first) {
    ++stats_.recoveries;
    const int64_t off = now_us - bus_off_since_us_;
    stats_.bus_off_us += off;
    const uint32_t restarts =
        now.has_device_counters && prev.has_device_counters ? now.device.restarts - prev.device.restarts : 0;
    msg += ifname_ +
           format(" is back from BUS-OFF after %.3f s (%u restart%s): ", static_cast<double>(off) * 1e-6,
                  restarts, restarts == 1 ? "" : "s") +
           to_string(after) + berr;
    return msg;
  }
  if (after == CanState::kErrorPassive) {
    ++stats_.passive_entries;
    return msg + ifname_ + " is ERROR-PASSIVE" + berr + ": errors on the bus";
  }
  if (after == CanState::kErrorWarning) return msg + ifname_ + " is ERROR-WARNING" + berr;
  return msg + ifname_ + " is " + to_string(after) + berr +
         (first ? "" : std::string(" (was ") + to_string(before) + ")");
}

std::string describe(const CanLinkInfo& l) {
  std::string s =
      std::string(l.name_view()) + " (" + (l.kind[0] != 0 ? std::string(l.kind_view()) : "?") + "): ";
  if (!l.up) s += "down, ";
  if (l.has_state) {
    s += to_string(l.state);
    if (l.has_berr)
      s += format(" (berr tx %u rx %u)", unsigned{l.tx_error_count}, unsigned{l.rx_error_count});
    s += ", ";
  }
  if (l.bitrate > 0) {
    s += format("bitrate %u sample-point %.3f", l.bitrate, l.sample_point_permille / 1000.0);
    if (l.data_bitrate > 0) s += format(", dbitrate %u", l.data_bitrate);
    s += ", ";
  } else if (l.controller()) {
    s += "no bit rate set, ";
  }
  if (l.has_restart_ms) s += format("restart-ms %u, ", l.restart_ms);
  s += format("mtu %u (%s), txqueuelen %u", l.mtu, l.mtu == 72 ? "CAN FD" : "classic CAN", l.txqueuelen);
  return s;
}

std::vector<LinkFinding> check_can_link(const CanLinkInfo& l, uint32_t expected_bitrate) {
  std::vector<LinkFinding> f;
  const std::string n(l.name_view());
  if (!l.up || (l.has_state && l.state == CanState::kStopped)) {
    f.push_back(
        {true, n + " is down" +
                   (l.controller() ? "; as root: ip link set " + n + " type can bitrate " +
                                         std::to_string(expected_bitrate > 0 ? expected_bitrate : 1000000) +
                                         " restart-ms 100 && ip link set " + n + " up"
                                   : "; as root: ip link set " + n + " up")});
    return f;
  }
  if (!l.controller()) return f;  // vcan and friends: no controller, no bit rate
  const std::string berr =
      l.has_berr ? format(" (berr tx %u rx %u)", unsigned{l.tx_error_count}, unsigned{l.rx_error_count}) : "";
  if (l.has_state && l.state == CanState::kBusOff)
    f.push_back(
        {true, n + " is BUS-OFF" + berr +
                   ": the controller takes no part in the bus after too many transmit errors (wiring, "
                   "termination, a node at another bit rate); fix the bus, then as root: ip link set " +
                   n + " type can restart" +
                   (l.restart_ms > 0 ? format(" (or wait: restart-ms %u)", l.restart_ms) : "")});
  if (l.has_state && l.state == CanState::kErrorPassive)
    f.push_back(
        {true, n + " is ERROR-PASSIVE" + berr +
                   ": the bus has errors (wiring, termination, a node at another bit rate, no other node "
                   "acknowledging)"});
  if (l.has_state && l.state == CanState::kErrorWarning)
    f.push_back({false, n + " is ERROR-WARNING" + berr + ": errors on the bus, not yet error-passive"});
  if (l.bitrate == 0)
    f.push_back({true, n + ": no bit rate set; as root: ip link set " + n + " down && ip link set " + n +
                           " type can bitrate " +
                           std::to_string(expected_bitrate > 0 ? expected_bitrate : 1000000) +
                           " && ip link set " + n + " up"});
  else if (expected_bitrate > 0 && l.bitrate != expected_bitrate)
    f.push_back(
        {true, n + format(" runs at %u bit/s, the configuration says %u bit/s", l.bitrate, expected_bitrate) +
                   "; as root: ip link set " + n + " down && ip link set " + n + " type can bitrate " +
                   std::to_string(expected_bitrate) + " && ip link set " + n + " up"});
  if (l.has_restart_ms && l.restart_ms == 0)
    f.push_back(
        {false, n +
                    ": restart-ms 0: after a bus-off the controller stays off until restarted by hand "
                    "(ip link set " +
                    n + " type can restart); restart-ms 100 restarts it by itself"});
  return f;
}

json::Json can_link_json(const CanLinkInfo& s, const CanLinkInfo* e) {
  json::Json j = json::Json::object();
  j["interface"] = std::string(s.name_view());
  j["kind"] = std::string(s.kind_view());
  j["up"] = s.up;
  j["mtu"] = uint64_t{s.mtu};
  j["fd"] = s.mtu == 72;
  j["txqueuelen"] = uint64_t{s.txqueuelen};
  if (s.controller()) {
    j["state"] = s.has_state ? to_string(s.state) : "UNKNOWN";
    j["berr_tx"] = uint64_t{s.tx_error_count};
    j["berr_rx"] = uint64_t{s.rx_error_count};
    j["bitrate"] = uint64_t{s.bitrate};
    j["sample_point"] = json::rounded(s.sample_point_permille / 1000.0, "%.3f");
    j["data_bitrate"] = uint64_t{s.data_bitrate};
    j["restart_ms"] = s.has_restart_ms ? json::Json(uint64_t{s.restart_ms}) : json::Json();
  }
  if (e != nullptr) {
    if (e->controller()) {
      j["end_state"] = e->has_state ? to_string(e->state) : "UNKNOWN";
      j["end_berr_tx"] = uint64_t{e->tx_error_count};
      j["end_berr_rx"] = uint64_t{e->rx_error_count};
    }
    const CanLinkCounters& a = s.counters;
    const CanLinkCounters& b = e->counters;
    json::Json& d = j["during_run"] = json::Json::object();
    d["rx_packets"] = moved(a.rx_packets, b.rx_packets);
    d["tx_packets"] = moved(a.tx_packets, b.tx_packets);
    d["rx_errors"] = moved(a.rx_errors, b.rx_errors);
    d["rx_over_errors"] = moved(a.rx_over_errors, b.rx_over_errors);
    d["rx_fifo_errors"] = moved(a.rx_fifo_errors, b.rx_fifo_errors);
    d["rx_missed_errors"] = moved(a.rx_missed_errors, b.rx_missed_errors);
    d["rx_dropped"] = moved(a.rx_dropped, b.rx_dropped);
    d["tx_errors"] = moved(a.tx_errors, b.tx_errors);
    d["tx_dropped"] = moved(a.tx_dropped, b.tx_dropped);
    if (s.has_device_counters && e->has_device_counters) {
      d["bus_error"] = moved(s.device.bus_error, e->device.bus_error);
      d["error_warning"] = moved(s.device.error_warning, e->device.error_warning);
      d["error_passive"] = moved(s.device.error_passive, e->device.error_passive);
      d["bus_off"] = moved(s.device.bus_off, e->device.bus_off);
      d["arbitration_lost"] = moved(s.device.arbitration_lost, e->device.arbitration_lost);
      d["restarts"] = moved(s.device.restarts, e->device.restarts);
    }
  }
  return j;
}

std::string socketcan_interface(std::string_view uri) {
  if (uri.empty() || uri.starts_with("simbus:")) return "";
  if (uri.starts_with("socketcan:")) uri.remove_prefix(10);
  if (uri.find(':') != std::string_view::npos) return "";
  return std::string(uri);
}

}  // namespace hil::bus
