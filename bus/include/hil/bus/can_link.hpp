// What the driver of a CAN interface says about it, read by rtnetlink (RTM_GETLINK): the kind of
// link (a controller "can", or "vcan"), the controller state (ERROR-ACTIVE / WARNING / PASSIVE /
// BUS-OFF / STOPPED), the bus-error counters, the bit timing, restart-ms, the MTU and txqueuelen,
// and the interface's counters (the driver's RX errors and overruns, the CAN device statistics:
// bus-off events, restarts). The same facts `ip -details -statistics link show can0` prints.
//
// Read with this project's own netlink code (can_link.cpp): one request, one answer, no library.
// Parsing a message (parse_can_link) and querying (CanLinkQuery::read) never allocate, so an
// endpoint may look at its link in a control loop (only when something went wrong: it is a
// system call and a few µs).
//
// Judging a link before a run (check_can_link) is shared by `hil preflight`, `hil run` and the
// reports, so they refuse the same things.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hil/json/json_fwd.hpp"

namespace hil::bus {

/// The controller state (linux/can/netlink.h `enum can_state`, same values).
enum class CanState : uint8_t {
  kErrorActive = 0,   ///< RX/TX error count < 96
  kErrorWarning = 1,  ///< RX/TX error count < 128
  kErrorPassive = 2,  ///< RX/TX error count < 256
  kBusOff = 3,        ///< TX error count >= 256: the controller takes no part in the bus
  kStopped = 4,       ///< the interface is down
  kSleeping = 5,
  kUnknown = 255,  ///< not reported (vcan, or not a CAN link)
};
/// As `ip -details link show` prints it: "ERROR-ACTIVE", "BUS-OFF", ...
[[nodiscard]] const char* to_string(CanState s) noexcept;

/// The interface counters the harness cares about (struct rtnl_link_stats64).
struct CanLinkCounters {
  uint64_t rx_packets = 0, tx_packets = 0;
  uint64_t rx_errors = 0, tx_errors = 0;
  uint64_t rx_dropped = 0, tx_dropped = 0;
  uint64_t rx_over_errors = 0;  ///< the controller's RX FIFO overran (frames lost in hardware)
  uint64_t rx_fifo_errors = 0;
  uint64_t rx_missed_errors = 0;
};

/// The CAN device statistics (struct can_device_stats, IFLA_INFO_XSTATS of a controller).
struct CanDeviceCounters {
  uint32_t bus_error = 0, error_warning = 0, error_passive = 0, bus_off = 0, arbitration_lost = 0,
           restarts = 0;
};

struct CanLinkInfo {
  static constexpr uint32_t kCtrlModeFd = 0x20;  ///< CAN_CTRLMODE_FD

  std::array<char, 16> name{};  ///< interface name
  std::array<char, 16> kind{};  ///< IFLA_INFO_KIND: "can" (a controller), "vcan", ...; "" if none
  int ifindex = 0;
  bool up = false;       ///< IFF_UP (administratively up)
  bool running = false;  ///< IFF_RUNNING: carrier (a controller drops it while bus-off)
  uint32_t mtu = 0;      ///< 16 classic CAN, 72 CAN FD
  uint32_t txqueuelen = 0;
  bool has_state = false;  ///< IFLA_CAN_STATE was reported (a controller)
  CanState state = CanState::kUnknown;
  bool has_berr = false;  ///< IFLA_CAN_BERR_COUNTER was reported
  uint16_t tx_error_count = 0, rx_error_count = 0;
  uint32_t bitrate = 0;                ///< bit/s (0: none, e.g. vcan)
  uint32_t sample_point_permille = 0;  ///< 750 = 0.750
  uint32_t data_bitrate = 0;           ///< CAN FD data phase bit/s (0: none)
  bool has_restart_ms = false;
  uint32_t restart_ms = 0;  ///< automatic restart after bus-off (0: by hand only)
  uint32_t ctrlmode = 0;    ///< CAN_CTRLMODE_* switched on
  bool has_ctrlmode_supported = false;
  uint32_t ctrlmode_supported = 0;  ///< CAN_CTRLMODE_* the controller can do
  CanLinkCounters counters;
  bool has_device_counters = false;
  CanDeviceCounters device;

