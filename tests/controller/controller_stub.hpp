// Test side of the bus-level tests and the round-trip benchmark of hil-controller:
// - ControllerProcess starts the built binary (fork + exec), stderr/stdout to a file, and waits for
//   it with a bound;
// - VehicleStub is one bus endpoint that plays every other node of the vehicle bus (IMU 30, mocap
//   31, ESCs 20..23, ground station 40, and any "foreign" node) and watches the controller's
//   frames. It opens with receive_own, so it sees its own frames in the bus's one global order:
//   a controller frame is "in reply" to an IMU sample only if it comes after that sample's last
//   frame on the bus.
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::controller_test {

namespace dc = hil::dronecan;
using bus::CanFrame;

inline int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A unique simbus scope for one test (so parallel tests never share a bus).
inline std::string unique_scope(const std::string& tag) {
  static int n = 0;
  std::string s = "ctl-" + std::to_string(::getpid()) + "-" + std::to_string(n++) + "-" + tag;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s.substr(0, 48);
}

class ControllerProcess {
 public:
  ControllerProcess(const std::vector<std::string>& args, const std::string& output_path,
                    const std::vector<int>& cpus = {}) {
    const int out = ::open(output_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out < 0) throw std::runtime_error("cannot create " + output_path);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::dup2(out, STDOUT_FILENO);
      ::dup2(out, STDERR_FILENO);
      if (!cpus.empty()) {
        cpu_set_t set;
        CPU_ZERO(&set);
        for (int c : cpus) CPU_SET(c, &set);
        sched_setaffinity(0, sizeof set, &set);
      }
      std::vector<std::string> a{HIL_CONTROLLER_BIN};
      a.insert(a.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& s : a) argv.push_back(s.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
    ::close(out);
  }
  ~ControllerProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ControllerProcess(const ControllerProcess&) = delete;
  ControllerProcess& operator=(const ControllerProcess&) = delete;

  void signal(int sig) const { ::kill(pid_, sig); }
  /// The exit code (or 128 + signal) once the process ended within timeout_us; nullopt if not.
  std::optional<int> wait_exit(int64_t timeout_us) {
    const int64_t end = monotonic_us() + timeout_us;
    for (;;) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (monotonic_us() > end) return std::nullopt;
      const timespec pause{0, 1'000'000};
      nanosleep(&pause, nullptr);
    }
  }
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

/// The default node IDs (docs/architecture.md, "Node IDs").
struct Ids {
  uint8_t controller = 10;
  uint8_t esc_base = 20;
  uint8_t imu = 30;
  uint8_t mocap = 31;
  uint8_t ground_station = 40;
};

/// One decoded transfer from the controller, with where it was on the bus.
struct Seen {
  dc::Message msg;
  dc::CanId can_id;
  uint8_t transfer_id = 0;
  int64_t wall_us = 0;  ///< when the test node received it (CLOCK_MONOTONIC)
  int64_t bus_us = 0;   ///< the bus's stamp of its first frame (simbus without bus time: the send time)
};

/// The controller's frames after one IMU sample.
struct Reply {
  std::vector<Seen> stray;  ///< controller transfers that reached the bus before the sample's last frame
  std::vector<Seen> reply;  ///< after it, up to and including the RawCommand
  bool complete = false;    ///< the RawCommand arrived
  [[nodiscard]] const dc::RawCommand* raw() const {
    return reply.empty() ? nullptr : std::get_if<dc::RawCommand>(&reply.back().msg);
  }
  [[nodiscard]] const dc::InteractionState* state() const {
    for (const auto& s : reply)
      if (const auto* p = std::get_if<dc::InteractionState>(&s.msg)) return p;
    return nullptr;
  }
};

/// Sensor values of a vehicle hovering at rest, level, at p_WB_W.
struct HoverData {
  std::array<float, 3> p_WB_W{0.0f, 0.0f, -1.0f};
  float g = 9.80665f;
};

class VehicleStub {
 public:
  static constexpr int64_t kReplyTimeoutUs = 5'000'000;

  explicit VehicleStub(const std::string& uri, Ids ids = {}, bool fd = false, int spin_us = 0)
      : ids_(ids),
        transport_(fd ? dc::Transport::kFd : dc::Transport::kClassic),
        monitor_({.local_node_id = 0, .transport = transport_, .ids = {}}),
        imu_pub_(ids.imu, dc::ImuSample::kDefaultDtid, dc::kPriorityHigh, transport_),
        mocap_pub_(ids.mocap, dc::MocapPose::kDefaultDtid, dc::kPriorityHigh, transport_),
        info_client_(ids.ground_station, transport_) {
    bus::BusOptions o;
    o.receive_own = true;
    o.fd = fd;
    o.spin_us = spin_us;
    bus_ = bus::open_bus(uri, o);
    for (uint8_t i = 0; i < 4; ++i)
      esc_pubs_.emplace_back(static_cast<uint8_t>(ids.esc_base + i), dc::EscStatus::kDefaultDtid,
                             dc::kPriorityMedium, transport_);
  }

  bus::Transport& bus() { return *bus_; }
  const Ids& ids() const { return ids_; }

  // ---- sending ---------------------------------------------------------------------------------
  template <class T>
  void send_msg(dc::Publisher<T>& pub, const T& m) {
    std::array<CanFrame, dc::Publisher<T>::kMaxFrames> frames;
    const dc::EncodeResult r = pub.publish(m, frames);
    if (!r.ok()) throw std::runtime_error("encode failed");
    for (std::size_t i = 0; i < r.frames; ++i) send_frame(frames[i]);
    last_sent_ = frames[r.frames - 1];
  }
  void send_frame(const CanFrame& f) {
    if (bus_->send(f) != bus::Status::kOk) throw std::runtime_error("send failed");
  }
  void send_mocap(const dc::MocapPose& m) { send_msg(mocap_pub_, m); }
  void send_esc_status(const dc::EscStatus& m, uint8_t node_offset) {
    send_msg(esc_pubs_.at(node_offset), m);
  }
  void send_node_status(uint8_t node, uint8_t health = dc::NodeStatus::kHealthOk) {
    dc::NodeStatus s;
    s.health = health;
    s.uptime_sec = 1;
    send_msg(status_pub(node), s);
  }
  void send_command(const dc::InteractionCommand& c, uint8_t source) { send_msg(command_pub(source), c); }
  /// Sends an IMU sample and collects the controller's reply up to its RawCommand.
  Reply cycle(const dc::ImuSample& s) {
    send_msg(imu_pub_, s);
    return collect(last_sent_);
  }
  /// Sends an IMU sample from another node (not the IMU) with the same content.
  void send_imu_from(uint8_t node, const dc::ImuSample& s) {
    auto it = foreign_imu_.find(node);
    if (it == foreign_imu_.end())
      it = foreign_imu_
               .emplace(node, dc::Publisher<dc::ImuSample>(node, dc::ImuSample::kDefaultDtid,
                                                           dc::kPriorityHigh, transport_))
               .first;
    send_msg(it->second, s);
  }
  void request_node_info(uint8_t server) {
    std::array<CanFrame, 1> f;
    if (!info_client_.request(server, f).ok()) throw std::runtime_error("encode failed");
    send_frame(f[0]);
  }

  // ---- the default schedule around one IMU sample at sensor time t_us (2 ms grid) ----------------
  /// Sends what falls due at t (mocap every 10 ms, ESC Status every 50 ms, NodeStatus of every
  /// required node every 1 s), then the IMU sample last, and returns the controller's reply.
  Reply step(int64_t t_us, const HoverData& h = {}) {
    if (t_us % 10'000 == 0) {
      dc::MocapPose m;
      m.timestamp_us = t_us;
      m.p_WB_W = h.p_WB_W;
      m.p_WB_W[0] += (t_us / 10000) % 2 == 0 ? 1e-6f : -1e-6f;  // a real pose's noise: never stuck
      send_mocap(m);
    }
    if (t_us % 50'000 == 0)
      for (uint8_t i = 0; i < 4; ++i) send_esc_status(esc_status(i), i);
    if (t_us % 1'000'000 == 0) send_required_node_status();
    return cycle(hover_imu(t_us, h));
  }
  void send_required_node_status() {
    for (uint8_t n : {ids_.ground_station, ids_.imu, ids_.mocap}) send_node_status(n);
    for (uint8_t i = 0; i < 4; ++i) send_node_status(static_cast<uint8_t>(ids_.esc_base + i));
  }
  static dc::ImuSample hover_imu(int64_t t_us, const HoverData& h = {}) {
    dc::ImuSample s;
    s.timestamp_us = t_us;
    s.angular_velocity_B = {(t_us / 2000) % 2 == 0 ? 1e-5f : -1e-5f, 0.0f,
                            0.0f};  // a real IMU's noise: never stuck
    s.specific_force_B = {0.0f, 0.0f, -h.g};
    return s;
  }
  static dc::EscStatus esc_status(uint8_t i) {
    dc::EscStatus e;
    e.esc_index = i;
    e.voltage = 12.0f;
    e.current = 3.0f;
    e.temperature = 310.0f;
    e.rpm = 6000;
    return e;
  }

  // ---- receiving -------------------------------------------------------------------------------
  /// Waits (at most timeout_us) for the next transfer from the controller, ignoring own frames.
  std::optional<Seen> next_from_controller(int64_t timeout_us) {
    const int64_t end = monotonic_us() + timeout_us;
    CanFrame f;
    for (;;) {
      const int64_t left = end - monotonic_us();
      if (left < 0) return std::nullopt;
      const bus::Status s = bus_->receive(f, left);
      if (s == bus::Status::kTimeout) return std::nullopt;
      if (s != bus::Status::kOk) continue;
      if (auto seen = take(f)) return seen;
    }
  }
  /// Every controller transfer decoded so far that was not returned by another call.
  std::vector<Seen> drain(int64_t timeout_us = 0) {
    std::vector<Seen> v;
    while (auto s = next_from_controller(timeout_us)) v.push_back(*s);
    return v;
  }
  const dc::Receiver& monitor() const { return monitor_; }

 private:
  dc::Publisher<dc::NodeStatus>& status_pub(uint8_t node) {
    auto it = status_pubs_.find(node);
    if (it == status_pubs_.end())
      it = status_pubs_
               .emplace(node, dc::Publisher<dc::NodeStatus>(node, dc::NodeStatus::kDefaultDtid,
                                                            dc::kPriorityLow, transport_))
               .first;
    return it->second;
  }
  dc::Publisher<dc::InteractionCommand>& command_pub(uint8_t node) {
    auto it = command_pubs_.find(node);
    if (it == command_pubs_.end())
      it =
          command_pubs_
              .emplace(node, dc::Publisher<dc::InteractionCommand>(node, dc::InteractionCommand::kDefaultDtid,
                                                                   dc::kPriorityMedium, transport_))
              .first;
    return it->second;
  }
  // A controller frame into the monitor; a decoded transfer when one completes.
  std::optional<Seen> take(const CanFrame& f) {
    if (!f.extended()) return std::nullopt;
    const dc::CanId id = dc::parse_can_id(f.id);
    if (id.source_node_id != ids_.controller) return std::nullopt;
    const dc::Receiver::Event& ev = monitor_.on_frame(f, f.timestamp_us);
    if (ev.rx != dc::RxStatus::kComplete) {
      if (dc::is_rejection(ev.rx))
        throw std::runtime_error(std::string("controller frame rejected: ") + dc::to_string(ev.rx));
      return std::nullopt;
    }
    if (ev.decode != dc::DecodeStatus::kOk) throw std::runtime_error("controller transfer does not decode");
    return Seen{ev.message, ev.transfer.can_id, ev.transfer.transfer_id, monotonic_us(),
                ev.transfer.timestamp_us};
  }
  Reply collect(const CanFrame& last_of_sample) {
    Reply r;
    bool after = false;
    const int64_t end = monotonic_us() + kReplyTimeoutUs;
    CanFrame f;
    while (!r.complete) {
      const int64_t left = end - monotonic_us();
      if (left < 0) return r;
      const bus::Status s = bus_->receive(f, left);
      if (s != bus::Status::kOk) continue;
      if (!after && f == last_of_sample && dc::parse_can_id(f.id).source_node_id == ids_.imu) {
        after = true;
        continue;
      }
      auto seen = take(f);
      if (!seen) continue;
      if (!after) {
        r.stray.push_back(*seen);
      } else {
        r.reply.push_back(*seen);
        if (std::holds_alternative<dc::RawCommand>(seen->msg)) r.complete = true;
      }
    }
    return r;
  }

  Ids ids_;
  dc::Transport transport_;
  std::unique_ptr<bus::Transport> bus_;
  dc::Receiver monitor_;
  dc::Publisher<dc::ImuSample> imu_pub_;
  dc::Publisher<dc::MocapPose> mocap_pub_;
  std::vector<dc::Publisher<dc::EscStatus>> esc_pubs_;
  std::map<uint8_t, dc::Publisher<dc::NodeStatus>> status_pubs_;
  std::map<uint8_t, dc::Publisher<dc::InteractionCommand>> command_pubs_;
  std::map<uint8_t, dc::Publisher<dc::ImuSample>> foreign_imu_;
  dc::GetNodeInfoClient info_client_;
  CanFrame last_sent_{};
};

/// A private simbus, a VehicleStub on it, and hil-controller started on it (in that order, so the
/// stub sees the start-up NodeStatus).
struct Rig {
  std::string scope;
  std::unique_ptr<bus::SimbusOwner> owner;
  std::unique_ptr<VehicleStub> stub;
  std::unique_ptr<ControllerProcess> proc;
  std::string out_path;
  std::string report_path;

  explicit Rig(const std::string& tag, std::vector<std::string> extra_args = {}, bool fd = false,
               int spin_us = 0, const std::vector<int>& cpus = {},
               const std::string& params = HIL_SOURCE_DIR "/controller/params/pelican.yaml") {
    scope = unique_scope(tag);
    ::setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
    owner = std::make_unique<bus::SimbusOwner>("vehicle");
    stub = std::make_unique<VehicleStub>(owner->uri(), Ids{}, fd, spin_us);
    const std::string dir = std::filesystem::temp_directory_path().string();
    out_path = dir + "/" + scope + ".out";
    report_path = dir + "/" + scope + ".json";
    std::vector<std::string> args{"--bus", owner->uri(), "--node-id", "10",        "--params",
                                  params,  "--report",   report_path, "--spin-us", std::to_string(spin_us)};
    if (fd) args.push_back("--fd");
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    proc = std::make_unique<ControllerProcess>(args, out_path, cpus);
  }
  ~Rig() {
    proc.reset();
    ::unlink(out_path.c_str());
    ::unlink(report_path.c_str());
  }
  std::string output() const { return read_file(out_path); }
  std::string report() const { return read_file(report_path); }
};

}  // namespace hil::controller_test
