// Virtual mass (eq. 20 / eq. 10): the exact discretisation against the analytic solution; the
// steady state against a pinned vehicle gives f_ext = −(K_p^r/K_p^v)·f_v; the law itself.
#include <gtest/gtest.h>

#include <cmath>

#include "hil/control/impedance.hpp"
#include "hil/control/virtual_mass.hpp"

using namespace hil::control;

namespace {

// Analytic solution of m p̈ + D ṗ + K p = F from (p0, v0), written here independently.
AxisState analytic(double m, double D, double K, double F, double p0, double v0, double t) {
  if (K == 0.0) {  // m v̇ = F − D v
    const double a = D / m;
    const double vinf = F / D;
    const double e = std::exp(-a * t);
    return {p0 + vinf * t + (v0 - vinf) * (1 - e) / a, vinf + (v0 - vinf) * e};
  }
  const double pinf = F / K;
  const double x0 = p0 - pinf;
  const double w0 = std::sqrt(K / m);
  const double zeta = D / (2 * std::sqrt(K * m));
  if (zeta < 1.0) {
    const double wd = w0 * std::sqrt(1 - zeta * zeta);
    const double s = zeta * w0;
    const double A = x0, B = (v0 + s * x0) / wd;
    const double e = std::exp(-s * t), c = std::cos(wd * t), sn = std::sin(wd * t);
    return {pinf + e * (A * c + B * sn), e * ((-s * A + wd * B) * c + (-s * B - wd * A) * sn)};
  }
  // overdamped: roots r1, r2
  const double q = w0 * std::sqrt(zeta * zeta - 1);
  const double r1 = -zeta * w0 + q, r2 = -zeta * w0 - q;
  const double c2 = (v0 - r1 * x0) / (r2 - r1), c1 = x0 - c2;
  return {pinf + c1 * std::exp(r1 * t) + c2 * std::exp(r2 * t),
          c1 * r1 * std::exp(r1 * t) + c2 * r2 * std::exp(r2 * t)};
}

void check_against_analytic(const VirtualMassAxisParams& p, Coupling c, const VirtualMassAxisInput& in,
                            double dt) {
  VirtualMassAxis vm(p, c);
  const AxisState s0{0.3, -0.7};
  vm.reset(s0);
  const double d_rel = c == Coupling::kGeneric ? p.damping_rel_Ns_m : 0.0;
  const double D = d_rel + p.damping_abs_Ns_m;
  const double K = p.stiffness_N_m + p.anchor_N_m;
  const double F = in.f_v_N + d_rel * in.v_r_m_s + p.stiffness_N_m * in.p_r_m + p.anchor_N_m * in.p_anchor_m;
  for (int k = 1; k <= 2000; ++k) {
    ASSERT_EQ(vm.step(in, dt), StepStatus::kOk);
    if (k % 100 == 0) {
      const AxisState a = analytic(p.mass_kg, D, K, F, s0.p_m, s0.v_m_s, k * dt);
      EXPECT_NEAR(vm.state().p_m, a.p_m, 1e-12 * (1 + std::abs(a.p_m))) << "k = " << k;
      EXPECT_NEAR(vm.state().v_m_s, a.v_m_s, 1e-12 * (1 + std::abs(a.v_m_s))) << "k = " << k;
    }
  }
}

}  // namespace

TEST(VirtualMass, ExactDiscretisationUnderdamped) {
  check_against_analytic({1.6, 14.4, 3.0, 0.0, 0.0}, Coupling::kQuadrotor, {0.1, 0.0, 0.5, 0.0}, 0.002);
}

TEST(VirtualMass, ExactDiscretisationOverdampedWithAnchorAndGenericCoupling) {
  check_against_analytic({0.5, 4.0, 6.0, 2.0, 3.0}, Coupling::kGeneric, {0.2, 0.3, -0.4, 1.0}, 0.004);
}

TEST(VirtualMass, ExactDiscretisationWithoutSpring) {
  check_against_analytic({2.0, 0.0, 1.5, 0.0, 0.0}, Coupling::kQuadrotor, {5.0, 1.0, 0.8, 0.0}, 0.001);
}

TEST(VirtualMass, ExactForAnyStepSize) {
  // Stable and exact even with a step far beyond any explicit scheme's limit (ω h = 30).
  const VirtualMassAxisParams p{0.01, 9.0, 0.05, 0.0, 0.0};
  VirtualMassAxis vm(p, Coupling::kQuadrotor);
  vm.reset({0.0, 0.0});
  ASSERT_EQ(vm.step({0.0, 0.0, 0.1, 0.0}, 1.0), StepStatus::kOk);
  const AxisState a = analytic(0.01, 0.05, 9.0, 0.1, 0.0, 0.0, 1.0);
  EXPECT_NEAR(vm.state().p_m, a.p_m, 1e-13);
  EXPECT_NEAR(vm.state().v_m_s, a.v_m_s, 1e-12);
}

