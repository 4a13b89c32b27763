#include "bench1d/bench1d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hil/control/impedance.hpp"
#include "hil/control/virtual_mass.hpp"

namespace hil::harness::bench1d {

namespace ctl = hil::control;

namespace {

void need(bool ok, const char* option, const char* what) {
  if (!ok) throw std::invalid_argument(std::string(option) + " " + what);
}

// The controller-library objects for one run.
struct Coupled {
  ctl::ImpedanceAxis imp;
  ctl::VirtualMassAxis vm;

  explicit Coupled(const Params& p)
      : imp({p.k_r, p.d_r}, p.coupling == Coupling::kGeneric ? ctl::ImpedanceDamping::kRelative
                                                             : ctl::ImpedanceDamping::kAbsolute),
        vm(make_vm(p),
           p.coupling == Coupling::kGeneric ? ctl::Coupling::kGeneric : ctl::Coupling::kQuadrotor) {}

  static ctl::VirtualMassAxisParams make_vm(const Params& p) {
    ctl::VirtualMassAxisParams v;
    v.mass_kg = p.m_v;
    v.stiffness_N_m = p.k_v;
    v.anchor_N_m = 0.0;
    if (p.coupling == Coupling::kGeneric) {
      v.damping_rel_Ns_m = p.d_v;
      v.damping_abs_Ns_m = p.d_v2;
    } else {
      v.damping_rel_Ns_m = 0.0;
      v.damping_abs_Ns_m = p.d_v;  // K_d^v of eq. 20
    }
    return v;
  }

  // The continuous derivative [ẋ_r, ẍ_r, ẋ_v, ẍ_v].
  Eigen::Vector4d deriv(const Params& p, const Eigen::Vector4d& s) const {
    const double u = imp.force(s[0], s[1], s[2], s[3]);
    const double a_r = (u + wall_force(p, s[0], s[1])) / p.m_r;
    const double a_v = vm.acceleration({s[2], s[3]}, {s[0], s[1], p.f_v, 0.0});
    return {s[1], a_r, s[3], a_v};
  }

  State step(const Params& p, const State& st, double h) {
    if (p.scheme == Scheme::kRk4) {
      const Eigen::Vector4d s(st.x_r, st.v_r, st.x_v, st.v_v);
      const Eigen::Vector4d k1 = deriv(p, s), k2 = deriv(p, s + h / 2 * k1), k3 = deriv(p, s + h / 2 * k2),
                            k4 = deriv(p, s + h * k3);
      const Eigen::Vector4d n = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      return {n[0], n[1], n[2], n[3]};
    }
    // Zero-order hold: what the sampled controller does.
    const double u = imp.force(st.x_r, st.v_r, st.x_v, st.v_v);
    vm.reset({st.x_v, st.v_v});
    (void)vm.step({st.x_r, st.v_r, p.f_v, 0.0}, h);
    auto f = [&](double x, double v) { return (u + wall_force(p, x, v)) / p.m_r; };
    const double x = st.x_r, v = st.v_r;
    const double k1x = v, k1v = f(x, v);
    const double k2x = v + h / 2 * k1v, k2v = f(x + h / 2 * k1x, v + h / 2 * k1v);
    const double k3x = v + h / 2 * k2v, k3v = f(x + h / 2 * k2x, v + h / 2 * k2v);
    const double k4x = v + h * k3v, k4v = f(x + h * k3x, v + h * k3v);
    return {x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v),
            vm.state().p_m, vm.state().v_m_s};
  }
};

}  // namespace

void validate(const Params& p) {
  auto pos = [](double x) { return std::isfinite(x) && x > 0; };
  auto nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  need(pos(p.m_r), "--m-r", "must be > 0");
  need(pos(p.m_v), "--m-v", "must be > 0");
  need(nonneg(p.k_r), "--k-r", "must be >= 0");
  need(nonneg(p.d_r), "--d-r", "must be >= 0");
  need(nonneg(p.k_v), "--k-v", "must be >= 0");
  need(nonneg(p.d_v), "--d-v", "must be >= 0");
  need(nonneg(p.d_v2), "--d-v2", "must be >= 0");
  need(std::isfinite(p.f_v), "--f-v", "must be finite");
  need(nonneg(p.k_wall), "--k-wall", "must be >= 0");
  need(nonneg(p.lambda_wall), "--lambda-wall", "must be >= 0");
  need(std::isfinite(p.x_wall), "--x-wall", "must be finite");
  need(std::isfinite(p.x_r0) && std::isfinite(p.v_r0) && std::isfinite(p.x_v0) && std::isfinite(p.v_v0),
       "initial state", "must be finite");
  need(pos(p.duration_s), "--duration", "must be > 0");
  need(pos(p.dt_s) && p.dt_s <= p.duration_s, "--dt", "must be > 0 and <= --duration");
  need(p.duration_s / p.dt_s <= 1e8, "--dt", "gives more than 1e8 steps");
  need(pos(p.sample_s), "--sample", "must be > 0");
  need(!p.wall || p.x_r0 < p.x_wall, "--x-wall",
       "must be beyond the initial position of the real mass (x_r0)");
}

