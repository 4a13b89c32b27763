// A CAN bus endpoint: the one interface the controller, the plant and the harness use to talk on a
// bus, whatever carries it (SocketCAN on vcan0/can0, or the embedded simbus).
//
// Semantics (identical on every transport; tests/bus/transport_suite.cpp proves it):
// - A frame sent by one endpoint reaches every other endpoint of the bus, in one global send order.
//   It does not come back to its sender unless the sender opened with `receive_own`
//   (CAN_RAW_RECV_OWN_MSGS semantics).
// - Each endpoint has its own receive filters (CAN_RAW_FILTER semantics, see CanFilter); frames that
//   no filter accepts are never seen by that endpoint.
// - Classic frames (0..8 bytes) and, when `fd` is enabled, FD frames (0..64 bytes, BRS/ESI) keep
//   their exact bytes. An endpoint without `fd` never receives FD frames (like a classic raw socket).
// - Error frames (CAN_ERR_FLAG frames of SocketCAN) are delivered only to endpoints that asked for
//   them (`error_frames`); receive() returns Status::kErrorFrame for them, and to_error_event()
//   (error_event.hpp) decodes them.
// - Every frame that is rejected or dropped on its way through an endpoint is counted by a named
//   reason (Counter); nothing is dropped silently.
//
// Real-time rules: send(), receive(), set_bus_time_us() and stats() never allocate, never throw,
// never log. Construction (open_bus) and configuration (set_filters) validate and throw.
//
// Time: CanFrame::timestamp_us of a received frame is
// - SocketCAN: the kernel's receive time (SO_TIMESTAMPNS, CLOCK_REALTIME) in µs since the epoch;
// - simbus: the bus time when virtual time is set on the bus (set_bus_time_us), otherwise
//   CLOCK_REALTIME at the moment of sending, in µs since the epoch (same clock as SocketCAN, so logs
//   of both transports mean the same thing and candump tools show real dates).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hil/bus/can_frame.hpp"

