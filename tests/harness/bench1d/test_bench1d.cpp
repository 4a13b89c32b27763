// The 1-D benchmark against closed forms written here (not taken from the code).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "bench1d/bench1d.hpp"

using namespace hil::harness::bench1d;

namespace {

Summary run(const Params& p) {
  Summary s{};
  (void)simulate(p, &s);
  return s;
}

}  // namespace

// Steady state with the wall (v = 0, both equations at rest): k_r (x_r − x_v) = f_ext and
// k_v (x_v − x_r) = f_v, so |f_ext| = (k_r/k_v) f_v whatever the dampings and masses.
TEST(Bench1d, SteadyWallForceIsKrOverKvTimesFv) {
  for (Coupling c : {Coupling::kGeneric, Coupling::kQuadrotor}) {
    for (double r : {0.5, 1.0, 2.0}) {
      Params p;
      p.coupling = c;
      if (c == Coupling::kQuadrotor) p.d_v2 = 0.0;
      p.k_v = r * p.k_r;
      p.d_v = p.d_v * std::sqrt(r);
      const Summary s = run(p);
      const double expected = p.k_r / p.k_v * p.f_v;
      EXPECT_NEAR(s.ss_force_N, expected, 0.005 * expected) << "k_v/k_r = " << r;
      EXPECT_TRUE(s.settled);
      // Positions: x_r at the wall plus the penetration f/k; x_v a spring length f_v/k_v further.
      EXPECT_NEAR(s.ss_x_r_m, p.x_wall + expected / p.k_wall, 1e-6);
      EXPECT_NEAR(s.ss_x_v_m - s.ss_x_r_m, p.f_v / p.k_v, 0.005 * p.f_v / p.k_v);
    }
  }
}

// Figure 4's claim: m_v changes the transient only.
TEST(Bench1d, VirtualMassChangesOnlyTheTransient) {
  std::vector<Summary> s;
  for (double r : {0.1, 1.0, 10.0}) {
    Params p;
    p.m_v = r * p.m_r;
    s.push_back(run(p));
  }
  for (const Summary& x : s) {
    EXPECT_NEAR(x.ss_force_N, s[1].ss_force_N, 0.005 * s[1].ss_force_N);
    EXPECT_NEAR(x.ss_x_r_m, s[1].ss_x_r_m, 0.005 * s[1].ss_x_r_m);
    EXPECT_NEAR(x.ss_x_v_m, s[1].ss_x_v_m, 0.005 * s[1].ss_x_v_m);
  }
  EXPECT_GT(s[2].impact_time_s, 1.5 * s[1].impact_time_s);  // heavier virtual mass: slower approach
  EXPECT_LT(s[0].impact_time_s, s[1].impact_time_s);
}

// Eq. 11 written here: γ = [ẋ_r, ẋ_v, x_r, x_v], with f̂_v = −d_v2 ẋ_v + f_v.
TEST(Bench1d, Eq11MatrixAndItsMarginalStability) {
  const Params p;
  const double mr = p.m_r, mv = p.m_v, dr = p.d_r, dv = p.d_v, dv2 = p.d_v2, kr = p.k_r, kv = p.k_v;
  Eigen::Matrix4d a;
  a << -dr / mr, dr / mr, -kr / mr, kr / mr,         //
      dv / mv, -(dv + dv2) / mv, kv / mv, -kv / mv,  //
      1, 0, 0, 0,                                    //
      0, 1, 0, 0;
  EXPECT_NEAR((state_matrix(p) - a).norm(), 0.0, 1e-12 * a.norm());
  const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(a).eigenvalues();
  int zeros = 0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(ev[i]) < 1e-9 * a.norm()) {
      ++zeros;
    } else {
      EXPECT_LT(ev[i].real(), 0.0) << ev[i];
    }
  }
  EXPECT_EQ(zeros, 1);
  // Without d_v2 the free translation is a double integrator: two eigenvalues at zero.
  Eigen::Matrix4d a0 = a;
  a0(1, 1) = -dv / mv;
  const Eigen::Vector4cd ev0 = Eigen::EigenSolver<Eigen::Matrix4d>(a0).eigenvalues();
  int zeros0 = 0;
  for (int i = 0; i < 4; ++i) zeros0 += std::abs(ev0[i]) < 1e-6 ? 1 : 0;
  EXPECT_EQ(zeros0, 2);
}

