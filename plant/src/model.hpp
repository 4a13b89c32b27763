// The plant's force laws, as pure functions (no state, no allocation). Frames: W world NED, B body
// FRD; R_WB rotates body vectors into world.
#pragma once

#include <array>

#include "hil/plant/world.hpp"

namespace hil::plant::detail {

// Wrench about the CoM in body axes.
struct BodyWrench {
  Vec3 force_B = Vec3::Zero();
  Vec3 torque_B = Vec3::Zero();
};

// Rotors, eq. 12/13 of the paper made explicit: rotor i at r_i produces thrust T_i = k_f ω_i² along
// −z_B (torque r_i × T_i(−ẑ)), the drag-torque reaction +s_i k_m ω_i² ẑ_B, and with the rotor's
// angular momentum h_i = −s_i J_r ω_i ẑ_B (relative to the airframe) the gyroscopic torque
// M_gy = −ω_B × Σ h_i = J_r (Σ s_i ω_i) (ω_B × ẑ_B).
BodyWrench rotor_wrench(const VehicleParams& v, const std::array<double, kNumRotors>& omega_rad_s,
                        const Vec3& w_WB_B);

// Aerodynamic drag of the airframe in still air: F = −D_lin∘v_B − D_quad∘|v_B|∘v_B,
// M = −D_ang∘ω_B (∘ per body axis).
BodyWrench drag_wrench(const VehicleParams& v, const Vec3& v_WB_B, const Vec3& w_WB_B);

// Contact of one airframe point with one wall (law in world.hpp, WallParams).
struct PointContact {
  bool in_contact = false;
  double penetration_m = 0.0;   // δ ≥ 0
  double normal_force_N = 0.0;  // F_n ≥ 0
  Vec3 force_W = Vec3::Zero();  // on the vehicle, at the point
};
// p_W, v_W: position and velocity of the point; m_eff_kg: the smallest effective mass of the
// airframe at the point; h_s: the physics step (for the friction regularisation floor).
PointContact hunt_crossley(const WallParams& wall, const Vec3& unit_normal_W, const Vec3& p_W,
                           const Vec3& v_W, double m_eff_kg, double h_s);

// Push force at simulated time t, in the push's frame (world or body), before rotation.
Vec3 push_force(const PushParams& push, int64_t t_us);

// The smallest effective mass of a free rigid body (mass m, inertia J about the CoM, body axes) at a
// point r_B: 1/λ_max(W), with the point mobility W = I/m − [r]× J⁻¹ [r]×.
double min_effective_mass(double mass_kg, const Vec3& inertia_diag_kg_m2, const Vec3& r_B_m);

// Exp map: the unit quaternion of the rotation vector θ (angle |θ| about θ/|θ|).
Eigen::Quaterniond quat_exp(const Vec3& theta);

}  // namespace hil::plant::detail
