// The shared vehicle preset: the one definition of every physical number that both sides of the bus
// use — the controller (its parameter table's defaults, controller/include/hil/control/params.hpp)
// and the plant (the defaults of hil::plant::World, plant/include/hil/plant/world.hpp). Neither side
// writes these numbers itself; controller/params/pelican.yaml spells them out for users and a test
// checks it against this header (tests/controller/test_params.cpp).
//
// An AscTec-Pelican-class quadrotor. Sources:
// - gravity: standard gravity, 9.80665 m/s² (ISO 80000-3), along +z of the NED world frame;
// - mass 1.6 kg: the AscTec Pelican's maximum take-off weight is about 1.65 kg;
// - inertia diag(0.016, 0.016, 0.032) kg·m²: the ETH RotorS Pelican model's (0.01, 0.01, 0.02) for
//   its 1.0 kg model, scaled with the mass;
// - "+" layout, arm 0.21 m, in body FRD: rotor 0 at (+L, 0), 1 at (0, +L), 2 at (−L, 0), 3 at (0, −L);
//   the reaction torque of rotor i on the airframe is +s_i k_m ω_i² about +z_B, s = (+1, −1, +1, −1);
// - thrust constant k_f = 8.54858e-6 N/(rad/s)² (RotorS' default motor constant), moment constant
//   0.016 m (k_m = 0.016 k_f), ω_max = 838 rad/s at ESC command 8191, motor time constants 0.0125 s
//   up and 0.025 s down (RotorS' Pelican);
// - the contact probe F_e (the paper's frame of interaction, p_e^b): a rigid rod tip at
//   (0.40, 0, 0) m in body FRD, ahead of the propeller tips (0.21 + 0.127 m).
#pragma once

#include <array>

namespace hil::preset {

inline constexpr double kGravity_m_s2 = 9.80665;
inline constexpr double kMass_kg = 1.6;
inline constexpr std::array<double, 3> kInertia_kg_m2{0.016, 0.016, 0.032};
inline constexpr double kArmLength_m = 0.21;
inline constexpr std::array<int, 4> kRotorSpin{+1, -1, +1, -1};
inline constexpr double kThrustConstant = 8.54858e-6;                               ///< k_f [N/(rad/s)²]
inline constexpr double kMomentConstant_m = 0.016;                                  ///< k_m / k_f [m]
inline constexpr double kDragTorqueConstant = kMomentConstant_m * kThrustConstant;  ///< k_m [N·m/(rad/s)²]
inline constexpr double kOmegaMax_rad_s = 838.0;
inline constexpr double kMotorTauUp_s = 0.0125;
inline constexpr double kMotorTauDown_s = 0.025;
inline constexpr std::array<double, 3> kProbe_B_m{0.40, 0.0, 0.0};

}  // namespace hil::preset
