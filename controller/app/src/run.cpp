#include "hil/controller_node/run.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <vector>

#include "hil/bus/can_link.hpp"
#include "hil/bus/transport.hpp"
#include "hil/cli/log.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/controller_node/cli.hpp"
#include "hil/controller_node/cycle_timing.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/controller_node/report.hpp"
#include "hil/controller_node/services.hpp"
#include "hil/dronecan/build_info.hpp"
#include "hil/dronecan/catalog.hpp"

namespace hil::controller_node {

namespace {

namespace dc = hil::dronecan;

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) {
  g_signal = sig;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking receive returns kInterrupted
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int64_t monotonic_us() noexcept {
  return monotonic_ns() / 1000;
}

// One burst per reply: on simbus one lock and one wake-up of a sleeping reader (the plant) instead
// of one per frame. A frame the transport refuses (counted there) is skipped, so that the
// RawCommand, last, still goes out.
void send_all(bus::Transport& bus, std::span<const bus::CanFrame> frames) noexcept {
  while (!frames.empty()) {
    std::size_t sent = 0;
    const bus::Status s = bus.send_burst(frames, sent);
    frames = frames.subspan(s == bus::Status::kOk ? frames.size() : std::min(frames.size(), sent + 1));
  }
}

// Receive filters: the message types the node consumes, and service requests addressed to it.
std::vector<bus::CanFilter> receive_filters(const dc::DataTypeIds& ids, uint8_t node_id) {
  constexpr uint32_t kMessageMask = (0xFFFFU << 8) | 0x80U;  // DTID + service bit
  std::vector<bus::CanFilter> f;
  for (const uint16_t dtid :
       {dc::dtid_of<dc::ImuSample>(ids), dc::dtid_of<dc::MocapPose>(ids), dc::EscStatus::kDefaultDtid,
        dc::dtid_of<dc::InteractionCommand>(ids), dc::NodeStatus::kDefaultDtid})
    f.push_back(bus::CanFilter::extended(static_cast<uint32_t>(dtid) << 8, kMessageMask));
  for (const uint16_t dtid : {dc::GetNodeInfoRequest::kDefaultDtid, dc::GetSetRequest::kDefaultDtid,
                              dc::ExecuteOpcodeRequest::kDefaultDtid, dc::RestartNodeRequest::kDefaultDtid,
                              dc::dtid_of<dc::SessionRequest>(ids)}) {
    const uint32_t req =
        (static_cast<uint32_t>(dtid) << 16) | (1U << 15) | (static_cast<uint32_t>(node_id) << 8) | 0x80U;
    f.push_back(bus::CanFilter::extended(req, (0xFFU << 16) | (1U << 15) | (0x7FU << 8) | 0x80U));
  }
  return f;
}

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal";
}

// At most `burst` log lines per second of wall time for rare events; the rest are counted.
class LogLimiter {
 public:
  bool allow(int64_t now_us) {
    if (now_us - window_us_ >= 1'000'000) {
      if (suppressed_ > 0) spdlog::warn("{} log lines suppressed in the last second", suppressed_);
      window_us_ = now_us;
      lines_ = 0;
      suppressed_ = 0;
    }
    if (lines_ < kBurst) {
      ++lines_;
      return true;
    }
    ++suppressed_;
    return false;
  }

 private:
  static constexpr int kBurst = 10;
  int64_t window_us_ = 0;
  int lines_ = 0;
  uint64_t suppressed_ = 0;
};

std::optional<control::ControllerConfig> load_config(const CliOptions& o, control::ParamValues& values) {
  try {
    values = control::load_params_file(o.params);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());  // ParamsError: "FILE:LINE:COLUMN: key 'a.b': reason"
    return std::nullopt;
  }
  if (o.ground_station_node) {
    try {
      values.set(control::ParamId::nodes_gs, *o.ground_station_node);
    } catch (const std::exception& e) {
      spdlog::error("--ground-station-node {}: {}", *o.ground_station_node, e.what());
      return std::nullopt;
    }
  }
  try {
    return control::make_config(values);
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", o.params, e.what());
    return std::nullopt;
  }
}

}  // namespace

