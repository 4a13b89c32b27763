#include "metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "fault_metrics.hpp"

namespace hil::harness {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

const Series* find(const SeriesTable& t, const std::string& name) {
  const auto it = t.find(name);
  return it == t.end() || it->second.empty() ? nullptr : &it->second;
}

MetricValue missing(std::string_view name, std::string_view unit, std::string why) {
  return {std::string(name), std::string(unit), std::nullopt, std::move(why)};
}

/// The F/T normal force of the first wall with a sensor: the column ft<i>_fz_N.
std::string ft_normal_column(const SensedWall& w) {
  return "ft" + std::to_string(w.sensor) + "_fz_N";
}

/// The wall a truth metric looks at: the first with an F/T sensor, else wall 0.
std::size_t pressed_wall(const Scenario& sc) {
  const auto w = sensed_wall(sc);
  return w ? w->wall : 0;
}

// --- metrics of the wall F/T sensor (bus) ---

/// The wall F/T normal force series, or why there is none (`unit` names the missing value's unit).
const Series* ft_normal(const MetricInputs& in, std::string_view name, std::string_view unit,
                        std::string& column, std::optional<MetricValue>& why) {
  const auto wall = sensed_wall(in.sc);
  if (!wall) {
    why = missing(name, unit, "no wall with an F/T sensor");
    return nullptr;
  }
  column = ft_normal_column(*wall);
  const Series* f = find(in.series, column);
  if (!f) why = missing(name, unit, "no F/T readings in the bus log");
  return f;
}

MetricValue contact_force(const MetricInputs& in) {
  constexpr std::string_view kName = "contact_force";
  std::string col;
  std::optional<MetricValue> why;
  const Series* f = ft_normal(in, kName, "N", col, why);
  if (!f) return *why;
  return {std::string(kName), "N", window_stat(*f, Stat::kMean, in.e.t0_us, in.e.t1_us), "mean of " + col};
}

MetricValue peak_contact_force(const MetricInputs& in) {
  constexpr std::string_view kName = "peak_contact_force";
  std::string col;
  std::optional<MetricValue> why;
  const Series* f = ft_normal(in, kName, "N", col, why);
  if (!f) return *why;
  return {std::string(kName), "N", window_stat(*f, Stat::kMax, in.e.t0_us, in.e.t1_us), "max of " + col};
}

MetricValue contact_force_error(const MetricInputs& in) {
  constexpr std::string_view kName = "contact_force_error";
  std::string col;
  std::optional<MetricValue> why;
  const Series* f = ft_normal(in, kName, "N", col, why);
  if (!f) return *why;
  const auto mean = window_stat(*f, Stat::kMean, in.e.t0_us, in.e.t1_us);
  const auto pred = predicted_contact_force(in.sc, in.e.t0_us);
  if (!pred || *pred <= 0)
    return missing(kName, "-", "no virtual force toward the wall is commanded at the window start");
  if (!mean) return missing(kName, "-", "no F/T readings in the window");
  return {std::string(kName), "-", std::abs(*mean - *pred) / *pred,
          "|mean " + col + " (" + fmt(*mean) + " N) - closed form (" + fmt(*pred) + " N)| / " + fmt(*pred) +
              "; closed form " + predicted_contact_force_note(in.sc, in.e.t0_us)};
}

/// RMS over the controller's State times in the window of (n . f_ext estimate) - reference, where
/// `reference` is a series of the force the vehicle applies along -n; nullopt with no sample.
std::optional<double> estimate_rms(const MetricInputs& in, const Series& reference, const plant::Vec3& n,
                                   const Series& ex, const Series& ey, const Series& ez) {
  double acc = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < ex.v.size(); ++i) {
    const int64_t t = ex.t_us[i];
    if (t < in.e.t0_us || t > in.e.t1_us) continue;
    const auto ft = value_at(reference, t);
    const auto y = value_at(ey, t);
    const auto z = value_at(ez, t);
    if (!ft || !y || !z) continue;
    // The wall pushes the vehicle along +n with the force the vehicle applies to the wall (ft).
    const double est = n.x() * ex.v[i] + n.y() * *y + n.z() * *z;
    acc += (est - *ft) * (est - *ft);
    ++k;
  }
  if (k == 0) return std::nullopt;
  return std::sqrt(acc / static_cast<double>(k));
}