namespace hil::bus {

/// Result of a transport call. Everything but kOk and kErrorFrame is also counted in the stats.
enum class Status : uint8_t {
  kOk = 0,        ///< frame sent / data frame received
  kErrorFrame,    ///< receive: an error frame was received (frame.error() is true)
  kTimeout,       ///< receive: nothing arrived within the timeout (0 = poll)
  kInterrupted,   ///< receive: a signal interrupted the wait (EINTR); nothing was consumed
  kInvalidFrame,  ///< send: validate(frame) failed, or an error frame was given to send
  kFdNotEnabled,  ///< send: FD frame on an endpoint opened without `fd`
  kTxBufferFull,  ///< send: the interface's transmit queue is full (ENOBUFS/EAGAIN); not sent
  kNetworkDown,   ///< send/receive: the interface is down (ENETDOWN) or gone (ENODEV)
  kBusBroken,     ///< simbus: the bus lock is unrecoverable (a process died while repairing it)
  kUnsupported,   ///< the call has no meaning on this transport (e.g. bus time on SocketCAN)
  kIoError,       ///< any other OS error; last_errno() has the errno
};
[[nodiscard]] const char* to_string(Status s) noexcept;

/// Named counters of an endpoint. Every rejection and every drop has one.
enum class Counter : uint8_t {
  kTxFrames = 0,    ///< frames sent
  kRxFrames,        ///< data frames received (returned with kOk)
  kRxErrorFrames,   ///< error frames received (returned with kErrorFrame)
  kTxInvalidFrame,  ///< send rejected: invalid frame (validate()) or an error frame
  kTxFdNotEnabled,  ///< send rejected: FD frame, endpoint without `fd`
  kTxBufferFull,    ///< send rejected: transmit queue full
  kTxNetworkDown,   ///< send rejected: interface down
  kTxIoError,       ///< send failed: other OS error
  kRxOverrun,       ///< frames lost because this endpoint read too slowly (socket rx queue
                    ///< overflow, SO_RXQ_OVFL; or simbus ring overrun): counts frames, not events
  kRxTruncated,     ///< receive: a read returned a size that is neither a classic nor an FD frame
  kRxFdOnClassic,   ///< receive: an FD frame reached an endpoint without `fd` (dropped)
  kRxInvalidFrame,  ///< receive: a frame that fails validate() came off the bus (dropped)
  kRxIoError,       ///< receive failed: OS error
  kRxInterrupted,   ///< receive interrupted by a signal
  kLockRecovered,   ///< simbus: the bus lock was taken over from a dead process (EOWNERDEAD)
  kBusBroken,       ///< simbus: the bus lock was found unrecoverable
  // Error events by class (a single error frame may count in several classes).
  kErrTxTimeout,        ///< CAN_ERR_TX_TIMEOUT
  kErrLostArbitration,  ///< CAN_ERR_LOSTARB
  kErrController,       ///< CAN_ERR_CRTL (any controller problem, incl. warning/passive)
  kErrWarning,          ///< controller reached the error-warning level (rx or tx)
  kErrPassive,          ///< controller reached error-passive (rx or tx)
  kErrProtocol,         ///< CAN_ERR_PROT: protocol violation
  kErrTransceiver,      ///< CAN_ERR_TRX
  kErrNoAck,            ///< CAN_ERR_ACK
  kErrBusOff,           ///< CAN_ERR_BUSOFF
  kErrBusError,         ///< CAN_ERR_BUSERROR
  kErrRestarted,        ///< CAN_ERR_RESTARTED
  // simbus wait/wake, per receive() call or send, not per frame (how the handoff was paid for).
  kRxWaits,     ///< receive() calls that found nothing and waited
  kRxSpins,     ///< waits that spun first (SpinPolicy: the bound, or the adaptive rule)
  kRxSpinHits,  ///< spins that a new frame ended (no sleep)
  kRxSleeps,    ///< futex sleeps (FUTEX_WAIT calls)
  kTxWakeups,   ///< sends that woke sleeping endpoints (FUTEX_WAKE calls)
  // simbus hold (BusOptions::hold_senders), per send or burst.
  kTxHeld,          ///< sends that waited for the bus's holding reader to make room
  kTxHoldTimeouts,  ///< holds given up after kSimbusHoldTimeoutUs (the hold is then released)
  kCount
};
inline constexpr std::size_t kCounterCount = static_cast<std::size_t>(Counter::kCount);
/// snake_case name of a counter, e.g. "rx_overrun", for reports and telemetry.
[[nodiscard]] const char* to_string(Counter c) noexcept;

struct TransportStats {
  std::array<uint64_t, kCounterCount> value{};
  [[nodiscard]] uint64_t operator[](Counter c) const noexcept { return value[static_cast<std::size_t>(c)]; }
  void add(Counter c, uint64_t n = 1) noexcept { value[static_cast<std::size_t>(c)] += n; }
};

/// A receive filter with the exact semantics of SocketCAN's `struct can_filter` (CAN_RAW_FILTER):
/// a frame whose identifier word `w` (identifier | kEffFlag if extended | kRtrFlag if RTR) satisfies
/// `(w & mask) == (id & mask)` is accepted; with kInvFlag set in `id` the test is inverted (`!=`).
/// If `mask` has kEffFlag but `id` does not, the filter matches base frames only and the mask is
/// reduced to the 11 identifier bits (the kernel does the same). A frame is received once if any
/// filter of the endpoint accepts it. Error frames are not subject to filters (see `error_frames`).
struct CanFilter {
  static constexpr uint32_t kEffFlag = 0x80000000U;  ///< CAN_EFF_FLAG
  static constexpr uint32_t kRtrFlag = 0x40000000U;  ///< CAN_RTR_FLAG
  static constexpr uint32_t kInvFlag = 0x20000000U;  ///< CAN_INV_FILTER (in `id` only)
  uint32_t id = 0;
  uint32_t mask = 0;

