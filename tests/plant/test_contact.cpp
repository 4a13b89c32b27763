// Walls: Hunt–Crossley equilibrium, the wall F/T sensor, the IMU in contact, an elastic bounce,
// Coulomb sliding, the stiffness rule.
#include <gtest/gtest.h>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

// Gravity off, the probe tip touching a wall at x_w with normal −x, a constant push F along +x at the
// probe (on the line through the CoM: no torque). Equilibrium: k δ^n = F ⇒ δ = (F/k)^(1/n).
World pressed_world(double force_N, double exponent) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.p_WB_W_m = Vec3(0.0, 0.0, -1.0);
  WallParams wall;
  wall.point_W_m = Vec3(0.40, 0.0, -1.0);  // the probe tip at t = 0
  wall.normal_W = Vec3(-1.0, 0.0, 0.0);
  wall.exponent = exponent;
  wall.stiffness_N_per_m = exponent == 1.0 ? 1e4 : 2e5;
  // λ δ^n: enough damping that the contact settles within the test for either exponent.
  wall.damping_N_s_per_m2 = exponent == 1.0 ? 1.5e4 : 1e6;
  FtSensorParams ft;
  wall.ft_sensor = ft;
  wall.ft_origin_W_m = Vec3(0.40, 0.1, -1.0);  // 10 cm beside the contact: a torque about it
  w.walls.push_back(wall);
  PushParams push;
  push.magnitude_N = force_N;
  push.direction = Vec3(1.0, 0.0, 0.0);
  push.point_B_m = Vec3(0.40, 0.0, 0.0);
  w.pushes.push_back(push);
  return w;
}

void check_equilibrium(double force_N, double exponent) {
  World w = pressed_world(force_N, exponent);
  const double k = w.walls[0].stiffness_N_per_m;
  Plant p(w);
  test::run_steps(p, 6000);
  const double delta = std::pow(force_N / k, 1.0 / exponent);
  const WallTruth& wt = p.truth().walls[0];
  ASSERT_TRUE(wt.in_contact);
  EXPECT_NEAR(wt.penetration_m, delta, 1e-6 * delta);
  EXPECT_NEAR(wt.normal_force_N, force_N, 1e-6 * force_N);
  EXPECT_NEAR(p.truth().p_WB_W_m.x(), delta, 1e-6 * delta);
  EXPECT_LT(p.truth().v_WB_W_m_s.norm(), 1e-6);
}

TEST(PlantContact, PressedOnAWallSettlesAtHuntCrossleyPenetration) {
  check_equilibrium(10.0, 1.0);
}
TEST(PlantContact, PressedOnAWallSettlesAtHuntCrossleyPenetrationExponent) {
  check_equilibrium(15.0, 1.5);
}

// The wall's sensor frame for normal −x: z_S = +x (into the wall), x_S = world down, y_S = z_S × x_S =
// −y. The vehicle presses with F along +x: Fz_S = +F. Torque about the origin o, 10 cm to +y of the
// contact point c: (c − o) × F_wall = (δ, −0.1, 0) × (F, 0, 0) = (0, 0, 0.1 F) in W, i.e. Tx_S = 0.1 F.
TEST(PlantContact, WallSensorReadsTheContactWrenchWithinItsNoise) {
  const double F = 10.0;
  World w = pressed_world(F, 1.0);
  Plant p(w);
  test::run_steps(p, 5000);
  const WallTruth& wt = p.truth().walls[0];
  EXPECT_NEAR(wt.sensor_force_S_N.z(), F, 1e-6);
  EXPECT_NEAR(wt.sensor_force_S_N.x(), 0.0, 1e-9);
  EXPECT_NEAR(wt.sensor_force_S_N.y(), 0.0, 1e-9);
  EXPECT_NEAR(wt.sensor_torque_S_N_m.x(), 0.1 * F, 1e-6);
  EXPECT_NEAR(wt.sensor_torque_S_N_m.y(), 0.0, 1e-9);
  EXPECT_NEAR(wt.sensor_torque_S_N_m.z(), 0.0, 1e-9);

  // With the default (Mini40-like) noise and quantisation: every reading within 5σ + one count, and
  // the mean within its standard error.
  World noisy = pressed_world(F, 1.0);
  Plant q(noisy);
  test::run_steps(q, 2000);
  const FtSensorParams& s = *noisy.walls[0].ft_sensor;
  double sum_fz = 0.0;
  double sum_tx = 0.0;
  int n = 0;
  while (n < 2000) {
    q.step();
    if (!q.samples().wall_ft_due[0]) continue;
    const WrenchSample& r = q.samples().wall_ft[0];
    EXPECT_LT(std::abs(r.force_N.z() - F), 5.0 * s.noise_std[2] + s.resolution[2]);
    EXPECT_LT(std::abs(r.torque_N_m.x() - 0.1 * F), 5.0 * s.noise_std[3] + s.resolution[3]);
    sum_fz += r.force_N.z();
    sum_tx += r.torque_N_m.x();
    ++n;
  }
  EXPECT_NEAR(sum_fz / n, F, 4.0 * s.noise_std[2] / std::sqrt(n) + 0.01 * s.resolution[2]);
  EXPECT_NEAR(sum_tx / n, 0.1 * F, 4.0 * s.noise_std[3] / std::sqrt(n) + 0.01 * s.resolution[3]);
}

