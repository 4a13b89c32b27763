#include "fault_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>

#include "hil/dronecan/failsafe_codes.hpp"

namespace hil::harness {
namespace {

// The action names in code order: the wire's table (hil/dronecan/failsafe_codes.hpp).
constexpr auto kActions = [] {
  std::array<std::string_view, std::size(dronecan::kFailsafeActions)> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = dronecan::kFailsafeActions[i].name;
  return a;
}();

int code_of(const std::array<std::string_view, std::size(kActions)>& names, std::size_t n,
            const std::string& name) {
  for (std::size_t i = 0; i < n; ++i)
    if (name == names[i]) return static_cast<int>(i);
  return -1;
}

std::string reason_name(double code) {
  return failsafe_reason_name(static_cast<int>(code));
}
std::string action_name(double code) {
  const auto c = static_cast<std::size_t>(code);
  return c < std::size(kActions) ? std::string(kActions[c]) : "action " + std::to_string(c);
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

const Series* find(const SeriesTable& t, const std::string& name) {
  const auto it = t.find(name);
  return it == t.end() || it->second.empty() ? nullptr : &it->second;
}

using json::Json;

// A process's JSON report; null when there is none or it is not one JSON object.
Json read_report(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    Json n = json::parse(ss.str(), path);
    return n.is_object() ? n : Json();
  } catch (const json::JsonError&) {
    return nullptr;
  }
}

Json bus_node(const BusLogSummary& b, const RunOutcome* run) {
  Json n = Json::object();
  uint64_t error_frames = 0, overrun = 0;
  if (run != nullptr)
    for (const RecorderStats& r : run->recorder) {
      error_frames += r.error_frames;
      overrun += r.overrun;
    }
  n["error_frames"] = error_frames;  // what the recorder saw (bus-off, restarted, ...)
  n["recorder_overrun"] = overrun;
  n["frames"] = b.frames;
  n["transfers"] = b.transfers;
  n["bad_lines"] = b.bad_lines;
  Json& m = n["messages"] = Json::object();
  for (const auto& [k, v] : b.messages) m[k] = v;
  Json& r = n["rejected"] = Json::object();
  for (const auto& [k, v] : b.rejected) r[k] = v;
  return n;
}

/// Walks `rest` into `node`: the longest key matching a prefix of rest (up to a dot or its end).
std::optional<double> walk(const Json& node, const std::string& rest, const std::string& done,
                           std::string& why) {
  if (rest.empty()) {
    if (node.is_boolean()) return node.get<bool>() ? 1.0 : 0.0;
    if (node.is_number()) return node.get<double>();
    if (node.is_string()) {
      why = "'" + done + "' is '" + node.get<std::string>() + "', not a number";
      return std::nullopt;
    }
    why = "'" + done + "' is not a number (a " +
          (node.is_object()  ? "mapping"
           : node.is_array() ? "list"
                             : "null") +
          ")";
    return std::nullopt;
  }
  if (node.is_array()) {
    const auto dot = rest.find('.');
    const std::string head = rest.substr(0, dot);
    std::size_t idx = 0;
    try {
      idx = std::stoul(head);
    } catch (const std::exception&) {
      why = "'" + done + "' is a list: index it by number";
      return std::nullopt;
    }
    if (idx >= node.size()) {
      why = "'" + done + "' has " + std::to_string(node.size()) + " elements";
      return std::nullopt;
    }
    return walk(node[idx], dot == std::string::npos ? "" : rest.substr(dot + 1), done + "." + head, why);
  }
  if (!node.is_object()) {
    why = "'" + done + "' has no key '" + rest + "'";
    return std::nullopt;
  }
  std::string best;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string& k = it.key();
    if (k.size() <= best.size()) continue;
    if (rest == k || (rest.size() > k.size() && rest.compare(0, k.size(), k) == 0 && rest[k.size()] == '.'))
      best = k;
  }
  if (best.empty()) {
    std::string keys;
    for (auto it = node.begin(); it != node.end(); ++it) keys += (keys.empty() ? "" : ", ") + it.key();
    why = "'" + done + "' has no key matching '" + rest + "' (keys: " + keys + ")";
    return std::nullopt;
  }
  return walk(node.at(best), rest.size() == best.size() ? "" : rest.substr(best.size() + 1),
              done + "." + best, why);
}

/// First sample at or after t0 where pred(value) holds (with its index).
template <class Pred>
std::optional<std::size_t> first_after(const Series& s, int64_t t0, Pred pred) {
  for (std::size_t i = 0; i < s.v.size(); ++i)
    if (s.t_us[i] >= t0 && pred(i)) return i;
  return std::nullopt;
}

/// Indices of the floors: walls whose outward normal points up (world NED: n_z < -0.9).
std::vector<std::size_t> floors(const Scenario& sc) {
  std::vector<std::size_t> f;
  for (std::size_t i = 0; i < sc.world.walls.size(); ++i)
    if (sc.world.walls[i].normal_W.normalized().z() < -0.9) f.push_back(i);
  return f;
}

struct Touchdown {
  int64_t t_us;
  double speed;
};
std::optional<Touchdown> touchdown_after(const Scenario& sc, const SeriesTable& s, int64_t t0) {
  const Series* vx = find(s, "v_x_m_s");
  const Series* vy = find(s, "v_y_m_s");
  const Series* vz = find(s, "v_z_m_s");
  if (!vx || !vy || !vz) return std::nullopt;
  std::optional<Touchdown> best;
  for (std::size_t w : floors(sc)) {
    const Series* c = find(s, "wall" + std::to_string(w) + "_contact");
    if (!c) continue;
    // The first row at or after t0 in contact (a vehicle resting on the floor at t0 touches down
    // at once, with its speed ~0).
    for (std::size_t i = 0; i < c->v.size(); ++i) {
      if (c->t_us[i] < t0 || c->v[i] <= 0.5) continue;
      // The speed of the row before the contact too: the contact force already decelerates this one.
      const std::size_t j = i > 0 ? i - 1 : i;
      const double sp = std::sqrt(vx->v[i] * vx->v[i] + vy->v[i] * vy->v[i] + vz->v[i] * vz->v[i]);
      const double sp0 = std::sqrt(vx->v[j] * vx->v[j] + vy->v[j] * vy->v[j] + vz->v[j] * vz->v[j]);
      if (!best || c->t_us[i] < best->t_us) best = Touchdown{c->t_us[i], std::max(sp, sp0)};
      break;
    }
  }
  return best;
}

double tilt_deg(double qx, double qy) {
  // Angle between body z and world z: cos = 1 - 2 (qx^2 + qy^2) for a unit quaternion.
  const double c = std::clamp(1.0 - 2.0 * (qx * qx + qy * qy), -1.0, 1.0);
  return std::acos(c) * 180.0 / 3.14159265358979323846;
}

MetricValue missing(const std::string& name, const std::string& unit, std::string why) {
  return {name, unit, std::nullopt, std::move(why)};
}

}  // namespace

