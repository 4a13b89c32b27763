// The plant: a quadrotor airframe (Simbody free body) with four rotors, walls, human pushes, sensors
// and ESCs, advanced by a fixed step. No I/O, no clock, no logging; step() never throws and never
// allocates, Simbody included (its realize(Stage::Acceleration) would allocate two 6-element
// temporaries per call, so the free body's forward dynamics take an allocation-free route:
// plant/src/simbody_body.cpp; tests/plant/test_no_alloc).
//
// Time model. The plant's clock t is int64 µs, advancing by dt_us per step(). After construction and
// after every step(), samples() holds the sensor readings that fall due at time_us() and truth() the
// ground truth at time_us(); both come from the one Simbody realisation of that instant.
//
// Integration (one Simbody realisation per step; h = dt): velocity Verlet with a predicted
// velocity for the force evaluation,
//   p⁺ = p + v h + ½ a h²,   q⁺ = Exp(ω h + ½ α h²) ⊗ q  (ω, α in W; then normalised),
//   forces at (p⁺, q⁺, v + a h, ω + α h, rotor speeds at t + h)  →  a⁺, α⁺  (Simbody),
//   v⁺ = v + ½ (a + a⁺) h,   ω⁺ = ω + ½ (α + α⁺) h.
// It is exact for constant acceleration (free fall), symplectic (bounded energy error) for
// position-dependent forces such as the Hunt–Crossley spring, and second order with velocity-
// dependent ones (damping, drag, friction), which see the predicted velocity. Motor speeds follow
// their first-order law exactly: ω_i⁺ = ω* + (ω_i − ω*) exp(−h/τ), τ = τ_up if ω* > ω_i else τ_down.
//
// ESC commands. set_esc_command(i, c, t_eff) queues a command that takes effect at t_eff; a step that
// starts at t applies every queued command with t_eff ≤ t (commands are quantised up to the physics
// step grid: a command effective inside (t, t + h) acts from t + h). Commands must arrive in
// non-decreasing t_eff per ESC.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "hil/plant/world.hpp"

