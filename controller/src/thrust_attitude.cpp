#include "hil/control/thrust_attitude.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hil::control {

ThrustAttitudeMap::ThrustAttitudeMap(const ThrustAttitudeParams& p) : p_(p) {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  if (!(std::isfinite(p.mass_kg) && p.mass_kg > 0)) fail("thrust map: mass_kg must be finite and > 0");
  if (!(std::isfinite(p.gravity_m_s2) && p.gravity_m_s2 > 0)) fail("thrust map: gravity_m_s2 must be > 0");
  if (!(std::isfinite(p.thrust_min_N) && p.thrust_min_N >= 0)) fail("thrust map: thrust_min_N must be >= 0");
  if (!(std::isfinite(p.thrust_max_N) && p.thrust_max_N > p.thrust_min_N))
    fail("thrust map: thrust_max_N must be > thrust_min_N");
  if (!(std::isfinite(p.tilt_max_rad) && p.tilt_max_rad > 0 && p.tilt_max_rad < std::numbers::pi / 2))
    fail("thrust map: tilt_max_rad must be in (0, pi/2)");
  if (!(std::isfinite(p.singular_thrust_N) && p.singular_thrust_N > 0))
    fail("thrust map: singular_thrust_N must be > 0");
}

Quat ThrustAttitudeMap::attitude_from_b3_yaw(const Vec3& b3, double yaw) {
  const Vec3 b2c(-std::sin(yaw), std::cos(yaw), 0.0);
  Vec3 b1 = b2c.cross(b3);
  const double n = b1.norm();
  // |b2c × b3| = 0 only for a 90° roll, which the tilt limit excludes; fall back to the heading.
  b1 = n > 1e-9 ? Vec3(b1 / n) : Vec3(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3 b2 = b3.cross(b1);
  Mat3 r;
  r.col(0) = b1;
  r.col(1) = b2;
  r.col(2) = b3;
  Quat q(r);
  q.normalize();
  return q;
}

ThrustAttitude ThrustAttitudeMap::solve(const Vec3& u_W, double yaw) const {
  ThrustAttitude out;
  const double mg = p_.mass_kg * p_.gravity_m_s2;
  auto level = [&](uint8_t flag) {
    // Safe output for the rejected cases: level attitude (yaw kept if finite), minimum thrust.
    out.flags |= flag;
    const double psi = std::isfinite(yaw) ? yaw : 0.0;
    out.thrust_N = p_.thrust_min_N;
    out.phi_rad = 0.0;
    out.theta_rad = 0.0;
    out.q_WB_des = attitude_from_b3_yaw(z_hat(), psi);
    out.u_applied_W = Vec3(0, 0, -p_.thrust_min_N) + mg * z_hat();
    return out;
  };
  if (!all_finite(u_W) || !std::isfinite(yaw)) return level(thrust_flags::kNonFinite);

  Vec3 w = u_W - mg * z_hat();  // the thrust vector f·(−R e3) that eq. 16 asks for
  if (w.norm() < p_.singular_thrust_N) return level(thrust_flags::kSingular);

  // Tilt limit: the angle between w and −ẑ (up). Keep the vertical part, scale the horizontal part.
  const double up = -w.z();  // > 0 when thrust points up
  const double horiz = std::hypot(w.x(), w.y());
  const double tan_max = std::tan(p_.tilt_max_rad);
  if (up <= 0.0 || horiz > up * tan_max) {
    out.flags |= thrust_flags::kTiltLimited;
    const double up_kept = std::max(up, p_.thrust_min_N > 0 ? p_.thrust_min_N : p_.singular_thrust_N);
    const double scale = horiz > 0 ? up_kept * tan_max / horiz : 0.0;
    w = Vec3(w.x() * scale, w.y() * scale, -up_kept);
  }
  double f = w.norm();
  if (f < p_.thrust_min_N) {
    out.flags |= thrust_flags::kThrustClampedLow;
    w *= p_.thrust_min_N / f;
    f = p_.thrust_min_N;
  } else if (f > p_.thrust_max_N) {
    out.flags |= thrust_flags::kThrustClampedHigh;
    w *= p_.thrust_max_N / f;
    f = p_.thrust_max_N;
  }
  out.thrust_N = f;
  out.theta_rad = std::asin(std::clamp(w.x() / f, -1.0, 1.0));
  out.phi_rad = std::atan2(-w.y(), -w.z());
  out.q_WB_des = attitude_from_b3_yaw(-w / f, yaw);
  out.u_applied_W = w + mg * z_hat();
  return out;
}

}  // namespace hil::control
