#include "hil/control/params.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hil/control/vehicle_controller.hpp"

namespace hil::control {

namespace {

constexpr std::array<ParamSpec, kParamCount> kTable{{
#define HIL_X(id, key, unit, def, lo, hi, kind, meaning) \
  ParamSpec{ParamId::id, key, unit, def, lo, hi, ParamKind::kind, meaning, safe_in_flight(ParamId::id)},
    HIL_CONTROL_PARAMS(HIL_X)
#undef HIL_X
}};

int64_t seconds_to_us(double s) {
  return static_cast<int64_t>(std::llround(s * 1e6));
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::span<const ParamSpec> param_table() {
  return kTable;
}

const ParamSpec& spec(ParamId id) {
  return kTable[static_cast<size_t>(id)];
}

std::optional<ParamId> find_param(std::string_view key) {
  for (const auto& s : kTable)
    if (s.key == key) return s.id;
  return std::nullopt;
}

std::optional<int> choice_index(const ParamSpec& s, std::string_view name) {
  std::string_view rest = s.unit;
  int i = 0;
  while (true) {
    const size_t bar = rest.find('|');
    if (rest.substr(0, bar) == name) return i;
    if (bar == std::string_view::npos) return std::nullopt;
    rest.remove_prefix(bar + 1);
    ++i;
  }
}

std::string format_value(const ParamSpec& s, double v) {
  if (s.kind == ParamKind::kChoice) {
    std::string_view rest = s.unit;
    for (int i = 0;; ++i) {
      const size_t bar = rest.find('|');
      if (i == static_cast<int>(v)) return std::string(rest.substr(0, bar));
      if (bar == std::string_view::npos) break;
      rest.remove_prefix(bar + 1);
    }
  }
  return number(v);
}

std::string check_value(const ParamSpec& s, double v) {
  if (!std::isfinite(v)) return "is not a finite number";
  if (s.kind != ParamKind::kReal && v != std::round(v)) return "must be an integer";
  if (v < s.min || v > s.max) {
    if (s.kind == ParamKind::kChoice) return "must be one of " + std::string(s.unit);
    return "= " + number(v) + " is out of range [" + number(s.min) + ", " + number(s.max) + "] " +
           std::string(s.unit);
  }
  return {};
}

uint64_t params_fingerprint() {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  auto add = [&h](std::string_view bytes) {
    for (const char c : bytes) {
      h ^= static_cast<uint8_t>(c);
      h *= 0x100000001b3ULL;
    }
  };
  char buf[128];
  for (const auto& s : kTable) {
    std::snprintf(buf, sizeof buf, "|%d|%.17g|%.17g|%.17g|%d\n", static_cast<int>(s.kind), s.default_value,
                  s.min, s.max, s.safe_in_flight ? 1 : 0);
    add(s.key);
    add("|");
    add(s.unit);
    add(buf);
  }
  return h;
}

ParamValues::ParamValues() {
  for (const auto& s : kTable) v_[static_cast<size_t>(s.id)] = s.default_value;
}

void ParamValues::set(ParamId id, double v) {
  const ParamSpec& s = spec(id);
  const std::string why = check_value(s, v);
  if (!why.empty()) throw std::invalid_argument("parameter '" + std::string(s.key) + "' " + why);
  v_[static_cast<size_t>(id)] = v;
}

std::string params_table_text(const ParamValues* current) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-28s %-18s %12s %12s %12s%s  %s\n", "key", "unit", "default", "min",
                "max", current ? "        value" : "", "meaning");
  out += line;
  for (const auto& s : kTable) {
    const std::string unit = s.kind == ParamKind::kChoice ? "(choice)" : std::string(s.unit);
    std::string value;
    if (current) {
      char vb[64];
      std::snprintf(vb, sizeof vb, " %12s", format_value(s, current->get(s.id)).c_str());
      value = vb;
    }
    std::string meaning(s.meaning);
    if (s.kind == ParamKind::kChoice) meaning += " [" + std::string(s.unit) + "]";
    std::snprintf(line, sizeof line, "%-28.*s %-18s %12s %12s %12s%s  %s\n", static_cast<int>(s.key.size()),
                  s.key.data(), unit.c_str(), format_value(s, s.default_value).c_str(),
                  format_value(s, s.min).c_str(), format_value(s, s.max).c_str(), value.c_str(),
                  meaning.c_str());
    out += line;
  }
  try {
    const std::string a = authority_text(make_config(current ? *current : ParamValues{}));
    out += '\n';
    out += a;
  } catch (const std::invalid_argument& e) {
    out += "\nderived authority: none (";
    out += e.what();
    out += ")\n";
  }
  return out;
}

std::string authority_text(const ControllerConfig& c) {
  const Authority& a = c.authority;
  auto n3 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  std::string out = "derived authority (authority.hpp; every limit with 80% headroom):\n";
  out += "  rotor moment authority at hover (roll, pitch, yaw): " + n3(a.moment_hover_N_m.x()) + ", " +
         n3(a.moment_hover_N_m.y()) + ", " + n3(a.moment_hover_N_m.z()) + " N*m\n";
  out += "  attitude integral bound (roll, pitch, yaw):         " + n3(a.integral_limit_N_m.x()) + ", " +
         n3(a.integral_limit_N_m.y()) + ", " + n3(a.integral_limit_N_m.z()) + " N*m\n";
  out += "  contact point F_e (body FRD):                        (" + n3(c.contact_B_m.x()) + ", " +
         n3(c.contact_B_m.y()) + ", " + n3(c.contact_B_m.z()) + ") m\n";
  out += "  contact-force capacity:                             " + n3(a.capacity_N) + " N (tilt " +
         n3(a.at_capacity.tilt_rad) + " rad, thrust " + n3(a.at_capacity.thrust_N) + " N, contact moment (" +
         n3(a.at_capacity.moment_B_N_m.x()) + ", " + n3(a.at_capacity.moment_B_N_m.y()) + ", " +
         n3(a.at_capacity.moment_B_N_m.z()) + ") N*m)\n";
  out += "  limited by " + a.limited_by + "\n";
  out += "  force bound applied: " +
         (c.fl.max_force_N > 0 ? "fl.max_force = " + n3(c.fl.max_force_N) + " N"
                               : std::string("the capacity (fl.max_force = 0)")) +
         ", or a smaller operator bound\n";
  return out;
}

ControllerConfig make_config(const ParamValues& pv) {
  for (const auto& s : kTable) {
    const std::string why = check_value(s, pv.get(s.id));
    if (!why.empty()) throw std::invalid_argument("parameter '" + std::string(s.key) + "' " + why);
  }
  auto g = [&](ParamId id) { return pv.get(id); };
  using P = ParamId;
  ControllerConfig c{};
  c.mass_kg = g(P::vehicle_mass);
  c.gravity_m_s2 = g(P::vehicle_gravity);
  c.contact_B_m = Vec3(g(P::vehicle_contact_x), g(P::vehicle_contact_y), g(P::vehicle_contact_z));

  c.est.gravity_m_s2 = c.gravity_m_s2;
  c.est.att_gain_1_s = g(P::est_att_gain);
  c.est.gyro_bias_gain_1_s2 = g(P::est_bias_gain);
  c.est.pos_bandwidth_rad_s = g(P::est_pos_bw);
  c.est.accel_bias_bandwidth_rad_s = g(P::est_accel_bias_bw);
  c.est.mocap_period_s = g(P::est_mocap_period);
  c.est.max_mocap_age_s = g(P::est_mocap_max_age);
  c.est.imu_period_s = g(P::est_imu_period);
  c.est.max_imu_dt_s = g(P::est_max_imu_dt);
  if ((2.0 * c.est.pos_bandwidth_rad_s + c.est.accel_bias_bandwidth_rad_s) * c.est.mocap_period_s >= 1.0)
    throw std::invalid_argument(
        "parameters 'est.pos_bandwidth', 'est.accel_bias_bandwidth' and 'est.mocap_period': need "
        "(2*pos_bandwidth + accel_bias_bandwidth)*period < 1");
  if (Estimator::kHistory * c.est.imu_period_s < c.est.max_mocap_age_s)
    throw std::invalid_argument("parameter 'est.mocap_max_age' exceeds 128 periods of 'est.imu_period'");

  c.coupling = g(P::vm_coupling) == 0 ? Coupling::kQuadrotor : Coupling::kGeneric;
  const P vm_ids[3][5] = {
      {P::vm_x_mass, P::vm_x_stiffness, P::vm_x_damping_abs, P::vm_x_damping_rel, P::vm_x_anchor},
      {P::vm_y_mass, P::vm_y_stiffness, P::vm_y_damping_abs, P::vm_y_damping_rel, P::vm_y_anchor},
      {P::vm_z_mass, P::vm_z_stiffness, P::vm_z_damping_abs, P::vm_z_damping_rel, P::vm_z_anchor}};
  for (size_t i = 0; i < 3; ++i)
    c.vm[i] = {g(vm_ids[i][0]), g(vm_ids[i][1]), g(vm_ids[i][2]), g(vm_ids[i][3]), g(vm_ids[i][4])};
  c.f_v_max_N = g(P::vm_f_v_max);
  c.imp[0] = {g(P::imp_x_kp), g(P::imp_x_kd)};
  c.imp[1] = {g(P::imp_y_kp), g(P::imp_y_kd)};
  c.imp[2] = {g(P::imp_z_kp), g(P::imp_z_kd)};

  const P rx[4] = {P::rotor0_x, P::rotor1_x, P::rotor2_x, P::rotor3_x};
  const P ry[4] = {P::rotor0_y, P::rotor1_y, P::rotor2_y, P::rotor3_y};
  const P rs[4] = {P::rotor0_spin, P::rotor1_spin, P::rotor2_spin, P::rotor3_spin};
  for (size_t i = 0; i < 4; ++i) {
    c.rotor.x_m[i] = g(rx[i]);
    c.rotor.y_m[i] = g(ry[i]);
    c.rotor.spin[i] = static_cast<int>(g(rs[i]));
    if (c.rotor.spin[i] == 0)
      throw std::invalid_argument("parameter '" + std::string(spec(rs[i]).key) + "' must be +1 or -1");
  }
  c.rotor.k_f = g(P::rotor_k_f);
  c.rotor.k_m = g(P::rotor_k_m);
  c.rotor.omega_max_rad_s = g(P::rotor_omega_max);
  c.rotor.omega_min_armed_rad_s = g(P::rotor_omega_min);
  if (c.rotor.omega_min_armed_rad_s >= c.rotor.omega_max_rad_s)
    throw std::invalid_argument("parameter 'rotor.omega_min_armed' must be below 'rotor.omega_max'");

  c.thrust.mass_kg = c.mass_kg;
  c.thrust.gravity_m_s2 = c.gravity_m_s2;
  c.thrust.tilt_max_rad = g(P::thrust_tilt_max);
  c.thrust.thrust_min_N = g(P::thrust_min);
  c.thrust.thrust_max_N = thrust_max_N(g(P::thrust_max_fraction), c.rotor.k_f, c.rotor.omega_max_rad_s);
  c.thrust.singular_thrust_N = g(P::thrust_singular);
  if (c.thrust.thrust_max_N <= c.mass_kg * c.gravity_m_s2)
    throw std::invalid_argument(
        "parameters 'thrust.max_fraction', 'rotor.k_f', 'rotor.omega_max': maximum thrust does not lift "
        "'vehicle.mass'");
  if (c.thrust.thrust_min_N >= c.thrust.thrust_max_N)
    throw std::invalid_argument("parameter 'thrust.min' must be below the maximum thrust");

  c.att.inertia_kg_m2 = Vec3(g(P::vehicle_ixx), g(P::vehicle_iyy), g(P::vehicle_izz));
  c.att.omega_n_roll_pitch_rad_s = g(P::att_wn_rp);
  c.att.omega_n_yaw_rad_s = g(P::att_wn_yaw);
  c.att.zeta = g(P::att_zeta);
  c.att.integral_gain_1_s = g(P::att_ki);

  // The authority (authority.hpp): the attitude integral's bound and the contact-force capacity.
  AuthorityInputs ai;
  ai.mass_kg = c.mass_kg;
  ai.gravity_m_s2 = c.gravity_m_s2;
  ai.tilt_max_rad = c.thrust.tilt_max_rad;
  ai.thrust_max_N = c.thrust.thrust_max_N;
  ai.rotor = c.rotor;
  ai.integral_gain_1_s = c.att.integral_gain_1_s;
  ai.integral_cap_N_m = g(P::att_ki_limit);
  ai.contact_B_m = c.contact_B_m;
  {
    const Vec3 wn(c.att.omega_n_roll_pitch_rad_s, c.att.omega_n_roll_pitch_rad_s, c.att.omega_n_yaw_rad_s);
    ai.k_R_N_m_rad = c.att.inertia_kg_m2.cwiseProduct(wn.cwiseProduct(wn));
  }
  c.authority = compute_authority(ai);
  c.att.integral_limit_N_m = c.authority.integral_limit_N_m;

  c.fo.mass_kg = c.mass_kg;
  c.fo.tau_s = g(P::fo_tau);
  c.fl.max_force_N = g(P::fl_max_force);
  c.fl.tau_s = g(P::fl_tau);
  c.fl.kp_r_N_m = Vec3(c.imp[0].kp_N_m, c.imp[1].kp_N_m, c.imp[2].kp_N_m);
  c.fl.kp_v_N_m = Vec3(c.vm[0].stiffness_N_m, c.vm[1].stiffness_N_m, c.vm[2].stiffness_N_m);
  if (c.fl.max_force_N > 0 && (c.fl.kp_r_N_m.minCoeff() <= 0 || c.fl.kp_v_N_m.minCoeff() <= 0))
    throw std::invalid_argument("parameter 'fl.max_force' > 0 needs imp.*.kp > 0 and vm.*.stiffness > 0");
  c.fl.capacity_N = c.authority.capacity_N;
  if (c.fl.max_force_N > c.authority.capacity_N)
    throw std::invalid_argument("parameter 'fl.max_force' = " + number(c.fl.max_force_N) +
                                " N is more than this vehicle can hold: its contact-force capacity is " +
                                number(c.authority.capacity_N) + " N, limited by " + c.authority.limited_by);

  c.fs.imu_timeout_us = seconds_to_us(g(P::fs_imu_timeout));
  c.fs.mocap_timeout_us = seconds_to_us(g(P::fs_mocap_timeout));
  c.fs.esc_timeout_us = seconds_to_us(g(P::fs_esc_timeout));
  c.fs.node_status_timeout_us = seconds_to_us(g(P::fs_node_timeout));
  c.fs.clear_us = seconds_to_us(g(P::fs_clear_time));
  c.fs.imu_stuck_us = seconds_to_us(g(P::fs_imu_stuck_time));
  c.fs.mocap_stuck_us = seconds_to_us(g(P::fs_mocap_stuck_time));
  c.fs.rotor_lost_us = seconds_to_us(g(P::fs_rotor_lost_time));
  c.fs.rotor_lost_ratio = g(P::fs_rotor_lost_ratio);
  c.hold = {g(P::hold_max_speed), g(P::hold_max_yaw_rate)};
  c.land = {g(P::land_speed), g(P::land_detect_speed), g(P::land_detect_error),
            seconds_to_us(g(P::land_detect_time)), seconds_to_us(g(P::land_timeout))};
  c.nodes = {static_cast<uint8_t>(g(P::nodes_gs)), static_cast<uint8_t>(g(P::nodes_imu)),
             static_cast<uint8_t>(g(P::nodes_mocap)), static_cast<uint8_t>(g(P::nodes_esc_base)),
             g(P::nodes_require_status) != 0};
  // The nodes the controller listens to are distinct nodes (an IMU that is also an ESC would be
  // heard as both).
  {
    struct Named {
      const char* key;
      int first, count;
    };
    const Named ns[] = {{"nodes.ground_station", c.nodes.ground_station, 1},
                        {"nodes.imu", c.nodes.imu, 1},
                        {"nodes.mocap", c.nodes.mocap, 1},
                        {"nodes.esc_base", c.nodes.esc_base, 4}};
    for (std::size_t a = 0; a < std::size(ns); ++a)
      for (std::size_t b = a + 1; b < std::size(ns); ++b)
        if (ns[a].first < ns[b].first + ns[b].count && ns[b].first < ns[a].first + ns[a].count)
          throw std::invalid_argument("parameters '" + std::string(ns[a].key) + "' and '" + ns[b].key +
                                      "' give the same node ID (ESCs are nodes.esc_base + 0..3)");
  }
  // The attitude loop's integral rule (AttitudeControl), named by its parameters.
  if (!(c.att.integral_gain_1_s <
        2.0 * c.att.zeta * std::min(c.att.omega_n_roll_pitch_rad_s, c.att.omega_n_yaw_rad_s)))
    throw std::invalid_argument(
        "parameter 'att.integral_gain' must be below 2 'att.zeta' min('att.omega_n_roll_pitch', "
        "'att.omega_n_yaw') "
        "(Routh stability of the attitude loop on every axis)");
  // Every rule of the components themselves: build the controller once, as hil-controller does.
  try {
    const VehicleController probe(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("controller parameters: ") + e.what());
  }
  return c;
}

}  // namespace hil::control
