#include "evaluate.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fault_metrics.hpp"
#include "hil/bus/candump.hpp"
#include "hil/dronecan/node.hpp"
#include "metrics.hpp"

namespace hil::harness {
namespace {

constexpr uint8_t kWallFtFirstNode = preset::kWallFtFirstNode;
constexpr uint8_t kHandFtNode = preset::kHandFtNode;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string fmt_window(const Expectation& e) {
  char b[64];
  std::snprintf(b, sizeof b, "[%.4g, %.4g] s", static_cast<double>(e.t0_us) / 1e6,
                static_cast<double>(e.t1_us) / 1e6);
  return b;
}

int ft_index_of_node(uint8_t node) {
  if (node == kWallFtFirstNode) return 0;
  if (node >= 52) return node - 51;  // 52 → 1, 53 → 2, ...
  return -1;
}

const Series* find(const SeriesTable& t, const std::string& name) {
  const auto it = t.find(name);
  return it == t.end() || it->second.empty() ? nullptr : &it->second;
}

/// Ground-station state (mode and f_v) in effect at t, replaying the scripted commands.
struct GsState {
  std::optional<plant::GsMode> mode;
  plant::Vec3 f_v = plant::Vec3::Zero();
  std::optional<plant::Vec3> p_ref;
  double force_limit = 0.0;
};
GsState gs_at(const Scenario& sc, int64_t t_us) {
  GsState s;
  for (const auto& c : sc.world.ground_station) {
    if (c.t_us > t_us) break;
    if (c.mode) s.mode = c.mode;
    if (c.f_v_W_N) s.f_v = *c.f_v_W_N;
    if (c.p_ref_W_m) s.p_ref = c.p_ref_W_m;
    if (c.force_limit_N) s.force_limit = *c.force_limit_N;
  }
  return s;
}

double param(const Scenario& sc, std::string_view key) {
  return sc.params.get(*control::find_param(key));
}

std::array<double, 3> axis_ratio_kr_over_kv(const Scenario& sc) {
  std::array<double, 3> r{};
  const char* ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const double kr = param(sc, std::string("imp.") + ax[i] + ".kp");
    const double kv = param(sc, std::string("vm.") + ax[i] + ".stiffness");
    r[static_cast<std::size_t>(i)] = kv > 0 ? kr / kv : std::nan("");
  }
  return r;
}

Verdict judge_one(const Expectation& e, std::optional<double> v, const std::string& what,
                  const std::string& unit, std::optional<double> equals = std::nullopt) {
  Verdict r;
  r.expectation = &e;
  r.value = v;
  if (!v) {
    r.pass = false;
    r.detail = what + ": no value (" + (unit.empty() ? std::string("no data") : unit) + ")";
    return r;
  }
  std::string bound;
  bool ok = true;
  if (equals) {
    ok = *v == *equals;
    bound =
        "expected exactly " + fmt(*equals) + (e.equals_counter.empty() ? "" : " (" + e.equals_counter + ")");
  } else if (e.near) {
    const double tol = e.relative ? std::abs(*e.near) * e.tol : e.tol;
    ok = std::abs(*v - *e.near) <= tol;
    bound = "expected " + fmt(*e.near) + " ± " + (e.relative ? fmt(100 * e.tol) + "%" : fmt(e.tol));
  } else {
    if (e.min) ok = ok && *v >= *e.min;
    if (e.max) ok = ok && *v <= *e.max;
    if (e.min && e.max)
      bound = "expected in [" + fmt(*e.min) + ", " + fmt(*e.max) + "]";
    else if (e.min)
      bound = "expected >= " + fmt(*e.min);
    else
      bound = "expected <= " + fmt(*e.max);
  }
  r.pass = ok;
  r.detail = what + " = " + fmt(*v) + (unit.empty() || unit == "-" ? "" : " " + unit) + ", " + bound;
  return r;
}

}  // namespace

bool Judgement::all_pass() const {
  return std::all_of(verdicts.begin(), verdicts.end(), [](const Verdict& v) { return v.pass; });
}