  /// Every frame (the default filter set of a new endpoint).
  static constexpr CanFilter all() noexcept { return {0, 0}; }
  /// Base (11-bit) data or RTR frames whose identifier matches `id` under `mask` (11 bits).
  static constexpr CanFilter standard(uint32_t id, uint32_t mask = 0x7FF) noexcept {
    return {id & 0x7FF, (mask & 0x7FF) | kEffFlag};
  }
  /// Extended (29-bit) frames whose identifier matches `id` under `mask` (29 bits).
  static constexpr CanFilter extended(uint32_t id, uint32_t mask = 0x1FFFFFFF) noexcept {
    return {(id & 0x1FFFFFFF) | kEffFlag, (mask & 0x1FFFFFFF) | kEffFlag};
  }
  /// The same filter, inverted: accepts what it rejected.
  [[nodiscard]] constexpr CanFilter inverted() const noexcept { return {id ^ kInvFlag, mask}; }
};

/// The identifier word of a frame as filters see it (see CanFilter).
[[nodiscard]] constexpr uint32_t filter_word(const CanFrame& f) noexcept {
  return f.id | ((f.flags & CanFrame::kExtended) != 0 ? CanFilter::kEffFlag : 0U) |
         ((f.flags & CanFrame::kRtr) != 0 ? CanFilter::kRtrFlag : 0U);
}
/// True if `f` passes `filters` (an empty set accepts nothing). Filters must be normalized
/// (normalize_filter) — open_bus and set_filters do that.
[[nodiscard]] bool filters_accept(std::span<const CanFilter> filters, const CanFrame& f) noexcept;
/// The kernel's normal form of a filter (id reduced by mask, SFF-only mask reduction). Throws
/// std::invalid_argument for a filter on error frames (kErrFlag in mask), which is not supported.
[[nodiscard]] CanFilter normalize_filter(CanFilter f);

/// Largest number of filters per endpoint (SocketCAN's CAN_RAW_FILTER_MAX).
inline constexpr std::size_t kMaxFilters = 512;

/// simbus: default bound on busy-waiting in receive() before sleeping on the futex [µs]: 0, by
/// measurement (docs/bus.md, "Figures"). Two processes that hand frames back and forth are kept on
/// one core by the scheduler (wake-affine); there a spinning receiver only delays the peer it waits
/// for (a 10 µs spin made the round trip 23 µs instead of 2 µs). Spinning pays only when the two
/// endpoints are pinned to different cores (round trip 0.6 µs instead of 2 µs).
inline constexpr int32_t kDefaultSpinUs = 0;

/// simbus: how BusOptions::spin_us is used when receive() finds nothing to read.
enum class SpinPolicy : uint8_t {
  /// Spin up to spin_us, then sleep on the futex.
  kFixed,
  /// Spin only while another endpoint of the bus is running (not waiting in receive()) on another
  /// CPU, so it can send while this one spins, and for at most about twice this endpoint's recent
  /// waits (bounded by spin_us); otherwise sleep at once. Endpoints publish which CPU they run on
  /// and whether they wait, in the bus's shared header (at the start and end of each wait, and on
  /// send when their CPU changed). For a lockstep pair on two cores: the waiting side never sleeps
  /// and the sending side never makes a wake-up syscall; when the scheduler puts both on one core,
  /// or the peer is itself waiting, it behaves like spin_us = 0.
  kAdaptive,
};

struct BusOptions {
  bool receive_own = false;   ///< own frames come back to this endpoint (CAN_RAW_RECV_OWN_MSGS)
  bool fd = false;            ///< endpoint sends and receives CAN FD frames (CAN_RAW_FD_FRAMES)
  bool error_frames = false;  ///< deliver error frames (CAN_RAW_ERR_FILTER = CAN_ERR_MASK)
  /// simbus: busy-wait this long in receive() before sleeping on the futex [µs]; 0 = sleep at
  /// once. Spinning buys latency with CPU, and only when sender and receiver run on different
  /// cores (pin them); never give it to endpoints off the critical path (e.g. a recorder).
  /// Ignored by SocketCAN.
  int32_t spin_us = kDefaultSpinUs;
  /// SocketCAN: the socket's receive buffer in bytes (SO_RCVBUFFORCE as root, else SO_RCVBUF within
  /// net.core.rmem_max); 0 keeps the kernel's default (~200 KiB: a few hundred frames). A recorder
  /// that must not lose frames while it is descheduled asks for megabytes. Ignored by simbus.
  int32_t rx_buffer_bytes = 0;
  SpinPolicy spin_policy = SpinPolicy::kFixed;  ///< simbus: see SpinPolicy
  /// simbus: this endpoint loses no frame. A sender whose frames would overrun it (the ring nearly
  /// full of frames it has not read) waits until it has read, or until kSimbusHoldTimeoutUs have
  /// passed (then the hold is released for good and overruns are counted as usual). For the
  /// recorder of a lockstep run, where a loaded machine may deschedule it for longer than the ring
  /// lasts; never for a real-time run (senders must not wait). At most one per bus (a second one
  /// throws). Ignored by SocketCAN.
  bool hold_senders = false;
  /// Receive filters; the default accepts every frame. An empty vector receives no data frames.
  std::vector<CanFilter> filters{CanFilter::all()};
};

/// One endpoint on a bus. Not thread-safe: one thread uses one endpoint (open another endpoint for
/// another thread). Closing (destruction) is always safe, also with frames in flight.
class Transport {
 public:
  virtual ~Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  /// Puts `frame` on the bus (never blocks, except for a holding reader: BusOptions::hold_senders).
  /// frame.timestamp_us is ignored.
  /// Returns kOk, or kInvalidFrame / kFdNotEnabled / kTxBufferFull / kNetworkDown / kBusBroken /
  /// kIoError (each counted).
  [[nodiscard]] virtual Status send(const CanFrame& frame) noexcept = 0;

  /// Sends `frames` in order, as send() would one by one (each validated and counted; the first
  /// failure stops the burst and is returned, `sent` = frames sent before it), but hands them over
  /// at once where the transport can: simbus appends them under one lock and wakes the sleeping
  /// readers once, so a reader is woken once per burst instead of once per frame. Never blocks,
  /// allocates or throws.
  [[nodiscard]] virtual Status send_burst(std::span<const CanFrame> frames, std::size_t& sent) noexcept {
    sent = 0;
    for (const CanFrame& f : frames) {
      const Status s = send(f);
      if (s != Status::kOk) return s;
      ++sent;
    }
    return Status::kOk;
  }

