#include "hil/plant_app/report.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hil/bus/cpu_affinity.hpp"
#include "hil/bus/simbus.hpp"
#include "hil/json/json.hpp"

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

using json::Json;

double sec(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

Json latency_object(const LatencyStats& l) {
  Json j = Json::object();
  j["count"] = l.count();
  j["median"] = l.percentile(0.5);
  j["p99"] = l.percentile(0.99);
  j["max"] = l.max();
  j["mean"] = l.mean();
  return j;
}

Json port_object(const BusPort& p, const std::vector<uint8_t>& nodes,
                 const std::optional<bus::CanLinkInfo>& link_start,
                 const std::optional<bus::CanLinkInfo>& link_end) {
  Json j = Json::object();
  j["uri"] = p.transport().uri();
  j["link"] = link_start ? bus::can_link_json(*link_start, link_end ? &*link_end : nullptr) : Json();
  j["nodes"] = nodes;
  const BusPort::Counters& c = p.counters;
  Json& txt = j["tx_transfers"] = Json::object();
  for (std::size_t i = 0; i < kTxKindCount; ++i) txt[to_string(static_cast<TxKind>(i))] = c.tx_transfers[i];
  Json& txf = j["tx_frames"] = Json::object();
  for (std::size_t i = 0; i < kTxKindCount; ++i) txf[to_string(static_cast<TxKind>(i))] = c.tx_frames[i];
  Json& txx = j["tx_failed_transfers"] = Json::object();
  for (std::size_t i = 0; i < kTxKindCount; ++i)
    txx[to_string(static_cast<TxKind>(i))] = c.tx_failed_transfers[i];
  Json& rxf = j["rx_frames"] = Json::object();
  for (std::size_t i = 0; i < kRxKindCount; ++i) rxf[to_string(static_cast<RxKind>(i))] = c.rx_frames[i];
  Json& rxt = j["rx_transfers"] = Json::object();
  for (std::size_t i = 0; i < kRxKindCount; ++i) rxt[to_string(static_cast<RxKind>(i))] = c.rx_transfers[i];
  j["rx_error_frames"] = c.rx_error_frames;
  Json& tr = j["transport"] = Json::object();
  const bus::TransportStats& ts = p.transport().stats();
  for (std::size_t i = 0; i < bus::kCounterCount; ++i)
    tr[bus::to_string(static_cast<bus::Counter>(i))] = ts.value[i];
  const dronecan::RxCounters& rc = p.receiver().rx_counters();
  Json& rx = j["dronecan_rx"] = Json::object();
  for (std::size_t i = 0; i < dronecan::kRxStatusCount; ++i) rx[kRxStatusKeys[i]] = rc.by_status[i];
  rx["abandoned"] = rc.abandoned;
  rx["evicted"] = rc.evicted;
  Json& dec = j["dronecan_decode"] = Json::object();
  const auto& dcnt = p.receiver().decode_counters();
  for (std::size_t i = 0; i < dronecan::kDecodeStatusCount; ++i) dec[kDecodeKeys[i]] = dcnt[i];
  return j;
}

Json timing_object(const PlantLoop& loop) {
  const LoopStats& st = loop.stats();
  Json j = Json::object();
  const double wall = sec(st.wall_ns);
  j["wall_s"] = wall;
  j["start_wait_s"] = sec(st.start_wait_ns);
  j["telemetry_finish_s"] = sec(st.telemetry_finish_ns);  // after the loop: truth.csv's text
  const double run_wall = sec(st.wall_ns - st.start_wait_ns - st.telemetry_finish_ns);
  j["real_time_factor"] = run_wall > 0 ? static_cast<double>(loop.plant().time_us()) * 1e-6 / run_wall : 0.0;
  j["physics_s"] = sec(st.physics_ns);
  j["nodes_s"] = sec(st.nodes_ns);
  j["telemetry_s"] = sec(st.telemetry_ns);
  j["wait_s"] = sec(st.wait_ns);
  j["lockstep_waits"] = st.lockstep_waits;
  return j;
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

namespace {

// The run's settings and the loop's exchange with the controller (the report's first keys).
void run_fields(Json& j, const Options& o, const RunConfig& c, const PlantLoop& loop, const RunResult& r,
                int exit_code) {
  const LoopStats& st = loop.stats();
  const plant::Plant& p = loop.plant();
  j["program"] = "hil-plant";
  j["exit_code"] = exit_code;
  j["exit_reason"] = to_string(r.reason);
  j["message"] = r.message;
  j["signal"] = r.signal;
  j["mode"] = c.realtime ? "realtime" : "lockstep";
  j["world"] = o.world_path;
  j["seed"] = c.world.seed;
  j["dt_us"] = c.world.dt_us;
  j["duration_us"] = c.duration_us;
  j["sim_time_us"] = p.time_us();
  j["sim_time_s"] = static_cast<double>(p.time_us()) * 1e-6;
  j["physics_steps"] = st.physics_steps;
  j["controller_node"] = static_cast<int>(c.controller_node);
  j["fd"] = c.fd;
  j["spin_us"] = c.spin_us;
  j["spin_policy"] = c.spin_adaptive ? "adaptive" : "fixed";
  j["cpus"] = bus::cpu_list_text(bus::allowed_cpus());
  j["command_latency_us"] = c.latency_us;
  j["command_latency_steps"] = c.latency_steps;
  j["command_latency_source"] = c.latency_from_bus_model ? "bus_model" : "flag";
  j["imu_samples_sent"] = st.imu_samples_sent;
  Json& raw = j["raw_commands"] = Json::object();
  raw["received"] = st.raw_commands_received;
  raw["applied"] = st.raw_commands_applied;
  raw["rejected"] = st.raw_commands_rejected;
  raw["unsolicited"] = st.raw_commands_unsolicited;
  raw["other_node"] = st.raw_commands_other_node;
  j["samples_unanswered"] = st.samples_unanswered;
  j["replies_lost_to_faults"] = st.replies_lost_to_faults;
  j["reply_timeout_us"] = c.reply_timeout_us;
  j["imu_resends"] = st.imu_resends;
  j["samples_after_controller_gone"] = st.samples_after_controller_gone;
  j["command_latency_from_stamps"] = c.latency_from_stamps;
}

// The plant's counters, the ground station's, the telemetry's and the buses'.
void counter_fields(Json& j, const Options& o, const RunConfig& c, const PlantLoop& loop,
                    const LinkSnapshots& links) {
  const LoopStats& st = loop.stats();
  const plant::PlantCounters& pc = loop.plant().counters();
  j["esc_timeouts"] = pc.esc_timeouts;
  Json& pl = j["plant"] = Json::object();
  pl["steps"] = pc.steps;
  pl["steps_refused_nonfinite"] = pc.steps_refused_nonfinite;
  pl["esc_commands_accepted"] = pc.esc_commands_accepted;
  pl["esc_rejected_bad_index"] = pc.esc_rejected_bad_index;
  pl["esc_rejected_out_of_range"] = pc.esc_rejected_out_of_range;
  pl["esc_rejected_queue_full"] = pc.esc_rejected_queue_full;
  pl["esc_rejected_out_of_order"] = pc.esc_rejected_out_of_order;
  pl["battery_brownouts"] = pc.battery_brownouts;
  Json& gs = j["ground_station"] = Json::object();
  gs["new_commands"] = loop.nodes().ground_station().new_commands_sent();
  gs["repeats"] = loop.nodes().ground_station().repeats_sent();
  j["get_node_info_answered"] = loop.nodes().get_node_info_answered();
  j["controller_status_seen"] = st.controller_status_seen;
  Json& tel = j["telemetry"] = Json::object();
  tel["path"] = o.telemetry_path ? Json(*o.telemetry_path) : Json();
  tel["every_us"] = c.telemetry_every_us;
  tel["rows"] = st.telemetry_rows;
  tel["bytes"] = loop.telemetry() != nullptr ? loop.telemetry()->bytes_written() : 0;
  tel["write_errors"] = loop.telemetry() != nullptr ? loop.telemetry()->write_errors() : 0;
  Json& buses = j["buses"] = Json::object();
  buses["vehicle"] =
      port_object(loop.vehicle_port(), loop.nodes().vehicle_nodes(), links.vehicle_start, links.vehicle_end);
  const BusPort* inst = loop.instrument_port();
  if (inst == nullptr)
    buses["instrument"] = nullptr;
  else if (inst == &loop.vehicle_port())
    buses["instrument"] = "shared with vehicle";
  else
    buses["instrument"] =
        port_object(*inst, loop.nodes().instrument_nodes(), links.instrument_start, links.instrument_end);
}

}  // namespace

std::string report_json(const Options& o, const RunConfig& c, const PlantLoop& loop, const RunResult& r,
                        int exit_code, const LinkSnapshots& links) {
  const LoopStats& st = loop.stats();
  Json j = Json::object();
  run_fields(j, o, c, loop, r, exit_code);
  counter_fields(j, o, c, loop, links);
  j["stamp_latency_us"] = c.latency_from_stamps ? latency_object(st.stamp_latency_us) : Json();
  j["medium_frames_delayed"] = bus::simbus_frames_delayed(loop.vehicle_port().transport());
  const FaultInjector* f = loop.faults();
  j["faults"] = f != nullptr ? f->report_json() : Json();
  if (r.stall.stalled) {
    Json& s = j["stall"] = Json::object();
    s["at_start"] = r.stall.at_start;
    s["t_us"] = r.stall.t_us;
    s["sample_t_us"] = r.stall.sample_t_us;
    s["waited_us"] = r.stall.waited_us;
    s["timeout_us"] = r.stall.at_start ? c.start_timeout_us : c.stall_timeout_us;
  } else {
    j["stall"] = nullptr;
  }
  j["timing"] = timing_object(loop);
  if (c.realtime) {
    Json& rt = j["realtime"] = Json::object();
    rt["command_latency_us"] = latency_object(st.command_latency_us);
    rt["deadline_misses"] = st.deadline_misses;
    rt["miss_lateness_us"] = latency_object(st.miss_lateness_us);
    rt["wakeup_late_us"] = latency_object(st.wakeup_late_us);
  } else {
    j["realtime"] = nullptr;
  }
  // Whole doubles as integers ("%g"); the buses' links have figures of fixed decimals.
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "buses") json::integral_numbers(it.value());
  return json::text(j);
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
