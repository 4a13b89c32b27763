// The world description: everything a plant run needs, as plain structs. The YAML loader
// (hil/plant/world_file.hpp) fills it; the harness may fill it directly. Default-constructed members
// are the project's shared vehicle preset and sensor defaults; every field can be overridden.
//
// Conventions: world frame W is NED (z down), body frame B is FRD with its origin at the centre of
// mass; quaternions are Hamilton, q_WB rotates body vectors into world (v_W = q_WB * v_B); SI units;
// times are int64 microseconds of simulated time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/preset/vehicle.hpp"

namespace hil::plant {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;  // (Fx, Fy, Fz, Tx, Ty, Tz) in N and N·m

inline constexpr int kNumRotors = 4;
inline constexpr int kMaxWalls = 8;
inline constexpr int kMaxContactPoints = 8;  // the probe plus up to 7 more airframe points
inline constexpr int kMaxPushes = 16;
inline constexpr int kMaxPushSamples = 200000;  // rows of one push CSV (200 s at 1 kHz)
// Limits of the initial state (validate_world), per axis.
inline constexpr double kMaxInitialPosition_m = 1e5;
inline constexpr double kMaxInitialSpeed_m_s = 1e3;
inline constexpr double kMaxInitialRate_rad_s = 1e3;
inline constexpr double kMaxInitialTurnPerStep_rad = 0.1;  // |w| dt of the initial body rate
inline constexpr double kQuaternionNormTolerance = 0.01;   // |‖q‖ − 1| of initial.q_WB_wxyz
inline constexpr int32_t kEscCommandMax = 8191;            // uavcan.equipment.esc.RawCommand: int14
inline constexpr int32_t kEscCommandMin = -8192;

// "+" layout of arm length L in body FRD: rotor 0 front (+L,0,0), 1 right (0,+L,0), 2 back (−L,0,0),
// 3 left (0,−L,0).
std::array<Vec3, kNumRotors> plus_layout(double arm_length_m);

// Vehicle preset: an AscTec-Pelican-class quadrotor. The numbers the controller uses too (mass,
// inertia, rotor layout and spins, k_f, the moment constant, ω_max, the motor time constants, the
// probe, gravity) come from the shared vehicle preset, hil/preset/vehicle.hpp, which names their
// sources; the plant-only ones are sourced here:
// - rotor inertia 7e-5 kg·m²: estimate, a 10-inch (0.254 m) 12 g propeller as a thin rod
//   (m L²/12 = 6.5e-5) plus a motor bell of ≈ 20 g at 14 mm radius (0.4e-5). (RotorS' box model with
//   the radius as its length gives 1.4e-5, an underestimate.)
// - drag: linear (0.2, 0.2, 0.1) N·s/m, of the order of RotorS' rotor drag coefficient 8.06e-5 times
//   Σω at hover (≈ 0.22 N·s/m); quadratic ½ρC_dA with A ≈ 0.05 m² side / 0.1 m² top, C_d ≈ 1:
//   (0.03, 0.03, 0.06) N·s²/m²; angular 1e-3 N·m·s/rad (estimate, small).
struct VehicleParams {
  double mass_kg = preset::kMass_kg;
  Vec3 inertia_diag_kg_m2{preset::kInertia_kg_m2[0], preset::kInertia_kg_m2[1],
                          preset::kInertia_kg_m2[2]};  // principal moments about body x, y, z at the CoM
  std::array<Vec3, kNumRotors> rotor_positions_B_m = plus_layout(preset::kArmLength_m);
  // s_i: the drag-torque reaction of rotor i on the airframe is +s_i k_m ω_i² about +z_B; the rotor
  // spins about −s_i z_B.
  std::array<int, kNumRotors> rotor_spin = preset::kRotorSpin;
  double k_f_N_per_rad2_s2 = preset::kThrustConstant;    // thrust k_f ω² along −z_B
  double moment_constant_m = preset::kMomentConstant_m;  // k_m = moment_constant · k_f
  double omega_max_rad_s = preset::kOmegaMax_rad_s;
  double tau_up_s = preset::kMotorTauUp_s;        // first-order motor time constant when speeding up
  double tau_down_s = preset::kMotorTauDown_s;    // ... and when slowing down
  double rotor_inertia_kg_m2 = 7e-5;              // about the rotor axis; for the gyroscopic torque
  Vec3 drag_linear_N_s_m{0.2, 0.2, 0.1};          // per body axis, air at rest
  Vec3 drag_quadratic_N_s2_m2{0.03, 0.03, 0.06};  // per body axis
  Vec3 drag_angular_N_m_s{1e-3, 1e-3, 1e-3};      // per body axis, on ω_B
  Vec3 probe_B_m{preset::kProbe_B_m[0], preset::kProbe_B_m[1], preset::kProbe_B_m[2]};  // the paper's F_e
  std::vector<Vec3> extra_contact_points_B_m;  // other airframe points that touch walls

