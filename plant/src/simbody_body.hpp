// The airframe as a Simbody free body (MobilizedBody::Free on Ground), used as the forward-dynamics
// oracle of the plant's own fixed-step integrator: one Simbody realisation per call (Stage::Velocity
// plus the articulated-body inertias; simbody_body.cpp says why not Stage::Acceleration).
//
// Internal header: Eigen types only, so that nothing but simbody_body.cpp (built as C++17, see
// plant/CMakeLists.txt) includes Simbody.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

namespace hil::plant::detail {

// Free-mobilizer coordinates, all in Ground (= world W): Simbody's generalised speeds of a Free
// mobilizer are w_FM and v_FM expressed in the parent frame F, here Ground.
struct RigidBodyState {
  Eigen::Quaterniond q_WB{1.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d p_WB_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WB_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();
};

// Applied wrench about the body origin (the centre of mass), expressed in W. Gravity included.
struct Wrench {
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
};

// Inertial accelerations in W: dω_WB/dt and the CoM acceleration (Simbody's udot of the Free mobilizer).
struct RigidBodyAccel {
  Eigen::Vector3d alpha_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
};

class SimbodyFreeBody {
 public:
  // Precondition: mass > 0, principal moments > 0 (the plant validates them).
  SimbodyFreeBody(double mass_kg, const Eigen::Vector3d& inertia_diag_kg_m2);
  ~SimbodyFreeBody();
  SimbodyFreeBody(const SimbodyFreeBody&) = delete;
  SimbodyFreeBody& operator=(const SimbodyFreeBody&) = delete;

  // Sets q and u in the Simbody State and solves M udot = f_applied − c(q, u), c the gyroscopic
  // ω × Jω term, with Simbody's articulated-body inertia and centrifugal force of the body (the
  // result of realize(Stage::Acceleration) for this system). No allocation after the first call.
  RigidBodyAccel accelerations(const RigidBodyState& x, const Wrench& applied);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil::plant::detail