MetricValue force_estimate_error(const MetricInputs& in) {
  constexpr std::string_view kName = "force_estimate_error";
  const auto wall = sensed_wall(in.sc);
  if (!wall) return missing(kName, "N", "no wall with an F/T sensor");
  const std::string col = ft_normal_column(*wall);
  const Series* f = find(in.series, col);
  const plant::Vec3 n = in.sc.world.walls[wall->wall].normal_W.normalized();
  const Series* ex = find(in.series, "ctl_fext_x_N");
  const Series* ey = find(in.series, "ctl_fext_y_N");
  const Series* ez = find(in.series, "ctl_fext_z_N");
  if (!f || !ex || !ey || !ez)
    return missing(kName, "N", "no F/T readings or no controller state in the bus log");
  const auto rms = estimate_rms(in, *f, n, *ex, *ey, *ez);
  if (!rms) return missing(kName, "N", "no controller state in the window");
  return {std::string(kName), "N", *rms,
          "RMS of (n . f_ext estimate) - " + col + " at the controller's state times"};
}

// --- metrics of the plant's ground truth ---

MetricValue force_estimate_rel_error(const MetricInputs& in) {
  constexpr std::string_view kName = "force_estimate_rel_error";
  const auto wall = sensed_wall(in.sc);
  if (!wall) return missing(kName, "-", "no wall with an F/T sensor");
  // The F/T truth: the sensor's noiseless input, the force the vehicle applies along z_S = -n.
  const std::string col = "wall" + std::to_string(wall->wall) + "_ft_fz_N";
  const Series* f = find(in.series, col);
  const plant::Vec3 n = in.sc.world.walls[wall->wall].normal_W.normalized();
  const Series* ex = find(in.series, "ctl_fext_x_N");
  const Series* ey = find(in.series, "ctl_fext_y_N");
  const Series* ez = find(in.series, "ctl_fext_z_N");
  if (!f || !ex || !ey || !ez) return missing(kName, "-", "no F/T truth or no controller state");
  const auto mean = window_stat(*f, Stat::kMean, in.e.t0_us, in.e.t1_us);
  if (!mean || *mean <= 0) return missing(kName, "-", "no contact force in the window");
  const auto rms = estimate_rms(in, *f, n, *ex, *ey, *ez);
  if (!rms) return missing(kName, "-", "no controller state in the window");
  return {
      std::string(kName), "-", *rms / *mean,
      "RMS of (n . f_ext estimate) - " + col + " (" + fmt(*rms) + " N) over its mean (" + fmt(*mean) + " N)"};
}

MetricValue max_penetration(const MetricInputs& in) {
  constexpr std::string_view kName = "max_penetration";
  // The wall being pressed (the first with an F/T sensor), else the deepest of all walls.
  const auto wall = sensed_wall(in.sc);
  const std::string col = wall ? "wall" + std::to_string(wall->wall) + "_penetration_m" : "penetration_m";
  const Series* p = find(in.series, col);
  if (!p) return missing(kName, "m", "no " + col + " in the truth");
  return {std::string(kName), "m", window_stat(*p, Stat::kMax, in.e.t0_us, in.e.t1_us), "max of " + col};
}

MetricValue contact_losses(const MetricInputs& in) {
  constexpr std::string_view kName = "contact_losses";
  if (in.sc.world.walls.empty()) return missing(kName, "-", "no wall");
  const std::string col = "wall" + std::to_string(pressed_wall(in.sc)) + "_contact";
  const Series* c = find(in.series, col);
  if (!c) return missing(kName, "-", "no " + col + " in the truth");
  double losses = 0;
  bool prev = false, first = true;
  for (std::size_t i = 0; i < c->v.size(); ++i) {
    if (c->t_us[i] < in.e.t0_us || c->t_us[i] > in.e.t1_us) continue;
    const bool on = c->v[i] > 0.5;
    if (!first && prev && !on) losses += 1;
    prev = on;
    first = false;
  }
  return {std::string(kName), "-", losses, "contact-to-no-contact transitions of " + col};
}