SeriesTable read_truth_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the telemetry file");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty telemetry file");
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) names.push_back(c);
  }
  if (names.empty() || names[0] != "t_s") throw std::runtime_error(path + ":1: the first column must be t_s");
  SeriesTable t;
  std::vector<Series*> cols(names.size(), nullptr);
  for (std::size_t i = 1; i < names.size(); ++i) cols[i] = &t[names[i]];
  uint64_t ln = 1;
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty()) continue;
    const char* p = line.data();
    const char* end = p + line.size();
    int64_t t_us = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      double v = 0;
      const auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc())
        throw std::runtime_error(path + ":" + std::to_string(ln) + ": column " + names[i] +
                                 " is not a number");
      p = r.ptr;
      if (i + 1 < names.size()) {
        if (p == end || *p != ',')
          throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected " +
                                   std::to_string(names.size()) + " columns");
        ++p;
      }
      if (i == 0)
        t_us = static_cast<int64_t>(std::llround(v * 1e6));
      else
        cols[i]->push(t_us, v);
    }
  }
  return t;
}

namespace {

// The series decode_bus_series makes of the decoded messages, and the transfers per message type.
// Series are looked up by name once, when first needed, and then written through pointers
// (std::map keeps its elements in place): names are not built per frame.
class SeriesSink {
 public:
  SeriesSink(SeriesTable& t, uint8_t controller_node) : t_(t), controller_node_(controller_node) {}

  void on_message(const dronecan::Receiver::Event& ev, int64_t ts) {
    const uint8_t src = ev.transfer.can_id.source_node_id;
    if (const auto* m = std::get_if<dronecan::InteractionState>(&ev.message)) {
      ++count_[kState];
      if (src == controller_node_) on_state(*m);
    } else if (const auto* w = std::get_if<dronecan::Wrench>(&ev.message)) {
      ++count_[kWrench];
      on_wrench(*w, src);
    } else if (const auto* r = std::get_if<dronecan::RawCommand>(&ev.message)) {
      ++count_[kRawCommand];
      for (std::size_t i = 0; i < r->count && i < 4; ++i) {
        if (esc_cmd_[i] == nullptr) esc_cmd_[i] = &t_["esc_cmd" + std::to_string(i) + "_bus"];
        esc_cmd_[i]->push(ts, static_cast<double>(r->cmd[i]));
      }
    } else if (std::holds_alternative<dronecan::ImuSample>(ev.message)) {
      ++count_[kImu];
    } else if (std::holds_alternative<dronecan::MocapPose>(ev.message)) {
      ++count_[kMocap];
    } else if (std::holds_alternative<dronecan::NodeStatus>(ev.message)) {
      ++count_[kNodeStatus];
    } else if (std::holds_alternative<dronecan::EscStatus>(ev.message)) {
      ++count_[kEscStatus];
    } else if (std::holds_alternative<dronecan::InteractionCommand>(ev.message)) {
      ++count_[kCommand];
    }
  }

  /// Transfers per message type into summary.messages (a type that never came has no entry).
  void add_counts(BusLogSummary& summary) const {
    for (std::size_t k = 0; k < kKinds; ++k)
      if (count_[k] > 0) summary.messages[kKindNames[k]] += count_[k];
  }

 private:
  using Vec3 = std::array<Series*, 3>;
  Vec3 series3(const std::string& prefix, const char* suffix) {
    const char* ax[3] = {"x", "y", "z"};
    Vec3 v{};
    for (int i = 0; i < 3; ++i) v[static_cast<std::size_t>(i)] = &t_[prefix + ax[i] + suffix];
    return v;
  }
  static void push3(const Vec3& s, int64_t ts, const std::array<float, 3>& v) {
    for (std::size_t i = 0; i < 3; ++i) s[i]->push(ts, v[i]);
  }

