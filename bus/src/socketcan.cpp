// SocketCAN transport: one CAN_RAW socket per endpoint. Uses only what kernel 6.1 offers
// (CAN_RAW_FD_FRAMES, CAN_RAW_FILTER, CAN_RAW_ERR_FILTER, CAN_RAW_RECV_OWN_MSGS, SO_TIMESTAMPNS,
// SO_RXQ_OVFL); nothing of CAN XL.
#include "socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>
#include <string>

#include "hil/bus/can_link.hpp"
#include "hil/bus/error_event.hpp"
#include "sys_error.hpp"

namespace hil::bus {
namespace {

const char* const kWaysOut =
    "Ways out: use the embedded bus 'simbus:NAME' (needs no kernel support); or let './hil test' run the "
    "SocketCAN tests in a qemu VM (tests/vm/run-in-vm.sh); or, on a kernel with CAN modules, as root: "
    "modprobe vcan && ip link add dev vcan0 type vcan && ip link set up vcan0";

int64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

int64_t monotonic_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

// Error classes every endpoint listens for, asked or not: the controller's own reports of its state
// (bus-off, restarted, controller problems such as an RX FIFO overrun). Counted; delivered only to
// endpoints that asked for error frames.
constexpr can_err_mask_t kStateErrors = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_CRTL;
// While the controller is bus-off, how often send() looks at the interface's carrier, in case the
// restarted report was missed (the driver drops the carrier while bus-off).
constexpr int64_t kCarrierCheckUs = 20'000;
// Sleeps while the queue below the socket is full (ENOBUFS: poll cannot tell when it has room).
constexpr int64_t kFirstBackoffUs = 20;
constexpr int64_t kMaxBackoffUs = 500;

void sleep_us(int64_t us) noexcept {
  timespec ts{static_cast<time_t>(us / 1000000), static_cast<long>((us % 1000000) * 1000)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

class SocketCan final : public Transport {
 public:
  SocketCan(std::string_view ifname, const BusOptions& options)
      : Transport("socketcan:" + std::string(ifname), std::string(ifname), options) {
    const std::string name(ifname);
    fd_ = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      const int err = errno;
      if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
        throw std::runtime_error(
            "socketcan:" + name +
            ": this kernel has no CAN support: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed with " +
            errno_text(err) + " (CONFIG_CAN unset, or modules can/can-raw not loaded). " + kWaysOut);
      throw std::runtime_error("socketcan:" + name +
                               ": socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errno_text(err));
    }
    try {
      configure(name);
    } catch (...) {
      close(fd_);
      throw;
    }
  }
  ~SocketCan() override { close(fd_); }

  Status send(const CanFrame& f) noexcept override {
    TxWait w;
    return send_one(f, w);
  }

  Status send_burst(std::span<const CanFrame> frames, std::size_t& sent) noexcept override {
    sent = 0;
    TxWait w;  // one wait budget for the whole burst: the cycle's
    for (const CanFrame& f : frames) {
      const Status s = send_one(f, w);
      if (s != Status::kOk) return s;
      ++sent;
    }
    return Status::kOk;
  }

  bool link(CanLinkInfo& out) noexcept override {
    if (!query_) return false;
    int err = 0;
    return query_->read(ifindex_, ifname_, out, err);
  }

  Status receive(CanFrame& out, int64_t timeout_us) noexcept override {
    int64_t deadline = 0;
    for (;;) {
      canfd_frame k{};
      iovec iov{&k, sizeof k};
      alignas(cmsghdr) char
          control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n < 0) {
        const int err = errno;
        if (err == EAGAIN || err == EWOULDBLOCK) {
          const Status st = wait_readable(timeout_us, deadline);
          if (st != Status::kOk) return st;
          continue;
        }
        if (err == EINTR) return reject(Counter::kRxInterrupted, Status::kInterrupted);
        last_errno_ = err;
        if (err == ENETDOWN || err == ENODEV || err == ENXIO)
          return reject(Counter::kRxIoError, Status::kNetworkDown);
        return reject(Counter::kRxIoError, Status::kIoError);
      }
      int64_t ts = INT64_MIN;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMPNS) {
          timespec t{};
          std::memcpy(&t, CMSG_DATA(c), sizeof t);
          ts = static_cast<int64_t>(t.tv_sec) * 1000000 + t.tv_nsec / 1000;
        } else if (c->cmsg_type == SO_TIMESTAMP) {
          timeval t{};
          std::memcpy(&t, CMSG_DATA(c), sizeof t);
          ts = static_cast<int64_t>(t.tv_sec) * 1000000 + t.tv_usec;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t drops = 0;
          std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
          // The kernel's count of frames dropped for this socket since it was opened.
          stats_.add(Counter::kRxOverrun, static_cast<uint32_t>(drops - drops_seen_));
          drops_seen_ = drops;
        }
      }
      if ((msg.msg_flags & MSG_TRUNC) != 0 || (n != CAN_MTU && n != CANFD_MTU)) {
        stats_.add(Counter::kRxTruncated);
        continue;
      }
      if (n == CANFD_MTU && !options_.fd) {
        stats_.add(Counter::kRxFdOnClassic);
        continue;
      }
      out.timestamp_us = ts != INT64_MIN ? ts : realtime_us();
      if ((k.can_id & CAN_ERR_FLAG) != 0) {
        out.id = k.can_id & CAN_ERR_MASK;
        out.flags = CanFrame::kError;
        out.len = static_cast<uint8_t>(k.len <= CAN_MAX_DLEN ? k.len : CAN_MAX_DLEN);
        std::memcpy(out.data.data(), k.data, out.len);
        const ErrorEvent e = to_error_event(out);
        count_error_event(e, stats_);
        if (e.bus_off()) {
          bus_off_ = true;
          next_carrier_check_us_ = monotonic_us() + kCarrierCheckUs;
        }
        if (e.has(kErrClassRestarted)) bus_off_ = false;
        if (!options_.error_frames) continue;  // the controller's report, not asked for: counted only
        stats_.add(Counter::kRxErrorFrames);
        return Status::kErrorFrame;
      }
      const bool ext = (k.can_id & CAN_EFF_FLAG) != 0;
      out.id = k.can_id & (ext ? CAN_EFF_MASK : CAN_SFF_MASK);
      out.flags = static_cast<uint8_t>((ext ? CanFrame::kExtended : 0) |
                                       ((k.can_id & CAN_RTR_FLAG) ? CanFrame::kRtr : 0));
      if (n == CANFD_MTU)
        out.flags |= static_cast<uint8_t>(CanFrame::kFd | ((k.flags & CANFD_BRS) ? CanFrame::kBrs : 0) |
                                          ((k.flags & CANFD_ESI) ? CanFrame::kEsi : 0));
      out.len = k.len;
      if (out.len > CanFrame::kMaxFdLen || validate(out) != FrameError::kNone) {
        stats_.add(Counter::kRxInvalidFrame);
        continue;
      }
      std::memcpy(out.data.data(), k.data, out.len);
      stats_.add(Counter::kRxFrames);
      return Status::kOk;
    }
  }

