// Parameter defaults exist only in the parameter table (param_table.hpp): every struct of the
// control laws, default-constructed, equals what make_config builds from the table's defaults
// (the per-axis structs equal the x axis; y and z are the table's own rows, checked too).
#include <gtest/gtest.h>

#include <cmath>

#include "hil/control/params.hpp"

namespace {

using namespace hil::control;

const ControllerConfig& defaults() {
  static const ControllerConfig c = make_config(ParamValues{});
  return c;
}

TEST(ParamDefaults, TheTableIsWhereTheDefaultsAre) {
  // param_default() is the table's column (what ParamValues{} and --print-params use).
  const ParamValues v;
  for (const ParamSpec& s : param_table()) {
    SCOPED_TRACE(std::string(s.key));
    EXPECT_EQ(param_default(s.id), s.default_value);
    EXPECT_EQ(v.get(s.id), s.default_value);
  }
}

TEST(ParamDefaults, EstimatorThrustAttitudeObserverStructs) {
  const ControllerConfig& c = defaults();
  const EstimatorParams e;
  EXPECT_EQ(e.gravity_m_s2, c.est.gravity_m_s2);
  EXPECT_EQ(e.att_gain_1_s, c.est.att_gain_1_s);
  EXPECT_EQ(e.gyro_bias_gain_1_s2, c.est.gyro_bias_gain_1_s2);
  EXPECT_EQ(e.pos_bandwidth_rad_s, c.est.pos_bandwidth_rad_s);
  EXPECT_EQ(e.accel_bias_bandwidth_rad_s, c.est.accel_bias_bandwidth_rad_s);
  EXPECT_EQ(e.mocap_period_s, c.est.mocap_period_s);
  EXPECT_EQ(e.max_mocap_age_s, c.est.max_mocap_age_s);
  EXPECT_EQ(e.max_imu_dt_s, c.est.max_imu_dt_s);
  EXPECT_EQ(e.imu_period_s, c.est.imu_period_s);

  const ThrustAttitudeParams t;
  EXPECT_EQ(t.mass_kg, c.thrust.mass_kg);
  EXPECT_EQ(t.gravity_m_s2, c.thrust.gravity_m_s2);
  EXPECT_EQ(t.thrust_min_N, c.thrust.thrust_min_N);
  EXPECT_EQ(t.thrust_max_N, c.thrust.thrust_max_N);
  // Written out independently: 0.9 of four rotors at 838 rad/s with k_f = 8.54858e-6.
  EXPECT_NEAR(t.thrust_max_N, 0.9 * 4 * 8.54858e-6 * 838.0 * 838.0, 1e-12);
  EXPECT_EQ(t.tilt_max_rad, c.thrust.tilt_max_rad);
  EXPECT_EQ(t.singular_thrust_N, c.thrust.singular_thrust_N);

  const AttitudeControlParams a;
  EXPECT_EQ(a.inertia_kg_m2, c.att.inertia_kg_m2);
  EXPECT_EQ(a.omega_n_roll_pitch_rad_s, c.att.omega_n_roll_pitch_rad_s);
  EXPECT_EQ(a.omega_n_yaw_rad_s, c.att.omega_n_yaw_rad_s);
  EXPECT_EQ(a.zeta, c.att.zeta);
  EXPECT_EQ(a.integral_gain_1_s, c.att.integral_gain_1_s);
  EXPECT_EQ(a.integral_limit_N_m, c.att.integral_limit_N_m);

  const RotorParams r;
  EXPECT_EQ(r.x_m, c.rotor.x_m);
  EXPECT_EQ(r.y_m, c.rotor.y_m);
  EXPECT_EQ(r.spin, c.rotor.spin);
  EXPECT_EQ(r.k_f, c.rotor.k_f);
  EXPECT_EQ(r.k_m, c.rotor.k_m);
  EXPECT_EQ(r.omega_max_rad_s, c.rotor.omega_max_rad_s);
  EXPECT_EQ(r.omega_min_armed_rad_s, c.rotor.omega_min_armed_rad_s);

  const ForceObserverParams fo;
  EXPECT_EQ(fo.mass_kg, c.fo.mass_kg);
  EXPECT_EQ(fo.tau_s, c.fo.tau_s);
  const ForceLimitParams fl;
  EXPECT_EQ(fl.max_force_N, c.fl.max_force_N);
  EXPECT_EQ(fl.kp_r_N_m, c.fl.kp_r_N_m);
  EXPECT_EQ(fl.kp_v_N_m, c.fl.kp_v_N_m);
  EXPECT_EQ(fl.tau_s, c.fl.tau_s);
  // The capacity is derived (authority.hpp), not a parameter: unbounded until make_config sets it.
  EXPECT_TRUE(std::isinf(fl.capacity_N));
  EXPECT_TRUE(std::isfinite(c.fl.capacity_N));
}

TEST(ParamDefaults, AuthorityInputsAreTheConfigsOwn) {
  const ControllerConfig& c = defaults();
  const AuthorityInputs in;
  EXPECT_EQ(in.mass_kg, c.mass_kg);
  EXPECT_EQ(in.gravity_m_s2, c.gravity_m_s2);
  EXPECT_EQ(in.tilt_max_rad, c.thrust.tilt_max_rad);
  EXPECT_EQ(in.thrust_max_N, c.thrust.thrust_max_N);
  EXPECT_EQ(in.integral_gain_1_s, c.att.integral_gain_1_s);
  EXPECT_EQ(in.contact_B_m, c.contact_B_m);
  // J ω_n², from the inertia and the natural frequencies of the config.
  const Vec3 wn(c.att.omega_n_roll_pitch_rad_s, c.att.omega_n_roll_pitch_rad_s, c.att.omega_n_yaw_rad_s);
  EXPECT_EQ(in.k_R_N_m_rad, c.att.inertia_kg_m2.cwiseProduct(wn.cwiseProduct(wn)));
  EXPECT_EQ(default_authority().integral_limit_N_m, c.authority.integral_limit_N_m);
  EXPECT_EQ(default_authority().capacity_N, c.authority.capacity_N);
}

TEST(ParamDefaults, PerAxisStructsAreTheXAxisRows) {
  const ControllerConfig& c = defaults();
  const VirtualMassAxisParams vm;
  EXPECT_EQ(vm.mass_kg, c.vm[0].mass_kg);
  EXPECT_EQ(vm.stiffness_N_m, c.vm[0].stiffness_N_m);
  EXPECT_EQ(vm.damping_abs_Ns_m, c.vm[0].damping_abs_Ns_m);
  EXPECT_EQ(vm.damping_rel_Ns_m, c.vm[0].damping_rel_Ns_m);
  EXPECT_EQ(vm.anchor_N_m, c.vm[0].anchor_N_m);
  const ImpedanceAxisParams imp;
  EXPECT_EQ(imp.kp_N_m, c.imp[0].kp_N_m);
  EXPECT_EQ(imp.kd_Ns_m, c.imp[0].kd_Ns_m);
  // The other axes come from their own rows.
  EXPECT_EQ(c.vm[2].stiffness_N_m, param_default(ParamId::vm_z_stiffness));
  EXPECT_EQ(c.imp[1].kd_Ns_m, param_default(ParamId::imp_y_kd));
}

}  // namespace