MetricValue settling_time(const MetricInputs& in) {
  constexpr std::string_view kName = "settling_time";
  if (in.sc.world.walls.empty()) return missing(kName, "s", "no wall");
  const std::string col = "wall" + std::to_string(pressed_wall(in.sc)) + "_fn_N";
  const Series* f = find(in.series, col);
  if (!f) return missing(kName, "s", "no " + col + " in the truth");
  const auto final_mean = window_stat(*f, Stat::kMean, in.e.t0_us, in.e.t1_us);
  std::optional<int64_t> first_contact;
  for (std::size_t i = 0; i < f->v.size(); ++i)
    if (f->v[i] > 0) {
      first_contact = f->t_us[i];
      break;
    }
  if (!first_contact || !final_mean || *final_mean <= 0) return missing(kName, "s", "no contact");
  const double band = 0.05 * *final_mean;
  int64_t settled = *first_contact;
  for (std::size_t i = 0; i < f->v.size() && f->t_us[i] <= in.e.t1_us; ++i)
    if (f->t_us[i] >= *first_contact && std::abs(f->v[i] - *final_mean) > band) settled = f->t_us[i];
  return {std::string(kName), "s", static_cast<double>(settled - *first_contact) / 1e6,
          "from first contact (" + fmt(static_cast<double>(*first_contact) / 1e6) + " s) until " + col +
              " stays within 5% of its mean over the window"};
}

MetricValue contact_time(const MetricInputs& in) {
  constexpr std::string_view kName = "contact_time";
  if (in.sc.world.walls.empty()) return missing(kName, "s", "no wall");
  const std::string col = "wall" + std::to_string(pressed_wall(in.sc)) + "_fn_N";
  const Series* f = find(in.series, col);
  if (!f) return missing(kName, "s", "no " + col + " in the truth");
  for (std::size_t i = 0; i < f->v.size(); ++i)
    if (f->t_us[i] >= in.e.t0_us && f->t_us[i] <= in.e.t1_us && f->v[i] > 0)
      return {std::string(kName), "s", static_cast<double>(f->t_us[i]) / 1e6,
              "first sample of " + col + " > 0 in the window"};
  return missing(kName, "s", "no contact in the window");
}

/// The vehicle's displacement along the first push, from the 0.5 s before it to the window.
std::optional<double> displacement_along_push(const MetricInputs& in, std::string_view name,
                                              std::optional<MetricValue>& why) {
  if (in.sc.world.pushes.empty()) {
    why = missing(name, "m", "no push");
    return std::nullopt;
  }
  const auto& push = in.sc.world.pushes.front();
  const plant::Vec3 d = push.direction.normalized();
  const Series* px = find(in.series, "p_x_m");
  const Series* py = find(in.series, "p_y_m");
  const Series* pz = find(in.series, "p_z_m");
  if (!px || !py || !pz) {
    why = missing(name, "m", "no position in the truth");
    return std::nullopt;
  }
  const int64_t b0 = std::max<int64_t>(0, push.start_us - 500000);
  const auto x0 = window_stat(*px, Stat::kMean, b0, push.start_us);
  const auto y0 = window_stat(*py, Stat::kMean, b0, push.start_us);
  const auto z0 = window_stat(*pz, Stat::kMean, b0, push.start_us);
  const auto x1 = window_stat(*px, Stat::kMean, in.e.t0_us, in.e.t1_us);
  const auto y1 = window_stat(*py, Stat::kMean, in.e.t0_us, in.e.t1_us);
  const auto z1 = window_stat(*pz, Stat::kMean, in.e.t0_us, in.e.t1_us);
  if (!x0 || !x1 || !y0 || !y1 || !z0 || !z1) {
    why = missing(name, "m", "no position before the push or in the window");
    return std::nullopt;
  }
  return d.x() * (*x1 - *x0) + d.y() * (*y1 - *y0) + d.z() * (*z1 - *z0);
}

