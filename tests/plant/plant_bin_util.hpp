// Helpers of the hil-plant integration tests: a private simbus scope per test, the hil-plant
// process (started from the built binary, HIL_PLANT_BIN), a recorder endpoint that writes a candump
// log, and a scripted controller node that answers ImuSamples with RawCommands.
#pragma once

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hil/bus/candump.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/preset/vehicle.hpp"

extern char** environ;

namespace hil::plant_app::test {

inline int64_t mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// A fresh folder under the system temp dir, removed at the end; and a private simbus scope
/// (HIL_SIMBUS_SCOPE, inherited by the processes the test starts).
class TestDir {
 public:
  TestDir() {
    static int counter = 0;
    scope_ = "pbt" + std::to_string(::getpid()) + "_" + std::to_string(++counter);
    ::setenv("HIL_SIMBUS_SCOPE", scope_.c_str(), 1);
    path_ = (std::filesystem::temp_directory_path() / ("hil-plant-test-" + scope_)).string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TestDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string scope_, path_;
};

/// hil-plant as a child process. Its stderr goes to a file; --ready-fd 3 is a pipe to the test.
class PlantProcess {
 public:
  PlantProcess(std::vector<std::string> args, const std::string& stderr_path) : stderr_path_(stderr_path) {
    int p[2];
    if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[1], 3);  // dup2 clears CLOEXEC on the copy
    posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv_s{HIL_PLANT_BIN};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(p[1]);
    ready_fd_ = p[0];
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
  }
  ~PlantProcess() {
    if (!exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (ready_fd_ >= 0) ::close(ready_fd_);
  }
  PlantProcess(const PlantProcess&) = delete;
  PlantProcess& operator=(const PlantProcess&) = delete;

  /// True once the plant wrote "ready\n" on its ready descriptor (false: it closed it or exited).
  bool wait_ready() {
    char buf[16] = {};
    std::size_t n = 0;
    while (n < 6) {
      const ssize_t r = ::read(ready_fd_, buf + n, sizeof buf - 1 - n);
      if (r <= 0) return false;
      n += static_cast<std::size_t>(r);
    }
    return std::string(buf, n) == "ready\n";
  }

  /// Exit code (128 + signal when killed), or nullopt if still running after timeout_ms.
  std::optional<int> wait_exit(int64_t timeout_ms) {
    const int64_t end = mono_us() + timeout_ms * 1000;
    for (;;) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return code_;
      }
      if (mono_us() >= end) return std::nullopt;
      ::usleep(2000);  // polling a child's exit, not a race: the result does not depend on it
    }
  }
  void signal(int sig) { ::kill(pid_, sig); }
  std::string stderr_text() const { return read_text(stderr_path_); }

 private:
  pid_t pid_ = -1;
  int ready_fd_ = -1;
  bool exited_ = false;
  int code_ = -1;
  std::string stderr_path_;
};