  void on_state(const dronecan::InteractionState& m) {
    if (!state_)
      state_ = StateSeries{&t_["ctl_mode"],
                           &t_["ctl_armed"],
                           &t_["ctl_failsafe_action"],
                           &t_["ctl_failsafe_reason"],
                           series3("ctl_vm_", "_m"),
                           series3("ctl_vm_v", "_m_s"),
                           series3("ctl_fext_", "_N")};
    const int64_t tm = m.timestamp_us;
    state_->mode->push(tm, static_cast<double>(m.mode));
    state_->armed->push(tm, m.armed ? 1.0 : 0.0);
    state_->fs_action->push(tm, static_cast<double>(m.failsafe_action));
    state_->fs_reason->push(tm, static_cast<double>(m.failsafe_reason));
    push3(state_->p, tm, m.p_v_W);
    push3(state_->v, tm, m.v_v_W);
    push3(state_->f, tm, m.f_ext_W);
  }

  void on_wrench(const dronecan::Wrench& w, uint8_t src) {
    std::optional<WrenchSeries>& ws = wrench_[src & 0x7F];
    if (!ws) {
      std::string prefix;
      if (src == kHandFtNode)
        prefix = "hand_";
      else if (const int k = ft_index_of_node(src); k >= 0)
        prefix = "ft" + std::to_string(k) + "_";
      else
        return;
      ws = WrenchSeries{series3(prefix + "f", "_N"), series3(prefix + "t", "_N_m")};
    }
    const int64_t tm = w.timestamp_us;
    push3(ws->f, tm, w.force_S);
    push3(ws->t, tm, w.torque_S);
  }

  struct StateSeries {
    Series *mode, *armed, *fs_action, *fs_reason;
    Vec3 p, v, f;
  };
  struct WrenchSeries {
    Vec3 f, t;
  };
  enum Kind { kState, kWrench, kRawCommand, kImu, kMocap, kNodeStatus, kEscStatus, kCommand, kKinds };
  static constexpr const char* kKindNames[kKinds] = {
      "hil.interaction.State",       "hil.sensors.Wrench",     "uavcan.equipment.esc.RawCommand",
      "hil.sensors.ImuSample",       "hil.sensors.MocapPose",  "uavcan.protocol.NodeStatus",
      "uavcan.equipment.esc.Status", "hil.interaction.Command"};

  SeriesTable& t_;
  uint8_t controller_node_;
  std::optional<StateSeries> state_;
  std::array<std::optional<WrenchSeries>, 128> wrench_;  // by source node
  std::array<Series*, 4> esc_cmd_{};
  std::array<uint64_t, kKinds> count_{};
};

// What the receivers rejected, per bus and reason, into summary.rejected.
void add_rejections(const std::map<std::string, std::unique_ptr<dronecan::Receiver>, std::less<>>& rx,
                    BusLogSummary& summary) {
  for (const auto& [iface, r] : rx) {
    for (std::size_t i = 0; i < dronecan::kRxStatusCount; ++i) {
      const auto st = static_cast<dronecan::RxStatus>(i);
      if (dronecan::is_rejection(st) && r->rx_counters()[st] > 0)
        summary.rejected[iface + ": " + dronecan::to_string(st)] += r->rx_counters()[st];
    }
    for (std::size_t i = 1; i < dronecan::kDecodeStatusCount; ++i)
      if (r->decode_counters()[i] > 0)
        summary.rejected[iface + ": decode " + dronecan::to_string(static_cast<dronecan::DecodeStatus>(i))] +=
            r->decode_counters()[i];
  }
}

// The decoding of decode_bus_series over any source of frames: next(frame, iface) yields the frames
// in log order, false at the end. One receiver per bus.
template <class Next>
SeriesTable decode_frames(Next&& next, BusLogSummary& summary, uint8_t controller_node) {
  SeriesTable t;
  SeriesSink sink(t, controller_node);
  const bus::CanFrame* frame = nullptr;
  std::string_view iface;
  std::map<std::string, std::unique_ptr<dronecan::Receiver>, std::less<>> rx;
  while (next(frame, iface)) {
    ++summary.frames;
    auto it = rx.find(iface);
    if (it == rx.end()) {
      dronecan::Receiver::Config cfg;
      cfg.local_node_id = 0;
      cfg.transport = frame->fd() ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
      it = rx.emplace(std::string(iface), std::make_unique<dronecan::Receiver>(cfg)).first;
    }
    const auto& ev = it->second->on_frame(*frame, frame->timestamp_us);
    if (!ev.has_message()) continue;
    ++summary.transfers;
    sink.on_message(ev, frame->timestamp_us);
  }
  sink.add_counts(summary);
  add_rejections(rx, summary);
  return t;
}

}  // namespace

