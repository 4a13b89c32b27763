#include "hil/plant/plant.hpp"

#include <cmath>
#include <cstring>
#include <exception>
#include <vector>

#include "esc.hpp"
#include "hil/plant/noise.hpp"
#include "model.hpp"
#include "sensors.hpp"
#include "simbody_body.hpp"

namespace hil::plant {

const char* to_string(CommandStatus s) {
  switch (s) {
    case CommandStatus::kAccepted: return "accepted";
    case CommandStatus::kBadIndex: return "bad_index";
    case CommandStatus::kOutOfRange: return "out_of_range";
    case CommandStatus::kQueueFull: return "queue_full";
    case CommandStatus::kOutOfOrder: return "out_of_order";
  }
  return "?";
}

namespace {

World normalised(World w) {
  validate_world(w);
  w.initial.q_WB.normalize();
  for (WallParams& wall : w.walls) {
    wall.normal_W.normalize();
    if (!wall.ft_origin_W_m) wall.ft_origin_W_m = wall.point_W_m;
  }
  for (PushParams& p : w.pushes) p.direction.normalize();
  return w;
}

// Rotation R_WS of a wall's sensor frame (columns x_S, y_S, z_S in W), see WallParams.
Eigen::Matrix3d wall_sensor_frame(const WallParams& wall) {
  const Vec3 z = -wall.normal_W;
  Vec3 x = wall.ft_x_hint_W - wall.ft_x_hint_W.dot(z) * z;
  if (x.norm() < 1e-6) x = Vec3::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Vec3::UnitY() - z.y() * z;
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

}  // namespace

struct Plant::Impl {
  World world;
  double h;
  Vec3 g_W;
  detail::SimbodyFreeBody body;
  NoiseSource noise;
  PlantCounters counters;
  detail::EscBank esc;
  detail::ImuModel imu;
  detail::MocapModel mocap;
  std::vector<detail::FtSensorModel> wall_ft;  // one per wall; used only where the wall has a sensor
  std::vector<Eigen::Matrix3d> R_WS;           // wall sensor frames
  std::optional<detail::FtSensorModel> hand_ft;
  std::array<Vec3, kMaxContactPoints> points_B{};
  std::array<double, kMaxContactPoints> points_m_eff{};
  int num_points = 0;

  int64_t t_us = 0;
  detail::RigidBodyState x;    // state at t
  detail::RigidBodyAccel acc;  // accelerations realised at t (with the predicted velocity)
  bool failed = false;
  const char* failure = "";
  char simbody_message[200] = {};  // what() of an exception of the dynamics, copied without allocating
  Samples samples;
  GroundTruth truth;
  // True sensor inputs at t, held over the next step by the F/T filters.
  std::array<Vec6, kMaxWalls> wall_wrench{};
  Vec6 hand_wrench = Vec6::Zero();

  explicit Impl(const World& w_in)
      : world(normalised(w_in)),
        h(static_cast<double>(world.dt_us) * 1e-6),
        g_W(0.0, 0.0, world.gravity_m_s2),
        body(world.vehicle.mass_kg, world.vehicle.inertia_diag_kg_m2),
        noise(world.seed),
        esc(world, &counters),
        imu(world.imu, world.dt_us),
        mocap(world.mocap, world.dt_us) {
    const VehicleParams& v = world.vehicle;
    points_B[0] = v.probe_B_m;
    num_points = 1;
    for (const Vec3& p : v.extra_contact_points_B_m) points_B[num_points++] = p;
    for (int i = 0; i < num_points; ++i) {
      points_m_eff[i] = detail::min_effective_mass(v.mass_kg, v.inertia_diag_kg_m2, points_B[i]);
    }
    for (const WallParams& wall : world.walls) {
      wall_ft.emplace_back(wall.ft_sensor.value_or(FtSensorParams{}), world.dt_us);
      R_WS.push_back(wall_sensor_frame(wall));
    }
    if (world.hand_ft) hand_ft.emplace(world.hand_ft->sensor, world.dt_us);

    x.q_WB = world.initial.q_WB;
    x.p_WB_W = world.initial.p_WB_W_m;
    x.v_WB_W = world.initial.v_WB_W_m_s;
    x.w_WB_W = x.q_WB * world.initial.w_WB_B_rad_s;
    acc = evaluate(x, 0);
    take_samples();
  }