  /// Takes the next frame for this endpoint into `out`. timeout_us == 0 polls, > 0 waits at most
  /// that long, < 0 waits forever. Returns kOk (data frame), kErrorFrame (error frame, only with
  /// `error_frames`), kTimeout, kInterrupted, kNetworkDown or kIoError. On anything but kOk and
  /// kErrorFrame, `out` is unspecified.
  [[nodiscard]] virtual Status receive(CanFrame& out, int64_t timeout_us) noexcept = 0;

  /// Takes the frames for this endpoint that are already there, at most out.size(), in order, as
  /// receive(f, 0) would one by one (data frames, and error frames with `error_frames`: tell them
  /// apart by CanFrame::error()); never waits. `got` = frames taken. Returns kOk when it took at
  /// least one, kTimeout when there was none, else what receive() would have (kNetworkDown,
  /// kIoError; `got` frames were taken before it). simbus takes them in one pass over its ring,
  /// for readers that take everything (the harness's recorder).
  [[nodiscard]] virtual Status receive_burst(std::span<CanFrame> out, std::size_t& got) noexcept {
    got = 0;
    while (got < out.size()) {
      const Status s = receive(out[got], 0);
      if (s == Status::kOk || s == Status::kErrorFrame) {
        ++got;
        continue;
      }
      if (s == Status::kTimeout || s == Status::kInterrupted) break;
      return s;
    }
    return got > 0 ? Status::kOk : Status::kTimeout;
  }

  /// Replaces the receive filters (see CanFilter; an empty set receives no data frames). Frames
  /// already queued for this endpoint before the call may still be filtered by the old set on
  /// SocketCAN. Throws std::invalid_argument (bad filter, too many) or std::runtime_error (OS).
  virtual void set_filters(std::span<const CanFilter> filters) = 0;

  /// simbus: sets the bus's virtual time; from now on every frame sent on this bus (by any
  /// endpoint) carries `t_us` as its timestamp, until it is set again or cleared with
  /// clear_bus_time(). Meant for the one endpoint that owns simulated time (the plant in lockstep).
  /// SocketCAN: returns kUnsupported.
  [[nodiscard]] virtual Status set_bus_time_us(int64_t t_us) noexcept = 0;
  /// simbus: back to wall-clock stamping. SocketCAN: kUnsupported.
  [[nodiscard]] virtual Status clear_bus_time() noexcept = 0;

  /// simbus: maps the bus's whole ring into this process now (6 MiB: 1 to 2 ms here), instead of
  /// one page fault for every 42 frames the first time the ring passes over them. For the endpoints
  /// of a lockstep or real-time loop, called before the loop where the time is hidden or does not
  /// matter (hil-plant during its set-up, hil-controller before its first NodeStatus),
  /// so that the loop takes no page faults on the bus. It only maps pages, so unlike the rest of
  /// this interface it may run on another thread while the endpoint is used (hil-plant maps its
  /// rings on a helper thread during its set-up). Best effort: false when nothing was mapped
  /// (kernels before 5.14 do not have it, and the pages fault in as before; SocketCAN has no ring).
  virtual bool prefault() noexcept { return false; }

  /// This endpoint's counters.
  [[nodiscard]] const TransportStats& stats() const noexcept { return stats_; }
  /// errno of the last kIoError / kNetworkDown (0 if none).
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }
  /// The URI this endpoint was opened with, in canonical form ("socketcan:vcan0", "simbus:x").
  [[nodiscard]] const std::string& uri() const noexcept { return uri_; }
  /// The interface name to write in candump logs ("vcan0", or the simbus name).
  [[nodiscard]] const std::string& interface_name() const noexcept { return ifname_; }
  [[nodiscard]] const BusOptions& options() const noexcept { return options_; }

 protected:
  Transport(std::string uri, std::string ifname, BusOptions options)
      : uri_(std::move(uri)), ifname_(std::move(ifname)), options_(std::move(options)) {}
  TransportStats stats_{};
  int last_errno_ = 0;
  std::string uri_;
  std::string ifname_;
  BusOptions options_;
};

/// Opens an endpoint on the bus named by `uri`:
/// - "socketcan:IFNAME", or a bare interface name ("vcan0", "can0", any name that is not
///   "simbus:..."): a SocketCAN raw socket bound to IFNAME;
/// - "simbus:NAME": the embedded shared-memory bus NAME (created if it does not exist; see
///   simbus.hpp for names, scopes and lifecycle);
/// - "" : the default simbus, "simbus:default".
/// Throws std::invalid_argument for a malformed URI or option, and std::runtime_error with a
/// message that names the cause and the way out when the bus cannot be opened (e.g. a kernel
/// without CAN support, a missing interface).
[[nodiscard]] std::unique_ptr<Transport> open_bus(std::string_view uri, const BusOptions& options = {});

}  // namespace hil::bus