RunFacts load_run_facts(const RunOutcome& run, const BusLogSummary& bus) {
  RunFacts f;
  f.run = &run;
  f.bus = &bus;
  f.plant_report = read_report(run.plant.report_path);
  f.controller_report = read_report(run.controller.report_path);
  return f;
}

std::optional<double> lookup_counter(const RunFacts& facts, const std::string& path, std::string& why) {
  const auto dot = path.find('.');
  const std::string root = path.substr(0, dot);
  const std::string rest = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (root == "bus") {
    if (facts.bus == nullptr) {
      why = "no bus summary";
      return std::nullopt;
    }
    return walk(bus_node(*facts.bus, facts.run), rest, "bus", why);
  }
  const Json& rep = root == "plant" ? facts.plant_report : facts.controller_report;
  if (!rep.is_object()) {
    why = "hil-" + root + " wrote no report (it crashed or was killed)";
    return std::nullopt;
  }
  return walk(rep, rest, root, why);
}

std::optional<int64_t> fault_start_us(const Scenario& sc, const RunFacts* facts, std::size_t k) {
  if (k >= sc.faults.entries.size()) return std::nullopt;
  const plant_app::FaultEntry& e = sc.faults.entries[k];
  if (e.kind != plant_app::FaultKind::kProcess) return e.at_us;
  if (facts == nullptr || facts->run == nullptr) return std::nullopt;
  // A controller that died: lockstep cannot pass an unanswered sample, so the simulated time at
  // which the harness saw it die is within a sample of its last reply; the time the signal was
  // sent is only what the recorder had read by then (it lags the bus by its polling).
  if (e.process.process == plant_app::ProcessName::kController && facts->run->controller_died_us >= 0)
    return facts->run->controller_died_us;
  for (std::size_t p = 0; p < sc.process_faults.size(); ++p) {
    if (sc.process_faults[p].index != k) continue;
    for (const auto& [idx, t] : facts->run->faults_applied)
      if (idx == p) return t;
  }
  return std::nullopt;
}