// An impulse I on the real mass, no wall, f_v = 0. Multiply eq. 9 by k_v and eq. 10 by k_r and add:
// the springs cancel,
//   k_v m_r ẍ_r + k_r m_v ẍ_v + (k_v d_r − k_r d_v)(ẋ_r − ẋ_v) + k_r d_v2 ẋ_v = 0.
// Integrate over [0⁺, ∞): velocities go from (I/m_r, 0) to (0, 0); ∫(ẋ_r − ẋ_v) = Δ(x_r − x_v) = 0
// because the pair starts and ends together (at rest the spring is relaxed); ∫ẋ_v = Δx_v. So
//   −k_v I + k_r d_v2 Δx = 0   ⇒   Δx_r = Δx_v = k_v I / (k_r d_v2).
// In the quadrotor form (absolute dampings d_r, d_v) the same sum gives
//   −k_v I + k_v d_r Δx + k_r d_v Δx = 0   ⇒   Δx = k_v I / (k_v d_r + k_r d_v).
TEST(Bench1d, ImpulseMovesThePairToTheClosedFormRest) {
  const double I = 0.002;  // N·s
  for (Coupling c : {Coupling::kGeneric, Coupling::kQuadrotor}) {
    for (Scheme sch : {Scheme::kZoh, Scheme::kRk4}) {
      Params p;
      p.wall = false;
      p.f_v = 0.0;
      p.coupling = c;
      p.scheme = sch;
      p.k_v = 1.5;  // unequal gains, so the asymmetric terms matter
      p.d_v = 0.05;
      if (c == Coupling::kQuadrotor) p.d_v2 = 0.0;
      p.v_r0 = I / p.m_r;
      p.duration_s = 20.0;
      const Summary s = run(p);
      const double expected = c == Coupling::kGeneric ? p.k_v * I / (p.k_r * p.d_v2)
                                                      : p.k_v * I / (p.k_v * p.d_r + p.k_r * p.d_v);
      EXPECT_NEAR(s.ss_x_r_m, expected, 0.005 * expected);
      EXPECT_NEAR(s.ss_x_v_m, expected, 0.005 * expected);
    }
  }
}

// Hunt–Crossley with the paper's η = x_w − x_r: force only while penetrating, always pushing out.
TEST(Bench1d, WallForcePushesOut) {
  Params p;
  EXPECT_EQ(wall_force(p, p.x_wall - 1e-3, 1.0), 0.0);
  const double d = 2e-3, v = 0.3;
  const double delta = (p.x_wall + d) - p.x_wall;  // the penetration as the code sees it
  EXPECT_NEAR(wall_force(p, p.x_wall + d, v), -(p.k_wall * delta + p.lambda_wall * delta * v), 1e-12);
  EXPECT_LE(wall_force(p, p.x_wall + d, -1.0), 0.0);  // leaving fast: no pull
  EXPECT_LT(wall_force(p, p.x_wall + d, -0.01), 0.0);
}

namespace {

// Largest difference of x_r and x_v between two runs over their common sample times.
double trace_diff(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  double worst = 0.0;
  size_t j = 0;
  for (const Sample& s : a) {
    while (j < b.size() && b[j].t < s.t - 1e-9) ++j;
    if (j < b.size() && std::abs(b[j].t - s.t) < 1e-9)
      worst = std::max({worst, std::abs(s.x_r - b[j].x_r), std::abs(s.x_v - b[j].x_v)});
  }
  return worst;
}

double order_ratio(Params p, double h) {
  p.sample_s = 0.01;
  p.dt_s = h;
  const auto t1 = simulate(p);
  p.dt_s = h / 2;
  const auto t2 = simulate(p);
  p.dt_s = h / 4;
  const auto t4 = simulate(p);
  return trace_diff(t1, t2) / trace_diff(t2, t4);  // ≈ 2^order
}

}  // namespace

// Halving the step: the zero-order-hold scheme is first order (ratio ≈ 2), RK4 on the smooth
// (wall-free) system fourth order (ratio ≈ 16).
TEST(Bench1d, IntegratorConvergesAtTheExpectedOrder) {
  Params p;
  p.duration_s = 2.0;
  const double zoh = order_ratio(p, 4e-4);
  EXPECT_GT(zoh, 1.7);
  EXPECT_LT(zoh, 2.3);
  Params q;
  q.duration_s = 2.0;
  q.wall = false;
  q.scheme = Scheme::kRk4;
  const double rk4 = order_ratio(q, 4e-3);
  EXPECT_GT(rk4, 13.0);
  EXPECT_LT(rk4, 19.0);
  RecordProperty("zoh_ratio", std::to_string(zoh));
  RecordProperty("rk4_ratio", std::to_string(rk4));
}

TEST(Bench1d, RejectsBadParametersNamingTheOption) {
  Params p;
  p.m_r = 0.0;
  try {
    validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--m-r"), std::string::npos);
  }
  Params q;
  q.dt_s = -1;
  EXPECT_THROW(validate(q), std::invalid_argument);
  Params w;
  w.x_wall = -1.0;  // behind the start
  EXPECT_THROW(validate(w), std::invalid_argument);
}

// The gnuplot helper: quoting and the script it feeds gnuplot.
#include "plot.hpp"

TEST(Plot, QuotesAndScript) {
  using namespace hil::harness::plot;
  EXPECT_EQ(quote("it's"), "'it''s'");
  Figure f;
  f.png_path = "out.png";
  f.title = "T";
  f.panels = {
      Panel{"p",
            "t [s]",
            "x [m]",
            {Series{"a.csv", 1, 2, 1.0, "x_r", false, 1}, Series{"a.csv", 1, 4, -1.0, "x_v", true, 2}}}};
  const std::string s = script(f, "pngcairo", "out.png.tmp");
  EXPECT_NE(s.find("set terminal pngcairo"), std::string::npos);
  EXPECT_NE(s.find("set output 'out.png.tmp'"), std::string::npos);
  EXPECT_NE(s.find("'a.csv' every ::1 using 1:($2*1) with lines lw 1.5 lc 1 dt 1 title 'x_r'"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("using 1:($4*-1) with lines lw 1.5 lc 2 dt 2 title 'x_v'"), std::string::npos) << s;
}