MetricValue rest_displacement(const MetricInputs& in) {
  constexpr std::string_view kName = "rest_displacement";
  std::optional<MetricValue> why;
  const auto disp = displacement_along_push(in, kName, why);
  if (!disp) return *why;
  return {std::string(kName), "m", *disp,
          "mean position in the window minus before the push, along the push"};
}

MetricValue rest_displacement_error(const MetricInputs& in) {
  constexpr std::string_view kName = "rest_displacement_error";
  std::optional<MetricValue> why;
  const auto disp = displacement_along_push(in, kName, why);
  if (!disp) return *why;
  const auto pred = predicted_rest_displacement(in.sc, in.series);
  if (!pred || *pred == 0)
    return missing(kName, "-", "no closed form (no push impulse, or an anchor on the push axis)");
  std::string note = "|";  // appended piecewise: GCC 12 warns (-Wrestrict) on one long "|" + ... chain
  note += fmt(*disp) + " m - closed form " + fmt(*pred) + " m| / " + fmt(std::abs(*pred));
  return {std::string(kName), "-", std::abs(*disp - *pred) / std::abs(*pred), note};
}

MetricValue position_error(const MetricInputs& in) {
  constexpr std::string_view kName = "position_error";
  const Series* px = find(in.series, "p_x_m");
  const Series* py = find(in.series, "p_y_m");
  const Series* pz = find(in.series, "p_z_m");
  if (!px || !py || !pz) return missing(kName, "m", "no position in the truth");
  double acc = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < px->v.size(); ++i) {
    const int64_t t = px->t_us[i];
    if (t < in.e.t0_us || t > in.e.t1_us) continue;
    const auto ref = commanded_reference(in.sc, t);
    if (!ref) continue;
    const double dx = px->v[i] - ref->x(), dy = py->v[i] - ref->y(), dz = pz->v[i] - ref->z();
    acc += dx * dx + dy * dy + dz * dz;
    ++k;
  }
  if (k == 0) return missing(kName, "m", "no reference commanded in the window");
  return {std::string(kName), "m", std::sqrt(acc / static_cast<double>(k)),
          "RMS |p - p_ref| over the window"};
}

// --- metrics of the fault record (fault_metrics.hpp computes them) ---

MetricValue of_fault_record(const MetricInputs& in) {
  return fault_metric(in.sc, in.series, in.e, in.facts);
}

using N = MetricNeeds;
constexpr std::string_view kWrench = "hil.sensors.Wrench";
constexpr std::string_view kState = "hil.interaction.State";