  // Forces at state s and time t, one Simbody realisation; fills the force parts of `truth`.
  detail::RigidBodyAccel evaluate(const detail::RigidBodyState& s, int64_t t) {
    const VehicleParams& v = world.vehicle;
    const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();  // R_WB
    const Vec3 w_B = R.transpose() * s.w_WB_W;
    const Vec3 v_B = R.transpose() * s.v_WB_W;

    const detail::BodyWrench rotors = detail::rotor_wrench(v, esc.omega(), w_B);
    const detail::BodyWrench drag = detail::drag_wrench(v, v_B, w_B);
    detail::Wrench total;
    total.force_W = R * (rotors.force_B + drag.force_B) + v.mass_kg * g_W;
    total.torque_W = R * (rotors.torque_B + drag.torque_B);

    // Walls: every contact point against every half-space.
    truth.contact_force_W_N.setZero();
    truth.penetration_m = 0.0;
    truth.num_walls = static_cast<int>(world.walls.size());
    Vec3 r_W[kMaxContactPoints];
    Vec3 v_W[kMaxContactPoints];
    for (int k = 0; k < num_points; ++k) {
      r_W[k] = R * points_B[k];
      v_W[k] = s.v_WB_W + s.w_WB_W.cross(r_W[k]);
    }
    for (size_t i = 0; i < world.walls.size(); ++i) {
      const WallParams& wall = world.walls[i];
      WallTruth& wt = truth.walls[i];
      wt = WallTruth{};
      Vec3 torque_on_wall_W = Vec3::Zero();
      for (int k = 0; k < num_points; ++k) {
        const Vec3 p_W = s.p_WB_W + r_W[k];
        const detail::PointContact c =
            detail::hunt_crossley(wall, wall.normal_W, p_W, v_W[k], points_m_eff[k], h);
        if (!c.in_contact) continue;
        wt.in_contact = true;
        wt.penetration_m = std::max(wt.penetration_m, c.penetration_m);
        wt.normal_force_N += c.normal_force_N;
        wt.force_on_vehicle_W_N += c.force_W;
        total.force_W += c.force_W;
        total.torque_W += r_W[k].cross(c.force_W);
        torque_on_wall_W += (p_W - *wall.ft_origin_W_m).cross(-c.force_W);
      }
      const Eigen::Matrix3d R_SW = R_WS[i].transpose();
      wt.sensor_force_S_N = R_SW * (-wt.force_on_vehicle_W_N);
      wt.sensor_torque_S_N_m = R_SW * torque_on_wall_W;
      wall_wrench[i] << wt.sensor_force_S_N, wt.sensor_torque_S_N_m;
      truth.contact_force_W_N += wt.force_on_vehicle_W_N;
      truth.penetration_m = std::max(truth.penetration_m, wt.penetration_m);
    }

    // Pushes.
    truth.push_force_W_N.setZero();
    Vec3 hand_W = Vec3::Zero();
    for (const PushParams& p : world.pushes) {
      const Vec3 f = detail::push_force(p, t);
      const Vec3 f_W = p.frame == PushFrame::kWorld ? f : Vec3(R * f);
      total.force_W += f_W;
      total.torque_W += (R * p.point_B_m).cross(f_W);
      truth.push_force_W_N += f_W;
      if (p.measured_by_hand_sensor) hand_W += f_W;
    }
    if (world.hand_ft) {
      truth.hand_force_N = world.hand_ft->frame == PushFrame::kWorld ? hand_W : Vec3(R.transpose() * hand_W);
      hand_wrench << truth.hand_force_N, Vec3::Zero();
    }
    return body.accelerations(s, total);
  }

  void take_samples() {
    const Eigen::Matrix3d R = x.q_WB.toRotationMatrix();
    GroundTruth& g = truth;
    g.t_us = t_us;
    g.p_WB_W_m = x.p_WB_W;
    g.q_WB = x.q_WB;
    g.v_WB_W_m_s = x.v_WB_W;
    g.w_WB_B_rad_s = R.transpose() * x.w_WB_W;
    g.a_WB_W_m_s2 = acc.a_W;
    g.alpha_WB_B_rad_s2 = R.transpose() * acc.alpha_W;
    g.specific_force_B_m_s2 = R.transpose() * (acc.a_W - g_W);
    g.rotor_speed_rad_s = esc.omega();
    g.rotor_target_rad_s = esc.target();
    g.esc_command = esc.latched();
    g.battery_voltage_V = esc.voltage_V();
    g.battery_soc = esc.soc();
    g.battery_current_A = esc.total_current_A();

    // Fixed order of noise draws: IMU, mocap, wall F/T (wall order), hand F/T.
    Samples& s = samples;
    s.t_us = t_us;
    s.imu_due = detail::due_at(t_us, imu.period_us());
    if (s.imu_due) s.imu = imu.read(t_us, g.w_WB_B_rad_s, g.specific_force_B_m_s2, noise);
    s.mocap_due = mocap.step(t_us, x.p_WB_W, x.q_WB, noise, &s.mocap);
    for (size_t i = 0; i < world.walls.size(); ++i) {
      s.wall_ft_due[i] = world.walls[i].ft_sensor && detail::due_at(t_us, wall_ft[i].period_us());
      if (s.wall_ft_due[i]) s.wall_ft[i] = wall_ft[i].read(t_us, noise);
    }
    s.hand_ft_due = hand_ft && detail::due_at(t_us, hand_ft->period_us());
    if (s.hand_ft_due) s.hand_ft = hand_ft->read(t_us, noise);
    for (int i = 0; i < kNumRotors; ++i) {
      s.esc_status_due[i] = detail::due_at(t_us, esc.status_period_us());
      if (s.esc_status_due[i]) s.esc_status[i] = esc.status(i, t_us);
    }
  }