SeriesTable decode_bus_series(const std::string& bus_log, BusLogSummary& summary, uint8_t controller_node) {
  bus::CandumpReader reader(bus_log, bus::CandumpReader::Mode::kLenient);
  bus::CandumpRecord rec;
  SeriesTable t = decode_frames(
      [&](const bus::CanFrame*& f, std::string_view& iface) {
        if (!reader.next(rec)) return false;
        f = &rec.frame;
        iface = rec.iface();
        return true;
      },
      summary, controller_node);
  summary.bad_lines = reader.errors();
  return t;
}

SeriesTable decode_bus_series(const std::vector<MergedFrame>& frames, const std::vector<std::string>& labels,
                              BusLogSummary& summary, uint8_t controller_node) {
  std::size_t i = 0;
  return decode_frames(
      [&](const bus::CanFrame*& f, std::string_view& iface) {
        if (i == frames.size()) return false;
        f = &frames[i].frame;
        iface =
            frames[i].lane < labels.size() ? std::string_view(labels[frames[i].lane]) : std::string_view("?");
        ++i;
        return true;
      },
      summary, controller_node);
}

std::optional<SensedWall> sensed_wall(const Scenario& sc) {
  for (std::size_t i = 0; i < sc.world.walls.size(); ++i)
    if (sc.world.walls[i].ft_sensor) return SensedWall{i, 0};
  return std::nullopt;
}

std::optional<plant::Vec3> commanded_reference(const Scenario& sc, int64_t t_us) {
  return gs_at(sc, t_us).p_ref;
}

double applied_force_bound(const Scenario& sc, int64_t t_us) {
  // The controller's own rule (force_observer.hpp) on the parameters the harness gave it and the
  // ground station's bound in force at t.
  const control::ControllerConfig c = control::make_config(sc.params);
  const bool gains = c.fl.kp_r_N_m.minCoeff() > 0 && c.fl.kp_v_N_m.minCoeff() > 0;
  return control::applied_force_bound(gs_at(sc, t_us).force_limit, c.fl.max_force_N, c.fl.capacity_N, gains);
}

std::optional<double> predicted_contact_force(const Scenario& sc, int64_t t_us) {
  const auto wall = sensed_wall(sc);
  if (!wall) return std::nullopt;
  const GsState g = gs_at(sc, t_us);
  if (!g.mode || *g.mode != plant::GsMode::kInteraction) return std::nullopt;
  const auto r = axis_ratio_kr_over_kv(sc);
  const plant::Vec3 n = sc.world.walls[wall->wall].normal_W.normalized();
  // Steady state of eq. 20: K_p^r (p_r - p_v) = f_ext and K_p^v (p_v - p_r) = f_v per axis, so the
  // force on the vehicle is -diag(K_p^r/K_p^v) f_v; the wall pushes along +n. The controller never
  // lets it exceed the bound it applies.
  const plant::Vec3 f_ext(-r[0] * g.f_v.x(), -r[1] * g.f_v.y(), -r[2] * g.f_v.z());
  double f = n.dot(f_ext);
  const double bound = applied_force_bound(sc, t_us);
  if (bound > 0) f = std::min(f, bound);
  return f;
}