double wall_force(const Params& p, double x_r, double v_r) {
  if (!p.wall) return 0.0;
  const double delta = x_r - p.x_wall;  // penetration, = −η of the paper
  if (delta <= 0.0) return 0.0;
  return -std::max(0.0, p.k_wall * delta + p.lambda_wall * delta * v_r);
}

State advance(const Params& p, State s, int64_t n) {
  Coupled c(p);
  for (int64_t i = 0; i < n; ++i) s = c.step(p, s, p.dt_s);
  return s;
}

std::vector<Sample> simulate(const Params& p, Summary* summary) {
  validate(p);
  Coupled c(p);
  const int64_t steps = static_cast<int64_t>(std::llround(p.duration_s / p.dt_s));
  const int64_t every = std::max<int64_t>(1, static_cast<int64_t>(std::llround(p.sample_s / p.dt_s)));
  std::vector<Sample> trace;
  trace.reserve(static_cast<size_t>(steps / every + 2));
  State s{p.x_r0, p.v_r0, p.x_v0, p.v_v0};
  auto record = [&](int64_t k) {
    const double t = static_cast<double>(k) * p.dt_s;
    trace.push_back({t, s.x_r, s.v_r, s.x_v, s.v_v, wall_force(p, s.x_r, s.v_r),
                     p.wall ? std::max(0.0, s.x_r - p.x_wall) : 0.0});
  };
  record(0);
  for (int64_t k = 1; k <= steps; ++k) {
    s = c.step(p, s, p.dt_s);
    if (k % every == 0 || k == steps) record(k);
  }
  if (summary) *summary = summarize(p, trace);
  return trace;
}

Summary summarize(const Params& p, const std::vector<Sample>& tr) {
  Summary s{};
  s.impact_time_s = std::numeric_limits<double>::quiet_NaN();
  if (tr.empty()) return s;
  for (size_t i = 1; i < tr.size() && p.wall; ++i)
    if (tr[i].x_r >= p.x_wall) {
      const Sample &a = tr[i - 1], &b = tr[i];
      const double f = b.x_r == a.x_r ? 0.0 : (p.x_wall - a.x_r) / (b.x_r - a.x_r);
      s.impact_time_s = a.t + std::clamp(f, 0.0, 1.0) * (b.t - a.t);
      break;
    }
  const Sample& end = tr.back();
  s.ss_force_N = std::abs(end.f_wall);
  s.ss_x_r_m = end.x_r;
  s.ss_x_v_m = end.x_v;
  s.peak_force_N = 0.0;
  for (const Sample& x : tr) s.peak_force_N = std::max(s.peak_force_N, std::abs(x.f_wall));
  // Settling: force band when in contact at the end, position band otherwise.
  const bool contact = s.ss_force_N > 0.0;
  const double band =
      contact ? 0.02 * s.ss_force_N : 0.02 * std::max(std::abs(end.x_r - tr.front().x_r), 1e-12);
  s.settling_time_s = 0.0;
  for (size_t i = tr.size(); i-- > 0;) {
    const double err =
        contact ? std::abs(std::abs(tr[i].f_wall) - s.ss_force_N) : std::abs(tr[i].x_r - end.x_r);
    if (err > band) {
      s.settling_time_s = tr[std::min(i + 1, tr.size() - 1)].t;
      break;
    }
  }
  s.settled = s.settling_time_s <= 0.9 * p.duration_s;
  return s;
}

Eigen::Matrix4d state_matrix(const Params& p_in) {
  Params p = p_in;
  p.wall = false;
  p.f_v = 0.0;
  const Coupled c(p);
  // Code order [x_r, v_r, x_v, v_v]; eq. 11 order γ = [ẋ_r, ẋ_v, x_r, x_v].
  const int to_code[4] = {1, 3, 0, 2};
  Eigen::Matrix4d a;
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e[to_code[j]] = 1.0;
    const Eigen::Vector4d d = c.deriv(p, e);  // [ẋ_r, ẍ_r, ẋ_v, ẍ_v]
    a(0, j) = d[1];
    a(1, j) = d[3];
    a(2, j) = d[0];
    a(3, j) = d[2];
  }
  return a;
}

}  // namespace hil::harness::bench1d
