#include "hil/plant_app/report.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <type_traits>

#include "hil/bus/cpu_affinity.hpp"
#include "hil/bus/simbus.hpp"

namespace hil::plant_app {
namespace {

// snake_case keys of the DroneCAN receive and decode statuses, by enum value.
constexpr const char* kRxStatusKeys[] = {"accepted",
                                         "complete",
                                         "incompatible_frame",
                                         "fd_not_enabled",
                                         "transport_mismatch",
                                         "not_for_this_node",
                                         "unknown_type",
                                         "anonymous_multi_frame",
                                         "missed_start",
                                         "wrong_toggle",
                                         "unexpected_transfer_id",
                                         "duplicate",
                                         "short_first_frame",
                                         "crc_mismatch",
                                         "too_long",
                                         "table_full"};
static_assert(std::size(kRxStatusKeys) == dronecan::kRxStatusCount);
constexpr const char* kDecodeKeys[] = {
    "ok", "truncated", "trailing_bytes", "array_too_long", "invalid_value", "unknown_type"};
static_assert(std::size(kDecodeKeys) == dronecan::kDecodeStatusCount);

// A small JSON writer: commas and indentation are handled here; objects nest with open()/close().
class Json {
 public:
  std::string s;

  void open(const char* k = nullptr) {
    if (k != nullptr) key(k);
    s += '{';
    first_ = true;
    ++depth_;
  }
  void close() {
    --depth_;
    s += '\n';
    s.append(static_cast<std::size_t>(2 * depth_), ' ');
    s += '}';
    first_ = false;
  }
  void key(const char* k) {
    if (!first_) s += ',';
    first_ = false;
    s += '\n';
    s.append(static_cast<std::size_t>(2 * depth_), ' ');
    str(k);
    s += ": ";
  }
  void str(std::string_view v) {
    s += '"';
    for (char c : v) {
      if (c == '"' || c == '\\') {
        s += '\\';
        s += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
        s += buf;
      } else {
        s += c;
      }
    }
    s += '"';
  }
  void num(double v) {
    if (!std::isfinite(v)) {
      s += "null";
      return;
    }
    char buf[32];
    s.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  }
  template <class T>
  void kv(const char* k, const T& v) {
    key(k);
    if constexpr (std::is_same_v<T, bool>)
      s += v ? "true" : "false";
    else if constexpr (std::is_convertible_v<T, std::string_view>)
      str(v);
    else if constexpr (std::is_floating_point_v<T>)
      num(static_cast<double>(v));
    else
      s += std::to_string(v);
  }
  void kv_null(const char* k) {
    key(k);
    s += "null";
  }
  template <class It>
  void kv_array(const char* k, It begin, It end) {
    key(k);
    s += '[';
    for (It it = begin; it != end; ++it) {
      if (it != begin) s += ", ";
      s += std::to_string(*it);
    }
    s += ']';
  }