// Dropped on a floor (normal −z: up) onto a contact point under the CoM: during the bounce the
// accelerometer reads the contact force per mass, f_B = R_BW F_contact / m, and g is absent from it.
TEST(PlantContact, ImuSpecificForceIncludesContactForce) {
  World w = test::quiet_world();
  w.vehicle.extra_contact_points_B_m = {Vec3(0.0, 0.0, 0.1)};
  w.initial.p_WB_W_m = Vec3(0.0, 0.0, -0.15);  // the point 5 cm above the floor
  WallParams floor;
  floor.point_W_m = Vec3::Zero();
  floor.normal_W = Vec3(0.0, 0.0, -1.0);
  w.walls.push_back(floor);
  Plant p(w);
  int in_contact = 0;
  for (int k = 0; k < 3000; ++k) {
    p.step();
    if (!p.samples().imu_due) continue;
    const GroundTruth& g = p.truth();
    const Vec3 expected = g.q_WB.conjugate() * g.contact_force_W_N / 1.6;
    ASSERT_LT((p.samples().imu.accel_B_m_s2 - expected).norm(), 1e-9) << k;
    if (g.walls[0].in_contact) ++in_contact;
  }
  EXPECT_GT(in_contact, 100);
  // Settled on the floor: the contact carries the weight, the accelerometer reads −g on z.
  EXPECT_NEAR(p.samples().imu.accel_B_m_s2.z(), -hil::preset::kGravity_m_s2, 1e-3);
  EXPECT_NEAR(p.truth().walls[0].penetration_m, 1.6 * hil::preset::kGravity_m_s2 / 1e4, 1e-6);
}

// λ = 0: the Hunt–Crossley spring is conservative and the integrator nearly so across the impact.
TEST(PlantContact, ElasticBounceKeepsItsEnergy) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.p_WB_W_m = Vec3(0.0, 0.0, -1.0);
  w.initial.v_WB_W_m_s = Vec3(0.5, 0.0, 0.0);
  WallParams wall;
  wall.point_W_m = Vec3(0.45, 0.0, 0.0);
  wall.normal_W = Vec3(-1.0, 0.0, 0.0);
  wall.damping_N_s_per_m2 = 0.0;
  w.walls.push_back(wall);
  Plant p(w);
  bool touched = false;
  while (p.time_us() < 500000) {
    p.step();
    touched = touched || p.truth().walls[0].in_contact;
  }
  ASSERT_TRUE(touched);
  EXPECT_FALSE(p.truth().walls[0].in_contact);
  // Measured: restitution 1.0006 (the impact and release fall between steps); bound 0.2%.
  EXPECT_NEAR(p.truth().v_WB_W_m_s.x(), -0.5, 0.001);
}

// With damping the bounce loses energy (Hunt–Crossley's hysteresis) and the force never pulls.
TEST(PlantContact, DampedBounceLosesEnergyAndNeverPulls) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.v_WB_W_m_s = Vec3(0.5, 0.0, 0.0);
  w.initial.p_WB_W_m = Vec3::Zero();
  WallParams wall;
  wall.point_W_m = Vec3(0.45, 0.0, 0.0);
  wall.normal_W = Vec3(-1.0, 0.0, 0.0);
  w.walls.push_back(wall);
  Plant p(w);
  while (p.time_us() < 500000) {
    p.step();
    ASSERT_GE(p.truth().walls[0].normal_force_N, 0.0);
    ASSERT_LE(p.truth().contact_force_W_N.x(), 0.0);  // always away from the wall (−x)
  }
  const double v = p.truth().v_WB_W_m_s.x();
  EXPECT_LT(v, 0.0);
  EXPECT_GT(v, -0.45);
}

// Sliding on a floor on four feet: Coulomb friction decelerates the CoM by μ g (the regularisation
// changes this by (v_ε/v)²/2 < 1e-3 here), until it stops.
TEST(PlantContact, CoulombFrictionDeceleratesByMuG) {
  World w = test::quiet_world();
  const double mu = 0.3;
  w.vehicle.probe_B_m = Vec3(0.4, 0.0, -0.2);  // lifted out of the way
  w.vehicle.extra_contact_points_B_m = {Vec3(0.1, 0.1, 0.1), Vec3(0.1, -0.1, 0.1), Vec3(-0.1, 0.1, 0.1),
                                        Vec3(-0.1, -0.1, 0.1)};
  WallParams floor;
  floor.point_W_m = Vec3::Zero();
  floor.normal_W = Vec3(0.0, 0.0, -1.0);
  floor.friction_mu = mu;
  floor.damping_N_s_per_m2 = 3e4;
  w.walls.push_back(floor);
  // Start resting on its feet (each carries m g / 4) and sliding along x.
  w.initial.p_WB_W_m = Vec3(0.0, 0.0, -0.1 + 1.6 * hil::preset::kGravity_m_s2 / 4.0 / 1e4);
  w.initial.v_WB_W_m_s = Vec3(1.0, 0.0, 0.0);
  Plant p(w);
  test::run_steps(p, 150);
  const double t = 0.15;
  EXPECT_NEAR(p.truth().v_WB_W_m_s.x(), 1.0 - mu * hil::preset::kGravity_m_s2 * t, 0.01);
  test::run_steps(p, 1000);
  EXPECT_LT(std::abs(p.truth().v_WB_W_m_s.x()), 1e-3);
  EXPECT_NEAR(p.truth().p_WB_W_m.x(), 1.0 / (2.0 * mu * hil::preset::kGravity_m_s2), 0.01);
}

TEST(PlantContact, TooStiffAWallIsRefusedNamingTheField) {
  World w = test::quiet_world();
  WallParams wall;
  wall.stiffness_N_per_m = 1e6;
  w.walls.push_back(wall);
  try {
    Plant p(w);
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.field(), "walls[0].stiffness_N_per_m");
    EXPECT_NE(std::string(e.what()).find("too stiff"), std::string::npos);
  }
}

}  // namespace
}  // namespace hil::plant
