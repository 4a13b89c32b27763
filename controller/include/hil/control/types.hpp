// Common types of the control library.
//
// Conventions: world frame W is NED (x north, y east, z down), body frame B is
// FRD (x forward, y right, z down). Quaternions are Hamilton, stored (w, x, y, z) as Eigen does;
// q_WB rotates body vectors into the world: v_W = q_WB * v_B. SI units; time is int64 microseconds.
// Every type here is fixed-size: nothing in a control step allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>


namespace hil::control {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

// Gravity acts along +z_W (down) in NED; its value is the parameter vehicle.gravity (the vehicle
// preset's, hil/preset/vehicle.hpp).

/// Unit vector ẑ of the world frame (down).
inline Vec3 z_hat() {
  return Vec3::UnitZ();
}

inline bool all_finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}
inline bool all_finite(const Quat& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
}

/// Microseconds to seconds (only at the boundary where a law needs dt as a double).
inline constexpr double us_to_s(int64_t us) {
  return static_cast<double>(us) * 1e-6;
}

}  // namespace hil::control