  [[nodiscard]] std::string_view name_view() const noexcept { return name.data(); }
  [[nodiscard]] std::string_view kind_view() const noexcept { return kind.data(); }
  /// A real CAN controller (link kind "can"): bit rate, state and error counters apply.
  [[nodiscard]] bool controller() const noexcept { return kind_view() == "can"; }
  [[nodiscard]] bool fd_capable_mtu() const noexcept { return mtu == 72; }
};

/// Parses one RTM_NEWLINK message (netlink header included) into `out`. False when it is not
/// one (or is cut short). Never allocates.
bool parse_can_link(std::span<const uint8_t> message, CanLinkInfo& out) noexcept;

/// A netlink route socket for link queries. Construction opens it (throws std::runtime_error);
/// read() sends RTM_GETLINK for one interface and parses the answer, without allocating.
class CanLinkQuery {
 public:
  CanLinkQuery();
  ~CanLinkQuery();
  CanLinkQuery(const CanLinkQuery&) = delete;
  CanLinkQuery& operator=(const CanLinkQuery&) = delete;
  /// By interface index (fast path) or by name (ifindex 0). False with errno_out set when the
  /// kernel refused (ENODEV: no such interface).
  bool read(int ifindex, std::string_view name, CanLinkInfo& out, int& errno_out) noexcept;

 private:
  int fd_ = -1;
  uint32_t seq_ = 0;
  std::array<uint8_t, 16384> buf_{};
};

/// Where processes get link facts from: the kernel (netlink_can_link_reader) or, in tests, a
/// scripted source (a state the emulation cannot produce, such as BUS-OFF).
class CanLinkReader {
 public:
  virtual ~CanLinkReader() = default;
  /// The link named `ifname`; false (with a reason in `error`) when it cannot be read.
  virtual bool read(std::string_view ifname, CanLinkInfo& out, std::string& error) = 0;
};
/// The kernel's answer, by rtnetlink. One per process, created on first use.
CanLinkReader& netlink_can_link_reader();

/// Follows one controller's state for a long-running process (hil-controller on the vehicle's can0).
/// poll() reads the link through a CanLinkReader and returns a line to log when the state changed:
/// entering BUS-OFF (and what brings it back: the driver's restart after restart-ms, or only a
/// manual restart when restart-ms is 0), leaving it (after how long), entering and leaving
/// ERROR-PASSIVE and ERROR-WARNING. It counts what it saw. Not for a control step (it allocates):
/// the process polls it when a send was refused or an error frame reported a state, and once a
/// second.
class CanLinkMonitor {
 public:
  CanLinkMonitor(CanLinkReader& reader, std::string ifname);
  /// Reads the link (now_us: a monotonic clock) and returns what changed since the last poll, or
  /// "" (the first poll reports any state but ERROR-ACTIVE). A link that cannot be read is
  /// reported once, and again once it can.
  std::string poll(int64_t now_us);

  struct Stats {
    uint64_t polls = 0;
    uint64_t bus_off_entries = 0;  ///< polls that found BUS-OFF after another state
    uint64_t recoveries = 0;       ///< polls that found the controller back from BUS-OFF
    uint64_t passive_entries = 0;  ///< polls that found ERROR-PASSIVE after a better state
    int64_t bus_off_us = 0;        ///< time between a BUS-OFF poll and the next poll without it
    uint64_t read_failures = 0;
  };
  [[nodiscard]] const Stats& stats() const noexcept { return stats_; }
  [[nodiscard]] bool bus_off() const noexcept {
    return have_ && last_.has_state && last_.state == CanState::kBusOff;
  }
  [[nodiscard]] const CanLinkInfo& last() const noexcept { return last_; }
  [[nodiscard]] bool have() const noexcept { return have_; }

 private:
  CanLinkReader& reader_;
  std::string ifname_;
  CanLinkInfo last_;
  bool have_ = false;
  bool failing_ = false;
  int64_t bus_off_since_us_ = 0;
  Stats stats_;
};

/// `ip -details` style, one line: "can0 (can): ERROR-ACTIVE (berr tx 0 rx 0), bitrate 1000000
/// sample-point 0.750, restart-ms 100, mtu 16 (classic CAN), txqueuelen 10".
[[nodiscard]] std::string describe(const CanLinkInfo& l);

/// One finding about a link before it is used.
struct LinkFinding {
  bool refuse = false;  ///< true: do not start on this link; false: a warning
  std::string what;     ///< "can0: BUS-OFF: ..." (names the interface and the way out)
};
/// What `hil preflight` and `hil run` say about a link: refused when it is down or STOPPED,
/// BUS-OFF or ERROR-PASSIVE, or its bit rate differs from `expected_bitrate` (0: any); a warning
/// when it is ERROR-WARNING, or restart-ms is 0 (a bus-off would last until a manual restart).
/// vcan links have no controller: nothing to judge but being up.
[[nodiscard]] std::vector<LinkFinding> check_can_link(const CanLinkInfo& l, uint32_t expected_bitrate);

/// The link as a JSON object for reports: the facts of `start` and, when given, how the driver's
/// counters moved until `end` (`end` null: start only).
[[nodiscard]] json::Json can_link_json(const CanLinkInfo& start, const CanLinkInfo* end);

/// The interface name of a SocketCAN bus URI ("socketcan:can0" or "can0" -> "can0"); "" for a
/// simbus URI or "".
[[nodiscard]] std::string socketcan_interface(std::string_view uri);

}  // namespace hil::bus