int run_controller(const CliOptions& o) {
  cli::setup_logging("hil-controller");  // the format of all three binaries (hil/cli/log.hpp)
  control::ParamValues values;
  if (o.print_params) {
    if (!o.params.empty() && !load_config(o, values)) return 2;
    std::cout << control::params_table_text(o.params.empty() ? nullptr : &values);
    return 0;
  }
  const std::optional<control::ControllerConfig> config = load_config(o, values);
  if (!config) return 2;

  const NodeOptions nopt = node_options(o);
  std::unique_ptr<ControllerNode> node;
  ParamServer params(values, o.params, nopt.node_id);
  try {
    node = std::make_unique<ControllerNode>(nopt, *config);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  std::unique_ptr<bus::Transport> bus;
  try {
    bus::BusOptions bo;
    bo.fd = o.fd;
    bo.spin_us = o.spin_us;
    bo.spin_policy = o.spin_adaptive ? bus::SpinPolicy::kAdaptive : bus::SpinPolicy::kFixed;
    bo.filters = receive_filters(nopt.ids, nopt.node_id);
    bus = bus::open_bus(o.bus, bo);
    (void)bus->prefault();  // no page faults of the ring in the control loop (simbus)
  } catch (const std::exception& e) {
    spdlog::error("cannot open bus '{}': {}", o.bus, e.what());
    return 2;
  }
  node->attach_transport_stats(&bus->stats());
  // A real CAN controller: its state as the driver reports it, now and whenever it changes.
  std::optional<bus::CanLinkInfo> link_start;
  std::unique_ptr<bus::CanLinkMonitor> link_monitor;
  if (bus::CanLinkInfo li; bus->link(li)) {
    link_start = li;
    spdlog::info("link {}", bus::describe(li));
    for (const bus::LinkFinding& f : bus::check_can_link(li, 0)) spdlog::warn("{}", f.what);
    if (li.controller()) {
      link_monitor =
          std::make_unique<bus::CanLinkMonitor>(bus::netlink_can_link_reader(), std::string(li.name_view()));
      (void)link_monitor->poll(monotonic_us());  // the state at the start (warned above)
    }
  }
  if (const std::string err = apply_realtime(o.realtime); !err.empty()) {
    spdlog::error("{}", err);
    return 2;
  }
  install_signal_handlers();

  const int64_t t0 = monotonic_us();
  send_all(*bus, node->start());
  const auto& nodes = config->nodes;
  spdlog::info("node {} on {} ({}), params {}, ground station {}, IMU {}, mocap {}, ESCs {}..{}, spin {} us",
               o.node_id, bus->uri(), o.fd ? "CAN FD" : "classic CAN", o.params, nodes.ground_station,
               nodes.imu, nodes.mocap, nodes.esc_base, nodes.esc_base + 3, o.spin_us);

  constexpr int64_t kSilenceUs = 1'000'000;  // no IMU sample for this long => wall-clock heartbeat
  constexpr int64_t kHeartbeatUs = 1'000'000;
  constexpr int64_t kMaxWaitUs = 100'000;  // bound on one receive wait (see run.hpp)
  int64_t now = t0;
  int64_t last_sample_us = t0;
  int64_t next_heartbeat_us = t0 + kHeartbeatUs;
  bool silent = false;
  uint64_t logged_changes = 0;
  uint64_t logged_conflicts = 0;
  LogLimiter limiter;
  int frames_since_clock = 0;
  // What makes the link monitor look at once: refused sends and the controller's own reports.
  auto link_events = [&] {
    const bus::TransportStats& t = bus->stats();
    return t[bus::Counter::kTxNetworkDown] + t[bus::Counter::kErrBusOff] + t[bus::Counter::kErrRestarted] +
           t[bus::Counter::kErrPassive] + t[bus::Counter::kErrWarning];
  };
  uint64_t link_events_seen = link_events();
  int64_t next_link_poll_us = t0 + 1'000'000;
  CycleTiming timing;
  bus::CanFrame frame;

  bool restart = false;
  while (g_signal == 0) {
    const int64_t wake = now - last_sample_us < kSilenceUs ? last_sample_us + kSilenceUs : next_heartbeat_us;
    const int64_t wait = std::clamp<int64_t>(wake - now, 0, kMaxWaitUs);
    const bus::Status s = bus->receive(frame, wait);
    if (s == bus::Status::kOk) {
      const bool timed = timing.sample();  // one frame in CycleTiming::kSampleEvery gets a clock read
      const int64_t rx_ns = timed ? monotonic_ns() : 0;
      send_all(*bus, node->on_frame(frame));
      if (timed) timing.record(monotonic_ns() - rx_ns, node->cycle_ran());
      if (node->pending_request() != nullptr) {
        // A configuration service: answered here, between two frames (so between two cycles).
        now = monotonic_us();
        const bool in_flight = node->controller().armed() && now - last_sample_us < kSilenceUs;
        std::span<const bus::CanFrame> reply;
        const ServiceAction act = answer_pending(*node, params, in_flight, reply);
        send_all(*bus, reply);
        if (!act.log.empty() && limiter.allow(now)) spdlog::info("{}", act.log);
        if (act.restart) {
          restart = true;
          break;
        }
      }
      // A frame in the middle of a transfer changes nothing the clock is needed for: skip the
      // read (2 of an IMU sample's 3 frames), but read at least every 32 frames.
      if (!node->transfer_completed() && ++frames_since_clock < 32) continue;
      frames_since_clock = 0;
      now = monotonic_us();  // after the reply is out: the plant is not waiting for this
      if (node->cycle_ran()) {
        last_sample_us = now;
        if (silent) {
          silent = false;
          spdlog::info("IMU samples flowing again: NodeStatus on sensor time");
        }
      }
      if (node->state_changes() != logged_changes && limiter.allow(now)) {
        logged_changes = node->state_changes();
        const control::InteractionStateOut& st = node->last_state();
        spdlog::info("t={} us: mode {}, {}, failsafe {} ({})", st.t_us, control::mode_name(st.mode),
                     st.armed ? "armed" : "disarmed", control::reason_name(st.failsafe_reason),
                     control::action_name(st.failsafe_action));
      }
      if (node->count(NodeCounter::kNodeIdConflict) != logged_conflicts && limiter.allow(now)) {
        logged_conflicts = node->count(NodeCounter::kNodeIdConflict);
        spdlog::warn("another node publishes NodeStatus with this node's ID {} ({} times)", o.node_id,
                     logged_conflicts);
      }
    } else {
      now = monotonic_us();
      if (s != bus::Status::kTimeout && s != bus::Status::kInterrupted && s != bus::Status::kErrorFrame) {
        if (limiter.allow(now)) spdlog::warn("receive: {} (errno {})", bus::to_string(s), bus->last_errno());
        const timespec pause{0, 1'000'000};  // a broken interface must not turn the loop into a spin
        nanosleep(&pause, nullptr);
      }
    }
    if (link_monitor && (now >= next_link_poll_us || link_events() != link_events_seen)) {
      link_events_seen = link_events();
      next_link_poll_us = now + 1'000'000;
      if (const std::string m = link_monitor->poll(now); !m.empty() && limiter.allow(now))
        spdlog::warn("{}", m);
    }
    if (now - last_sample_us >= kSilenceUs && now >= next_heartbeat_us) {
      if (!silent) {
        silent = true;
        spdlog::info("no IMU sample for 1 s: NodeStatus heartbeat on wall-clock time");
      }
      send_all(*bus, node->heartbeat(static_cast<uint32_t>((now - t0) / 1'000'000)));
      next_heartbeat_us = now + kHeartbeatUs;
    }
  }

  send_all(*bus, node->final_command());  // disarm
  RunInfo info;
  info.version = std::string(dc::this_build().version);
  info.bus_uri = bus->uri();
  info.params_file = o.params;
  info.fd = o.fd;
  info.spin_us = o.spin_us;
  info.spin_adaptive = o.spin_adaptive;
  info.exit_reason = restart ? "RestartNode" : signal_name(static_cast<int>(g_signal));
  info.wall_time_s = static_cast<double>(monotonic_us() - t0) * 1e-6;
  info.timing = &timing;
  info.link_start = link_start;
  if (bus::CanLinkInfo li; link_start && bus->link(li)) info.link_end = li;
  info.link_monitor = link_monitor.get();
  spdlog::info("{}", report_summary(*node, bus->stats(), info));
  if (!o.report.empty()) {
    try {
      write_file_atomic(o.report, report_json(*node, bus->stats(), info));
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
  }
  if (restart) {
    // uavcan.protocol.RestartNode: the process image starts again with the same arguments (same PID,
    // so a supervisor such as systemd sees the same service); its uptime starts at 0, which is how
    // other nodes see the restart. The bus endpoint (close-on-exec) closes with the old image.
    bus.reset();
    node.reset();
    std::vector<char*> argv;
    std::vector<std::string> args = o.argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    spdlog::info("re-executing {}", args.empty() ? "" : args[0]);
    spdlog::default_logger()->flush();
    ::execv("/proc/self/exe", argv.data());
    spdlog::error("RestartNode: execv failed (errno {}): exiting so that the supervisor restarts it", errno);
    return 1;
  }
  return 0;
}

int controller_main(int argc, char** argv) {
  cli::setup_logging("hil-controller");
  try {
    const CliResult r = parse_cli(argc, argv);
    if (r.exit_code) return *r.exit_code;
    return run_controller(r.options);
  } catch (const std::bad_alloc&) {
    // Every input has a size limit (docs/bad-input.md); this is a backstop, never an abort.
    spdlog::error("out of memory");
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace hil::controller_node