MetricValue fault_metric(const Scenario& sc, const SeriesTable& s, const Expectation& e,
                         const RunFacts* facts) {
  const std::string& name = e.metric;
  if (name == "controller_died_at") {
    if (facts == nullptr || facts->run == nullptr || facts->run->controller_died_us < 0)
      return missing(name, "s", "hil-controller did not die before the end");
    return {name, "s", static_cast<double>(facts->run->controller_died_us) / 1e6,
            "when the harness saw hil-controller exit"};
  }
  const auto t0 = fault_start_us(sc, facts, e.fault);
  const std::string which = "fault " + std::to_string(e.fault) + " (" +
                            (e.fault < sc.faults.entries.size() ? sc.faults.entries[e.fault].label : "?") +
                            ")";
  if (!t0) return missing(name, "s", which + " was never applied");
  auto delay = [&](int64_t t) { return static_cast<double>(t - *t0) / 1e6; };
  const std::string from = "from " + which + " at " + fmt(static_cast<double>(*t0) / 1e6) + " s";

  if (name == "fault_applied_at") {
    const plant_app::FaultEntry& f = sc.faults.entries[e.fault];
    if (f.kind == plant_app::FaultKind::kProcess)
      return {name, "s", static_cast<double>(*t0) / 1e6, "the harness sent SIG" + f.process.signal_name};
    std::string why;
    const auto first =
        facts ? lookup_counter(*facts,
                               "plant.faults.entries." + std::to_string(e.fault) + ".first_applied_us", why)
              : std::nullopt;
    if (!first) return missing(name, "s", why.empty() ? "no plant report" : why);
    if (*first < 0) return missing(name, "s", which + " never acted (nothing matched in its window)");
    return {name, "s", *first / 1e6, "the plant's injector first acted"};
  }
  if (name == "failsafe_delay") {
    const Series* r = find(s, "ctl_failsafe_reason");
    const Series* a = find(s, "ctl_failsafe_action");
    if (!r || !a) return missing(name, "s", "no controller State in the bus log");
    const int rc = e.reason.empty() ? -1 : failsafe_reason_code(e.reason).value_or(-1);
    const int ac = e.action.empty() ? -1 : code_of(kActions, std::size(kActions), e.action);
    const auto i = first_after(*r, *t0, [&](std::size_t k) {
      return (rc < 0 || static_cast<int>(r->v[k]) == rc) &&
             (ac < 0 || (k < a->v.size() && static_cast<int>(a->v[k]) == ac));
    });
    const std::string what =
        (e.reason.empty() ? std::string() : "reason " + e.reason) +
        (e.action.empty() ? "" : (e.reason.empty() ? "action " : ", action ") + e.action);
    if (!i) return missing(name, "s", "no State with failsafe " + what + " after " + which);
    return {name, "s", delay(r->t_us[*i]), "first State with failsafe " + what + ", " + from};
  }
  if (name == "disarm_delay") {
    const Series* armed = find(s, "ctl_armed");
    if (!armed) return missing(name, "s", "no controller State in the bus log");
    const auto i = first_after(*armed, *t0, [&](std::size_t k) { return armed->v[k] < 0.5; });
    if (!i) return missing(name, "s", "the controller never said disarmed after " + which);
    return {name, "s", delay(armed->t_us[*i]), "first State disarmed, " + from};
  }
  if (name == "motors_off_delay") {
    std::array<const Series*, 4> c{};
    for (int k = 0; k < 4; ++k)
      if (!(c[static_cast<std::size_t>(k)] = find(s, "esc_cmd" + std::to_string(k))))
        return missing(name, "s", "no esc_cmd columns in the truth");
    const auto i = first_after(*c[0], *t0, [&](std::size_t k) {
      for (const Series* x : c)
        if (k >= x->v.size() || x->v[k] != 0.0) return false;
      return true;
    });
    if (!i) return missing(name, "s", "some ESC kept a non-zero command after " + which);
    return {name, "s", delay(c[0]->t_us[*i]), "every ESC's latched command 0 (truth), " + from};
  }
  if (name == "touchdown_delay" || name == "touchdown_speed") {
    if (floors(sc).empty())
      return missing(name, name == "touchdown_speed" ? "m/s" : "s", "no floor (a wall whose normal is up)");
    const auto td = touchdown_after(sc, s, *t0);
    if (!td) return missing(name, name == "touchdown_speed" ? "m/s" : "s", "no floor contact after " + which);
    if (name == "touchdown_delay") return {name, "s", delay(td->t_us), "first floor contact, " + from};
    return {name, "m/s", td->speed, "speed at the first floor contact after " + which};
  }
  if (name == "loss_of_control_delay") {
    const Series* qx = find(s, "q_x");
    const Series* qy = find(s, "q_y");
    if (!qx || !qy) return missing(name, "s", "no attitude in the truth");
    std::optional<int64_t> lost;
    std::string how;
    if (const auto i =
            first_after(*qx, *t0, [&](std::size_t k) { return tilt_deg(qx->v[k], qy->v[k]) > 60.0; })) {
      lost = qx->t_us[*i];
      how = "tilt above 60 deg";
    }
    if (const auto td = touchdown_after(sc, s, *t0); td && td->speed > 2.0 && (!lost || td->t_us < *lost)) {
      lost = td->t_us;
      how = "floor impact at " + fmt(td->speed) + " m/s";
    }
    if (!lost) return missing(name, "s", "the vehicle stayed under control after " + which);
    return {name, "s", delay(*lost), how + ", " + from};
  }
  return missing(name, "", "unknown fault metric");
}

