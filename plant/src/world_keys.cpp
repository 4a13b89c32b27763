#include "hil/plant/world_keys.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hil/input/nearest_name.hpp"

namespace hil::plant {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> v3(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
std::vector<double> v6(const Vec6& v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}
std::vector<double> s_of_us(int64_t us) {
  return {static_cast<double>(us) / 1e6};
}

// Shorthands for the rows below: a closed interval, (0, hi], no interval.
struct R {
  double min, max;
  bool open;
};
constexpr R kIn(double lo, double hi) {
  return {lo, hi, false};
}
constexpr R kPos(double hi) {
  return {0.0, hi, true};
}
constexpr R kNone{kNaN, kNaN, false};

WorldKey key(std::string_view k, std::string_view type, std::string_view unit, R r, std::string_view rule,
             std::string_view description, std::vector<double> (*value)(const World&),
             std::string_view default_text = "") {
  return WorldKey{k, type, unit, r.min, r.max, r.open, rule, description, value, default_text};
}

// The F/T sensor keys, shared by walls[].ft_sensor and hand_ft_sensor (`get` picks the sensor).
template <const FtSensorParams& (*Get)(const World&)>
void ft_keys(std::vector<WorldKey>& t, std::string_view base_rate, std::string_view base_bw,
             std::string_view base_bias, std::string_view base_noise, std::string_view base_range,
             std::string_view base_res) {
  t.push_back(key(base_rate, "number", "Hz", kNone,
                  "> 0; the period 1e6/rate a whole multiple of physics.dt_us", "the sensor's sample rate",
                  [](const World& w) { return std::vector<double>{Get(w).rate_hz}; }));
  t.push_back(key(base_bw, "number", "Hz", kIn(0, 1e6), "", "first-order low-pass cut-off (0: no filter)",
                  [](const World& w) { return std::vector<double>{Get(w).bandwidth_hz}; }));
  t.push_back(key(base_bias, "vec6", "N, N m", kNone, "finite", "bias of (Fx, Fy, Fz, Tx, Ty, Tz)",
                  [](const World& w) { return v6(Get(w).bias); }));
  t.push_back(key(base_noise, "vec6", "N, N m", kIn(0, 1e4), "", "noise standard deviation per component",
                  [](const World& w) { return v6(Get(w).noise_std); }));
  t.push_back(key(base_range, "vec6", "N, N m", kPos(1e6), "",
                  "full scale per component (readings clip there)",
                  [](const World& w) { return v6(Get(w).range); }));
  t.push_back(key(base_res, "vec6", "N, N m", kNone, "each in [0, its range]",
                  "quantisation step per component (0: none)",
                  [](const World& w) { return v6(Get(w).resolution); }));
}

const FtSensorParams& wall_ft(const World& w) {
  return *w.walls.front().ft_sensor;
}
const FtSensorParams& hand_ft(const World& w) {
  return w.hand_ft->sensor;
}

std::vector<WorldKey> make_table() {
  std::vector<WorldKey> t;
  auto add = [&](WorldKey k) { t.push_back(k); };
  using V = std::vector<double>;
  // The top level.
  add(key("seed", "integer", "", kNone, "0 .. 2^64 - 1", "every random draw of the plant comes from it",
          [](const World& w) { return V{static_cast<double>(w.seed)}; }));
  add(key("duration_s", "number", "s", kNone, ">= 0 (a scenario needs > 0); or duration_us",
          "length of the run (0: until stopped, for hil-plant alone)",
          [](const World& w) { return s_of_us(w.duration_us); }));
  add(key("duration_us", "integer", "us", kNone, "the same as duration_s, in microseconds",
          "length of the run", [](const World& w) { return V{static_cast<double>(w.duration_us)}; }));
  add(key("physics", "mapping", "", kNone, "", "the physics step and gravity", nullptr, "-"));
  add(key("physics.dt_us", "integer", "us", kIn(10, 100000), "", "physics step",
          [](const World& w) { return V{static_cast<double>(w.dt_us)}; }));
  add(key("physics.gravity_m_s2", "number", "m/s^2", kIn(0, 100), "", "gravity along +z_W (down)",
          [](const World& w) { return V{w.gravity_m_s2}; }));
  // The vehicle.
  add(key("vehicle", "mapping", "", kNone, "", "the airframe, rotors, drag and contact points", nullptr,
          "-"));
  add(key("vehicle.preset", "choice", "", kNone, "pelican", "the vehicle preset the defaults come from",
          nullptr, "pelican"));
  add(key("vehicle.mass_kg", "number", "kg", kPos(1e4), "", "mass",
          [](const World& w) { return V{w.vehicle.mass_kg}; }));
  add(key("vehicle.inertia_diag_kg_m2", "vec3", "kg m^2", kPos(1e4),
          "triangle inequality of principal moments", "principal moments about body x, y, z",
          [](const World& w) { return v3(w.vehicle.inertia_diag_kg_m2); }));
  add(key("vehicle.arm_length_m", "number", "m", kNone, "finite; not with rotor_positions_B_m",
          "the '+' rotor layout of this arm length", nullptr, "the preset's layout"));
  add(key("vehicle.rotor_positions_B_m", "list", "m", kNone,
          "4 finite positions (FRD); not with arm_length_m", "rotor positions in the body frame", nullptr,
          "the '+' layout of the preset's arm"));
  add(key("vehicle.rotor_spin", "vec4", "", kNone, "each +1 or -1", "spin direction s_i of each rotor",
          [](const World& w) {
            V v;
            for (int s : w.vehicle.rotor_spin) v.push_back(s);
            return v;
          }));
  add(key("vehicle.k_f_N_per_rad2_s2", "number", "N/(rad/s)^2", kPos(1.0), "",
          "thrust constant k_f (T = k_f w^2)",
          [](const World& w) { return V{w.vehicle.k_f_N_per_rad2_s2}; }));
  add(key("vehicle.moment_constant_m", "number", "m", kIn(0, 1), "", "drag torque k_m = moment_constant k_f",
          [](const World& w) { return V{w.vehicle.moment_constant_m}; }));
  add(key("vehicle.omega_max_rad_s", "number", "rad/s", kPos(1e5), "", "rotor speed at full ESC command",
          [](const World& w) { return V{w.vehicle.omega_max_rad_s}; }));
  add(key("vehicle.tau_up_s", "number", "s", kPos(10), "", "motor time constant when speeding up",
          [](const World& w) { return V{w.vehicle.tau_up_s}; }));
  add(key("vehicle.tau_down_s", "number", "s", kPos(10), "", "motor time constant when slowing down",
          [](const World& w) { return V{w.vehicle.tau_down_s}; }));
  add(key("vehicle.rotor_inertia_kg_m2", "number", "kg m^2", kIn(0, 1), "",
          "rotor inertia (gyroscopic torque)",
          [](const World& w) { return V{w.vehicle.rotor_inertia_kg_m2}; }));
  add(key("vehicle.drag_linear_N_s_m", "vec3", "N s/m", kIn(0, 1e3), "", "linear drag per body axis",
          [](const World& w) { return v3(w.vehicle.drag_linear_N_s_m); }));
  add(key("vehicle.drag_quadratic_N_s2_m2", "vec3", "N s^2/m^2", kIn(0, 1e3), "",
          "quadratic drag per body axis",
          [](const World& w) { return v3(w.vehicle.drag_quadratic_N_s2_m2); }));
  add(key("vehicle.drag_angular_N_m_s", "vec3", "N m s", kIn(0, 1e3), "", "angular drag per body axis",
          [](const World& w) { return v3(w.vehicle.drag_angular_N_m_s); }));
  add(key("vehicle.probe_B_m", "vec3", "m", kNone, "finite",
          "the contact probe's tip in the body frame (FRD)",
          [](const World& w) { return v3(w.vehicle.probe_B_m); }));
  add(key("vehicle.extra_contact_points_B_m", "list", "m", kNone, "at most 7 finite points",
          "further airframe contact points (feet)", nullptr, "[]"));
  // The initial state.
  add(key("initial", "mapping", "", kNone, "", "the state at t = 0", nullptr, "-"));
  add(key("initial.p_WB_W_m", "vec3", "m", kIn(-kMaxInitialPosition_m, kMaxInitialPosition_m), "",
          "position (NED)", [](const World& w) { return v3(w.initial.p_WB_W_m); }));
  add(key("initial.q_WB_wxyz", "vec4", "", kNone, "a unit quaternion (norm 1 +- 0.01); not with rpy_deg",
          "attitude (Hamilton w, x, y, z)", nullptr, "identity"));
  add(key("initial.rpy_deg", "vec3", "deg", kNone, "finite; not with q_WB_wxyz",
          "attitude as z-y-x roll, pitch, yaw", nullptr, "identity"));
  add(key("initial.v_WB_W_m_s", "vec3", "m/s", kIn(-kMaxInitialSpeed_m_s, kMaxInitialSpeed_m_s), "",
          "velocity (NED)", [](const World& w) { return v3(w.initial.v_WB_W_m_s); }));
  add(key("initial.w_WB_B_rad_s", "vec3", "rad/s", kNone,
          "|each| <= min(1000, 0.1 / physics.dt) (at most 0.1 rad per step)", "body rate (FRD)",
          [](const World& w) { return v3(w.initial.w_WB_B_rad_s); }));
  add(key("initial.rotor_speed_rad_s", "vec4", "rad/s", kNone,
          "each in [0, vehicle.omega_max_rad_s], or hover",
          "rotor speeds at t = 0 (hover: k_f w^2 = m g / 4)", [](const World& w) {
            return V(w.initial.rotor_speed_rad_s.begin(), w.initial.rotor_speed_rad_s.end());
          }));
  // Walls.
  add(key("walls", "list", "", kNone, "at most 8",
          "half-spaces the vehicle can touch (Hunt-Crossley contact)", nullptr, "[]"));
  add(key("walls[].name", "string", "", kNone, "", "label", nullptr, "\"\""));
  add(key("walls[].point_W_m", "vec3", "m", kNone, "finite", "a point on the surface",
          [](const World& w) { return v3(w.walls.front().point_W_m); }));
  add(key("walls[].normal_W", "vec3", "", kNone, "non-zero (normalised)", "outward normal",
          [](const World& w) { return v3(w.walls.front().normal_W); }));
  add(key("walls[].stiffness_N_per_m", "number", "N/m^n", kPos(1e9),
          "sqrt(k/m_eff) * dt <= 1 (stable at physics.dt_us)", "contact stiffness k",
          [](const World& w) { return V{w.walls.front().stiffness_N_per_m}; }));
  add(key("walls[].damping_N_s_per_m2", "number", "N s/m^(n+1)", kIn(0, 1e9), "", "contact damping lambda",
          [](const World& w) { return V{w.walls.front().damping_N_s_per_m2}; }));
  add(key("walls[].exponent", "number", "", kIn(1, 3), "", "Hunt-Crossley exponent n",
          [](const World& w) { return V{w.walls.front().exponent}; }));
  add(key("walls[].friction_mu", "number", "", kIn(0, 2), "", "Coulomb friction coefficient",
          [](const World& w) { return V{w.walls.front().friction_mu}; }));
  add(key("walls[].friction_slip_m_s", "number", "m/s", kPos(10), "", "friction regularisation speed v_s",
          [](const World& w) { return V{w.walls.front().friction_slip_m_s}; }));
  add(key("walls[].friction_viscous_N_s_m", "number", "N s/m", kIn(0, 1e4), "", "viscous friction b",
          [](const World& w) { return V{w.walls.front().friction_viscous_N_s_m}; }));
  add(key("walls[].ft_sensor", "mapping", "", kNone, "", "the wall's F/T sensor (nodes 50, 52, 53, ...)",
          nullptr, "none"));
  ft_keys<wall_ft>(t, "walls[].ft_sensor.rate_hz", "walls[].ft_sensor.bandwidth_hz", "walls[].ft_sensor.bias",
                   "walls[].ft_sensor.noise_std", "walls[].ft_sensor.range", "walls[].ft_sensor.resolution");
  add(key("walls[].ft_sensor.origin_W_m", "vec3", "m", kNone, "finite", "origin of the measured torque",
          nullptr, "the wall's point_W_m"));
  add(key("walls[].ft_sensor.x_hint_W", "vec3", "", kNone, "non-zero",
          "sensor x axis, projected onto the wall plane (z_S = -normal)",
          [](const World& w) { return v3(w.walls.front().ft_x_hint_W); }));
  // Pushes.
  add(key("pushes", "list", "", kNone, "at most 16", "forces applied to the airframe (a human push)", nullptr,
          "[]"));
  add(key("pushes[].profile", "choice", "", kNone, "step, ramp, half_sine, csv",
          "shape of the force over time", nullptr, "step"));
  add(key("pushes[].start_s", "number", "s", kNone, ">= 0, inside the run; or start_us", "start",
          [](const World& w) { return s_of_us(w.pushes.front().start_us); }));
  add(key("pushes[].start_us", "integer", "us", kNone, "the same as start_s, in microseconds", "start",
          [](const World& w) { return V{static_cast<double>(w.pushes.front().start_us)}; }));
  add(key("pushes[].duration_s", "number", "s", kNone, ">= 0 (> 0 for half_sine); or duration_us",
          "length (0: forever, for step and ramp)",
          [](const World& w) { return s_of_us(w.pushes.front().duration_us); }));
  add(key("pushes[].duration_us", "integer", "us", kNone, "the same as duration_s, in microseconds", "length",
          [](const World& w) { return V{static_cast<double>(w.pushes.front().duration_us)}; }));
  add(key("pushes[].ramp_s", "number", "s", kNone, "> 0 and <= duration for a ramp; or ramp_us",
          "ramp rise time", [](const World& w) { return s_of_us(w.pushes.front().ramp_us); }));
  add(key("pushes[].ramp_us", "integer", "us", kNone, "the same as ramp_s, in microseconds", "ramp rise time",
          [](const World& w) { return V{static_cast<double>(w.pushes.front().ramp_us)}; }));
  add(key("pushes[].magnitude_N", "number", "N", kIn(-1e4, 1e4), "", "amplitude A",
          [](const World& w) { return V{w.pushes.front().magnitude_N}; }));
  add(key("pushes[].direction", "vec3", "", kNone, "non-zero (normalised)",
          "direction of the force in `frame`",
          [](const World& w) { return v3(w.pushes.front().direction); }));
  add(key("pushes[].frame", "choice", "", kNone, "world, body", "frame of `direction`", nullptr, "world"));
  add(key("pushes[].point_B_m", "vec3", "m", kNone, "finite", "point of application (FRD)",
          [](const World& w) { return v3(w.pushes.front().point_B_m); }));
  add(key("pushes[].csv", "string", "", kNone, "required by, and only with, profile: csv",
          "file of t_s,f_N or t_s,fx_N,fy_N,fz_N rows (relative to the scenario)", nullptr, "-"));
  add(key("pushes[].measured_by_hand_sensor", "bool", "", kNone, "", "the hand F/T sensor measures this push",
          nullptr, "true"));
  // The hand tool's F/T sensor.
  add(key("hand_ft_sensor", "mapping", "", kNone, "", "the hand tool's F/T sensor (node 51)", nullptr,
          "none"));
  ft_keys<hand_ft>(t, "hand_ft_sensor.rate_hz", "hand_ft_sensor.bandwidth_hz", "hand_ft_sensor.bias",
                   "hand_ft_sensor.noise_std", "hand_ft_sensor.range", "hand_ft_sensor.resolution");
  add(key("hand_ft_sensor.frame", "choice", "", kNone, "world, body", "frame of the hand sensor's readings",
          nullptr, "world"));
  // Sensors and ESCs.
  add(key("imu", "mapping", "", kNone, "", "the IMU (node 20)", nullptr, "-"));
  add(key("imu.rate_hz", "number", "Hz", kNone, "> 0; the period 1e6/rate a whole multiple of physics.dt_us",
          "sample rate", [](const World& w) { return V{w.imu.rate_hz}; }));
  add(key("imu.gyro_noise_density", "number", "rad/s/sqrt(Hz)", kIn(0, 10), "", "gyro noise density",
          [](const World& w) { return V{w.imu.gyro_noise_density}; }));
  add(key("imu.gyro_bias_rad_s", "vec3", "rad/s", kNone, "finite", "gyro bias",
          [](const World& w) { return v3(w.imu.gyro_bias_rad_s); }));
  add(key("imu.gyro_range_rad_s", "number", "rad/s", kPos(1e4), "", "gyro full scale",
          [](const World& w) { return V{w.imu.gyro_range_rad_s}; }));
  add(key("imu.accel_noise_density", "number", "m/s^2/sqrt(Hz)", kIn(0, 100), "",
          "accelerometer noise density", [](const World& w) { return V{w.imu.accel_noise_density}; }));
  add(key("imu.accel_bias_m_s2", "vec3", "m/s^2", kNone, "finite", "accelerometer bias",
          [](const World& w) { return v3(w.imu.accel_bias_m_s2); }));
  add(key("imu.accel_range_m_s2", "number", "m/s^2", kPos(1e5), "", "accelerometer full scale",
          [](const World& w) { return V{w.imu.accel_range_m_s2}; }));
  add(key("mocap", "mapping", "", kNone, "", "the motion-capture bridge (node 21)", nullptr, "-"));
  add(key("mocap.rate_hz", "number", "Hz", kNone,
          "> 0; the period 1e6/rate a whole multiple of physics.dt_us", "pose rate",
          [](const World& w) { return V{w.mocap.rate_hz}; }));
  add(key("mocap.latency_s", "number", "s", kNone, "[0, 1]; or latency_us", "delay of each pose",
          [](const World& w) { return s_of_us(w.mocap.latency_us); }));
  add(key("mocap.latency_us", "integer", "us", kNone, "the same as latency_s, in microseconds",
          "delay of each pose", [](const World& w) { return V{static_cast<double>(w.mocap.latency_us)}; }));
  add(key("mocap.position_noise_m", "number", "m", kIn(0, 1), "", "position noise per axis",
          [](const World& w) { return V{w.mocap.position_noise_m}; }));
  add(key("mocap.attitude_noise_rad", "number", "rad", kIn(0, 1), "", "attitude noise",
          [](const World& w) { return V{w.mocap.attitude_noise_rad}; }));
  add(key("esc", "mapping", "", kNone, "", "the four ESCs (nodes 30..33) and the battery", nullptr, "-"));
  add(key("esc.timeout_s", "number", "s", kNone, "[0, 10] (0 disables); or timeout_us",
          "no valid command for longer stops the motor",
          [](const World& w) { return s_of_us(w.esc.timeout_us); }));
  add(key("esc.timeout_us", "integer", "us", kNone, "the same as timeout_s, in microseconds",
          "command timeout", [](const World& w) { return V{static_cast<double>(w.esc.timeout_us)}; }));
  add(key("esc.status_rate_hz", "number", "Hz", kNone,
          "> 0; the period 1e6/rate a whole multiple of physics.dt_us", "esc.Status rate",
          [](const World& w) { return V{w.esc.status_rate_hz}; }));
  add(key("esc.efficiency", "number", "", kPos(1), "", "eta in P_e = k_m w^3 / eta + P_idle",
          [](const World& w) { return V{w.esc.efficiency}; }));
  add(key("esc.idle_power_W", "number", "W", kIn(0, 1e3), "", "P_idle",
          [](const World& w) { return V{w.esc.idle_power_W}; }));
  add(key("esc.thermal_resistance_K_per_W", "number", "K/W", kIn(0, 100), "", "temperature rise per watt",
          [](const World& w) { return V{w.esc.thermal_resistance_K_per_W}; }));
  add(key("esc.thermal_time_constant_s", "number", "s", kPos(1e5), "", "temperature time constant",
          [](const World& w) { return V{w.esc.thermal_time_constant_s}; }));
  add(key("esc.ambient_K", "number", "K", kPos(400), "", "ambient temperature",
          [](const World& w) { return V{w.esc.ambient_K}; }));
  add(key("esc.battery", "mapping", "", kNone, "", "the battery (V = V_oc(SoC) - R I)", nullptr, "-"));
  add(key("esc.battery.voltage_full_V", "number", "V", kNone, "> voltage_empty_V",
          "open-circuit voltage when full", [](const World& w) { return V{w.esc.battery.voltage_full_V}; }));
  add(key("esc.battery.voltage_empty_V", "number", "V", kPos(1e3), "", "open-circuit voltage when empty",
          [](const World& w) { return V{w.esc.battery.voltage_empty_V}; }));
  add(key("esc.battery.capacity_Ah", "number", "Ah", kPos(1e3), "", "capacity",
          [](const World& w) { return V{w.esc.battery.capacity_Ah}; }));
  add(key("esc.battery.internal_resistance_ohm", "number", "ohm", kIn(0, 10), "", "internal resistance R",
          [](const World& w) { return V{w.esc.battery.internal_resistance_ohm}; }));
  add(key("esc.battery.initial_soc", "number", "", kIn(0, 1), "", "state of charge at t = 0",
          [](const World& w) { return V{w.esc.battery.initial_soc}; }));
  // The scripted ground station.
  add(key("ground_station", "list", "", kNone, "", "the commands the scripted ground station (node 40) sends",
          nullptr, "[]"));
  add(key("ground_station[].t_s", "number", "s", kNone,
          ">= 0, non-decreasing, inside the run; or t_us (required)", "when it is sent", nullptr,
          "required"));
  add(key("ground_station[].t_us", "integer", "us", kNone, "the same as t_s, in microseconds",
          "when it is sent", nullptr, "required"));
  add(key("ground_station[].arm", "bool", "", kNone, "", "arm (true) or disarm (false)", nullptr,
          "unchanged"));
  add(key("ground_station[].mode", "choice", "", kNone, "hold, interaction, land", "flight mode", nullptr,
          "unchanged"));
  add(key("ground_station[].f_v_W_N", "vec3", "N", kNone, "finite", "virtual force f_v (interaction mode)",
          nullptr, "unchanged"));
  add(key("ground_station[].p_ref_W_m", "vec3", "m", kNone, "finite", "reference position (NED)", nullptr,
          "unchanged"));
  add(key("ground_station[].yaw_rad", "number", "rad", kIn(-10, 10), "", "yaw reference", nullptr,
          "unchanged"));
  add(key("ground_station[].force_limit_N", "number", "N", kPos(1e4), "", "contact-force limit", nullptr,
          "unchanged"));
  return t;
}

const std::vector<WorldKey>& table() {
  static const std::vector<WorldKey> t = make_table();
  return t;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// "walls[3].exponent" -> "walls[].exponent".
std::string generic(std::string_view k) {
  std::string out;
  for (std::size_t i = 0; i < k.size(); ++i) {
    out += k[i];
    if (k[i] == '[') {
      while (i + 1 < k.size() && k[i + 1] != ']') ++i;
    }
  }
  return out;
}

}  // namespace

std::span<const WorldKey> world_keys() {
  return table();
}

const WorldKey* find_world_key(std::string_view key) {
  const std::string g = generic(key);
  for (const WorldKey& k : table())
    if (k.key == g) return &k;
  return nullptr;
}

std::vector<std::string_view> world_keys_under(std::string_view parent_path) {
  const std::string parent = generic(parent_path);
  std::vector<std::string_view> out;
  for (const WorldKey& k : table()) {
    std::string_view rest = k.key;
    if (!parent.empty()) {
      if (!rest.starts_with(parent) || rest.size() <= parent.size() + 1 || rest[parent.size()] != '.')
        continue;
      rest.remove_prefix(parent.size() + 1);
    }
    if (rest.find('.') == std::string_view::npos && rest.find('[') == std::string_view::npos)
      out.push_back(rest);
  }
  return out;
}

std::string closest_name(std::string_view name, std::span<const std::string_view> candidates) {
  return input::nearest_name(name, candidates, std::max<std::size_t>(1, name.size() / 3));
}

World world_key_example() {
  World w;
  w.walls.emplace_back();
  w.walls.front().ft_sensor = FtSensorParams{};
  w.pushes.emplace_back();
  w.hand_ft = HandFtParams{};
  w.ground_station.emplace_back();
  return w;
}

std::string world_key_default(const WorldKey& k) {
  if (k.value == nullptr) return std::string(k.default_text);
  static const World example = world_key_example();
  const std::vector<double> v = k.value(example);
  if (v.size() == 1) return num(v.front());
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string world_key_range(const WorldKey& k) {
  std::string s;
  if (!std::isnan(k.min)) {
    s.push_back(k.min_open ? '(' : '[');  // piecewise: GCC 12 warns (-Wrestrict) on "(" + std::string&&
    s += num(k.min) + ", " + num(k.max) + "]";
  }
  if (!k.rule.empty()) s += (s.empty() ? "" : "; ") + std::string(k.rule);
  return s.empty() ? "-" : s;
}

}  // namespace hil::plant