std::string predicted_contact_force_note(const Scenario& sc, int64_t t_us) {
  const GsState g = gs_at(sc, t_us);
  const control::ControllerConfig c = control::make_config(sc.params);
  const double bound = applied_force_bound(sc, t_us);
  std::string why = "(K_p^r/K_p^v)|f_v|";
  if (bound > 0) {
    why += " capped by the applied bound " + fmt(bound) + " N (";
    if (g.force_limit > 0 && g.force_limit <= bound)
      why += "the ground station's force_limit_N";
    else if (c.fl.max_force_N > 0 && c.fl.max_force_N <= bound)
      why += "fl.max_force";
    else
      why += "the vehicle's contact-force capacity";
    why += ")";
  }
  return why;
}

std::optional<plant::Vec3> predicted_rest_offset(const Scenario& sc, const SeriesTable& s) {
  if (sc.world.pushes.empty()) return std::nullopt;
  const plant::Vec3 d = sc.world.pushes.front().direction.normalized();
  // The impulse along d from the plant's truth push force.
  const Series* fx = find(s, "push_x_N");
  const Series* fy = find(s, "push_y_N");
  const Series* fz = find(s, "push_z_N");
  if (!fx || !fy || !fz) return std::nullopt;
  double impulse = 0;
  for (std::size_t i = 1; i < fx->v.size(); ++i) {
    const double dt = static_cast<double>(fx->t_us[i] - fx->t_us[i - 1]) / 1e6;
    const double a = d.x() * fx->v[i - 1] + d.y() * fy->v[i - 1] + d.z() * fz->v[i - 1];
    const double b = d.x() * fx->v[i] + d.y() * fy->v[i] + d.z() * fz->v[i];
    impulse += 0.5 * (a + b) * dt;
  }
  // Per axis: Δ = I / (K_d^r + c + (K_p^r/K_p^v) K_d^v); along a general direction, the axes add.
  const char* ax[3] = {"x", "y", "z"};
  plant::Vec3 disp = plant::Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const std::string a = ax[i];
    if (param(sc, "vm." + a + ".anchor") > 0) continue;  // anchored axes return to the anchor
    const double kdr = param(sc, "imp." + a + ".kd");
    const double kpr = param(sc, "imp." + a + ".kp");
    const double kpv = param(sc, "vm." + a + ".stiffness");
    const double kdv = param(sc, "vm." + a + ".damping_abs");
    const double c = sc.world.vehicle.drag_linear_N_s_m[i];
    disp[i] = d[i] * impulse / (kdr + c + (kpr / kpv) * kdv);
  }
  return disp;
}

std::optional<double> predicted_rest_displacement(const Scenario& sc, const SeriesTable& s) {
  const auto offset = predicted_rest_offset(sc, s);
  if (!offset) return std::nullopt;
  return sc.world.pushes.front().direction.normalized().dot(*offset);
}

Judgement judge(const Scenario& sc, const SeriesTable& series) {
  return judge(sc, series, nullptr);
}

Judgement judge(const Scenario& sc, const SeriesTable& series, const RunFacts* facts) {
  Judgement j;
  for (const auto& e : sc.expect) {
    if (!e.counter.empty()) {
      std::string why = "no reports of the run";
      const std::optional<double> v = facts ? lookup_counter(*facts, e.counter, why) : std::nullopt;
      std::optional<double> equals = e.equals;
      if (!e.equals_counter.empty()) {
        std::string why2 = "no reports of the run";
        equals = facts ? lookup_counter(*facts, e.equals_counter, why2) : std::nullopt;
        if (!equals) {
          Verdict bad;
          bad.expectation = &e;
          bad.value = v;
          bad.detail =
              "counter " + e.counter + ": the bound " + e.equals_counter + " has no value (" + why2 + ")";
          j.verdicts.push_back(std::move(bad));
          continue;
        }
      }
      j.verdicts.push_back(judge_one(e, v, "counter " + e.counter, v ? std::string() : why, equals));
      continue;
    }
    if (const MetricDef* def = find_metric(e.metric)) {
      MetricValue m = def->compute({sc, series, e, facts});
      const std::string what = def->windowed ? e.metric + " over " + fmt_window(e) : e.metric;
      Verdict v = judge_one(e, m.value, what, m.value ? m.unit : m.note);
      if (m.value) v.detail += " (" + m.note + ")";
      j.metrics.push_back(std::move(m));
      j.verdicts.push_back(std::move(v));
      continue;
    }
    const Series* s = find(series, e.metric);
    const std::string what = std::string(to_string(e.stat)) + " of " + e.metric + " over " + fmt_window(e);
    if (!s) {
      Verdict v;
      v.expectation = &e;
      v.detail = "no signal '" + e.metric + "' in this run's record";
      j.verdicts.push_back(std::move(v));
      continue;
    }
    j.verdicts.push_back(judge_one(e, window_stat(*s, e.stat, e.t0_us, e.t1_us), what, s->unit));
  }
  return j;
}

