#include "hil/control/authority.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hil/control/thrust_attitude.hpp"

namespace hil::control {

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string vec(const Vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3g, %.3g, %.3g)", v.x(), v.y(), v.z());
  return b;
}

const char* axis_name(int i) {
  return i == 0 ? "roll" : i == 1 ? "pitch" : "yaw";
}

}  // namespace

ContactLoad contact_load(const AuthorityInputs& in, double force_N) {
  ContactLoad c;
  const double mg = in.mass_kg * in.gravity_m_s2;
  // The wall ahead of (or behind) the vehicle, normal to its heading; the push along ±x toward p_e.
  const Vec3 d = in.contact_B_m.x() < 0 ? Vec3(-1, 0, 0) : Vec3(1, 0, 0);
  const Vec3 w = force_N * d - mg * z_hat();  // the thrust vector of eq. 16 at rest
  c.force_N = force_N;
  c.thrust_N = w.norm();
  c.tilt_rad = std::atan2(force_N, mg);
  const Mat3 R = ThrustAttitudeMap::attitude_from_b3_yaw(-w / c.thrust_N, 0.0).toRotationMatrix();
  const Vec3 r_W = R * in.contact_B_m;
  const Vec3 f_B = R.transpose() * (-force_N * d);
  c.moment_B_N_m = R.transpose() * r_W.cross(-force_N * d);
  // S = [p]× [f]× = f pᵀ − (p · f) I: its diagonal.
  const Vec3& p = in.contact_B_m;
  c.stiffness_B_N_m_rad = f_B.cwiseProduct(p) - Vec3::Constant(p.dot(f_B));
  return c;
}

double moment_authority(const Mixer& mixer, double thrust_N, int axis) {
  const Mat4& inv = mixer.T_M_inv();
  const double lo = mixer.rotor_thrust_min_N(), hi = mixer.rotor_thrust_max_N();
  double pos = std::numeric_limits<double>::infinity(), neg = pos;
  for (int j = 0; j < 4; ++j) {
    const double base = inv(j, 0) * thrust_N;
    if (base < lo || base > hi) return 0.0;
    const double c = inv(j, 1 + axis);
    if (c > 0) {
      pos = std::min(pos, (hi - base) / c);
      neg = std::min(neg, (base - lo) / c);
    } else if (c < 0) {
      pos = std::min(pos, (base - lo) / -c);
      neg = std::min(neg, (hi - base) / -c);
    }
  }
  return std::min(pos, neg);
}

Authority compute_authority(const AuthorityInputs& in) {
  const Mixer mixer(in.rotor);
  const double h = kAuthorityHeadroom;
  const double mg = in.mass_kg * in.gravity_m_s2;
  Authority a;
  for (int i = 0; i < 3; ++i) {
    a.moment_hover_N_m[i] = moment_authority(mixer, mg, i);
    a.integral_limit_N_m[i] = in.integral_cap_N_m > 0 ? std::min(in.integral_cap_N_m, a.moment_hover_N_m[i])
                                                      : a.moment_hover_N_m[i];
  }
  // The first limit that force F breaks ("" if none).
  auto broken = [&](double f) -> std::string {
    const ContactLoad c = contact_load(in, f);
    if (c.tilt_rad > h * in.tilt_max_rad)
      return "tilt: " + num(c.tilt_rad) +
             " rad needed, 80% of thrust.tilt_max = " + num(h * in.tilt_max_rad) + " rad";
    if (c.thrust_N > in.thrust_max_N)
      return "thrust: " + num(c.thrust_N) +
             " N needed, the maximum (thrust.max_fraction of 4 k_f omega_max^2) is " + num(in.thrust_max_N) +
             " N";
    Vec4 wrench;
    wrench << c.thrust_N, c.moment_B_N_m / h;
    const Vec4 f_rotor = mixer.T_M_inv() * wrench;
    if (f_rotor.maxCoeff() > mixer.rotor_thrust_max_N() || f_rotor.minCoeff() < mixer.rotor_thrust_min_N())
      return "rotor saturation: the contact moment " + vec(c.moment_B_N_m) + " N*m at the contact point " +
             vec(in.contact_B_m) +
             " m (vehicle.contact_*) needs more than 80% of what the rotors can make at " + num(c.thrust_N) +
             " N of thrust (rotor.omega_max, rotor.omega_min_armed, rotor.r*)";
    if (in.integral_gain_1_s > 0)
      for (int i = 0; i < 3; ++i)
        if (std::abs(c.moment_B_N_m[i]) > h * a.integral_limit_N_m[i])
          return std::string("attitude integral: the contact moment about ") + axis_name(i) + ", " +
                 num(c.moment_B_N_m[i]) + " N*m at the contact point " + vec(in.contact_B_m) +
                 " m, is more than 80% of the integral's bound " + num(a.integral_limit_N_m[i]) +
                 " N*m (att.integral_limit)";
    for (int i = 0; i < 3; ++i)
      if (c.stiffness_B_N_m_rad[i] > h * in.k_R_N_m_rad[i])
        return std::string("contact stiffness: pressing ") + num(f) + " N at the contact point " +
               vec(in.contact_B_m) + " m turns the vehicle about " + axis_name(i) + " with " +
               num(c.stiffness_B_N_m_rad[i]) + " N*m/rad, more than 80% of the attitude loop's stiffness " +
               num(in.k_R_N_m_rad[i]) + " N*m/rad (J omega_n^2: att.omega_n_" +
               (i == 2 ? "yaw" : "roll_pitch") + ", vehicle.inertia_*)";
    return {};
  };
  if (const std::string why = broken(0.0); !why.empty()) {
    a.capacity_N = 0.0;
    a.limited_by = why;
    a.at_capacity = contact_load(in, 0.0);
    return a;
  }
  // Scan up in 1/500 of the range to the first force that breaks a limit (a contact point above the
  // centre of mass makes a moment that first falls, then rises: the limits need not break only
  // once), then bisect that step.
  const double f_end = mg * std::tan(in.tilt_max_rad);  // the tilt limit breaks before this
  const double step = f_end / 500.0;
  double ok = 0.0, bad = f_end;
  for (int k = 1; k <= 500; ++k) {
    const double f = k * step;
    if (!broken(f).empty()) {
      bad = f;
      break;
    }
    ok = f;
  }
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (ok + bad);
    (broken(mid).empty() ? ok : bad) = mid;
  }
  a.capacity_N = ok;
  a.limited_by = broken(bad);
  a.at_capacity = contact_load(in, ok);
  return a;
}

const Authority& default_authority() {
  static const Authority a = compute_authority(AuthorityInputs{});
  return a;
}

}  // namespace hil::control
