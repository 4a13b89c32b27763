// The paper's Section III benchmark: a real mass coupled to a virtual mass, pushed by f_v against a
// Hunt–Crossley wall. The coupling is the controller library's own code — hil::control::ImpedanceAxis
// (the real mass's side, eq. 9 / eq. 18) and hil::control::VirtualMassAxis (eq. 10 / eq. 20) — so
// what is benchmarked is what flies. Only the real mass and the wall are simulated here.
//
// Generic coupling (eqs. 9–10 with f̂_v = −d_v2 ẋ_v + f_v):
//   m_r ẍ_r + d_r (ẋ_r − ẋ_v) + k_r (x_r − x_v) = f_ext
//   m_v ẍ_v + d_v (ẋ_v − ẋ_r) + d_v2 ẋ_v + k_v (x_v − x_r) = f_v
// Quadrotor coupling (eq. 20, absolute dampings K_d^r = d_r, K_d^v = d_v; d_v2 unused):
//   m_r ẍ_r + d_r ẋ_r + k_r (x_r − x_v) = f_ext
//   m_v ẍ_v + d_v ẋ_v + k_v (x_v − x_r) = f_v
// Wall (Hunt–Crossley, the paper's reference [9]) at x_w, the mass approaching from x < x_w. The paper
// writes η = x_w − x_r and f_ext = kη + λη η̇ for η < 0; with δ = −η = x_r − x_w ≥ 0 the penetration,
// the physical force is the repulsive F = k δ + λ δ δ̇ (δ̇ = ẋ_r), acting on the mass toward −x:
//   f_ext = −max(0, k δ + λ δ δ̇) for δ > 0, 0 otherwise
// (in the paper's symbols f_ext = kη − λη η̇: the printed +λη η̇ would pull the mass into the wall
// while it penetrates). The max(0, ·) removes the sticky pull Hunt–Crossley gives when the mass
// leaves faster than k/λ.
//
// Integration, both with step dt:
//   kZoh (default, what flies): per step the controller side is sampled — u = ImpedanceAxis::force
//     at the step's start state is held, the virtual mass advances by VirtualMassAxis::step (exact
//     for the vehicle state held), and the real mass and the wall are integrated by RK4 under the
//     held u. Globally first order in dt (the zero-order hold).
//   kRk4: the continuous system above, RK4 on the 4-state [x_r, v_r, x_v, v_v] using
//     VirtualMassAxis::acceleration and ImpedanceAxis::force. Fourth order where the force is smooth.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace hil::harness::bench1d {

enum class Coupling : uint8_t { kGeneric, kQuadrotor };
enum class Scheme : uint8_t { kZoh, kRk4 };

struct Params {
  double m_r = 0.008;           ///< real mass [kg]
  double m_v = 0.008;           ///< virtual mass [kg]
  double k_r = 1.0;             ///< [N/m]
  double d_r = 0.1;             ///< [N·s/m]
  double k_v = 1.0;             ///< [N/m]
  double d_v = 0.1;             ///< [N·s/m]
  double d_v2 = 0.02;           ///< [N·s/m], generic coupling only
  double f_v = 0.1;             ///< [N], applied from t = 0
  double k_wall = 1000.0;       ///< Hunt–Crossley k [N/m]
  double lambda_wall = 5000.0;  ///< Hunt–Crossley λ [N·s/m²]
  double x_wall = 0.1;          ///< [m]
  bool wall = true;
  double x_r0 = 0.0, v_r0 = 0.0, x_v0 = 0.0, v_v0 = 0.0;  ///< initial state
  Coupling coupling = Coupling::kGeneric;
  Scheme scheme = Scheme::kZoh;
  double duration_s = 12.0;
  double dt_s = 1e-4;
  double sample_s = 1e-3;  ///< trace interval (a multiple of dt is used)
};

/// Throws std::invalid_argument naming the option ("--m-r must be > 0").
void validate(const Params& p);

struct State {
  double x_r = 0, v_r = 0, x_v = 0, v_v = 0;
};

/// f_ext on the real mass from the wall (≤ 0, see above).
double wall_force(const Params& p, double x_r, double v_r);

struct Sample {
  double t, x_r, v_r, x_v, v_v, f_wall, penetration;
};

struct Summary {
  double impact_time_s;    ///< first x_r ≥ x_w (interpolated); NaN if never
  double settling_time_s;  ///< last time the wall force (or x_r without contact) is outside ±2 % of its final
                           ///< value
  bool settled;         ///< settling_time_s ≤ 0.9 · duration
  double peak_force_N;  ///< max |f_ext|
  double ss_force_N;    ///< |f_ext| at the end
  double ss_x_r_m, ss_x_v_m;
};

/// Runs the benchmark; returns the trace (every sample_s) and fills the summary.
std::vector<Sample> simulate(const Params& p, Summary* summary = nullptr);

/// Advances a state by n steps (no trace) — the inner loop simulate() uses, for the benchmark.
State advance(const Params& p, State s, int64_t n);

/// The state matrix of eq. 11 (γ = [ẋ_r, ẋ_v, x_r, x_v], no wall) as the code implements it: the
/// columns are the code's derivative at the unit states.
Eigen::Matrix4d state_matrix(const Params& p);

Summary summarize(const Params& p, const std::vector<Sample>& trace);

}  // namespace hil::harness::bench1d
