// Force observer (eq. 19) on a simple closed-loop point mass with a known constant external force;
// the force limit keeps the predicted and the estimated force under the bound.
#include <gtest/gtest.h>

#include <cmath>

#include "hil/control/force_observer.hpp"
#include "hil/control/impedance.hpp"

using namespace hil::control;

TEST(ForceObserver, RecoversAConstantExternalForce) {
  // Point mass m v̇ = u + f_ext under eq. 18, reference fixed at 0, f_ext constant.
  const double m = 1.6, dt = 0.002;
  const Vec3 f_ext(0.8, -0.3, 1.1);
  const PositionImpedance imp({ImpedanceAxisParams{14.4, 9.6}, {14.4, 9.6}, {25.6, 12.8}},
                              ImpedanceDamping::kAbsolute);
  ForceObserver fo({m, 0.05});
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  for (int k = 0; k < 5000; ++k) {
    const Vec3 u = imp.force(p, v, Vec3::Zero(), Vec3::Zero());
    const Vec3 a = (u + f_ext) / m;
    // exact integration of constant acceleration over dt
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    ASSERT_TRUE(fo.update(a, u, dt));
  }
  EXPECT_NEAR((fo.f_ext_hat_W() - f_ext).norm(), 0.0, 1e-9);
  // At rest eq. 19 reduces to K_p^r (p_r − p_r*) = f_ext: the mass sits at f_ext/K_p^r.
  EXPECT_NEAR(p.x(), 0.8 / 14.4, 1e-6);
}

TEST(ForceObserver, FilterIsTheStatedFirstOrderLowPass) {
  ForceObserver fo({2.0, 0.1});
  ASSERT_TRUE(fo.update(Vec3(1.0, 0, 0), Vec3::Zero(), 0.1));  // raw step of m·a = 2 N
  EXPECT_NEAR(fo.f_ext_hat_W().x(), 2.0 * (1.0 - std::exp(-1.0)), 1e-15);
  EXPECT_FALSE(fo.update(Vec3(NAN, 0, 0), Vec3::Zero(), 0.1));
  EXPECT_NEAR(fo.f_ext_hat_W().x(), 2.0 * (1.0 - std::exp(-1.0)), 1e-15);
}

TEST(ForceLimit, ScalesTheCommandSoThePredictionIsUnderTheBound) {
  ForceLimit fl({0.5, Vec3(14.4, 14.4, 25.6), Vec3(7.2, 7.2, 25.6), 0.5});
  // K_p^r/K_p^v = 2 on x: f_v = 0.4 N predicts 0.8 N > 0.5 N.
  const Vec3 f = fl.limit(Vec3(0.4, 0, 0), Vec3::Zero(), 0.002);
  EXPECT_NEAR(fl.predicted_f_ext(f).norm(), 0.5, 1e-12);
  EXPECT_TRUE(fl.active());
  const Vec3 g = fl.limit(Vec3(0.1, 0, 0), Vec3::Zero(), 0.002);
  EXPECT_NEAR((g - Vec3(0.1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(ForceLimit, IntegratorBacksOffWhileTheEstimateIsOverTheBound) {
  ForceLimit fl({0.5, Vec3::Constant(10.0), Vec3::Constant(10.0), 0.5});
  // A model error: the real force is 3× the predicted one. Close the loop f_est = 3 · f_v.
  Vec3 f_v = Vec3::Zero();
  for (int k = 0; k < 20000; ++k) f_v = fl.limit(Vec3(0.4, 0, 0), 3.0 * f_v, 0.002);
  EXPECT_NEAR(3.0 * f_v.norm(), 0.5, 5e-3);
  // Disabled: passes through.
  ForceLimit off({0.0, Vec3::Zero(), Vec3::Zero(), 0.5});
  EXPECT_EQ(off.limit(Vec3(3, 2, 1), Vec3(9, 9, 9), 0.002), Vec3(3, 2, 1));
}
