#include "vehicle/preflight.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <variant>

#include "hil/bus/error_event.hpp"
#include "hil/bus/transport.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::string subject(std::string_view role, uint8_t id) {
  return std::string(role) + " (" + std::to_string(id) + ")";
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

bool is_get_node_info(const bus::CanFrame& f) {
  if (!f.extended()) return false;
  const dc::CanId id = dc::parse_can_id(f.id);
  return id.service() && id.data_type_id == dc::GetNodeInfoRequest::kDefaultDtid;
}

// What run_preflight hears on the bus, and the GetNodeInfo requests it sends.
struct Listener {
  const PreflightOptions& o;
  BusObservation obs;
  std::array<int64_t, 128> status_at{}, esc_at{}, asked_at{};
  std::array<bool, 128> esc_seen{}, asked{};

  // GetNodeInfo to every node heard and not yet answered (again after 1 s).
  void ask_unanswered(int64_t now, dc::GetNodeInfoClient& client, bus::Transport& bus) {
    std::array<bus::CanFrame, 4> req{};
    for (int id = 1; id < 128; ++id) {
      NodeSeen& n = obs.nodes[static_cast<std::size_t>(id)];
      if (!n.status_seen || n.info || id == o.own_node_id) continue;
      if (asked[static_cast<std::size_t>(id)] && now - asked_at[static_cast<std::size_t>(id)] < 1'000'000)
        continue;
      const dc::EncodeResult r = client.request(static_cast<uint8_t>(id), req);
      for (std::size_t k = 0; r.ok() && k < r.frames; ++k) (void)bus.send(req[k]);
      asked[static_cast<std::size_t>(id)] = true;
      asked_at[static_cast<std::size_t>(id)] = now;
    }
  }

  void on_error_frame(const bus::CanFrame& f) {
    ++obs.error_frames;
    const bus::ErrorEvent e = bus::to_error_event(f);
    obs.bus_off = obs.bus_off || e.bus_off();
    obs.error_passive = obs.error_passive || e.error_passive();
    obs.error_warning = obs.error_warning || e.error_warning();
    if (e.counters_valid) {
      obs.max_tx_errors = std::max<int>(obs.max_tx_errors, e.tx_errors);
      obs.max_rx_errors = std::max<int>(obs.max_rx_errors, e.rx_errors);
    }
  }

  // A data frame: the bus time it took (GetNodeInfo traffic is preflight's own, not counted), and
  // the transfer it completes.
  void on_frame(const bus::CanFrame& f, int64_t now, dc::Receiver& rx) {
    const bool gni = is_get_node_info(f);
    const double t_us = dc::frame_time_us(f, o.timing);
    if (!gni) {
      ++obs.frames;
      obs.bus_time_us += t_us;
    }
    uint8_t src = 0;
    if (f.extended()) src = dc::parse_can_id(f.id).source_node_id;
    if (src > 0 && !gni) {
      ++obs.nodes[src].frames;
      obs.nodes[src].bus_time_us += t_us;
    }
    const dc::Receiver::Event& ev = rx.on_frame(f, now);
    if (ev.has_message()) on_transfer(ev, now);
  }

  void on_transfer(const dc::Receiver::Event& ev, int64_t now) {
    const uint8_t src = ev.transfer.can_id.source_node_id;
    NodeSeen& n = obs.nodes[src];
    if (const auto* st = std::get_if<dc::NodeStatus>(&ev.message)) {
      n.status_seen = true;
      n.health = st->health;
      n.mode = st->mode;
      n.uptime_s = st->uptime_sec;
      ++n.status_count;
      status_at[src] = now;
    } else if (const auto* info = std::get_if<dc::GetNodeInfoResponse>(&ev.message)) {
      if (ev.transfer.can_id.destination_node_id != o.own_node_id) return;
      n.info = true;
      n.name = std::string(info->name_view());
      n.software =
          std::to_string(info->software_version.major) + "." + std::to_string(info->software_version.minor);
      n.hardware =
          std::to_string(info->hardware_version.major) + "." + std::to_string(info->hardware_version.minor);
    } else if (const auto* esc = std::get_if<dc::EscStatus>(&ev.message)) {
      if (src >= o.esc_base && src < o.esc_base + 4 && esc->esc_index == src - o.esc_base) {
        esc_seen[src] = true;
        esc_at[src] = now;
      }
    }
  }

  // The window's length and every node's ages at its end.
  void finish(int64_t t0, int64_t t_end) {
    obs.window_us = t_end - t0;
    for (int id = 1; id < 128; ++id) {
      NodeSeen& n = obs.nodes[static_cast<std::size_t>(id)];
      n.id = static_cast<uint8_t>(id);
      if (n.status_seen) n.status_age_us = t_end - status_at[static_cast<std::size_t>(id)];
      if (esc_seen[static_cast<std::size_t>(id)])
        n.esc_status_age_us = t_end - esc_at[static_cast<std::size_t>(id)];
    }
  }
};

}  // namespace

