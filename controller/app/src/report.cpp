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

namespace hil::controller_node {

namespace dc = hil::dronecan;

namespace {

std::string quoted(std::string_view s) {
  std::string r = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      r += '\\';
      r += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      r += buf;
    } else {
      r += ch;
    }
  }
  return r + "\"";
}

// A flat JSON object under construction: `"key": value` pairs.
class Obj {
 public:
  explicit Obj(int indent) : pad_(static_cast<std::size_t>(indent), ' ') {}
  Obj& raw(std::string_view key, const std::string& value) {
    s_ += first_ ? "{\n" : ",\n";
    first_ = false;
    s_ += pad_ + "  " + quoted(key) + ": " + value;
    return *this;
  }
  Obj& num(std::string_view key, uint64_t v) { return raw(key, std::to_string(v)); }
  Obj& str(std::string_view key, std::string_view v) { return raw(key, quoted(v)); }
  Obj& boolean(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
  std::string done() { return first_ ? "{}" : s_ + "\n" + pad_ + "}"; }

 private:
  std::string pad_;
  std::string s_;
  bool first_ = true;
};

std::string active_reasons_json(uint32_t mask) {
  std::string r = "[";
  bool first = true;
  for (int i = 1; i < control::kFailsafeReasonCount; ++i) {
    if ((mask & (1U << i)) == 0) continue;
    if (!first) r += ", ";
    first = false;
    r += quoted(control::reason_name(static_cast<control::FailsafeReason>(i)));
  }
  return r + "]";
}

}  // namespace

std::string report_json(const ControllerNode& node, const bus::TransportStats& transport,
                        const RunInfo& info) {
  const control::VehicleController& ctl = node.controller();
  const control::InteractionStateOut& st = ctl.last_output().state;

  Obj fin(2);
  fin.num("t_us", static_cast<uint64_t>(st.t_us < 0 ? 0 : st.t_us))
      .str("mode", control::mode_name(st.mode))
      .boolean("armed", st.armed)
      .str("failsafe_reason", control::reason_name(st.failsafe_reason))
      .str("failsafe_action", control::action_name(st.failsafe_action))
      .raw("active_reasons", active_reasons_json(st.active_reasons));

  Obj nodec(2);
  for (std::size_t i = 0; i < kNodeCounterCount; ++i)
    nodec.num(counter_name(static_cast<NodeCounter>(i)), node.counters()[i]);
  Obj lib(2);
  for (std::size_t i = 0; i < ctl.counters().size(); ++i)
    lib.num(control::counter_name(static_cast<control::Counter>(i)), ctl.counters()[i]);
  Obj rx(2);
  const dc::RxCounters& rc = node.receiver().rx_counters();
  for (std::size_t i = 0; i < dc::kRxStatusCount; ++i)
    rx.num(key_of(static_cast<dc::RxStatus>(i)), rc.by_status[i]);
  rx.num("abandoned", rc.abandoned).num("evicted", rc.evicted);
  Obj dec(2);
  for (std::size_t i = 0; i < dc::kDecodeStatusCount; ++i)
    dec.num(key_of(static_cast<dc::DecodeStatus>(i)), node.receiver().decode_counters()[i]);
  Obj tr(2);
  for (std::size_t i = 0; i < bus::kCounterCount; ++i)
    tr.num(bus::to_string(static_cast<bus::Counter>(i)), transport.value[i]);

  char wall[32];
  std::snprintf(wall, sizeof wall, "%.6f", info.wall_time_s);
  auto real = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", v);
    return std::string(b);
  };
  Obj timing(2);
  if (info.timing != nullptr) {
    const CycleTiming& t = *info.timing;
    Obj cyc(4);
    cyc.num("sampled", t.cycles())
        .raw("mean", real(t.cycle_mean_us()))
        .raw("median", real(t.cycle_percentile_us(0.5)))
        .raw("p99", real(t.cycle_percentile_us(0.99)))
        .raw("max", real(t.cycle_max_us()));
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    timing.num("frames", t.frames())
        .num("sampled_frames", t.sampled_frames())
        .num("sample_every", CycleTiming::kSampleEvery)
        .raw("busy_s", real(t.busy_s()))
        .raw("cycle_us", cyc.done())
        .raw("cpu_user_s", real(static_cast<double>(ru.ru_utime.tv_sec) + ru.ru_utime.tv_usec * 1e-6))
        .raw("cpu_sys_s", real(static_cast<double>(ru.ru_stime.tv_sec) + ru.ru_stime.tv_usec * 1e-6));
  }
  Obj top(0);
  top.str("program", "hil-controller")
      .str("version", info.version)
      .str("bus", info.bus_uri)
      .num("node_id", node.options().node_id)
      .str("params", info.params_file)
      .boolean("fd", info.fd)
      .raw("spin_us", std::to_string(info.spin_us))
      .str("spin_policy", info.spin_adaptive ? "adaptive" : "fixed")
      .str("cpus", bus::cpu_list_text(bus::allowed_cpus()))
      .str("exit_reason", info.exit_reason)
      .raw("wall_time_s", wall)
      .num("cycles", node.count(NodeCounter::kImuCycles))
      .num("raw_commands_sent", node.count(NodeCounter::kRawCommandsSent))
      .num("rejections_total", node.total_rejections())
      .raw("final_state", fin.done())
      .raw("node", nodec.done())
      .raw("controller", lib.done())
      .raw("dronecan_rx", rx.done())
      .raw("dronecan_decode", dec.done())
      .raw("transport", tr.done());
  if (info.timing != nullptr) top.raw("timing", timing.done());
  top.raw("link", info.link_start
                      ? bus::can_link_json(*info.link_start, info.link_end ? &*info.link_end : nullptr, 2)
                      : "null");
  if (info.link_monitor != nullptr) {
    const bus::CanLinkMonitor::Stats& m = info.link_monitor->stats();
    Obj ev(2);
    ev.num("polls", m.polls)
        .num("bus_off_entries", m.bus_off_entries)
        .num("recoveries", m.recoveries)
        .num("passive_entries", m.passive_entries)
        .raw("bus_off_s", real(static_cast<double>(m.bus_off_us) * 1e-6))
        .num("read_failures", m.read_failures);
    top.raw("link_events", ev.done());
  } else {
    top.raw("link_events", "null");
  }
  return top.done() + "\n";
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