  void set_filters(std::span<const CanFilter> filters) override {
    if (filters.size() > kMaxFilters)
      throw std::invalid_argument(uri_ + ": " + std::to_string(filters.size()) + " filters, at most " +
                                  std::to_string(kMaxFilters));
    can_filter k[kMaxFilters];
    for (std::size_t i = 0; i < filters.size(); ++i) {
      (void)normalize_filter(filters[i]);  // rejects what we do not support
      k[i].can_id = filters[i].id;
      k[i].can_mask = filters[i].mask;
    }
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : k,
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
      throw std::runtime_error(uri_ + ": setsockopt(CAN_RAW_FILTER): " + errno_text(errno));
    options_.filters.assign(filters.begin(), filters.end());
  }

  Status set_bus_time_us(int64_t) noexcept override { return Status::kUnsupported; }
  Status clear_bus_time() noexcept override { return Status::kUnsupported; }

 private:
  Status reject(Counter c, Status s) noexcept {
    stats_.add(c);
    return s;
  }

  // The wait budget of one send() or send_burst() call.
  struct TxWait {
    int64_t deadline_us = 0;  // 0: no wait yet
    int64_t backoff_us = kFirstBackoffUs;
  };

  Status send_one(const CanFrame& f, TxWait& w) noexcept {
    if (f.error() || validate(f) != FrameError::kNone)
      return reject(Counter::kTxInvalidFrame, Status::kInvalidFrame);
    if (f.fd() && !options_.fd) return reject(Counter::kTxFdNotEnabled, Status::kFdNotEnabled);
    if (bus_off_ && still_bus_off()) {
      last_errno_ = ENETDOWN;
      return reject(Counter::kTxNetworkDown, Status::kNetworkDown);
    }
    canfd_frame k{};
    k.can_id = f.id | (f.extended() ? CAN_EFF_FLAG : 0U) | (f.rtr() ? CAN_RTR_FLAG : 0U);
    k.len = f.len;
    std::size_t size = CAN_MTU;
    if (f.fd()) {
      size = CANFD_MTU;
      k.flags = static_cast<uint8_t>(((f.flags & CanFrame::kBrs) ? CANFD_BRS : 0) |
                                     ((f.flags & CanFrame::kEsi) ? CANFD_ESI : 0));
    }
    std::memcpy(k.data, f.data.data(), f.len);
    for (;;) {
      const ssize_t n = ::send(fd_, &k, size, MSG_DONTWAIT);
      if (n == static_cast<ssize_t>(size)) {
        stats_.add(Counter::kTxFrames);
        return Status::kOk;
      }
      if (n >= 0) {  // a raw CAN socket writes whole frames or nothing
        last_errno_ = EIO;
        return reject(Counter::kTxIoError, Status::kIoError);
      }
      const int err = errno;
      if (err == EINTR) continue;
      last_errno_ = err;
      if (err == ENOBUFS || err == EAGAIN) {
        if (wait_for_room(w, err == EAGAIN)) continue;
        return reject(Counter::kTxBufferFull, Status::kTxBufferFull);
      }
      if (err == ENETDOWN || err == ENODEV || err == ENXIO)
        return reject(Counter::kTxNetworkDown, Status::kNetworkDown);
      if (err == EINVAL) return reject(Counter::kTxInvalidFrame, Status::kInvalidFrame);
      return reject(Counter::kTxIoError, Status::kIoError);
    }
  }