TEST(VirtualMass, LawIsEq20AndEq10) {
  const VirtualMassAxisParams p{2.0, 5.0, 0.7, 0.9, 1.3};
  const AxisState s{0.4, -0.2};
  const VirtualMassAxisInput in{0.1, 0.6, 0.25, -0.3};
  const VirtualMassAxis quad(p, Coupling::kQuadrotor), gen(p, Coupling::kGeneric);
  // m_v v̇_v + K_d^v v_v + K_p^v (p_v − p_r) + k_a (p_v − p_a) = f_v
  EXPECT_NEAR(quad.acceleration(s, in), (0.25 - 0.7 * -0.2 - 5.0 * (0.4 - 0.1) - 1.3 * (0.4 + 0.3)) / 2.0,
              1e-15);
  // m_v v̇_v + d_v (v_v − v_r) + d_v2 v_v + k_v (p_v − p_r) + k_a (p_v − p_a) = f_v
  EXPECT_NEAR(gen.acceleration(s, in),
              (0.25 - 0.9 * (-0.2 - 0.6) - 0.7 * -0.2 - 5.0 * (0.4 - 0.1) - 1.3 * (0.4 + 0.3)) / 2.0, 1e-15);
}

TEST(VirtualMass, SteadyStateAgainstAPinnedVehicle) {
  // The vehicle is held by a wall at p_r = 0.5 (v_r = 0). The virtual mass settles at
  // p_v = p_r + f_v/K_p^v and the wall must supply f_ext = −u = K_p^r (p_r − p_v) (eq. 19 at rest),
  // i.e. f_ext = −(K_p^r/K_p^v) f_v.
  for (double kp_v : {7.2, 14.4, 28.8}) {
    VirtualMass vm(
        {VirtualMassAxisParams{1.6, kp_v, 9.6, 0, 0}, {1.6, kp_v, 9.6, 0, 0}, {1.6, kp_v, 9.6, 0, 0}},
        Coupling::kQuadrotor);
    const PositionImpedance imp({ImpedanceAxisParams{14.4, 9.6}, {14.4, 9.6}, {14.4, 9.6}},
                                ImpedanceDamping::kAbsolute);
    const Vec3 p_r(0.5, -0.2, -1.0), f_v(0.3, -0.1, 0.05);
    vm.reset(p_r, Vec3::Zero());
    for (int k = 0; k < 20000; ++k)
      ASSERT_EQ(vm.step({p_r, Vec3::Zero(), f_v, Vec3::Zero()}, 0.002), StepStatus::kOk);
    const Vec3 u = imp.force(p_r, Vec3::Zero(), vm.p_W(), Vec3::Zero());
    const Vec3 f_ext = -u;
    const Vec3 expected = -(14.4 / kp_v) * f_v;
    EXPECT_NEAR((f_ext - expected).norm(), 0.0, 1e-9) << "K_p^v = " << kp_v;
  }
}

TEST(VirtualMass, RejectsBadInputsWithoutMoving) {
  VirtualMassAxis vm({1.0, 1.0, 1.0, 0, 0}, Coupling::kQuadrotor);
  vm.reset({1.0, 2.0});
  EXPECT_EQ(vm.step({0, 0, 0, 0}, 0.0), StepStatus::kBadStep);
  EXPECT_EQ(vm.step({0, 0, 0, 0}, -1.0), StepStatus::kBadStep);
  EXPECT_EQ(vm.step({NAN, 0, 0, 0}, 0.01), StepStatus::kNonFinite);
  EXPECT_EQ(vm.state().p_m, 1.0);
  EXPECT_EQ(vm.state().v_m_s, 2.0);
  EXPECT_THROW(VirtualMassAxis({0.0, 1, 1, 0, 0}, Coupling::kQuadrotor, "vm.x."), std::invalid_argument);
  try {
    VirtualMassAxis({1.0, -1, 1, 0, 0}, Coupling::kQuadrotor, "vm.x.");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vm.x.stiffness"), std::string::npos) << e.what();
  }
}

TEST(VirtualMass, MatrixExponentialOfADiagonalAndANilpotent) {
  Mat3 d = Mat3::Zero();
  d.diagonal() << -3.0, 0.5, 7.0;
  const Mat3 e = expm3(d);
  EXPECT_NEAR(e(0, 0) / std::exp(-3.0), 1.0, 1e-14);
  EXPECT_NEAR(e(1, 1) / std::exp(0.5), 1.0, 1e-14);
  EXPECT_NEAR(e(2, 2) / std::exp(7.0), 1.0, 1e-14);
  Mat3 n = Mat3::Zero();
  n(0, 1) = 2.0;
  n(1, 2) = 3.0;  // exp = I + N + N²/2
  const Mat3 en = expm3(n);
  EXPECT_NEAR(en(0, 2), 3.0, 1e-15);
  EXPECT_NEAR(en(0, 1), 2.0, 1e-15);
}