namespace hil::plant {

struct ImuSample {
  int64_t t_us = 0;
  Vec3 gyro_B_rad_s = Vec3::Zero();
  Vec3 accel_B_m_s2 = Vec3::Zero();  // specific force, see ImuParams
};

struct MocapSample {
  int64_t t_measured_us = 0;   // the instant the pose is of
  int64_t t_delivered_us = 0;  // t_measured + latency, rounded up to the physics step
  Vec3 p_WB_W_m = Vec3::Zero();
  Eigen::Quaterniond q_WB{1.0, 0.0, 0.0, 0.0};
};

struct WrenchSample {
  int64_t t_us = 0;
  Vec3 force_N = Vec3::Zero();     // in the sensor frame
  Vec3 torque_N_m = Vec3::Zero();  // in the sensor frame, about its origin
};

// Contents of uavcan.equipment.esc.Status.
struct EscStatusSample {
  int64_t t_us = 0;
  uint8_t esc_index = 0;
  uint32_t error_count = 0;  // timeouts and rejected commands since the motor last (re)started
  float voltage_V = 0.0f;
  float current_A = 0.0f;
  float temperature_K = 0.0f;
  int32_t rpm = 0;               // ≥ 0
  uint8_t power_rating_pct = 0;  // latched command / 8191, in percent
};

// The readings that fall due at t_us; a reading is valid only where its `*_due` flag is set.
struct Samples {
  int64_t t_us = 0;
  bool imu_due = false;
  ImuSample imu;
  bool mocap_due = false;  // a pose was delivered at t_us (measured latency earlier)
  MocapSample mocap;
  std::array<bool, kMaxWalls> wall_ft_due{};  // indexed like World::walls; only walls with a sensor
  std::array<WrenchSample, kMaxWalls> wall_ft{};
  bool hand_ft_due = false;
  WrenchSample hand_ft;
  std::array<bool, kNumRotors> esc_status_due{};
  std::array<EscStatusSample, kNumRotors> esc_status{};
};

struct WallTruth {
  bool in_contact = false;
  double penetration_m = 0.0;                // deepest contact point
  double normal_force_N = 0.0;               // Σ F_n over contact points
  Vec3 force_on_vehicle_W_N = Vec3::Zero();  // normal + friction, Σ over points
  Vec3 sensor_force_S_N = Vec3::Zero();      // noiseless wall F/T input (see WallParams)
  Vec3 sensor_torque_S_N_m = Vec3::Zero();
};

struct GroundTruth {
  int64_t t_us = 0;
  Vec3 p_WB_W_m = Vec3::Zero();
  Eigen::Quaterniond q_WB{1.0, 0.0, 0.0, 0.0};
  Vec3 v_WB_W_m_s = Vec3::Zero();
  Vec3 w_WB_B_rad_s = Vec3::Zero();
  Vec3 a_WB_W_m_s2 = Vec3::Zero();            // CoM inertial acceleration
  Vec3 alpha_WB_B_rad_s2 = Vec3::Zero();      // angular acceleration, body axes
  Vec3 specific_force_B_m_s2 = Vec3::Zero();  // R_BW (a_W − g_W): the noiseless accelerometer
  std::array<double, kNumRotors> rotor_speed_rad_s{};
  // The ESC targets and latched commands of the step that ended at t_us (commands effective at t_us
  // are latched when the next step starts).
  std::array<double, kNumRotors> rotor_target_rad_s{};
  std::array<int32_t, kNumRotors> esc_command{};
  Vec3 contact_force_W_N = Vec3::Zero();  // Σ over walls, on the vehicle
  double penetration_m = 0.0;             // max over walls
  int num_walls = 0;
  std::array<WallTruth, kMaxWalls> walls{};
  Vec3 push_force_W_N = Vec3::Zero();  // Σ over pushes, on the vehicle
  Vec3 hand_force_N = Vec3::Zero();    // noiseless hand F/T input, in its frame
  double battery_voltage_V = 0.0;
  double battery_soc = 0.0;
  double battery_current_A = 0.0;
};

enum class StepStatus { kOk, kNonFiniteState };
enum class CommandStatus { kAccepted, kBadIndex, kOutOfRange, kQueueFull, kOutOfOrder };
const char* to_string(CommandStatus status);

// Every rejection has a counter.
struct PlantCounters {
  uint64_t steps = 0;
  uint64_t steps_refused_nonfinite = 0;  // step() after the state went non-finite
  uint64_t esc_commands_accepted = 0;
  uint64_t esc_rejected_bad_index = 0;
  uint64_t esc_rejected_out_of_range = 0;  // outside int14 [−8192, 8191]
  uint64_t esc_rejected_queue_full = 0;    // more than kEscQueueDepth pending
  uint64_t esc_rejected_out_of_order = 0;  // t_eff earlier than the last queued one
  std::array<uint64_t, kNumRotors> esc_timeouts{};
  uint64_t battery_brownouts = 0;  // load exceeded what the battery can deliver; V clamped
};

inline constexpr int kEscQueueDepth = 16;

class Plant {
 public:
  // Validates the world (throws WorldError naming the field), builds the Simbody model, realises the
  // initial state and takes the samples due at t = 0.
  explicit Plant(const World& world);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Advances by dt_us. After a non-finite state the plant stops and returns kNonFiniteState: the
  // state (or its predicted half) is no longer finite, or Simbody refused to realise it (an
  // exception of the dynamics, caught here at the step boundary: step() itself never throws).
  // failure_reason() then says which.
  StepStatus step();
  // Why the plant stopped ("" while it runs): e.g. "the predicted state is not finite (the physics
  // diverged)", "Simbody: Inertia matrix contains a NaN ...". Valid for the plant's lifetime.
  const char* failure_reason() const;

  // Queues a RawCommand value for ESC `esc_index` taking effect at `effective_us` (see the top).
  CommandStatus set_esc_command(int esc_index, int32_t command, int64_t effective_us);
  // The four commands of one RawCommand; returns the first non-accepted status, if any.
  CommandStatus set_esc_commands(const std::array<int32_t, kNumRotors>& commands, int64_t effective_us);

  int64_t time_us() const;
  int64_t dt_us() const;
  const Samples& samples() const;
  const GroundTruth& truth() const;
  const PlantCounters& counters() const;
  const World& world() const;  // as validated and normalised

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil::plant