std::vector<RunEvent> run_events(const Scenario& sc, const SeriesTable& s, const RunFacts& facts) {
  std::vector<RunEvent> ev;
  for (std::size_t k = 0; k < sc.faults.entries.size(); ++k) {
    if (const auto t = fault_start_us(sc, &facts, k))
      ev.push_back({*t, "fault " + std::to_string(k) + " starts: " + sc.faults.entries[k].label});
  }
  const Series* r = find(s, "ctl_failsafe_reason");
  const Series* a = find(s, "ctl_failsafe_action");
  if (r && a) {
    double prev_r = 0, prev_a = 0;
    for (std::size_t i = 0; i < r->v.size() && i < a->v.size(); ++i) {
      if (r->v[i] != prev_r || a->v[i] != prev_a) {
        if (r->v[i] != 0 || a->v[i] != 0)
          ev.push_back(
              {r->t_us[i], "failsafe " + reason_name(r->v[i]) + " (action " + action_name(a->v[i]) + ")"});
        else
          ev.push_back({r->t_us[i], "failsafe cleared"});
      }
      prev_r = r->v[i];
      prev_a = a->v[i];
    }
  }
  if (const Series* armed = find(s, "ctl_armed")) {
    double prev = 0;
    for (std::size_t i = 0; i < armed->v.size(); ++i) {
      if (armed->v[i] != prev) ev.push_back({armed->t_us[i], armed->v[i] > 0.5 ? "armed" : "disarmed"});
      prev = armed->v[i];
    }
  }
  if (facts.run != nullptr && facts.run->controller_died_us >= 0)
    ev.push_back({facts.run->controller_died_us, "hil-controller died"});
  // Motors off and touchdown after the first fault (what the fault led to).
  if (const auto t0 = fault_start_us(sc, &facts, 0)) {
    Expectation probe;
    probe.fault = 0;
    for (const char* m : {"motors_off_delay", "touchdown_delay", "loss_of_control_delay"}) {
      probe.metric = m;
      const MetricValue v = fault_metric(sc, s, probe, &facts);
      if (!v.value) continue;
      const int64_t t = *t0 + static_cast<int64_t>(std::llround(*v.value * 1e6));
      std::string what = std::string(m) == "motors_off_delay"  ? "motors off (every ESC command 0)"
                         : std::string(m) == "touchdown_delay" ? "touchdown"
                                                               : "loss of control";
      if (std::string(m) == "touchdown_delay") {
        probe.metric = "touchdown_speed";
        if (const MetricValue sp = fault_metric(sc, s, probe, &facts); sp.value)
          what += " at " + fmt(*sp.value) + " m/s";
      }
      if (std::string(m) == "loss_of_control_delay") what += ": " + v.note.substr(0, v.note.find(", from"));
      ev.push_back({t, what});
    }
  }
  std::stable_sort(ev.begin(), ev.end(),
                   [](const RunEvent& x, const RunEvent& y) { return x.t_us < y.t_us; });
  return ev;
}

std::string failsafe_reason_name(int code) {
  // The wire's table (hil/dronecan/failsafe_codes.hpp), which the controller raises by.
  if (code == 0) return "none";
  const dronecan::FailsafeReasonInfo* r =
      code > 0 ? dronecan::failsafe_reason_info(static_cast<unsigned>(code)) : nullptr;
  return r ? std::string(r->name) : "reason " + std::to_string(code);
}

std::optional<int> failsafe_reason_code(const std::string& name) {
  for (const dronecan::FailsafeReasonInfo& r : dronecan::kFailsafeReasons)
    if (r.name == name) return static_cast<int>(r.reason);
  return std::nullopt;
}

std::optional<int> failsafe_action_code(const std::string& name) {
  for (const dronecan::FailsafeActionInfo& a : dronecan::kFailsafeActions)
    if (a.action != dronecan::FailsafeAction::kNone && a.name == name) return static_cast<int>(a.action);
  return std::nullopt;
}

std::string failsafe_action_names() {
  std::string list;
  for (const dronecan::FailsafeActionInfo& a : dronecan::kFailsafeActions)
    if (a.action != dronecan::FailsafeAction::kNone) list += (list.empty() ? "" : ", ") + std::string(a.name);
  return list;
}

}  // namespace hil::harness
