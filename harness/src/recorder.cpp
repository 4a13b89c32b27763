#include "recorder.hpp"

#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "hil/bus/candump.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::harness {
namespace {

constexpr std::size_t kBatchBytes = 64 * 1024;

bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::size_t append_lane_record(char* out, const bus::CanFrame& f) noexcept {
  const int64_t ts = f.timestamp_us;
  std::memcpy(out, &ts, 8);
  std::memcpy(out + 8, &f.id, 4);
  out[12] = static_cast<char>(f.flags);
  out[13] = static_cast<char>(f.len);
  out[14] = out[15] = 0;
  const std::size_t n = std::min<std::size_t>(f.len, bus::CanFrame::kMaxFdLen);
  const std::size_t padded = (n + 7) & ~std::size_t{7};
  std::memcpy(out + 16, f.data.data(), n);
  std::memset(out + 16 + n, 0, padded - n);
  return 16 + padded;
}

namespace {

// Reads the records of one lane in blocks.
class LaneReader {
 public:
  explicit LaneReader(std::string path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path_ + ": " + std::strerror(errno));
  }
  ~LaneReader() { ::close(fd_); }
  LaneReader(const LaneReader&) = delete;
  LaneReader& operator=(const LaneReader&) = delete;

  bool next(bus::CanFrame& f) {
    if (!fill(16)) {
      if (end_ == pos_) return false;
      damaged("cut off");
    }
    const char* p = buf_.data() + pos_;
    int64_t ts = 0;
    std::memcpy(&ts, p, 8);
    uint32_t id = 0;
    std::memcpy(&id, p + 8, 4);
    const auto flags = static_cast<uint8_t>(p[12]), len = static_cast<uint8_t>(p[13]);
    if (len > bus::CanFrame::kMaxFdLen || p[14] != 0 || p[15] != 0) damaged("damaged");
    const std::size_t size = 16 + ((std::size_t{len} + 7) & ~std::size_t{7});
    if (!fill(size)) damaged("cut off");
    p = buf_.data() + pos_;
    f = bus::CanFrame{};
    f.timestamp_us = ts;
    f.id = id;
    f.flags = flags;
    f.len = len;
    std::memcpy(f.data.data(), p + 16, len);
    pos_ += size;
    ++records_;
    return true;
  }

 private:
  // True once at least n unread bytes are buffered; false at the end of the file before that.
  bool fill(std::size_t n) {
    while (end_ - pos_ < n) {
      if (pos_ > 0) {
        std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
        end_ -= pos_;
        pos_ = 0;
      }
      const ssize_t got = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) throw std::runtime_error("read error on " + path_ + ": " + std::strerror(errno));
      if (got == 0) return false;
      end_ += static_cast<std::size_t>(got);
    }
    return true;
  }
  [[noreturn]] void damaged(const char* how) const {
    throw std::runtime_error(path_ + ": record " + std::to_string(records_ + 1) + " is " + how +
                             " (a bus capture of the recorder)");
  }

  std::string path_;
  int fd_ = -1;
  std::vector<char> buf_ = std::vector<char>(256 * 1024);
  std::size_t pos_ = 0, end_ = 0;
  uint64_t records_ = 0;
};

}  // namespace

struct Recorder::Lane {
  RecordedBus bus;
  std::unique_ptr<bus::Transport> endpoint;
  int fd = -1;
  std::thread thread;
  std::vector<char> buf = std::vector<char>(kBatchBytes + kLaneRecordMax);
  std::vector<bus::CanFrame> frames_in = std::vector<bus::CanFrame>(256);  // one receive_burst
  std::size_t used = 0;
  std::atomic<uint64_t> frames{0}, error_frames{0}, write_errors{0};
  std::atomic<int64_t> last_ts{-1};
  std::atomic<int64_t> sim_ts{-1};
  std::atomic<int64_t> cpu_ns{0};                // this lane's thread CPU time, stored when it ends
  std::unique_ptr<dronecan::Receiver> clock_rx;  // decodes ImuSample where frames carry wall time
  RecorderStats final_stats;