// clang-format off
constexpr std::array<MetricDef, 20> kRegistry{{
    {"contact_force_error", "-",
     "relative error of the mean wall F/T normal force against the closed form (K_p^r/K_p^v)|f_v|, capped by "
     "the force bound the controller applies",
     N::kBus, "ft<i>_fz_N of the first wall with an F/T sensor; the scenario's ground_station commands and controller parameters", kWrench, true, false, contact_force_error},
    {"contact_force", "N", "mean wall F/T normal force (the force the vehicle applies to the wall)",
     N::kBus, "ft<i>_fz_N of the first wall with an F/T sensor", kWrench, true, false, contact_force},
    {"peak_contact_force", "N", "largest wall F/T normal force",
     N::kBus, "ft<i>_fz_N of the first wall with an F/T sensor", kWrench, true, false, peak_contact_force},
    {"max_penetration", "m",
     "largest penetration into the wall with the F/T sensor (any wall without one; plant truth)",
     N::kTruth, "wall<w>_penetration_m (else penetration_m)", "", true, false, max_penetration},
    {"contact_losses", "-", "times the contact opened after first being made (plant truth)",
     N::kTruth, "wall<w>_contact", "", true, false, contact_losses},
    {"settling_time", "s", "from first contact until the wall force stays within 5% of its final mean",
     N::kTruth, "wall<w>_fn_N", "", true, false, settling_time},
    {"contact_time", "s", "time of the first contact with the pressed wall within the window (plant truth)",
     N::kTruth, "wall<w>_fn_N", "", true, false, contact_time},
    {"force_estimate_error", "N", "RMS of the controller's estimated contact force minus the wall F/T",
     N::kBus, "ft<i>_fz_N, ctl_fext_x_N, ctl_fext_y_N, ctl_fext_z_N", "hil.sensors.Wrench, hil.interaction.State", true, false, force_estimate_error},
    {"force_estimate_rel_error", "-",
     "RMS of the controller's estimated contact force minus the F/T truth (the sensor's noiseless input), "
     "over the truth's mean",
     N::kTruth, "wall<w>_ft_fz_N (truth), ctl_fext_x_N, ctl_fext_y_N, ctl_fext_z_N", kState, true, false, force_estimate_rel_error},
    {"rest_displacement", "m", "displacement of the vehicle along the push, from before it to the end",
     N::kTruth, "p_x_m, p_y_m, p_z_m; the scenario's first push", "", true, false, rest_displacement},
    {"rest_displacement_error", "-", "relative error of rest_displacement against the closed form",
     N::kTruth, "p_x_m, p_y_m, p_z_m, push_x_N, push_y_N, push_z_N; the controller parameters", "", true, false, rest_displacement_error},
    {"position_error", "m", "RMS distance of the vehicle from the commanded reference",
     N::kTruth, "p_x_m, p_y_m, p_z_m; the ground_station p_ref_W_m commands", "", true, false, position_error},
    // Fault metrics: times are measured from the start of fault `fault` (its at_s; for a process
    // fault, when the harness sent the signal).
    {"failsafe_delay", "s",
     "from the fault to the first controller State with failsafe `reason` (and `action`, if given)",
     N::kFaultRecord, "ctl_failsafe_reason, ctl_failsafe_action", kState, false, true, of_fault_record},
    {"disarm_delay", "s", "from the fault to the first controller State that says disarmed",
     N::kFaultRecord, "ctl_armed", kState, false, true, of_fault_record},
    {"motors_off_delay", "s",
     "from the fault to the first instant every ESC's latched command is 0 (plant truth)",
     N::kFaultRecord, "esc_cmd0 .. esc_cmd3 (truth)", "", false, true, of_fault_record},
    {"touchdown_delay", "s",
     "from the fault to the first contact with a floor (a wall whose normal points up)",
     N::kFaultRecord, "wall<w>_contact, v_x_m_s, v_y_m_s, v_z_m_s (truth)", "", false, true, of_fault_record},
    {"touchdown_speed", "m/s",
     "speed of the vehicle at that first floor contact (a landing is slow, a fall is not)",
     N::kFaultRecord, "wall<w>_contact, v_x_m_s, v_y_m_s, v_z_m_s (truth)", "", false, true, of_fault_record},
    {"loss_of_control_delay", "s",
     "from the fault to the first instant the vehicle is tilted more than 60 deg or hits a floor faster than "
     "2 m/s",
     N::kFaultRecord, "q_x, q_y, wall<w>_contact, v_x_m_s, v_y_m_s, v_z_m_s (truth)", "", false, true, of_fault_record},
    {"fault_applied_at", "s",
     "simulated time at which the fault first acted (the plant's injector, or the harness's signal)",
     N::kFaultRecord, "the plant's report (faults.entries.<k>.first_applied_us)", "", false, true, of_fault_record},
    {"controller_died_at", "s",
     "simulated time at which the harness saw hil-controller exit (none if it did not)",
     N::kFaultRecord, "the run's outcome", "", false, false, of_fault_record},
}};
// clang-format on

}  // namespace

std::string_view to_string(MetricNeeds n) {
  switch (n) {
    case MetricNeeds::kBus: return "bus signals";
    case MetricNeeds::kTruth: return "the plant's ground truth";
    case MetricNeeds::kFaultRecord: return "the run's fault record";
  }
  return "?";
}

std::span<const MetricDef> metric_registry() {
  return kRegistry;
}

const MetricDef* find_metric(std::string_view name) {
  const auto it =
      std::find_if(kRegistry.begin(), kRegistry.end(), [&](const MetricDef& m) { return m.name == name; });
  return it == kRegistry.end() ? nullptr : &*it;
}

bool is_builtin_metric(std::string_view name) {
  return find_metric(name) != nullptr;
}

}  // namespace hil::harness