  // A full transmit queue: waits for room within the call's budget; false once it is spent.
  // EAGAIN: this socket's own send buffer is full, and POLLOUT says when a frame has left. ENOBUFS:
  // the interface's queue (txqueuelen) is full below the socket, which poll cannot see: short
  // sleeps, doubling up to kMaxBackoffUs.
  bool wait_for_room(TxWait& w, bool socket_full) noexcept {
    if (options_.tx_wait_us <= 0) return false;
    const int64_t now = monotonic_us();
    if (w.deadline_us == 0) {
      w.deadline_us = now + options_.tx_wait_us;
      stats_.add(Counter::kTxQueueWaits);
    }
    const int64_t left = w.deadline_us - now;
    if (left <= 0) return false;
    if (socket_full) {
      pollfd p{fd_, POLLOUT, 0};
      const timespec rel{static_cast<time_t>(left / 1000000), static_cast<long>((left % 1000000) * 1000)};
      (void)ppoll(&p, 1, &rel, nullptr);
    } else {
      sleep_us(std::min(w.backoff_us, left));
      w.backoff_us = std::min(w.backoff_us * 2, kMaxBackoffUs);
    }
    stats_.add(Counter::kTxQueueWaitUs, static_cast<uint64_t>(monotonic_us() - now));
    return true;
  }