  void flush() {
    if (used == 0) return;
    if (!write_all(fd, buf.data(), used)) write_errors.fetch_add(1, std::memory_order_relaxed);
    used = 0;
  }
};

Recorder::Recorder(std::vector<RecordedBus> buses, int64_t poll_us, bool hold_senders) : poll_us_(poll_us) {
  std::set<std::string> held;
  for (auto& b : buses) {
    auto lane = std::make_unique<Lane>();
    lane->bus = b;
    bus::BusOptions opt;
    opt.fd_if_available = true;  // FD frames where the bus carries them; a classic-only can0 is fine
    opt.error_frames = true;
    opt.spin_us = 0;
    opt.rx_buffer_bytes = 32 * 1024 * 1024;  // SocketCAN: seconds of traffic while descheduled
    opt.hold_senders = hold_senders && held.insert(b.uri).second;  // one holding reader per bus
    lane->endpoint = bus::open_bus(b.uri, opt);
    if (!b.stamps_are_sim_time) {
      dronecan::Receiver::Config cfg;
      cfg.local_node_id = 0;
      lane->clock_rx = std::make_unique<dronecan::Receiver>(cfg);
    }
    lane->fd = ::open(b.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (lane->fd < 0) throw std::runtime_error("cannot create " + b.log_path + ": " + std::strerror(errno));
    lanes_.push_back(std::move(lane));
  }
}

Recorder::~Recorder() {
  stop();
  for (auto& l : lanes_)
    if (l->fd >= 0) ::close(l->fd);
}

void Recorder::start() {
  for (auto& l : lanes_) l->thread = std::thread([this, &l] { run(*l); });
}

// Lanes whose stamps are wall time (lane.clock_rx): the simulated clock from the IMU samples. (Lanes
// stamped with simulated time publish their newest stamp per burst, in run().)
void Recorder::note_clock(Lane& lane, const bus::CanFrame& f, bus::Status s) {
  if (s == bus::Status::kOk) {
    const auto& ev = lane.clock_rx->on_frame(f, f.timestamp_us);
    if (const auto* imu = std::get_if<dronecan::ImuSample>(&ev.message))
      lane.sim_ts.store(imu->timestamp_us, std::memory_order_relaxed);
  }
}

void Recorder::run(Lane& lane) {
  bus::CanFrame f;
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    bool got_any = false;
    for (;;) {
      std::size_t got = 0;
      (void)lane.endpoint->receive_burst(lane.frames_in, got);
      if (got == 0) break;
      got_any = true;
      uint64_t frames = 0, error_frames = 0;  // published once per burst, not per frame
      for (std::size_t i = 0; i < got; ++i) {
        const bus::CanFrame& g = lane.frames_in[i];
        const bus::Status s = g.error() ? bus::Status::kErrorFrame : bus::Status::kOk;
        lane.used += append_lane_record(lane.buf.data() + lane.used, g);
        ++(s == bus::Status::kOk ? frames : error_frames);
        if (lane.clock_rx) note_clock(lane, g, s);  // sim-time stamps: sim_ts below
        if (lane.used >= kBatchBytes) lane.flush();
      }
      const int64_t last_ts = lane.frames_in[got - 1].timestamp_us;
      lane.frames.fetch_add(frames, std::memory_order_relaxed);
      lane.error_frames.fetch_add(error_frames, std::memory_order_relaxed);
      lane.last_ts.store(last_ts, std::memory_order_relaxed);
      if (!lane.clock_rx) lane.sim_ts.store(last_ts, std::memory_order_relaxed);
    }
    lane.flush();
    if (stopping && !got_any) {
      timespec cpu{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu);
      lane.cpu_ns.store(static_cast<int64_t>(cpu.tv_sec) * 1'000'000'000 + cpu.tv_nsec);
      return;
    }
    if (got_any) continue;
    if (lane.bus.stamps_are_sim_time) {
      // simbus: poll, so senders never pay a wake-up for the recorder; stop() ends the sleep.
      std::unique_lock<std::mutex> lock(stop_mutex_);
      stop_cv_.wait_for(lock, std::chrono::microseconds(poll_us_),
                        [this] { return stop_.load(std::memory_order_acquire); });
    } else {
      // SocketCAN: the kernel queues every frame for every socket anyway; block (bounded, to notice
      // stop) so the socket's receive queue never overflows while the recorder sleeps.
      const bus::Status s = lane.endpoint->receive(f, 20000);
      if (s == bus::Status::kOk || s == bus::Status::kErrorFrame) {
        lane.used += append_lane_record(lane.buf.data() + lane.used, f);
        (s == bus::Status::kOk ? lane.frames : lane.error_frames).fetch_add(1, std::memory_order_relaxed);
        lane.last_ts.store(f.timestamp_us, std::memory_order_relaxed);
        note_clock(lane, f, s);
      }
    }
  }
}

void Recorder::stop() {
  {
    const std::lock_guard<std::mutex> lock(stop_mutex_);
    stop_.store(true, std::memory_order_release);
  }
  stop_cv_.notify_all();
  for (auto& l : lanes_) {
    if (l->thread.joinable()) l->thread.join();
  }
}

std::vector<RecorderStats> Recorder::stats() const {
  std::vector<RecorderStats> out;
  for (const auto& l : lanes_) {
    RecorderStats s;
    s.frames = l->frames.load();
    s.error_frames = l->error_frames.load();
    s.write_errors = l->write_errors.load();
    s.last_timestamp_us = l->last_ts.load();
    s.cpu_s = static_cast<double>(l->cpu_ns.load()) * 1e-9;
    if (!l->thread.joinable()) s.overrun = l->endpoint->stats()[bus::Counter::kRxOverrun];
    out.push_back(s);
  }
  return out;
}

int64_t Recorder::sim_time_us() const {
  int64_t t = -1;
  for (const auto& l : lanes_) t = std::max(t, l->sim_ts.load(std::memory_order_relaxed));
  return t;
}

uint64_t merge_lanes(const std::vector<LaneFile>& lanes, const std::string& out_path,
                     std::vector<MergedFrame>* keep) {
  std::vector<std::unique_ptr<LaneReader>> readers;
  std::vector<bus::CanFrame> head(lanes.size());
  std::vector<bool> has(lanes.size(), false);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    readers.push_back(std::make_unique<LaneReader>(lanes[i].path));
    has[i] = readers[i]->next(head[i]);
  }
  const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + out_path + ": " + std::strerror(errno));
  if (keep != nullptr) {
    // Most records are 24 bytes (8 data bytes): room for all of them at once, no regrowth.
    std::uintmax_t bytes = 0;
    std::error_code ec;
    for (const auto& l : lanes) bytes += std::filesystem::file_size(l.path, ec);
    if (!ec) keep->reserve(keep->size() + static_cast<std::size_t>(bytes / 24) + 16);
  }
  std::vector<char> buf(kBatchBytes + bus::kCandumpLineBuf);
  std::size_t used = 0;
  uint64_t lines = 0;
  bool ok = true;
  for (;;) {
    std::size_t best = lanes.size();
    for (std::size_t i = 0; i < lanes.size(); ++i)
      if (has[i] && (best == lanes.size() || head[i].timestamp_us < head[best].timestamp_us)) best = i;
    if (best == lanes.size()) break;
    bus::CanFrame logged = head[best];
    logged.timestamp_us += lanes[best].log_offset_us;
    used += bus::format_candump_line(logged, lanes[best].label,
                                     std::span<char>(buf.data() + used, buf.size() - used));
    ++lines;
    if (keep != nullptr) keep->push_back({head[best], static_cast<uint32_t>(best)});
    if (used >= kBatchBytes) {
      ok = ok && write_all(fd, buf.data(), used);
      used = 0;
    }
    has[best] = readers[best]->next(head[best]);
  }
  ok = ok && write_all(fd, buf.data(), used);
  ::close(fd);
  if (!ok) throw std::runtime_error("write error on " + out_path + ": " + std::strerror(errno));
  return lines;
}

}  // namespace hil::harness