void add_derived_series(const Scenario& sc, SeriesTable& decoded) {
  const plant::WallParams* wall = nullptr;
  for (const auto& w : sc.world.walls)
    if (w.ft_sensor) {
      wall = &w;
      break;
    }
  if (wall == nullptr || !decoded.count("ctl_fext_x_N")) return;
  const plant::Vec3 n = wall->normal_W.normalized();
  const Series& x = decoded["ctl_fext_x_N"];
  const Series& y = decoded["ctl_fext_y_N"];
  const Series& z = decoded["ctl_fext_z_N"];
  Series out;
  for (std::size_t i = 0; i < x.v.size() && i < y.v.size() && i < z.v.size(); ++i)
    out.push(x.t_us[i], n.x() * x.v[i] + n.y() * y.v[i] + n.z() * z.v[i]);
  decoded["ctl_fext_normal_N"] = std::move(out);
}

std::vector<std::string> bus_signal_names(const Scenario& sc) {
  std::vector<std::string> n{"ctl_mode", "ctl_armed", "ctl_failsafe_action", "ctl_failsafe_reason"};
  for (const char* a : {"x", "y", "z"}) n.push_back(std::string("ctl_vm_") + a + "_m");
  for (const char* a : {"x", "y", "z"}) n.push_back(std::string("ctl_vm_v") + a + "_m_s");
  for (const char* a : {"x", "y", "z"}) n.push_back(std::string("ctl_fext_") + a + "_N");
  auto wrench = [&](const std::string& prefix) {
    for (const char* a : {"x", "y", "z"}) n.push_back(prefix + "f" + a + "_N");
    for (const char* a : {"x", "y", "z"}) n.push_back(prefix + "t" + a + "_N_m");
  };
  int sensors = 0;
  for (const auto& w : sc.world.walls)
    if (w.ft_sensor) wrench("ft" + std::to_string(sensors++) + "_");
  if (sc.world.hand_ft) wrench("hand_");
  for (int i = 0; i < 4; ++i) n.push_back("esc_cmd" + std::to_string(i) + "_bus");
  if (sensed_wall(sc)) n.emplace_back("ctl_fext_normal_N");
  return n;
}

bool is_bus_signal(std::string_view name) {
  auto digits_then = [&](std::size_t from, std::string_view rest) {
    std::size_t i = from;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
    return i > from && name.substr(i).starts_with(rest);
  };
  return name.starts_with("ctl_") || name.starts_with("hand_") ||
         (name.starts_with("ft") && digits_then(2, "_")) ||
         (name.starts_with("esc_cmd") && digits_then(7, "_bus") && name.ends_with("_bus"));
}

std::optional<std::string> needs_beyond_bus(const Expectation& e) {
  if (!e.counter.empty()) {
    if (e.counter.starts_with("bus.") && (e.equals_counter.empty() || e.equals_counter.starts_with("bus.")))
      return std::nullopt;
    return "a counter of the processes' reports";
  }
  if (const MetricDef* def = find_metric(e.metric)) {
    if (def->needs == MetricNeeds::kBus) return std::nullopt;
    return std::string(to_string(def->needs));
  }
  if (is_bus_signal(e.metric)) return std::nullopt;
  return "the plant's ground truth (signal " + e.metric + " is not decoded from the bus)";
}

}  // namespace hil::harness