/// Records every frame of one bus (a third endpoint) into a candump file and a vector.
class Recorder {
 public:
  Recorder(const std::string& uri, const std::string& path, bool fd = false)
      : bus_(bus::open_bus(uri,
                           [fd] {
                             bus::BusOptions o;
                             o.fd = fd;
                             return o;
                           }())),
        writer_(path) {
    thread_ = std::thread([this] { loop(); });
  }
  ~Recorder() { stop(); }
  /// Takes every frame still in the ring, then stops. Call after every sender is done.
  void stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    thread_.join();
  }
  const std::vector<bus::CanFrame>& frames() const { return frames_; }
  std::size_t count() const { return count_.load(); }

 private:
  void loop() {
    bus::CanFrame f;
    for (;;) {
      const bool stopping = stop_.load();
      const bus::Status st = bus_->receive(f, stopping ? 0 : 20'000);
      if (st == bus::Status::kOk) {
        (void)writer_.write(f, bus_->interface_name());
        frames_.push_back(f);
        ++count_;
      } else if (stopping) {
        return;
      }
    }
  }
  std::unique_ptr<bus::Transport> bus_;
  bus::CandumpWriter writer_;
  std::vector<bus::CanFrame> frames_;
  std::atomic<std::size_t> count_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// A scripted controller node: NodeStatus at start (and at 1 Hz of IMU time, or of wall time when
/// no sample came for 1 s), one RawCommand per ImuSample from `answer` (nullopt: no reply).
struct ControllerScript {
  uint8_t node_id = 10;
  bool fd = false;
  std::function<std::optional<std::array<int32_t, 4>>(const dronecan::ImuSample&)> answer;
  /// Called in the controller's thread before the reply of each sample.
  std::function<void(const dronecan::ImuSample&)> on_sample;
  /// Every probe_every-th sample: wait probe_wait_us before replying and count the frames that
  /// arrived meanwhile (a plant in lockstep sends nothing until the reply).
  int probe_every = 0;
  int64_t probe_wait_us = 2000;
  int32_t spin_us = 0;  ///< BusOptions::spin_us of the controller's endpoint
  int cpu = -1;         ///< pin the controller's thread to this CPU (-1: no)
  /// Loss on the wire, as a real bus has it: a received frame this returns true for never reaches
  /// the controller's receiver (`n`: the frame's number since the start).
  std::function<bool(const bus::CanFrame&, uint64_t n)> lose_frame;
  /// The answer to this sample is encoded (its transfer ID used) but never reaches the bus.
  std::function<bool(const dronecan::ImuSample&)> lose_reply;
  /// Wait this long [µs] before answering this sample (0: at once).
  std::function<int64_t(const dronecan::ImuSample&)> reply_delay_us;
};

class ScriptedController {
 public:
  ScriptedController(const std::string& uri, ControllerScript script)
      : script_(std::move(script)),
        bus_(bus::open_bus(uri,
                           [&] {
                             bus::BusOptions o;
                             o.fd = script_.fd;
                             return o;
                           }())),
        rx_({script_.node_id, tp(), {}, 32}),
        status_pub_(script_.node_id, dronecan::NodeStatus::kDefaultDtid, dronecan::kPriorityLow, tp()),
        cmd_pub_(script_.node_id, dronecan::RawCommand::kDefaultDtid, dronecan::kPriorityHigh, tp()) {
    send_status();  // as soon as the endpoint is open
    thread_ = std::thread([this] { loop(); });
  }
  ~ScriptedController() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    thread_.join();
  }

  // Read after stop().
  std::vector<int64_t> sample_times;
  uint64_t replies = 0;
  uint64_t probes = 0;
  uint64_t probe_violations = 0;
  uint64_t status_sent = 0;
  uint64_t wall_heartbeats = 0;
  uint64_t frames_lost = 0;          ///< by lose_frame
  uint64_t replies_lost = 0;         ///< by lose_reply
  uint64_t duplicates_answered = 0;  ///< duplicate samples answered with the last answer's frames
  std::atomic<uint64_t> samples{0};

 private:
  dronecan::Transport tp() const {
    return script_.fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  }
  void send_status() {
    dronecan::NodeStatus s;
    s.uptime_sec = static_cast<uint32_t>(status_sent);
    std::array<bus::CanFrame, 1> fr;
    const auto r = status_pub_.publish(s, fr);
    if (r.ok()) (void)bus_->send(fr[0]);
    ++status_sent;
  }
  void loop() {
    if (script_.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(script_.cpu, &set);
      pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    }
    bus::CanFrame f;
    int64_t last_activity = mono_us();
    int64_t next_status_t = 1'000'000;
    while (!stop_) {
      const bus::Status st = bus_->receive(f, 20'000);
      if (st != bus::Status::kOk) {
        if (mono_us() - last_activity >= 1'000'000) {
          send_status();
          ++wall_heartbeats;
          last_activity = mono_us();
        }
        continue;
      }
      if (script_.lose_frame && script_.lose_frame(f, frame_no_++)) {
        ++frames_lost;
        continue;
      }
      const auto& ev = rx_.on_frame(f, f.timestamp_us);
      if (ev.rx == dronecan::RxStatus::kDuplicate && f.extended() && last_answer_frames_ > 0 &&
          dronecan::parse_can_id(f.id).data_type_id == ImuDtid() &&
          dronecan::parse_can_id(f.id).source_node_id == 30) {
        // The plant retransmitted a sample we answered: the same answer, frame for frame (what
        // hil-controller does).
        for (std::size_t i = 0; i < last_answer_frames_; ++i) (void)bus_->send(last_answer_[i]);
        ++duplicates_answered;
        continue;
      }
      const auto* imu = std::get_if<dronecan::ImuSample>(&ev.message);
      if (imu == nullptr || ev.transfer.can_id.source_node_id != 30) continue;
      last_activity = mono_us();
      sample_times.push_back(imu->timestamp_us);
      ++samples;
      if (script_.probe_every > 0 &&
          sample_times.size() % static_cast<std::size_t>(script_.probe_every) == 0) {
        ++probes;
        ::usleep(static_cast<useconds_t>(script_.probe_wait_us));
        bus::CanFrame g;
        if (bus_->receive(g, 0) == bus::Status::kOk) {
          ++probe_violations;
          (void)rx_.on_frame(g, g.timestamp_us);
        }
      }
      if (script_.on_sample) script_.on_sample(*imu);
      if (imu->timestamp_us >= next_status_t) {
        send_status();
        next_status_t += 1'000'000;
      }
      const auto cmd = script_.answer ? script_.answer(*imu) : std::nullopt;
      if (!cmd) continue;
      dronecan::RawCommand rc;
      rc.count = 4;
      for (int i = 0; i < 4; ++i) rc.cmd[static_cast<std::size_t>(i)] = (*cmd)[static_cast<std::size_t>(i)];
      const auto r = cmd_pub_.publish(rc, last_answer_);
      last_answer_frames_ = r.frames;
      if (script_.reply_delay_us)
        if (const int64_t d = script_.reply_delay_us(*imu); d > 0) ::usleep(static_cast<useconds_t>(d));
      if (script_.lose_reply && script_.lose_reply(*imu)) {
        ++replies_lost;
        continue;
      }
      for (std::size_t i = 0; i < r.frames; ++i) (void)bus_->send(last_answer_[i]);
      ++replies;
    }
  }

  static uint16_t ImuDtid() { return dronecan::dtid_of<dronecan::ImuSample>(dronecan::DataTypeIds{}); }

  ControllerScript script_;
  uint64_t frame_no_ = 0;
  std::array<bus::CanFrame, dronecan::Publisher<dronecan::RawCommand>::kMaxFrames> last_answer_{};
  std::size_t last_answer_frames_ = 0;
  std::unique_ptr<bus::Transport> bus_;
  dronecan::Receiver rx_;
  dronecan::Publisher<dronecan::NodeStatus> status_pub_;
  dronecan::Publisher<dronecan::RawCommand> cmd_pub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// A telemetry CSV: column names and rows of numbers.
struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return i;
    throw std::runtime_error("no column " + name);
  }
  double at(std::size_t row, const std::string& name) const { return rows.at(row).at(col(name)); }
};

inline Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return c;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) c.columns.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
    c.rows.push_back(std::move(row));
  }
  return c;
}

/// The hover command of the Pelican preset, written here from the world's defaults:
/// k_f ω² = m g / 4, cmd = round(8191 ω / ω_max).
inline int32_t pelican_hover_command() {
  const double m = 1.6, g = hil::preset::kGravity_m_s2, k_f = 8.54858e-6, omega_max = 838.0;
  const double omega = std::sqrt(m * g / (4.0 * k_f));
  return static_cast<int32_t>(std::lround(8191.0 * omega / omega_max));
}

}  // namespace hil::plant_app::test
