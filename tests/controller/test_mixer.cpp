// Eq. 12: mixer ∘ inverse mixer is the identity inside the limits; saturation keeps roll/pitch and
// collective thrust before yaw; the ESC map is the preset's ω = ω_max · cmd / 8191.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hil/control/mixer.hpp"

using namespace hil::control;

namespace {

constexpr double kL = 0.21, kKf = 8.54858e-6, kKm = 0.016 * 8.54858e-6;

// T_M written here from the preset: rotor i at (x_i, y_i), thrust along −z_B, moment (−y f, x f, 0),
// reaction torque s_i k_m ω² about +z_B.
Mat4 preset_T_M() {
  const double x[4] = {kL, 0, -kL, 0}, y[4] = {0, kL, 0, -kL}, s[4] = {1, -1, 1, -1};
  Mat4 t;
  for (int i = 0; i < 4; ++i) t.col(i) << 1.0, -y[i], x[i], s[i] * kKm / kKf;
  return t;
}

}  // namespace

TEST(Mixer, MatchesThePresetGeometry) {
  const Mixer m{RotorParams{}};
  EXPECT_NEAR((m.T_M() - preset_T_M()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((m.T_M() * m.T_M_inv() - Mat4::Identity()).norm(), 0.0, 1e-12);
}

TEST(Mixer, IdentityInsideLimits) {
  const Mixer m{RotorParams{}};
  const Mat4 T = preset_T_M();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> f(6.0, 18.0), mxy(-0.15, 0.15), mz(-0.02, 0.02);
  for (int k = 0; k < 1000; ++k) {
    const double thrust = f(rng);
    const Vec3 M(mxy(rng), mxy(rng), mz(rng));
    const MixerOutput out = m.mix(thrust, M);
    ASSERT_EQ(out.flags, 0);
    const Vec4 wrench = T * out.rotor_thrust_N;
    EXPECT_NEAR(wrench[0], thrust, 1e-12);
    EXPECT_NEAR((wrench.tail<3>() - M).norm(), 0.0, 1e-12);
  }
}

TEST(Mixer, YawIsSacrificedFirst) {
  const Mixer m{RotorParams{}};
  const Mat4 T = preset_T_M();
  const MixerOutput out = m.mix(15.0, Vec3(0.2, -0.1, 5.0));  // absurd yaw demand
  EXPECT_EQ(out.flags, mixer_flags::kYawReduced);
  const Vec4 w = T * out.rotor_thrust_N;
  EXPECT_NEAR(w[0], 15.0, 1e-12);
  EXPECT_NEAR(w[1], 0.2, 1e-12);
  EXPECT_NEAR(w[2], -0.1, 1e-12);
  EXPECT_GT(w[3], 0.0);
  EXPECT_LT(w[3], 5.0);
  // Some rotor sits on a limit: the yaw got all the room there was.
  const double lo = m.rotor_thrust_min_N(), hi = m.rotor_thrust_max_N();
  EXPECT_TRUE(std::abs(out.rotor_thrust_N.maxCoeff() - hi) < 1e-12 ||
              std::abs(out.rotor_thrust_N.minCoeff() - lo) < 1e-12);
}

TEST(Mixer, CollectiveGivesWayToRollPitch) {
  const Mixer m{RotorParams{}};
  const Mat4 T = preset_T_M();
  const double hi = m.rotor_thrust_max_N();
  // Near-maximum collective with a pitch moment: rotor 0 would exceed its maximum.
  const MixerOutput out = m.mix(4 * hi - 0.1, Vec3(0, 0.3, 0.01));
  EXPECT_TRUE(out.flags & mixer_flags::kCollectiveReduced);
  const Vec4 w = T * out.rotor_thrust_N;
  EXPECT_NEAR(w[2], 0.3, 1e-12);  // pitch kept
  EXPECT_LT(w[0], 4 * hi - 0.1);  // collective reduced
  EXPECT_NEAR(out.rotor_thrust_N.maxCoeff(), hi, 1e-12);
}

TEST(Mixer, RollPitchScaledOnlyWhenTheyAloneDoNotFit) {
  const Mixer m{RotorParams{}};
  const Mat4 T = preset_T_M();
  const double lo = m.rotor_thrust_min_N(), hi = m.rotor_thrust_max_N();
  const Vec3 M(10.0, 5.0, 0.0);  // far beyond the arm's authority
  const MixerOutput out = m.mix(12.0, M);
  EXPECT_TRUE(out.flags & mixer_flags::kRollPitchScaled);
  const Vec4 w = T * out.rotor_thrust_N;
  EXPECT_NEAR(w[1] / w[2], 2.0, 1e-9);  // direction kept
  EXPECT_NEAR(out.rotor_thrust_N.maxCoeff() - out.rotor_thrust_N.minCoeff(), hi - lo, 1e-9);
}

TEST(Mixer, EscMapIsThePresetSpeedMap) {
  const Mixer m{RotorParams{}};
  // thrust → ω = sqrt(f/k_f) → cmd = round(8191 ω / 838)
  for (double f : {0.05, 0.5, 1.0, 3.92, 5.0}) {
    const double omega = std::sqrt(f / kKf);
    EXPECT_EQ(m.esc_command(f), static_cast<int16_t>(std::lround(8191 * omega / 838.0)));
  }
  EXPECT_EQ(m.esc_command(0.0), 0);
  EXPECT_EQ(m.esc_command(-1.0), 0);
  EXPECT_EQ(m.esc_command(NAN), 0);
  EXPECT_EQ(m.esc_command(1e3), 8191);
  EXPECT_DOUBLE_EQ(m.speed_of_command(8191), 838.0);
  EXPECT_DOUBLE_EQ(m.speed_of_command(0), 0.0);
  EXPECT_DOUBLE_EQ(m.speed_of_command(-5), 0.0);
}

TEST(Mixer, RejectsASingularLayout) {
  RotorParams p;
  p.spin = {1, 1, 1, 1};
  EXPECT_THROW(Mixer{p}, std::invalid_argument);
}
