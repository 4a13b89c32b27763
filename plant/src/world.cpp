#include "hil/plant/world.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hil/plant/world_keys.hpp"
#include "model.hpp"

namespace hil::plant {
namespace {

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

std::string idx(const std::string& base, size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

void require(bool ok, const std::string& field, const std::string& message) {
  if (!ok) throw WorldError(field, message);
}

void finite3(const Vec3& v, const std::string& field) {
  require(v.allFinite(), field, "must be finite");
}

void in_range(double x, double lo, double hi, const std::string& field) {
  require(std::isfinite(x) && x >= lo && x <= hi, field,
          "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(x));
}

// The interval the key table gives the key at `field` ("walls[2].exponent": walls[].exponent;
// world_keys.hpp), checked on x.
void in_spec(double x, const std::string& field) {
  const WorldKey* k = find_world_key(field);
  if (k == nullptr || std::isnan(k->min)) throw std::logic_error("world key without an interval: " + field);
  if (k->min_open)
    require(std::isfinite(x) && x > k->min && x <= k->max, field,
            "must be in (" + fmt(k->min) + ", " + fmt(k->max) + "], got " + fmt(x));
  else
    in_range(x, k->min, k->max, field);
}

void unit_direction(const Vec3& v, const std::string& field) {
  finite3(v, field);
  require(v.norm() > 1e-9, field, "must be a non-zero direction");
}

void validate_ft(const FtSensorParams& p, int64_t dt_us, const std::string& base) {
  period_us_for(p.rate_hz, dt_us, base + ".rate_hz");
  in_spec(p.bandwidth_hz, base + ".bandwidth_hz");
  for (int j = 0; j < 6; ++j) {
    require(std::isfinite(p.bias[j]), base + ".bias", "must be finite");
    in_spec(p.noise_std[j], base + ".noise_std");
    in_spec(p.range[j], base + ".range");
    in_range(p.resolution[j], 0.0, p.range[j], base + ".resolution");
  }
}

}  // namespace

std::array<Vec3, kNumRotors> plus_layout(double l) {
  return {Vec3(l, 0.0, 0.0), Vec3(0.0, l, 0.0), Vec3(-l, 0.0, 0.0), Vec3(0.0, -l, 0.0)};
}

int64_t period_us_for(double rate_hz, int64_t dt_us, const std::string& field) {
  require(std::isfinite(rate_hz) && rate_hz > 0.0, field, "must be > 0, got " + fmt(rate_hz));
  const double period = 1e6 / rate_hz;
  const auto p = static_cast<int64_t>(std::llround(period));
  require(std::abs(period - static_cast<double>(p)) < 1e-6 && p >= dt_us && p % dt_us == 0, field,
          "the period 1e6/rate = " + fmt(period) +
              " us must be a whole multiple of physics.dt_us = " + std::to_string(dt_us));
  return p;
}

const char* to_string(GsMode mode) {
  switch (mode) {
    case GsMode::kHold: return "hold";
    case GsMode::kInteraction: return "interaction";
    case GsMode::kLand: return "land";
  }
  return "?";
}

std::optional<GsMode> gs_mode_from_string(const std::string& name) {
  for (GsMode m : {GsMode::kHold, GsMode::kInteraction, GsMode::kLand}) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

void validate_world(const World& w) {
  in_spec(static_cast<double>(w.dt_us), "physics.dt_us");
  require(w.duration_us >= 0, "duration_us", "must be >= 0");
  in_spec(w.gravity_m_s2, "physics.gravity_m_s2");

  const VehicleParams& v = w.vehicle;
  in_spec(v.mass_kg, "vehicle.mass_kg");
  for (int j = 0; j < 3; ++j) in_spec(v.inertia_diag_kg_m2[j], "vehicle.inertia_diag_kg_m2");
  const Vec3& J = v.inertia_diag_kg_m2;
  require(J.x() + J.y() >= J.z() && J.y() + J.z() >= J.x() && J.z() + J.x() >= J.y(),
          "vehicle.inertia_diag_kg_m2", "violates the triangle inequality of principal moments");
  for (int i = 0; i < kNumRotors; ++i) {
    finite3(v.rotor_positions_B_m[i], "vehicle.rotor_positions_B_m");
    require(v.rotor_spin[i] == 1 || v.rotor_spin[i] == -1, "vehicle.rotor_spin",
            "each entry must be +1 or -1");
  }
  in_spec(v.k_f_N_per_rad2_s2, "vehicle.k_f_N_per_rad2_s2");
  in_spec(v.moment_constant_m, "vehicle.moment_constant_m");
  in_spec(v.omega_max_rad_s, "vehicle.omega_max_rad_s");
  in_spec(v.tau_up_s, "vehicle.tau_up_s");
  in_spec(v.tau_down_s, "vehicle.tau_down_s");
  in_spec(v.rotor_inertia_kg_m2, "vehicle.rotor_inertia_kg_m2");
  for (int j = 0; j < 3; ++j) {
    in_spec(v.drag_linear_N_s_m[j], "vehicle.drag_linear_N_s_m");
    in_spec(v.drag_quadratic_N_s2_m2[j], "vehicle.drag_quadratic_N_s2_m2");
    in_spec(v.drag_angular_N_m_s[j], "vehicle.drag_angular_N_m_s");
  }
  finite3(v.probe_B_m, "vehicle.probe_B_m");
  require(v.extra_contact_points_B_m.size() < static_cast<size_t>(kMaxContactPoints),
          "vehicle.extra_contact_points_B_m", "at most " + std::to_string(kMaxContactPoints - 1) + " points");
  for (size_t i = 0; i < v.extra_contact_points_B_m.size(); ++i) {
    finite3(v.extra_contact_points_B_m[i], idx("vehicle.extra_contact_points_B_m", i));
  }

  // The initial state within what one physics step represents: positions within 100 km, speeds
  // below 1000 m/s and body rates that turn the vehicle by at most 0.1 rad in one step (and below
  // 1000 rad/s) per axis. Beyond them the explicit step is not meaningful (Euler's equations at
  // omega h ~ 1 diverge within a few steps; the plant would stop with a non-finite state).
  const InitialState& x = w.initial;
  const double rate_max =
      std::min(kMaxInitialRate_rad_s, kMaxInitialTurnPerStep_rad / (static_cast<double>(w.dt_us) * 1e-6));
  for (int j = 0; j < 3; ++j) {
    in_spec(x.p_WB_W_m[j], "initial.p_WB_W_m");
    in_spec(x.v_WB_W_m_s[j], "initial.v_WB_W_m_s");
    in_range(x.w_WB_B_rad_s[j], -rate_max, rate_max, "initial.w_WB_B_rad_s");
  }
  // A unit quaternion to within kQuaternionNormTolerance: the plant normalises it, but a norm far
  // from 1 is a typo (and one that overflows would normalise to zero).
  require(x.q_WB.coeffs().allFinite() && std::abs(x.q_WB.norm() - 1.0) <= kQuaternionNormTolerance,
          "initial.q_WB_wxyz",
          "must be a unit quaternion (norm 1 +- " + fmt(kQuaternionNormTolerance) + "), got norm " +
              fmt(x.q_WB.norm()));
  for (int i = 0; i < kNumRotors; ++i) {
    in_range(x.rotor_speed_rad_s[i], 0.0, v.omega_max_rad_s, "initial.rotor_speed_rad_s");
  }

  // Contact points and their smallest effective masses, for the stiffness rule below.
  std::vector<Vec3> points{v.probe_B_m};
  points.insert(points.end(), v.extra_contact_points_B_m.begin(), v.extra_contact_points_B_m.end());
  double m_eff_min = v.mass_kg;
  for (const Vec3& r : points) {
    m_eff_min = std::min(m_eff_min, detail::min_effective_mass(v.mass_kg, v.inertia_diag_kg_m2, r));
  }
  const double h = static_cast<double>(w.dt_us) * 1e-6;

  require(w.walls.size() <= static_cast<size_t>(kMaxWalls), "walls",
          "at most " + std::to_string(kMaxWalls) + " walls");
  for (size_t i = 0; i < w.walls.size(); ++i) {
    const WallParams& wall = w.walls[i];
    const std::string b = idx("walls", i);
    finite3(wall.point_W_m, b + ".point_W_m");
    unit_direction(wall.normal_W, b + ".normal_W");
    in_spec(wall.stiffness_N_per_m, b + ".stiffness_N_per_m");
    in_spec(wall.damping_N_s_per_m2, b + ".damping_N_s_per_m2");
    in_spec(wall.exponent, b + ".exponent");
    in_spec(wall.friction_mu, b + ".friction_mu");
    in_spec(wall.friction_slip_m_s, b + ".friction_slip_m_s");
    in_spec(wall.friction_viscous_N_s_m, b + ".friction_viscous_N_s_m");
    // Stability of the explicit step: ω h ≤ 1 for the linearised contact stiffness n k δ^(n−1)
    // (at δ = 1 cm when n > 1) on the smallest effective mass of any contact point.
    const double k_lin = wall.exponent == 1.0
                             ? wall.stiffness_N_per_m
                             : wall.exponent * wall.stiffness_N_per_m * std::pow(0.01, wall.exponent - 1.0);
    const double omega_h = std::sqrt(k_lin / m_eff_min) * h;
    require(omega_h <= 1.0, b + ".stiffness_N_per_m",
            "too stiff for physics.dt_us: sqrt(k/m_eff) * dt = " + fmt(omega_h) +
                " > 1 (m_eff = " + fmt(m_eff_min) + " kg at the softest contact point); lower k or dt");
    if (wall.ft_sensor) validate_ft(*wall.ft_sensor, w.dt_us, b + ".ft_sensor");
    if (wall.ft_origin_W_m) finite3(*wall.ft_origin_W_m, b + ".ft_sensor.origin_W_m");
    unit_direction(wall.ft_x_hint_W, b + ".ft_sensor.x_hint_W");
  }

  require(w.pushes.size() <= static_cast<size_t>(kMaxPushes), "pushes",
          "at most " + std::to_string(kMaxPushes) + " pushes");
  for (size_t i = 0; i < w.pushes.size(); ++i) {
    const PushParams& p = w.pushes[i];
    const std::string b = idx("pushes", i);
    require(p.start_us >= 0, b + ".start_s", "must be >= 0");
    require(p.duration_us >= 0, b + ".duration_s", "must be >= 0");
    in_spec(p.magnitude_N, b + ".magnitude_N");
    unit_direction(p.direction, b + ".direction");
    finite3(p.point_B_m, b + ".point_B_m");
    switch (p.profile) {
      case PushProfile::kStep: break;
      case PushProfile::kRamp:
        require(p.ramp_us > 0, b + ".ramp_s", "must be > 0 for a ramp");
        require(p.duration_us == 0 || p.ramp_us <= p.duration_us, b + ".ramp_s", "must not exceed duration");
        break;
      case PushProfile::kHalfSine:
        require(p.duration_us > 0, b + ".duration_s", "must be > 0 for a half sine");
        break;
      case PushProfile::kSamples:
        require(p.samples.size() >= 2, b + ".csv", "needs at least two samples");
        for (size_t k = 0; k < p.samples.size(); ++k) {
          require(p.samples[k].force_N.allFinite(), b + ".csv",
                  "sample " + std::to_string(k) + " is not finite");
          require(k == 0 || p.samples[k].t_us > p.samples[k - 1].t_us, b + ".csv",
                  "sample times must be strictly increasing (sample " + std::to_string(k) + ")");
          require(p.samples[k].t_us >= 0, b + ".csv", "sample times must be >= 0");
        }
        break;
    }
  }
  if (w.hand_ft) validate_ft(w.hand_ft->sensor, w.dt_us, "hand_ft_sensor");

  const ImuParams& imu = w.imu;
  period_us_for(imu.rate_hz, w.dt_us, "imu.rate_hz");
  in_spec(imu.gyro_noise_density, "imu.gyro_noise_density");
  in_spec(imu.accel_noise_density, "imu.accel_noise_density");
  finite3(imu.gyro_bias_rad_s, "imu.gyro_bias_rad_s");
  finite3(imu.accel_bias_m_s2, "imu.accel_bias_m_s2");
  in_spec(imu.gyro_range_rad_s, "imu.gyro_range_rad_s");
  in_spec(imu.accel_range_m_s2, "imu.accel_range_m_s2");

  period_us_for(w.mocap.rate_hz, w.dt_us, "mocap.rate_hz");
  require(w.mocap.latency_us >= 0 && w.mocap.latency_us <= 1000000, "mocap.latency_us",
          "must be in [0, 1 s]");
  in_spec(w.mocap.position_noise_m, "mocap.position_noise_m");
  in_spec(w.mocap.attitude_noise_rad, "mocap.attitude_noise_rad");

  const EscParams& e = w.esc;
  require(e.timeout_us >= 0 && e.timeout_us <= 10000000, "esc.timeout_us",
          "must be in [0, 10 s] (0 disables)");
  period_us_for(e.status_rate_hz, w.dt_us, "esc.status_rate_hz");
  in_spec(e.efficiency, "esc.efficiency");
  in_spec(e.idle_power_W, "esc.idle_power_W");
  in_spec(e.thermal_resistance_K_per_W, "esc.thermal_resistance_K_per_W");
  in_spec(e.thermal_time_constant_s, "esc.thermal_time_constant_s");
  in_spec(e.ambient_K, "esc.ambient_K");
  const BatteryParams& bat = e.battery;
  in_spec(bat.voltage_empty_V, "esc.battery.voltage_empty_V");
  require(std::isfinite(bat.voltage_full_V) && bat.voltage_full_V > bat.voltage_empty_V,
          "esc.battery.voltage_full_V", "must exceed voltage_empty_V");
  in_spec(bat.capacity_Ah, "esc.battery.capacity_Ah");
  in_spec(bat.internal_resistance_ohm, "esc.battery.internal_resistance_ohm");
  in_spec(bat.initial_soc, "esc.battery.initial_soc");

  for (size_t i = 0; i < w.ground_station.size(); ++i) {
    const GroundStationCommand& c = w.ground_station[i];
    const std::string b = idx("ground_station", i);
    require(c.t_us >= 0, b + ".t_s", "must be >= 0");
    require(i == 0 || c.t_us >= w.ground_station[i - 1].t_us, b + ".t_s", "times must be non-decreasing");
    if (c.f_v_W_N) finite3(*c.f_v_W_N, b + ".f_v_W_N");
    if (c.p_ref_W_m) finite3(*c.p_ref_W_m, b + ".p_ref_W_m");
    if (c.yaw_ref_rad) in_spec(*c.yaw_ref_rad, b + ".yaw_rad");
    if (c.force_limit_N) in_spec(*c.force_limit_N, b + ".force_limit_N");
  }
}

}  // namespace hil::plant