 private:
  bool first_ = true;
  int depth_ = 0;
};

double sec(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

void latency_object(Json& j, const char* k, const LatencyStats& l) {
  j.open(k);
  j.kv("count", l.count());
  j.kv("median", l.percentile(0.5));
  j.kv("p99", l.percentile(0.99));
  j.kv("max", l.max());
  j.kv("mean", l.mean());
  j.close();
}

void port_object(Json& j, const char* k, const BusPort& p, const std::vector<uint8_t>& nodes,
                 const std::optional<bus::CanLinkInfo>& link_start,
                 const std::optional<bus::CanLinkInfo>& link_end) {
  j.open(k);
  j.kv("uri", p.transport().uri());
  if (link_start) {
    j.key("link");
    j.s += bus::can_link_json(*link_start, link_end ? &*link_end : nullptr, 4);
  } else {
    j.kv_null("link");
  }
  j.kv_array("nodes", nodes.begin(), nodes.end());
  const BusPort::Counters& c = p.counters;
  j.open("tx_transfers");
  for (std::size_t i = 0; i < kTxKindCount; ++i) j.kv(to_string(static_cast<TxKind>(i)), c.tx_transfers[i]);
  j.close();
  j.open("tx_frames");
  for (std::size_t i = 0; i < kTxKindCount; ++i) j.kv(to_string(static_cast<TxKind>(i)), c.tx_frames[i]);
  j.close();
  j.open("tx_failed_transfers");
  for (std::size_t i = 0; i < kTxKindCount; ++i)
    j.kv(to_string(static_cast<TxKind>(i)), c.tx_failed_transfers[i]);
  j.close();
  j.open("rx_frames");
  for (std::size_t i = 0; i < kRxKindCount; ++i) j.kv(to_string(static_cast<RxKind>(i)), c.rx_frames[i]);
  j.close();
  j.open("rx_transfers");
  for (std::size_t i = 0; i < kRxKindCount; ++i) j.kv(to_string(static_cast<RxKind>(i)), c.rx_transfers[i]);
  j.close();
  j.kv("rx_error_frames", c.rx_error_frames);
  j.open("transport");
  const bus::TransportStats& ts = p.transport().stats();
  for (std::size_t i = 0; i < bus::kCounterCount; ++i)
    j.kv(bus::to_string(static_cast<bus::Counter>(i)), ts.value[i]);
  j.close();
  const dronecan::RxCounters& rc = p.receiver().rx_counters();
  j.open("dronecan_rx");
  for (std::size_t i = 0; i < dronecan::kRxStatusCount; ++i) j.kv(kRxStatusKeys[i], rc.by_status[i]);
  j.kv("abandoned", rc.abandoned);
  j.kv("evicted", rc.evicted);
  j.close();
  j.open("dronecan_decode");
  const auto& dcnt = p.receiver().decode_counters();
  for (std::size_t i = 0; i < dronecan::kDecodeStatusCount; ++i) j.kv(kDecodeKeys[i], dcnt[i]);
  j.close();
  j.close();
}

}  // namespace

int exit_code_of(const RunResult& r) noexcept {
  switch (r.reason) {
    case ExitReason::kCompleted: return kExitOk;
    case ExitReason::kStalled: return kExitStalled;
    case ExitReason::kSignal: return kExitSignalBase + r.signal;
    case ExitReason::kNonFinite: return kExitNonFinite;
    case ExitReason::kBusError:
    case ExitReason::kTelemetryError: return kExitRuntimeError;
  }
  return kExitRuntimeError;
}

std::string report_json(const Options& o, const RunConfig& c, const PlantLoop& loop, const RunResult& r,
                        int exit_code, const LinkSnapshots& links) {
  const LoopStats& st = loop.stats();
  const plant::Plant& p = loop.plant();
  const plant::PlantCounters& pc = p.counters();
  Json j;
  j.open();
  j.kv("program", "hil-plant");
  j.kv("exit_code", exit_code);
  j.kv("exit_reason", to_string(r.reason));
  j.kv("message", r.message);
  j.kv("signal", r.signal);
  j.kv("mode", c.realtime ? "realtime" : "lockstep");
  j.kv("world", o.world_path);
  j.kv("seed", c.world.seed);
  j.kv("dt_us", c.world.dt_us);
  j.kv("duration_us", c.duration_us);
  j.kv("sim_time_us", p.time_us());
  j.kv("sim_time_s", static_cast<double>(p.time_us()) * 1e-6);
  j.kv("physics_steps", st.physics_steps);
  j.kv("controller_node", static_cast<int>(c.controller_node));
  j.kv("fd", c.fd);
  j.kv("spin_us", c.spin_us);
  j.kv("spin_policy", c.spin_adaptive ? "adaptive" : "fixed");
  j.kv("cpus", bus::cpu_list_text(bus::allowed_cpus()));
  j.kv("command_latency_us", c.latency_us);
  j.kv("command_latency_steps", c.latency_steps);
  j.kv("command_latency_source", c.latency_from_bus_model ? "bus_model" : "flag");
  j.kv("imu_samples_sent", st.imu_samples_sent);
  j.open("raw_commands");
  j.kv("received", st.raw_commands_received);
  j.kv("applied", st.raw_commands_applied);
  j.kv("rejected", st.raw_commands_rejected);
  j.kv("unsolicited", st.raw_commands_unsolicited);
  j.kv("other_node", st.raw_commands_other_node);
  j.close();
  j.kv("samples_unanswered", st.samples_unanswered);
  j.kv("replies_lost_to_faults", st.replies_lost_to_faults);
  j.kv("reply_timeout_us", c.reply_timeout_us);
  j.kv("imu_resends", st.imu_resends);
  j.kv("samples_after_controller_gone", st.samples_after_controller_gone);
  j.kv("command_latency_from_stamps", c.latency_from_stamps);
  j.kv_array("esc_timeouts", pc.esc_timeouts.begin(), pc.esc_timeouts.end());
  j.open("plant");
  j.kv("steps", pc.steps);
  j.kv("steps_refused_nonfinite", pc.steps_refused_nonfinite);
  j.kv("esc_commands_accepted", pc.esc_commands_accepted);
  j.kv("esc_rejected_bad_index", pc.esc_rejected_bad_index);
  j.kv("esc_rejected_out_of_range", pc.esc_rejected_out_of_range);
  j.kv("esc_rejected_queue_full", pc.esc_rejected_queue_full);
  j.kv("esc_rejected_out_of_order", pc.esc_rejected_out_of_order);
  j.kv("battery_brownouts", pc.battery_brownouts);
  j.close();
  j.open("ground_station");
  j.kv("new_commands", loop.nodes().ground_station().new_commands_sent());
  j.kv("repeats", loop.nodes().ground_station().repeats_sent());
  j.close();
  j.kv("get_node_info_answered", loop.nodes().get_node_info_answered());
  j.kv("controller_status_seen", st.controller_status_seen);
  j.open("telemetry");
  if (o.telemetry_path)
    j.kv("path", *o.telemetry_path);
  else
    j.kv_null("path");
  j.kv("every_us", c.telemetry_every_us);
  j.kv("rows", st.telemetry_rows);
  j.kv("bytes", loop.telemetry() != nullptr ? loop.telemetry()->bytes_written() : 0);
  j.kv("write_errors", loop.telemetry() != nullptr ? loop.telemetry()->write_errors() : 0);
  j.close();
  j.open("buses");
  port_object(j, "vehicle", loop.vehicle_port(), loop.nodes().vehicle_nodes(), links.vehicle_start,
              links.vehicle_end);
  const BusPort* inst = loop.instrument_port();
  if (inst == nullptr)
    j.kv_null("instrument");
  else if (inst == &loop.vehicle_port())
    j.kv("instrument", "shared with vehicle");
  else
    port_object(j, "instrument", *inst, loop.nodes().instrument_nodes(), links.instrument_start,
                links.instrument_end);
  j.close();
  if (c.latency_from_stamps)
    latency_object(j, "stamp_latency_us", st.stamp_latency_us);
  else
    j.kv_null("stamp_latency_us");
  j.kv("medium_frames_delayed", bus::simbus_frames_delayed(loop.vehicle_port().transport()));
  if (const FaultInjector* f = loop.faults()) {
    j.key("faults");
    j.s += f->report_json(2);
  } else {
    j.kv_null("faults");
  }
  if (r.stall.stalled) {
    j.open("stall");
    j.kv("at_start", r.stall.at_start);
    j.kv("t_us", r.stall.t_us);
    j.kv("sample_t_us", r.stall.sample_t_us);
    j.kv("waited_us", r.stall.waited_us);
    j.kv("timeout_us", r.stall.at_start ? c.start_timeout_us : c.stall_timeout_us);
    j.close();
  } else {
    j.kv_null("stall");
  }
  j.open("timing");
  const double wall = sec(st.wall_ns);
  j.kv("wall_s", wall);
  j.kv("start_wait_s", sec(st.start_wait_ns));
  j.kv("telemetry_finish_s", sec(st.telemetry_finish_ns));  // after the loop: truth.csv's text
  const double run_wall = sec(st.wall_ns - st.start_wait_ns - st.telemetry_finish_ns);
  j.kv("real_time_factor", run_wall > 0 ? static_cast<double>(p.time_us()) * 1e-6 / run_wall : 0.0);
  j.kv("physics_s", sec(st.physics_ns));
  j.kv("nodes_s", sec(st.nodes_ns));
  j.kv("telemetry_s", sec(st.telemetry_ns));
  j.kv("wait_s", sec(st.wait_ns));
  j.kv("lockstep_waits", st.lockstep_waits);
  j.close();
  if (c.realtime) {
    j.open("realtime");
    latency_object(j, "command_latency_us", st.command_latency_us);
    j.kv("deadline_misses", st.deadline_misses);
    latency_object(j, "miss_lateness_us", st.miss_lateness_us);
    latency_object(j, "wakeup_late_us", st.wakeup_late_us);
    j.close();
  } else {
    j.kv_null("realtime");
  }
  j.close();
  j.s += '\n';
  return j.s;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  const char* p = text.data();
  std::size_t n = text.size();
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": cannot write: " + std::strerror(e));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  int err = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot write: " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot write: " + std::strerror(e));
  }
}

}  // namespace hil::plant_app
