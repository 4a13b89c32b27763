#include "hil/controller_node/report.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "hil/bus/cpu_affinity.hpp"
#include "hil/json/json.hpp"

namespace hil::controller_node {

namespace dc = hil::dronecan;

namespace {

using json::Json;
using json::rounded;

Json active_reasons_json(uint32_t mask) {
  Json r = Json::array();
  for (int i = 1; i < control::kFailsafeReasonCount; ++i)
    if ((mask & (1U << i)) != 0) r.push_back(control::reason_name(static_cast<control::FailsafeReason>(i)));
  return r;
}

// Seconds and microseconds to 9 significant digits (a figure of this run, not a measurement to
// keep to the last bit).
Json real(double v) {
  return json::number(rounded(v, "%.9g"));  // a whole number as an integer, as "%.9g" writes it
}

Json final_state_json(const control::InteractionStateOut& st) {
  Json j = Json::object();
  j["t_us"] = static_cast<uint64_t>(st.t_us < 0 ? 0 : st.t_us);
  j["mode"] = control::mode_name(st.mode);
  j["armed"] = st.armed;
  j["failsafe_reason"] = control::reason_name(st.failsafe_reason);
  j["failsafe_action"] = control::action_name(st.failsafe_action);
  j["active_reasons"] = active_reasons_json(st.active_reasons);
  return j;
}

Json timing_json(const CycleTiming& t) {
  Json cyc = Json::object();
  cyc["sampled"] = t.cycles();
  cyc["mean"] = real(t.cycle_mean_us());
  cyc["median"] = real(t.cycle_percentile_us(0.5));
  cyc["p99"] = real(t.cycle_percentile_us(0.99));
  cyc["max"] = real(t.cycle_max_us());
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  Json j = Json::object();
  j["frames"] = t.frames();
  j["sampled_frames"] = t.sampled_frames();
  j["sample_every"] = CycleTiming::kSampleEvery;
  j["busy_s"] = real(t.busy_s());
  j["cycle_us"] = std::move(cyc);
  j["cpu_user_s"] = real(static_cast<double>(ru.ru_utime.tv_sec) + ru.ru_utime.tv_usec * 1e-6);
  j["cpu_sys_s"] = real(static_cast<double>(ru.ru_stime.tv_sec) + ru.ru_stime.tv_usec * 1e-6);
  return j;
}

// The counters of the node, the library, the DroneCAN receiver and the transport, by name.
void counter_objects(Json& top, const ControllerNode& node, const bus::TransportStats& transport) {
  const control::VehicleController& ctl = node.controller();
  Json& nodec = top["node"] = Json::object();
  for (std::size_t i = 0; i < kNodeCounterCount; ++i)
    nodec[counter_name(static_cast<NodeCounter>(i))] = node.counters()[i];
  Json& lib = top["controller"] = Json::object();
  for (std::size_t i = 0; i < ctl.counters().size(); ++i)
    lib[control::counter_name(static_cast<control::Counter>(i))] = ctl.counters()[i];
  Json& rx = top["dronecan_rx"] = Json::object();
  const dc::RxCounters& rc = node.receiver().rx_counters();
  for (std::size_t i = 0; i < dc::kRxStatusCount; ++i)
    rx[key_of(static_cast<dc::RxStatus>(i))] = rc.by_status[i];
  rx["abandoned"] = rc.abandoned;
  rx["evicted"] = rc.evicted;
  Json& dec = top["dronecan_decode"] = Json::object();
  for (std::size_t i = 0; i < dc::kDecodeStatusCount; ++i)
    dec[key_of(static_cast<dc::DecodeStatus>(i))] = node.receiver().decode_counters()[i];
  Json& tr = top["transport"] = Json::object();
  for (std::size_t i = 0; i < bus::kCounterCount; ++i)
    tr[bus::to_string(static_cast<bus::Counter>(i))] = transport.value[i];
}

}  // namespace

std::string report_json(const ControllerNode& node, const bus::TransportStats& transport,
                        const RunInfo& info) {
  Json top = Json::object();
  top["program"] = "hil-controller";
  top["version"] = info.version;
  top["bus"] = info.bus_uri;
  top["node_id"] = node.options().node_id;
  top["params"] = info.params_file;
  top["fd"] = info.fd;
  top["spin_us"] = info.spin_us;
  top["spin_policy"] = info.spin_adaptive ? "adaptive" : "fixed";
  top["cpus"] = bus::cpu_list_text(bus::allowed_cpus());
  top["exit_reason"] = info.exit_reason;
  top["wall_time_s"] = rounded(info.wall_time_s, "%.6f");
  top["cycles"] = node.count(NodeCounter::kImuCycles);
  top["raw_commands_sent"] = node.count(NodeCounter::kRawCommandsSent);
  top["rejections_total"] = node.total_rejections();
  top["final_state"] = final_state_json(node.controller().last_output().state);
  counter_objects(top, node, transport);
  if (info.timing != nullptr) top["timing"] = timing_json(*info.timing);
  top["link"] = info.link_start
                    ? bus::can_link_json(*info.link_start, info.link_end ? &*info.link_end : nullptr)
                    : Json();
  if (info.link_monitor != nullptr) {
    const bus::CanLinkMonitor::Stats& m = info.link_monitor->stats();
    Json& ev = top["link_events"] = Json::object();
    ev["polls"] = m.polls;
    ev["bus_off_entries"] = m.bus_off_entries;
    ev["recoveries"] = m.recoveries;
    ev["passive_entries"] = m.passive_entries;
    ev["bus_off_s"] = real(static_cast<double>(m.bus_off_us) * 1e-6);
    ev["read_failures"] = m.read_failures;
  } else {
    top["link_events"] = nullptr;
  }
  return json::text(top);
}

std::string report_summary(const ControllerNode& node, const bus::TransportStats& transport,
                           const RunInfo& info) {
  const control::VehicleController& ctl = node.controller();
  const control::InteractionStateOut& st = ctl.last_output().state;
  std::string s = "exit (" + info.exit_reason + "): " + std::to_string(node.count(NodeCounter::kImuCycles)) +
                  " control cycles, " + std::to_string(node.count(NodeCounter::kRawCommandsSent)) +
                  " RawCommands, mode " + std::string(control::mode_name(st.mode)) +
                  (st.armed ? " armed" : " disarmed") + ", failsafe " +
                  std::string(control::reason_name(st.failsafe_reason)) + "; " +
                  std::to_string(node.total_rejections()) + " rejections";
  std::string list;
  auto add = [&](std::string_view group, std::string_view name, uint64_t v) {
    if (v == 0) return;
    list += list.empty() ? "" : ", ";
    list += std::string(group) + "." + std::string(name) + "=" + std::to_string(v);
  };
  const dc::RxCounters& rc = node.receiver().rx_counters();
  for (std::size_t i = 0; i < dc::kRxStatusCount; ++i)
    if (dc::is_rejection(static_cast<dc::RxStatus>(i)))
      add("dronecan_rx", key_of(static_cast<dc::RxStatus>(i)), rc.by_status[i]);
  for (std::size_t i = 1; i < dc::kDecodeStatusCount; ++i)
    add("dronecan_decode", key_of(static_cast<dc::DecodeStatus>(i)), node.receiver().decode_counters()[i]);
  for (std::size_t i = 0; i < ctl.counters().size(); ++i)
    if (is_rejection(static_cast<control::Counter>(i)))
      add("controller", control::counter_name(static_cast<control::Counter>(i)), ctl.counters()[i]);
  for (std::size_t i = 0; i < kNodeCounterCount; ++i)
    if (is_rejection(static_cast<NodeCounter>(i)))
      add("node", counter_name(static_cast<NodeCounter>(i)), node.counters()[i]);
  for (std::size_t i = 0; i < bus::kCounterCount; ++i)
    if (is_rejection(static_cast<bus::Counter>(i)))
      add("transport", bus::to_string(static_cast<bus::Counter>(i)), transport.value[i]);
  if (!list.empty()) s += ": " + list;
  return s;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  auto fail = [&](const char* what) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write report " + path + ": " + what + ": " + std::strerror(e));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int e = errno;
    throw std::runtime_error("cannot write report " + path + ": " + std::strerror(e));
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail("write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("fsync");
  }
  if (::close(fd) != 0) fail("close");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("rename");
}

}  // namespace hil::controller_node