  // Bus-off was reported: still so unless the restart report came (receive() clears bus_off_) or the
  // carrier is back (a restart whose report this endpoint did not read), checked every
  // kCarrierCheckUs.
  bool still_bus_off() noexcept {
    const int64_t now = monotonic_us();
    if (now < next_carrier_check_us_) return true;
    next_carrier_check_us_ = now + kCarrierCheckUs;
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, ifname_.c_str(), std::min(ifname_.size() + 1, sizeof ifr.ifr_name));
    if (ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_RUNNING) != 0) {
      bus_off_ = false;
      return false;
    }
    return true;
  }

  Status wait_readable(int64_t timeout_us, int64_t& deadline) noexcept {
    if (timeout_us == 0) return Status::kTimeout;
    timespec rel{};
    const timespec* relp = nullptr;
    if (timeout_us > 0) {
      const int64_t now = monotonic_us();
      if (deadline == 0) deadline = now + timeout_us;
      const int64_t left = deadline - now;
      if (left <= 0) return Status::kTimeout;
      rel.tv_sec = static_cast<time_t>(left / 1000000);
      rel.tv_nsec = static_cast<long>((left % 1000000) * 1000);
      relp = &rel;
    }
    pollfd p{fd_, POLLIN, 0};
    const int rc = ppoll(&p, 1, relp, nullptr);
    if (rc > 0) return Status::kOk;
    if (rc == 0) return Status::kTimeout;
    if (errno == EINTR) return reject(Counter::kRxInterrupted, Status::kInterrupted);
    last_errno_ = errno;
    return reject(Counter::kRxIoError, Status::kIoError);
  }

  void setopt(int level, int opt, int value, const char* what) {
    if (setsockopt(fd_, level, opt, &value, sizeof value) != 0)
      throw std::runtime_error(uri_ + ": setsockopt(" + what + "): " + errno_text(errno));
  }

  void configure(const std::string& name) {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
    if (ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) {
      const int err = errno;
      if (err == ENODEV)
        throw std::runtime_error(uri_ + ": there is no network interface named '" + name + "' (" +
                                 errno_text(err) + "). " + kWaysOut);
      throw std::runtime_error(uri_ + ": ioctl(SIOCGIFINDEX): " + errno_text(err));
    }
    const int ifindex = ifr.ifr_ifindex;
    ifindex_ = ifindex;
    if (ioctl(fd_, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN)
      throw std::runtime_error(uri_ + ": interface '" + name + "' is not a CAN interface (hardware type " +
                               std::to_string(ifr.ifr_hwaddr.sa_family) + ")");
    // The driver's facts (kind, bit rate, what the controller can do), for the messages below and
    // for link(). Best effort: without an answer the checks fall back to the ioctls.
    CanLinkInfo info;
    bool have_info = false;
    try {
      query_ = std::make_unique<CanLinkQuery>();
      int err = 0;
      have_info = query_->read(ifindex, name, info, err);
    } catch (const std::exception&) {
      query_.reset();
    }
    const bool controller = have_info && info.controller();
    if (ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0)
      throw std::runtime_error(uri_ + ": interface '" + name + "' is down; as root: " +
                               (controller
                                    ? "ip link set " + name + " type can bitrate 1000000 restart-ms 100 && "
                                    : std::string()) +
                               "ip link set up " + name);
    const int mtu = ioctl(fd_, SIOCGIFMTU, &ifr) == 0 ? ifr.ifr_mtu : -1;
    if (!options_.fd && options_.fd_if_available && mtu == static_cast<int>(CANFD_MTU)) options_.fd = true;
    if (options_.fd) {
      if (mtu >= 0 && mtu != static_cast<int>(CANFD_MTU)) {
        std::string way;
        if (controller && info.has_ctrlmode_supported &&
            (info.ctrlmode_supported & CanLinkInfo::kCtrlModeFd) == 0)
          way = "this controller cannot do CAN FD: run without FD (classic CAN, the default)";
        else if (controller)
          way =
              "run without FD (classic CAN, the default), or switch the controller to CAN FD as root: ip "
              "link "
              "set " +
              name + " down && ip link set " + name +
              " type can bitrate 1000000 dbitrate 4000000 fd on && ip link set " + name + " up";
        else
          way = "run without FD (classic CAN, the default), or as root: ip link set " + name + " mtu 72";
        throw std::runtime_error(uri_ + ": CAN FD was asked for, but interface '" + name +
                                 "' carries classic CAN only (mtu " + std::to_string(mtu) + "); " + way);
      }
      setopt(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1, "CAN_RAW_FD_FRAMES");
    }
    setopt(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, options_.receive_own ? 1 : 0, "CAN_RAW_RECV_OWN_MSGS");
    const can_err_mask_t err_mask = options_.error_frames ? CAN_ERR_MASK : kStateErrors;
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0)
      throw std::runtime_error(uri_ + ": setsockopt(CAN_RAW_ERR_FILTER): " + errno_text(errno));
    set_filters(options_.filters);
    const int one = 1;
    if (setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0)
      setopt(SOL_SOCKET, SO_TIMESTAMP, 1, "SO_TIMESTAMP");
    setopt(SOL_SOCKET, SO_RXQ_OVFL, 1, "SO_RXQ_OVFL");
    if (options_.rx_buffer_bytes > 0) {
      // Root may exceed net.core.rmem_max; otherwise the kernel caps the request silently.
      const int bytes = options_.rx_buffer_bytes;
      if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0)
        (void)setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifindex;
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
      throw std::runtime_error(uri_ + ": bind to '" + name + "': " + errno_text(errno));
  }

  int fd_ = -1;
  int ifindex_ = 0;
  uint32_t drops_seen_ = 0;
  bool bus_off_ = false;  // the controller reported bus-off and no restart since
  int64_t next_carrier_check_us_ = 0;
  std::unique_ptr<CanLinkQuery> query_;  // link(): the driver's facts by rtnetlink
};

}  // namespace

std::unique_ptr<Transport> open_socketcan(std::string_view ifname, const BusOptions& options) {
  return std::make_unique<SocketCan>(ifname, options);
}

}  // namespace hil::bus