  double k_m() const { return moment_constant_m * k_f_N_per_rad2_s2; }
};

struct InitialState {
  Vec3 p_WB_W_m{0.0, 0.0, -1.0};
  Eigen::Quaterniond q_WB{1.0, 0.0, 0.0, 0.0};  // normalised by the plant
  Vec3 v_WB_W_m_s = Vec3::Zero();
  Vec3 w_WB_B_rad_s = Vec3::Zero();
  // Rotor speeds at t = 0; each ESC behaves as if it had been commanded this speed at t = 0 (so the
  // ESC timeout starts then).
  std::array<double, kNumRotors> rotor_speed_rad_s{0.0, 0.0, 0.0, 0.0};
};

// A 6-axis force/torque sensor. Model per axis j, evaluated every physics step of length h:
//   y ← y + α (w − y),  α = 1 − exp(−2π f_c h)   (first-order low-pass, exact for a held input);
//   reading = quantise(saturate(y + bias + σ·N(0,1)))  at the sensor's own rate, where saturate clips
//   to ±range and quantise rounds to the nearest multiple of resolution.
// Defaults like an ATI Mini40 with calibration SI-80-4: ranges Fx, Fy ±80 N, Fz ±240 N, Tx, Ty, Tz
// ±4 N·m (ATI Mini40 specifications); resolution 1/50 N (Fx, Fy), 1/25 N (Fz), 1/2000 N·m (T) —
// ATI's published Mini40 SI-80-4 figures as recalled, not re-checked against the current datasheet;
// noise σ = one resolution count; bandwidth 100 Hz (a software low-pass, chosen; the transducer's own
// resonance is in the kHz); rate 500 Hz (chosen).
struct FtSensorParams {
  double rate_hz = 500.0;
  double bandwidth_hz = 100.0;  // 0: no filter
  Vec6 bias = Vec6::Zero();
  Vec6 noise_std = (Vec6() << 0.02, 0.02, 0.04, 0.0005, 0.0005, 0.0005).finished();
  Vec6 range = (Vec6() << 80.0, 80.0, 240.0, 4.0, 4.0, 4.0).finished();
  Vec6 resolution = (Vec6() << 0.02, 0.02, 0.04, 0.0005, 0.0005, 0.0005).finished();  // 0: none
};

// A wall: the half-space {x : n̂·(x − point) < 0}; n̂ is the outward normal (from the wall into free
// space). Hunt–Crossley contact at each airframe contact point with penetration δ = max(0, −n̂·(x − point)):
//   F_n = max(0, k δ^n + λ δ^n δ̇)  along n̂  (the paper's Section III model, n = 1 there);
// friction (regularised Coulomb plus viscous), opposing the tangential velocity v_t of the point:
//   F_t = −μ F_n v_t / sqrt(|v_t|² + v_ε²) − b v_t,  v_ε = max(v_s, 2 μ F_n h / m_eff)
// where m_eff is the smallest effective mass of the airframe at that point. The floor on v_ε keeps
// the explicit step stable: the stick phase of a stiff Coulomb law cannot be resolved at 1 kHz, and
// the step (plant.hpp) damps a force of slope c = dF/dv only while c h / m_eff < 1 — at 1 its
// eigenvalue −1 leaves an undamped alternation from one step to the next (a 500 Hz ripple at 1 kHz,
// which the 500 Hz IMU and F/T samples alias to a bias, and which set a pressed probe rocking at
// 0.7 Hz). The regularised slope μ F_n / v_ε is at most m_eff / (2 h): the alternation decays by
// 0.39 per step.
struct WallParams {
  std::string name;
  Vec3 point_W_m{0.55, 0.0, 0.0};
  Vec3 normal_W{-1.0, 0.0, 0.0};  // normalised by the plant
  // Default 1e4 N/m: a probe tip with a stiff rubber pad on a rigid plate; the softest element in
  // series dominates. Why not stiffer: at h = 1 ms the contact must span many steps for every
  // effective mass at the probe (0.094 kg across the rod, 1.6 kg along it): ω h = sqrt(k/m_eff) h =
  // 0.33 at worst here; the plant refuses ω h > 1 (the scheme's limit is 2).
  double stiffness_N_per_m = 1e4;     // k, in N/m^n
  double damping_N_s_per_m2 = 1.5e4;  // λ, in N·s/m^(n+1); ≈ 3k(1−e)/(2v) for e = 0.5 at 0.5 m/s
  double exponent = 1.0;              // n, in [1, 3]
  double friction_mu = 0.3;
  double friction_slip_m_s = 0.01;      // v_s
  double friction_viscous_N_s_m = 0.0;  // b
  // The wall's F/T sensor, if any. It measures the force the vehicle applies to the wall (so a
  // press reads +Fz) and its torque about `ft_origin_W_m` (default: point_W_m), in the sensor frame
  // S: z_S = −n̂ (into the wall), x_S = the projection of ft_x_hint_W onto the wall plane (default
  // world +z, "down"; world +x if that is normal to the plane), y_S = z_S × x_S.
  std::optional<FtSensorParams> ft_sensor;
  std::optional<Vec3> ft_origin_W_m;
  Vec3 ft_x_hint_W{0.0, 0.0, 1.0};
};

enum class PushProfile { kStep, kRamp, kHalfSine, kSamples };
enum class PushFrame { kWorld, kBody };

// One sample of a tabulated push: time since the push's start, force in the push frame.
struct PushSample {
  int64_t t_us = 0;
  Vec3 force_N = Vec3::Zero();
};

// A human push: force f(t) applied at point_B_m on the airframe. With τ = t − start:
//   step:      f = A d̂                    for 0 ≤ τ < duration
//   ramp:      f = A d̂ min(τ/ramp, 1)     for 0 ≤ τ < duration
//   half_sine: f = A d̂ sin(π τ/duration)  for 0 ≤ τ ≤ duration
//   samples:   linear interpolation of `samples` (force vectors in the push frame) for
//              samples.front().t_us ≤ τ ≤ samples.back().t_us
// and 0 elsewhere; duration_us = 0 means "forever" for step and ramp. d̂ is expressed in `frame`
// (world: a fixed direction; body: turns with the airframe).
struct PushParams {
  PushProfile profile = PushProfile::kStep;
  int64_t start_us = 0;
  int64_t duration_us = 0;
  int64_t ramp_us = 0;
  double magnitude_N = 0.0;
  Vec3 direction{1.0, 0.0, 0.0};  // normalised by the plant
  PushFrame frame = PushFrame::kWorld;
  Vec3 point_B_m = Vec3::Zero();
  std::vector<PushSample> samples;  // profile kSamples only; times strictly increasing
  bool measured_by_hand_sensor = true;
};

// The hand tool's F/T sensor: reads the sum of the pushes it measures — the force the tool applies
// to the vehicle — in the world or body frame; its torque channel reads only bias and noise (a point
// contact at the tool tip, which is the sensor's origin).
struct HandFtParams {
  FtSensorParams sensor;
  PushFrame frame = PushFrame::kWorld;
};

// IMU at the centre of mass, axes = body FRD. Gyro: ω_B + bias + noise. Accelerometer: the specific
// force f_B = R_BW (a_W − g_W) + bias + noise (a_W the CoM's inertial acceleration, g_W = (0, 0, g)):
// zero in free fall, (0, 0, −g) when level at rest, and it includes contact and push forces.
// Per-sample σ = noise density · sqrt(rate). Each reading is clipped to ±range.
// Defaults: the ADIS16448 figures RotorS uses: gyro 3.394e-4 rad/s/√Hz (2·35 °/h/√Hz), accel 4e-3
// m/s²/√Hz; ranges ±2000 °/s and ±16 g (typical MEMS full scale, chosen); bias zero; 500 Hz.
struct ImuParams {
  double rate_hz = 500.0;
  double gyro_noise_density = 3.3937e-4;  // rad/s/√Hz
  Vec3 gyro_bias_rad_s = Vec3::Zero();
  double gyro_range_rad_s = 34.9066;  // 2000 °/s
  double accel_noise_density = 4e-3;  // m/s²/√Hz
  Vec3 accel_bias_m_s2 = Vec3::Zero();
  double accel_range_m_s2 = 156.96;  // 16 g
};

// Motion capture: pose measured at each multiple of its period, delivered latency_us later (rounded
// up to the physics step). Position noise σ_p per axis; attitude noise: q_meas = q_WB ⊗ Exp(δθ),
// δθ ~ N(0, σ_θ² I) in body axes. Defaults: an OptiTrack-class system at 100 Hz, 10 ms end-to-end.
struct MocapParams {
  double rate_hz = 100.0;
  int64_t latency_us = 10000;
  double position_noise_m = 3e-4;
  double attitude_noise_rad = 1.7e-3;  // ≈ 0.1°
};

// Battery: V_oc = V_empty + (V_full − V_empty)·SoC; terminal voltage V = V_oc − R I. Defaults: a 3S
// 6250 mAh LiPo as on the Pelican.
struct BatteryParams {
  double voltage_full_V = 12.6;
  double voltage_empty_V = 10.5;
  double capacity_Ah = 6.25;
  double internal_resistance_ohm = 0.03;
  double initial_soc = 1.0;
};

// ESCs: command c ∈ [−8192, 8191] (RawCommand int14; outside is rejected as invalid) maps to the
// target speed ω* = ω_max·c/8191 for c > 0 and 0 (stop) for c ≤ 0. No valid command for more than
// timeout_us ⇒ the target drops to 0 (ArduPilot AP_Periph's ESC_CMD_TIMO default: 200 ms; 0 disables).
// Status model: electrical power P_e = k_m ω³/η + P_idle, current I = P_e/V, temperature first-order
// toward T_amb + R_th (P_e − k_m ω³) with time constant τ_th.
struct EscParams {
  int64_t timeout_us = 200000;
  double status_rate_hz = 20.0;
  double efficiency = 0.75;
  double idle_power_W = 0.5;
  double thermal_resistance_K_per_W = 1.0;
  double thermal_time_constant_s = 60.0;
  double ambient_K = 298.15;
  BatteryParams battery;
};

// Ground-station commands for the binary's scripted ground-station node (the plant itself ignores
// them). Each sets only the fields it names.
enum class GsMode { kHold, kInteraction, kLand };
struct GroundStationCommand {
  int64_t t_us = 0;
  std::optional<bool> arm;
  std::optional<GsMode> mode;
  std::optional<Vec3> f_v_W_N;
  std::optional<Vec3> p_ref_W_m;
  std::optional<double> yaw_ref_rad;
  std::optional<double> force_limit_N;
};

struct World {
  uint64_t seed = 1;
  int64_t duration_us = 0;  // for the binary; 0: run until stopped
  int64_t dt_us = 1000;
  double gravity_m_s2 = preset::kGravity_m_s2;  // along +z_W (down)
  VehicleParams vehicle;
  InitialState initial;
  std::vector<WallParams> walls;
  std::vector<PushParams> pushes;
  std::optional<HandFtParams> hand_ft;
  ImuParams imu;
  MocapParams mocap;
  EscParams esc;
  std::vector<GroundStationCommand> ground_station;
};

// A world that breaks a rule; `field` is the path of the offending key as in the world file
// (e.g. "walls[0].stiffness_N_per_m").
class WorldError : public std::invalid_argument {
 public:
  WorldError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)), message_(message) {}
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string field_;
  std::string message_;
};

// Checks every range and cross-field rule; throws WorldError naming the first offending field.
void validate_world(const World& world);

// The sensor period for a rate, in µs; throws WorldError(field) unless 1e6/rate_hz is a whole
// multiple of dt_us.
int64_t period_us_for(double rate_hz, int64_t dt_us, const std::string& field);

const char* to_string(GsMode mode);
std::optional<GsMode> gs_mode_from_string(const std::string& name);

}  // namespace hil::plant