  StepStatus fail(const char* reason) {
    failed = true;
    failure = reason;
    ++counters.steps_refused_nonfinite;
    return StepStatus::kNonFiniteState;
  }

  StepStatus step() {
    if (failed) {
      ++counters.steps_refused_nonfinite;
      return StepStatus::kNonFiniteState;
    }
    // F/T filters over [t, t + h] with the wrench of t held (zero-order hold).
    for (size_t i = 0; i < world.walls.size(); ++i) {
      if (world.walls[i].ft_sensor) wall_ft[i].advance(wall_wrench[i]);
    }
    if (hand_ft) hand_ft->advance(hand_wrench);

    esc.advance(t_us);  // latch commands due at t, timeout rule, motor speeds to t + h

    // Velocity Verlet with a predicted velocity (see plant.hpp).
    const double hh = 0.5 * h * h;
    detail::RigidBodyState next;
    next.p_WB_W = x.p_WB_W + h * x.v_WB_W + hh * acc.a_W;
    next.q_WB = (detail::quat_exp(h * x.w_WB_W + hh * acc.alpha_W) * x.q_WB).normalized();
    next.v_WB_W = x.v_WB_W + h * acc.a_W;
    next.w_WB_W = x.w_WB_W + h * acc.alpha_W;
    const int64_t t_next = t_us + world.dt_us;
    // Simbody is never handed a state that is not finite (it throws on one, e.g. "Inertia matrix
    // contains a NaN"): the predicted state is checked first.
    if (!next.p_WB_W.allFinite() || !next.q_WB.coeffs().allFinite() || !next.v_WB_W.allFinite() ||
        !next.w_WB_W.allFinite())
      return fail("the predicted state is not finite (the physics diverged)");
    detail::RigidBodyAccel acc_next;
    try {
      acc_next = evaluate(next, t_next);
    } catch (const std::exception& e) {
      // Not the hot path's business to throw: the step ends here, the plant stops with a reason.
      std::strncpy(simbody_message, "Simbody: ", sizeof simbody_message - 1);
      std::strncat(simbody_message, e.what(), sizeof simbody_message - std::strlen(simbody_message) - 1);
      for (char& c : simbody_message)
        if (c == '\n') c = ' ';
      return fail(simbody_message);
    }
    next.v_WB_W = x.v_WB_W + (0.5 * h) * (acc.a_W + acc_next.a_W);
    next.w_WB_W = x.w_WB_W + (0.5 * h) * (acc.alpha_W + acc_next.alpha_W);

    if (!next.p_WB_W.allFinite() || !next.q_WB.coeffs().allFinite() || !next.v_WB_W.allFinite() ||
        !next.w_WB_W.allFinite() || !acc_next.a_W.allFinite() || !acc_next.alpha_W.allFinite())
      return fail("the state is not finite after the step (the physics diverged)");
    x = next;
    acc = acc_next;
    t_us = t_next;
    ++counters.steps;
    take_samples();
    return StepStatus::kOk;
  }
};

Plant::Plant(const World& world) : impl_(std::make_unique<Impl>(world)) {}
Plant::~Plant() = default;

StepStatus Plant::step() {
  return impl_->step();
}

const char* Plant::failure_reason() const {
  return impl_->failure;
}

CommandStatus Plant::set_esc_command(int esc_index, int32_t command, int64_t effective_us) {
  return impl_->esc.enqueue(esc_index, command, effective_us);
}

CommandStatus Plant::set_esc_commands(const std::array<int32_t, kNumRotors>& commands, int64_t effective_us) {
  CommandStatus first = CommandStatus::kAccepted;
  for (int i = 0; i < kNumRotors; ++i) {
    const CommandStatus s = impl_->esc.enqueue(i, commands[i], effective_us);
    if (first == CommandStatus::kAccepted) first = s;
  }
  return first;
}

int64_t Plant::time_us() const {
  return impl_->t_us;
}
int64_t Plant::dt_us() const {
  return impl_->world.dt_us;
}
const Samples& Plant::samples() const {
  return impl_->samples;
}
const GroundTruth& Plant::truth() const {
  return impl_->truth;
}
const PlantCounters& Plant::counters() const {
  return impl_->counters;
}
const World& Plant::world() const {
  return impl_->world;
}

}  // namespace hil::plant
