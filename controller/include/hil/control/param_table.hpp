// The controller's parameter table itself (HIL_CONTROL_PARAMS), its ids and its defaults, with no
// dependency on the parameter structs: the structs of the control laws (thrust_attitude.hpp,
// estimator.hpp, ...) take their default values from param_default() here, so a default exists only
// in the table. params.hpp adds the specs, the values, the checks and ControllerConfig.
// tests/controller/test_param_defaults.cpp requires every struct default to equal what make_config
// builds from the table's defaults.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hil/preset/nodes.hpp"
#include "hil/preset/vehicle.hpp"

namespace hil::control {

/// kBool is an integer 0/1 in files (true/false also read) and a boolean on the bus (GetSet).
enum class ParamKind : uint8_t { kReal, kInt, kChoice, kBool };

// X(id, key, unit, default, min, max, kind, meaning). For kChoice the unit lists the names, index =
// value ("quadrotor|generic": 0 = quadrotor).
// clang-format off
#define HIL_CONTROL_PARAMS(X) \
  X(vehicle_mass,        "vehicle.mass",        "kg",     preset::kMass_kg,      0.05,  100.0, kReal, "take-off mass m of eqs. 13-19") \
  X(vehicle_ixx,         "vehicle.inertia_xx",  "kg*m^2", preset::kInertia_kg_m2[0],    1e-5,  100.0, kReal, "inertia J about x_B (FRD)") \
  X(vehicle_iyy,         "vehicle.inertia_yy",  "kg*m^2", preset::kInertia_kg_m2[1],    1e-5,  100.0, kReal, "inertia J about y_B") \
  X(vehicle_izz,         "vehicle.inertia_zz",  "kg*m^2", preset::kInertia_kg_m2[2],    1e-5,  100.0, kReal, "inertia J about z_B") \
  X(vehicle_gravity,     "vehicle.gravity",     "m/s^2",  preset::kGravity_m_s2,  9.7,   9.9,   kReal, "gravity g along +z_W (NED down)") \
  X(vehicle_contact_x,   "vehicle.contact_x",   "m",      preset::kProbe_B_m[0],  -2.0,  2.0,   kReal, "contact point F_e (the paper's p_e) x in body FRD: its moment sets the authority") \
  X(vehicle_contact_y,   "vehicle.contact_y",   "m",      preset::kProbe_B_m[1],  -2.0,  2.0,   kReal, "contact point F_e y in body FRD") \
  X(vehicle_contact_z,   "vehicle.contact_z",   "m",      preset::kProbe_B_m[2],  -2.0,  2.0,   kReal, "contact point F_e z in body FRD") \
  X(rotor0_x,            "rotor.r0.x",          "m",      preset::kArmLength_m,    -2.0,   2.0,   kReal, "rotor 0 position x in body FRD") \
  X(rotor0_y,            "rotor.r0.y",          "m",      0.0,     -2.0,   2.0,   kReal, "rotor 0 position y in body FRD") \
  X(rotor0_spin,         "rotor.r0.spin",       "-",      preset::kRotorSpin[0],     -1.0,   1.0,   kInt,  "rotor 0 reaction torque sign s about +z_B (+1/-1)") \
  X(rotor1_x,            "rotor.r1.x",          "m",      0.0,     -2.0,   2.0,   kReal, "rotor 1 position x") \
  X(rotor1_y,            "rotor.r1.y",          "m",      preset::kArmLength_m,    -2.0,   2.0,   kReal, "rotor 1 position y") \
  X(rotor1_spin,         "rotor.r1.spin",       "-",      preset::kRotorSpin[1],     -1.0,   1.0,   kInt,  "rotor 1 reaction torque sign") \
  X(rotor2_x,            "rotor.r2.x",          "m",     -preset::kArmLength_m,    -2.0,   2.0,   kReal, "rotor 2 position x") \
  X(rotor2_y,            "rotor.r2.y",          "m",      0.0,     -2.0,   2.0,   kReal, "rotor 2 position y") \
  X(rotor2_spin,         "rotor.r2.spin",       "-",      preset::kRotorSpin[2],     -1.0,   1.0,   kInt,  "rotor 2 reaction torque sign") \
  X(rotor3_x,            "rotor.r3.x",          "m",      0.0,     -2.0,   2.0,   kReal, "rotor 3 position x") \
  X(rotor3_y,            "rotor.r3.y",          "m",     -preset::kArmLength_m,    -2.0,   2.0,   kReal, "rotor 3 position y") \
  X(rotor3_spin,         "rotor.r3.spin",       "-",      preset::kRotorSpin[3],     -1.0,   1.0,   kInt,  "rotor 3 reaction torque sign") \
  X(rotor_k_f,           "rotor.k_f",           "N/(rad/s)^2",   preset::kThrustConstant, 1e-9, 1e-2, kReal, "thrust f_i = k_f w_i^2") \
  X(rotor_k_m,           "rotor.k_m",           "N*m/(rad/s)^2", preset::kDragTorqueConstant, 1e-12, 1e-3, kReal, "reaction torque s_i k_m w_i^2 about +z_B") \
  X(rotor_omega_max,     "rotor.omega_max",     "rad/s",  preset::kOmegaMax_rad_s,    10.0,  1e4,   kReal, "rotor speed at ESC command 8191") \
  X(rotor_omega_min,     "rotor.omega_min_armed","rad/s", 100.0,    0.0,   1e4,   kReal, "idle rotor speed while armed (mixer lower limit)") \
  X(est_att_gain,        "est.att_gain",        "1/s",    2.0,      0.01,  100.0, kReal, "mocap attitude correction rate k_q") \
  X(est_bias_gain,       "est.gyro_bias_gain",  "1/s^2",  0.5,      0.0,   10.0,  kReal, "gyro bias integration gain k_b") \
  X(est_pos_bw,          "est.pos_bandwidth",   "rad/s",  8.0,      0.1,   40.0,  kReal, "mocap/accelerometer position observer bandwidth") \
  X(est_accel_bias_bw,   "est.accel_bias_bandwidth", "rad/s", 0.5,  0.0,   5.0,   kReal, "bandwidth of the acceleration-bias state (0 = none)") \
  X(est_mocap_period,    "est.mocap_period",    "s",      0.01,     0.001, 0.1,   kReal, "nominal mocap period T_m (sets the discrete gains)") \
  X(est_mocap_max_age,   "est.mocap_max_age",   "s",      0.2,      0.001, 0.25,  kReal, "poses older than this at fusion are rejected") \
  X(est_imu_period,      "est.imu_period",      "s",      0.002,    0.0005,0.02,  kReal, "nominal IMU period (sizes the delayed-pose history)") \
  X(est_max_imu_dt,      "est.max_imu_dt",      "s",      0.05,     0.001, 1.0,   kReal, "IMU gaps longer than this are not integrated") \
  X(vm_coupling,         "vm.coupling",         "quadrotor|generic", 0.0, 0.0, 1.0, kChoice, "virtual-mass coupling: eq. 20 absolute damping or eq. 10 relative+absolute") \
  X(vm_x_mass,           "vm.x.mass",           "kg",     1.6,      0.01,  100.0, kReal, "virtual mass m_v, x axis") \
  X(vm_x_stiffness,      "vm.x.stiffness",      "N/m",    14.4,     0.0,   1e4,   kReal, "K_p^v: spring virtual mass-vehicle, x") \
  X(vm_x_damping_abs,    "vm.x.damping_abs",    "N*s/m",  9.6,      0.0,   1e4,   kReal, "K_d^v (eq. 20) = d_v2 (eq. 10): absolute damping, x") \
  X(vm_x_damping_rel,    "vm.x.damping_rel",    "N*s/m",  0.0,      0.0,   1e4,   kReal, "d_v: relative damping (generic coupling only), x") \
  X(vm_x_anchor,         "vm.x.anchor",         "N/m",    0.0,      0.0,   1e4,   kReal, "anchor stiffness toward p_ref, x (0 = paper)") \
  X(vm_y_mass,           "vm.y.mass",           "kg",     1.6,      0.01,  100.0, kReal, "virtual mass m_v, y axis") \
  X(vm_y_stiffness,      "vm.y.stiffness",      "N/m",    14.4,     0.0,   1e4,   kReal, "K_p^v, y") \
  X(vm_y_damping_abs,    "vm.y.damping_abs",    "N*s/m",  9.6,      0.0,   1e4,   kReal, "K_d^v = d_v2, y") \
  X(vm_y_damping_rel,    "vm.y.damping_rel",    "N*s/m",  0.0,      0.0,   1e4,   kReal, "d_v (generic only), y") \
  X(vm_y_anchor,         "vm.y.anchor",         "N/m",    0.0,      0.0,   1e4,   kReal, "anchor stiffness, y (0 = paper)") \
  X(vm_z_mass,           "vm.z.mass",           "kg",     1.6,      0.01,  100.0, kReal, "virtual mass m_v, z axis") \
  X(vm_z_stiffness,      "vm.z.stiffness",      "N/m",    25.6,     0.0,   1e4,   kReal, "K_p^v, z") \
  X(vm_z_damping_abs,    "vm.z.damping_abs",    "N*s/m",  12.8,     0.0,   1e4,   kReal, "K_d^v = d_v2, z") \
  X(vm_z_damping_rel,    "vm.z.damping_rel",    "N*s/m",  0.0,      0.0,   1e4,   kReal, "d_v (generic only), z") \
  X(vm_z_anchor,         "vm.z.anchor",         "N/m",    25.6,     0.0,   1e4,   kReal, "anchor stiffness, z (> 0 holds the commanded altitude)") \
  X(vm_f_v_max,          "vm.f_v_max",          "N",      5.0,      0.0,   100.0, kReal, "per-axis clamp of the commanded f_v") \
  X(imp_x_kp,            "imp.x.kp",            "N/m",    14.4,     0.0,   1e4,   kReal, "K_p^r (eq. 18), x") \
  X(imp_x_kd,            "imp.x.kd",            "N*s/m",  9.6,      0.0,   1e4,   kReal, "K_d^r (eq. 18), x") \
  X(imp_y_kp,            "imp.y.kp",            "N/m",    14.4,     0.0,   1e4,   kReal, "K_p^r, y") \
  X(imp_y_kd,            "imp.y.kd",            "N*s/m",  9.6,      0.0,   1e4,   kReal, "K_d^r, y") \
  X(imp_z_kp,            "imp.z.kp",            "N/m",    25.6,     0.0,   1e4,   kReal, "K_p^r, z") \
  X(imp_z_kd,            "imp.z.kd",            "N*s/m",  12.8,     0.0,   1e4,   kReal, "K_d^r, z") \
  X(att_wn_rp,           "att.omega_n_roll_pitch","rad/s", 20.0,    0.5,   200.0, kReal, "attitude loop natural frequency, roll/pitch") \
  X(att_wn_yaw,          "att.omega_n_yaw",     "rad/s",  8.0,      0.5,   200.0, kReal, "attitude loop natural frequency, yaw (its stiffness holds a pushing probe)") \
  X(att_zeta,            "att.zeta",            "-",      0.8,      0.1,   3.0,   kReal, "attitude loop damping ratio") \
  X(att_ki,              "att.integral_gain",   "1/s",    4.0,      0.0,   50.0,  kReal, "attitude integral k_i (M_I += -k_i K_R e_R dt), < 2 zeta omega_n") \
  X(att_ki_limit,        "att.integral_limit",  "N*m",    0.0,      0.0,   5.0,   kReal, "cap on the attitude integral's per-axis bound; 0 = derived: the rotors' moment authority at hover") \
  X(thrust_tilt_max,     "thrust.tilt_max",     "rad",    0.6,      0.05,  1.2,   kReal, "maximum tilt of the thrust vector from vertical (a contact held needs <= 80% of it)") \
  X(thrust_min,          "thrust.min",          "N",      0.5,      0.0,   100.0, kReal, "lower clamp of the collective thrust f") \
  X(thrust_max_fraction, "thrust.max_fraction", "-",      0.9,      0.1,   1.0,   kReal, "upper clamp of f as a fraction of 4 k_f omega_max^2") \
  X(thrust_singular,     "thrust.singular",     "N",      0.01,     1e-6,  10.0,  kReal, "|u - m g z| below this is the singular case of eq. 16") \
  X(fo_tau,              "fo.tau",              "s",      0.05,     0.001, 10.0,  kReal, "force observer low-pass time constant") \
  X(fl_max_force,        "fl.max_force",        "N",      0.0,      0.0,   100.0, kReal, "contact-force bound F_max (0 = the vehicle's capacity); refused above the capacity") \
  X(fl_tau,              "fl.tau",              "s",      0.5,      0.01,  60.0,  kReal, "force-limit integrator time constant") \
  X(fs_imu_timeout,      "fs.imu_timeout",      "s",      0.05,     0.004, 1.0,   kReal, "IMU silent longer => disarm") \
  X(fs_mocap_timeout,    "fs.mocap_timeout",    "s",      0.1,      0.02,  5.0,   kReal, "newest mocap pose older => land") \
  X(fs_esc_timeout,      "fs.esc_timeout",      "s",      0.25,     0.05,  5.0,   kReal, "an ESC Status silent longer => land") \
  X(fs_node_timeout,     "fs.node_status_timeout","s",    3.0,      1.0,   30.0,  kReal, "a required NodeStatus silent longer => hold") \
  X(fs_imu_stuck_time,   "fs.imu_stuck_time",   "s",      0.1,      0.0,   10.0,  kReal, "IMU samples bit-identical this long => disarm (0 = off)") \
  X(fs_mocap_stuck_time, "fs.mocap_stuck_time", "s",      0.1,      0.0,   10.0,  kReal, "mocap poses bit-identical this long => land (0 = off)") \
  X(fs_rotor_lost_time,  "fs.rotor_lost_time",  "s",      0.1,      0.0,   10.0,  kReal, "an ESC's speed below fs.rotor_lost_ratio of its command this long => disarm (0 = off)") \
  X(fs_rotor_lost_ratio, "fs.rotor_lost_ratio", "-",      0.5,      0.05,  0.95,  kReal, "reported / commanded rotor speed below which a rotor counts as lost") \
  X(fs_clear_time,       "fs.clear_time",       "s",      1.0,      0.0,   60.0,  kReal, "a reason clears after its condition is false this long") \
  X(hold_max_speed,      "hold.max_speed",      "m/s",    0.5,      0.05,  5.0,   kReal, "hold-mode setpoint slew rate toward the commanded reference") \
  X(hold_max_yaw_rate,   "hold.max_yaw_rate",   "rad/s",  1.0,      0.05,  10.0,  kReal, "yaw setpoint slew rate") \
  X(land_speed,          "land.speed",          "m/s",    0.4,      0.05,  3.0,   kReal, "descent speed of the land setpoint") \
  X(land_detect_speed,   "land.detect_speed",   "m/s",    0.1,      0.01,  1.0,   kReal, "landed if |v| below this ...") \
  X(land_detect_error,   "land.detect_error",   "m",      0.3,      0.05,  5.0,   kReal, "... and the setpoint is this far below the vehicle ...") \
  X(land_detect_time,    "land.detect_time",    "s",      1.0,      0.1,   10.0,  kReal, "... for this long => disarm") \
  X(land_timeout,        "land.timeout",        "s",      60.0,     1.0,   600.0, kReal, "land mode longer than this => disarm") \
  X(nodes_gs,            "nodes.ground_station","-",      preset::kGroundStationNode,     1.0,   127.0, kInt,  "node ID of the only accepted command source") \
  X(nodes_imu,           "nodes.imu",           "-",      preset::kImuNode,     1.0,   127.0, kInt,  "node ID of the IMU") \
  X(nodes_mocap,         "nodes.mocap",         "-",      preset::kMocapNode,     1.0,   127.0, kInt,  "node ID of the mocap bridge") \
  X(nodes_esc_base,      "nodes.esc_base",      "-",      preset::kEscFirstNode,     1.0,   124.0, kInt,  "node ID of ESC 0 (ESC i = esc_base + i)") \
  X(nodes_require_status,"nodes.require_node_status","-", 1.0,      0.0,   1.0,   kBool, "1: NodeStatus of GS, IMU, mocap, ESCs required (3 s rule)")

// The parameters that may change while the vehicle is armed (the other attribute of the table, kept
// as its own list so the table's rows stay as they are). hil-controller applies a change of these
// between two control cycles without resetting the controller's state (VehicleController::retune:
// the virtual mass keeps its position and velocity, the force limit its integrator); every other
// parameter can be set only while disarmed. Gains and limits of the interaction loops are here; the
// vehicle model, the estimator, the attitude loop, the failsafe bounds and the node IDs are not.
#define HIL_CONTROL_PARAMS_SAFE_IN_FLIGHT(X) \
  X(vm_x_mass) X(vm_x_stiffness) X(vm_x_damping_abs) X(vm_x_damping_rel) X(vm_x_anchor) \
  X(vm_y_mass) X(vm_y_stiffness) X(vm_y_damping_abs) X(vm_y_damping_rel) X(vm_y_anchor) \
  X(vm_z_mass) X(vm_z_stiffness) X(vm_z_damping_abs) X(vm_z_damping_rel) X(vm_z_anchor) \
  X(vm_f_v_max) \
  X(imp_x_kp) X(imp_x_kd) X(imp_y_kp) X(imp_y_kd) X(imp_z_kp) X(imp_z_kd) \
  X(fl_max_force) X(fl_tau) \
  X(hold_max_speed) X(hold_max_yaw_rate) X(land_speed)
// clang-format on

enum class ParamId : uint16_t {
#define HIL_X(id, key, unit, def, lo, hi, kind, meaning) id,
  HIL_CONTROL_PARAMS(HIL_X)
#undef HIL_X
};

/// The table's default of parameter id (in the table's units: seconds, not µs).
inline constexpr double kParamDefaults[] = {
#define HIL_X(id, key, unit, def, lo, hi, kind, meaning) def,
    HIL_CONTROL_PARAMS(HIL_X)
#undef HIL_X
};
[[nodiscard]] constexpr double param_default(ParamId id) {
  return kParamDefaults[static_cast<std::size_t>(id)];
}

/// The upper clamp of the collective thrust: thrust.max_fraction of the four rotors at omega_max.
[[nodiscard]] constexpr double thrust_max_N(double max_fraction, double k_f, double omega_max_rad_s) {
  return max_fraction * 4.0 * k_f * omega_max_rad_s * omega_max_rad_s;
}
/// thrust_max_N() of the table's defaults.
[[nodiscard]] constexpr double default_thrust_max_N() {
  return thrust_max_N(param_default(ParamId::thrust_max_fraction), param_default(ParamId::rotor_k_f),
                      param_default(ParamId::rotor_omega_max));
}

}  // namespace hil::control