PreflightResult run_preflight(const PreflightOptions& o) {
  bus::BusOptions bo;
  bo.fd = o.fd;
  bo.error_frames = true;
  std::unique_ptr<bus::Transport> bus = bus::open_bus(o.bus, bo);
  const dc::Transport tr = o.fd ? dc::Transport::kFd : dc::Transport::kClassic;
  dc::Receiver rx({.local_node_id = 0, .transport = tr, .ids = {}});  // monitor: sees every transfer
  dc::GetNodeInfoClient client(o.own_node_id, tr);

  Listener l{o, {}, {}, {}, {}, {}, {}};
  const int64_t t0 = monotonic_us();
  const int64_t end = t0 + o.listen_us;
  bus::CanFrame f;
  for (int64_t now = t0; now < end; now = monotonic_us()) {
    l.ask_unanswered(now, client, *bus);
    const bus::Status s = bus->receive(f, std::min<int64_t>(end - now, 50'000));
    now = monotonic_us();
    if (s == bus::Status::kErrorFrame)
      l.on_error_frame(f);
    else if (s == bus::Status::kOk)
      l.on_frame(f, now, rx);
  }
  l.finish(t0, monotonic_us());
  l.obs.rx_overrun = bus->stats()[bus::Counter::kRxOverrun];
  if (bus::CanLinkInfo li; bus->link(li)) l.obs.link = li;
  return judge_preflight(o, l.obs);
}

PreflightResult judge_preflight(const PreflightOptions& o, const BusObservation& obs) {
  PreflightResult r;
  r.obs = obs;
  const double window_s = std::max<double>(1e-6, static_cast<double>(obs.window_us) * 1e-6);
  r.frames_per_s = static_cast<double>(obs.frames) / window_s;
  r.utilisation = obs.bus_time_us * 1e-6 / window_s;

  auto check = [&](std::string_view role, uint8_t id) {
    const NodeSeen& n = obs.nodes[id];
    const control::NodeStatusObservation ob{n.status_seen, n.status_age_us, n.health, n.mode};
    const control::NodeProblem p = control::check_required_node(ob, o.node_status_timeout_us);
    std::string what;
    switch (p) {
      case control::NodeProblem::kNone: return;
      case control::NodeProblem::kNeverSeen: what = "missing: no NodeStatus heard"; break;
      case control::NodeProblem::kSilent:
        what =
            "silent: last NodeStatus " + fmt("%.1f", static_cast<double>(n.status_age_us) * 1e-6) + " s ago";
        break;
      case control::NodeProblem::kUnhealthy:
        what = "unhealthy: health " + std::string(control::health_name(n.health));
        break;
      case control::NodeProblem::kNotOperational:
        what = "not operational: mode " + std::string(control::node_mode_name(n.mode));
        break;
    }
    r.problems.push_back({subject(role, id), what});
  };
  check("controller", o.controller);
  for (const control::RequiredNode& rn :
       control::required_nodes(o.ground_station, o.imu, o.mocap, o.esc_base))
    check(rn.role, rn.node_id);
  for (int i = 0; i < 4; ++i) {
    const auto id = static_cast<uint8_t>(o.esc_base + i);
    const NodeSeen& n = obs.nodes[id];
    if (!n.status_seen) continue;  // already reported missing
    if (!n.esc_status_age_us)
      r.problems.push_back({subject("esc" + std::to_string(i), id),
                            "no uavcan.equipment.esc.Status with esc_index " + std::to_string(i) + " heard"});
    else if (*n.esc_status_age_us > o.esc_status_timeout_us)
      r.problems.push_back({subject("esc" + std::to_string(i), id),
                            "esc.Status silent for " +
                                fmt("%.3f", static_cast<double>(*n.esc_status_age_us) * 1e-6) +
                                " s (controller's bound " +
                                fmt("%.3f", static_cast<double>(o.esc_status_timeout_us) * 1e-6) + " s)"});
  }
  if (r.utilisation > o.load_budget)
    r.problems.push_back({"bus", "load " + fmt("%.1f", 100 * r.utilisation) + "% of " +
                                     fmt("%.0f", o.timing.bitrate / 1000.0) + " kbit/s (" +
                                     fmt("%.0f", r.frames_per_s) + " frames/s) is over the " +
                                     fmt("%.0f", 100 * o.load_budget) + "% budget"});
  if (obs.error_frames > 0) {
    std::string what = std::to_string(obs.error_frames) + " CAN error frames";
    if (obs.bus_off) what += ", bus-off";
    if (obs.error_passive) what += ", error-passive";
    if (obs.error_warning) what += ", error-warning";
    if (obs.max_tx_errors >= 0)
      what += ", TEC up to " + std::to_string(obs.max_tx_errors) + ", REC up to " +
              std::to_string(obs.max_rx_errors);
    r.problems.push_back({"bus", what});
  }
  if (obs.rx_overrun > 0)
    r.problems.push_back(
        {"bus", std::to_string(obs.rx_overrun) + " frames lost by preflight's own endpoint (overrun)"});
  if (obs.link)
    for (const bus::LinkFinding& f : bus::check_can_link(*obs.link, o.timing.bitrate))
      (f.refuse ? void(r.problems.push_back({"link", f.what})) : void(r.warnings.push_back(f.what)));
  return r;
}

std::string preflight_report(const PreflightOptions& o, const PreflightResult& r) {
  const auto& obs = r.obs;
  const double window_s = std::max<double>(1e-6, static_cast<double>(obs.window_us) * 1e-6);
  std::string out;
  char line[320];
  std::snprintf(line, sizeof line, "preflight on %s: listened %.1f s\n\n", o.bus.c_str(), window_s);
  out += line;
  std::snprintf(line, sizeof line, "%4s  %-15s %-30s %-5s %-5s %-8s %-15s %7s %8s %7s  %s\n", "node", "role",
                "name", "sw", "hw", "health", "mode", "uptime", "frames/s", "load%", "check");
  out += line;
  std::array<std::string, 128> role{};
  role[o.controller] = "controller";
  for (const control::RequiredNode& rn :
       control::required_nodes(o.ground_station, o.imu, o.mocap, o.esc_base))
    role[rn.node_id] = std::string(rn.role);
  for (int id = 1; id < 128; ++id) {
    const NodeSeen& n = obs.nodes[static_cast<std::size_t>(id)];
    const bool required = !role[static_cast<std::size_t>(id)].empty();
    if (!n.status_seen && n.frames == 0 && !required) continue;
    std::string check = "ok";
    for (const Problem& p : r.problems)
      if (p.subject == subject(role[static_cast<std::size_t>(id)], static_cast<uint8_t>(id))) {
        check = p.what;
        break;
      }
    if (!required) check = n.status_seen ? "(not required)" : "(no NodeStatus; not required)";
    std::snprintf(line, sizeof line, "%4d  %-15s %-30s %-5s %-5s %-8s %-15s %7s %8.1f %7.2f  %s\n", id,
                  required ? role[static_cast<std::size_t>(id)].c_str() : "-",
                  n.info ? n.name.c_str() : (n.status_seen ? "(no GetNodeInfo answer)" : "-"),
                  n.info ? n.software.c_str() : "-", n.info ? n.hardware.c_str() : "-",
                  n.status_seen ? std::string(control::health_name(n.health)).c_str() : "-",
                  n.status_seen ? std::string(control::node_mode_name(n.mode)).c_str() : "-",
                  n.status_seen ? (std::to_string(n.uptime_s) + " s").c_str() : "-",
                  static_cast<double>(n.frames) / window_s, 100.0 * n.bus_time_us * 1e-6 / window_s,
                  check.c_str());
    out += line;
  }
  std::snprintf(
      line, sizeof line,
      "\nbus: %.0f frames/s, %.1f%% of %.0f kbit/s (worst-case stuffing; GetNodeInfo excluded; budget "
      "%.0f%%); %llu error frames%s\n",
      r.frames_per_s, 100 * r.utilisation, o.timing.bitrate / 1000.0, 100 * o.load_budget,
      static_cast<unsigned long long>(obs.error_frames),
      obs.max_tx_errors >= 0
          ? (", TEC " + std::to_string(obs.max_tx_errors) + " REC " + std::to_string(obs.max_rx_errors))
                .c_str()
          : "");
  out += line;
  if (o.schedule_utilisation) {
    std::snprintf(line, sizeof line,
                  "schedule of the configuration (`hil bus-load`): %.1f%% of %.0f kbit/s\n",
                  100 * *o.schedule_utilisation, o.timing.bitrate / 1000.0);
    out += line;
  }
  if (obs.link) out += "link: " + bus::describe(*obs.link) + "\n";
  for (const std::string& w : r.warnings) out += "warning: " + w + "\n";
  if (r.ok()) {
    out += "preflight OK: every required node is present, healthy and operational\n";
  } else {
    out += "preflight FAILED:\n";
    for (const Problem& p : r.problems) out += "  " + p.subject + ": " + p.what + "\n";
  }
  return out;
}

}  // namespace hil::harness
