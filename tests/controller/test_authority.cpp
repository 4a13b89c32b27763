// The derived authority (authority.hpp) against closed forms written here for the "+" layout of the
// preset, and the load-time rules: a force limit the vehicle cannot hold is refused with the limit
// that binds, naming the file, line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hil/control/params_yaml.hpp"

using namespace hil::control;

namespace {

// The preset, written here: "+" layout, arm L, rotor thrusts in [k_f w_min^2, k_f w_max^2].
constexpr double kM = 1.6, kG = 9.80665, kL = 0.21, kKf = 8.54858e-6, kKmOverKf = 0.016;
constexpr double kWmax = 838.0, kWmin = 100.0, kJz = 0.032, kJy = 0.016;
const double kFmax = kKf * kWmax * kWmax, kFmin = kKf * kWmin * kWmin;

// Roll or pitch: two opposite rotors share M / (2 L); yaw: all four share M k_f / (4 k_m).
double roll_pitch_authority(double thrust) {
  return 2 * kL * std::min(kFmax - thrust / 4, thrust / 4 - kFmin);
}
double yaw_authority(double thrust) {
  return 4 * kKmOverKf * std::min(kFmax - thrust / 4, thrust / 4 - kFmin);
}

std::string error_of(const std::string& text) {
  try {
    (void)load_params_text(text, "vehicle.yaml");
  } catch (const ParamsError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Authority, TheIntegralBoundIsTheRotorsAuthorityAtHover) {
  const ControllerConfig c = make_config(ParamValues{});
  const double hover = kM * kG;
  EXPECT_NEAR(c.authority.moment_hover_N_m.x(), roll_pitch_authority(hover), 1e-9);
  EXPECT_NEAR(c.authority.moment_hover_N_m.y(), roll_pitch_authority(hover), 1e-9);
  EXPECT_NEAR(c.authority.moment_hover_N_m.z(), yaw_authority(hover), 1e-9);
  EXPECT_EQ(c.att.integral_limit_N_m, c.authority.moment_hover_N_m);
  // att.integral_limit caps it where it is smaller.
  ParamValues v;
  v.set(ParamId::att_ki_limit, 0.3);
  const ControllerConfig capped = make_config(v);
  EXPECT_EQ(capped.att.integral_limit_N_m.x(), 0.3);
  EXPECT_EQ(capped.att.integral_limit_N_m.y(), 0.3);
  EXPECT_NEAR(capped.att.integral_limit_N_m.z(), yaw_authority(hover), 1e-9);  // below the cap
}

TEST(Authority, ContactLoadOfAProbeAheadOfTheCentreOfMass) {
  AuthorityInputs in;
  in.mass_kg = kM;
  in.gravity_m_s2 = kG;
  in.contact_B_m = Vec3(0.4, 0, 0);
  for (double f : {0.5, 2.0, 4.0}) {
    const ContactLoad c = contact_load(in, f);
    const double tilt = std::atan(f / (kM * kG));
    EXPECT_NEAR(c.tilt_rad, tilt, 1e-12);
    EXPECT_NEAR(c.thrust_N, std::hypot(f, kM * kG), 1e-12);
    // Nose down by the tilt, the probe is 0.4 sin(tilt) below the centre of mass: the wall's push
    // back (−f along x) makes a pitch moment of −0.4 f sin(tilt) (nose up) about body y.
    EXPECT_NEAR(c.moment_B_N_m.x(), 0.0, 1e-12);
    EXPECT_NEAR(c.moment_B_N_m.y(), -0.4 * f * std::sin(tilt), 1e-12);
    EXPECT_NEAR(c.moment_B_N_m.z(), 0.0, 1e-12);
    // The negative spring of pressing at 0.4 m: L f cos(tilt) about pitch and yaw, none about roll.
    EXPECT_NEAR(c.stiffness_B_N_m_rad.x(), 0.0, 1e-12);
    EXPECT_NEAR(c.stiffness_B_N_m_rad.y(), 0.4 * f * std::cos(tilt), 1e-12);
    EXPECT_NEAR(c.stiffness_B_N_m_rad.z(), 0.4 * f * std::cos(tilt), 1e-12);
  }
  // A probe 0.1 m below the centre of mass adds 0.1 f cos(tilt) of pitch moment.
  in.contact_B_m = Vec3(0.4, 0, 0.1);
  const ContactLoad c = contact_load(in, 2.0);
  const double tilt = std::atan(2.0 / (kM * kG));
  EXPECT_NEAR(c.moment_B_N_m.y(), -2.0 * (0.4 * std::sin(tilt) + 0.1 * std::cos(tilt)), 1e-12);
}

// Written here: the rotors must make 1/0.8 of the pitch moment 0.4 F sin(tilt) at thrust
// sqrt(F^2 + (m g)^2); the negative spring 0.4 F cos(tilt) must stay below 0.8 J w^2 about yaw and
// pitch; tilt and thrust are far from their limits at these forces.
double capacity_written_here(double omega_yaw) {
  auto holds = [omega_yaw](double f) {
    const double tilt = std::atan(f / (kM * kG)), thrust = std::hypot(f, kM * kG);
    return 0.4 * f * std::sin(tilt) / 0.8 <= roll_pitch_authority(thrust) &&
           0.4 * f * std::cos(tilt) <= 0.8 * kJz * omega_yaw * omega_yaw &&
           0.4 * f * std::cos(tilt) <= 0.8 * kJy * 20.0 * 20.0;
  };
  double lo = 0, hi = 10;
  for (int k = 0; k < 60; ++k) (holds(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

TEST(Authority, TheCapacityOfThePresetIsWhereTheProbeBucklesTheYawLoop) {
  const ControllerConfig c = make_config(ParamValues{});  // omega_n_yaw = 8 rad/s
  EXPECT_NEAR(c.authority.capacity_N, capacity_written_here(8.0), 1e-6);
  EXPECT_NEAR(c.authority.capacity_N, 4.24, 0.01);
  EXPECT_NE(c.authority.limited_by.find("contact stiffness"), std::string::npos) << c.authority.limited_by;
  EXPECT_NE(c.authority.limited_by.find("yaw"), std::string::npos) << c.authority.limited_by;
  EXPECT_EQ(c.fl.capacity_N, c.authority.capacity_N);
}

TEST(Authority, AStifferYawLoopLeavesItToTheRotors) {
  ParamValues v;
  v.set(ParamId::att_wn_yaw, 10.0);
  const ControllerConfig c = make_config(v);
  EXPECT_NEAR(c.authority.capacity_N, capacity_written_here(10.0), 1e-6);
  EXPECT_GT(c.authority.capacity_N, 5.0);
  EXPECT_NE(c.authority.limited_by.find("rotor saturation"), std::string::npos) << c.authority.limited_by;
}

TEST(Authority, ASlowYawLoopBucklesUnderTheProbe) {
  // omega_n_yaw = 6 rad/s: J_z w^2 = 1.15 N*m/rad; 0.4 F cos(tilt) may use 80% of it:
  // F mg / sqrt(F^2 + (mg)^2) = s = 0.8 J_z w^2 / 0.4, so F = s mg / sqrt((mg)^2 - s^2) = 2.33 N.
  ParamValues v;
  v.set(ParamId::att_wn_yaw, 6.0);
  const ControllerConfig c = make_config(v);
  const double s = 0.8 * kJz * 36.0 / 0.4, mg = kM * kG;
  EXPECT_NEAR(c.authority.capacity_N, s * mg / std::sqrt(mg * mg - s * s), 1e-6);
  EXPECT_NE(c.authority.limited_by.find("contact stiffness"), std::string::npos) << c.authority.limited_by;
  EXPECT_NE(c.authority.limited_by.find("yaw"), std::string::npos);
}

TEST(Authority, TheAppliedBoundIsTheSmallestAndNeverAboveTheCapacity) {
  EXPECT_EQ(applied_force_bound(0, 0, 5.0, true), 5.0);    // nothing set: the capacity
  EXPECT_EQ(applied_force_bound(3.0, 0, 5.0, true), 3.0);  // the operator's
  EXPECT_EQ(applied_force_bound(0, 2.0, 5.0, true), 2.0);  // fl.max_force
  EXPECT_EQ(applied_force_bound(3.0, 2.0, 5.0, true), 2.0);
  EXPECT_EQ(applied_force_bound(8.0, 0, 5.0, true), 5.0);     // an operator asking for more gets the capacity
  EXPECT_EQ(applied_force_bound(0, 0, INFINITY, true), 0.0);  // none at all
  EXPECT_EQ(applied_force_bound(3.0, 2.0, 5.0, false), 0.0);  // the gains cannot limit
}

TEST(Authority, AForceLimitTheVehicleCannotHoldIsRefusedAtLoad) {
  const ControllerConfig c = make_config(ParamValues{});
  EXPECT_EQ(error_of("fl:\n  max_force: 4.0\n"), "no error");
  const std::string e = error_of("fl:\n  tau: 0.5\n  max_force: 8.0\n");
  EXPECT_EQ(e.rfind("vehicle.yaml:3:3: key 'fl.max_force': parameter 'fl.max_force' = 8 N is more than this "
                    "vehicle can hold: its contact-force capacity is ",
                    0),
            0u)
      << e;
  EXPECT_NE(e.find("limited by contact stiffness"), std::string::npos) << e;
  // Its capacity follows the vehicle: a probe 0.2 m ahead makes half the moment.
  const std::string near = error_of("vehicle:\n  contact_x: 0.2\nfl:\n  max_force: 6.0\n");
  EXPECT_EQ(near, "no error");
  // A tilt limit too small for the force: refused, naming the tilt.
  const std::string tilt = error_of("thrust:\n  tilt_max: 0.2\nfl:\n  max_force: 4.0\n");
  EXPECT_NE(tilt.find("key 'fl.max_force'"), std::string::npos) << tilt;
  EXPECT_NE(tilt.find("limited by tilt"), std::string::npos) << tilt;
  (void)c;
}
