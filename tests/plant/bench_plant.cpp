// Cost of one physics step at 1 kHz (Plant::step, default sensors on), in free flight and in steady
// wall contact, and of the one Simbody realisation inside it (SimbodyFreeBody::accelerations) alone.
//   ./hil bench plant     or    build/release/tests/plant/bench_plant --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>

#include "hil/plant/plant.hpp"
#include "simbody_body.hpp"

namespace {

using hil::plant::Plant;
using hil::plant::World;

constexpr int32_t kHoverCommand = 6622;

// Hovering exactly (mass fitted to the integer command), ESC commands at 500 Hz like the controller's.
World hover_world() {
  World w;
  const double omega = w.vehicle.omega_max_rad_s * kHoverCommand / 8191.0;
  w.vehicle.mass_kg = 4.0 * w.vehicle.k_f_N_per_rad2_s2 * omega * omega / w.gravity_m_s2;
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  return w;
}

// The probe pressed on a wall with the wall's F/T sensor on, a 10 N push holding it there, the hand
// F/T sensor on: the contact path runs every step.
World contact_world() {
  World w = hover_world();
  hil::plant::WallParams wall;
  wall.point_W_m = hil::plant::Vec3(0.40, 0.0, -1.0);
  wall.normal_W = hil::plant::Vec3(-1.0, 0.0, 0.0);
  wall.ft_sensor = hil::plant::FtSensorParams{};
  w.walls.push_back(wall);
  w.hand_ft = hil::plant::HandFtParams{};
  hil::plant::PushParams push;
  push.magnitude_N = 10.0;
  push.point_B_m = hil::plant::Vec3(0.40, 0.0, 0.0);
  w.pushes.push_back(push);
  return w;
}

void run_steps(benchmark::State& state, const World& w) {
  Plant p(w);
  for (auto _ : state) {
    if (p.time_us() % 2000 == 0) {
      p.set_esc_commands({kHoverCommand, kHoverCommand, kHoverCommand, kHoverCommand}, p.time_us());
    }
    benchmark::DoNotOptimize(p.step());
  }
  state.counters["in_contact"] = p.truth().walls[0].in_contact ? 1.0 : 0.0;
}

void BM_PlantStepFreeFlight(benchmark::State& state) {
  World w = hover_world();
  hil::plant::WallParams far_wall;  // one wall, never touched: the geometry test still runs
  far_wall.point_W_m = hil::plant::Vec3(50.0, 0.0, 0.0);
  w.walls.push_back(far_wall);
  run_steps(state, w);
}
BENCHMARK(BM_PlantStepFreeFlight);

void BM_PlantStepWallContact(benchmark::State& state) {
  run_steps(state, contact_world());
}
BENCHMARK(BM_PlantStepWallContact);

// The realisation alone, on a state that changes every call (so Simbody's cache never short-cuts).
void BM_SimbodyRealisation(benchmark::State& state) {
  hil::plant::detail::SimbodyFreeBody body(1.6, Eigen::Vector3d(0.016, 0.016, 0.032));
  hil::plant::detail::RigidBodyState x;
  hil::plant::detail::Wrench f;
  f.force_W = Eigen::Vector3d(0.1, 0.0, 0.0);
  double s = 0.0;
  for (auto _ : state) {
    s += 1e-6;
    x.q_WB = Eigen::Quaterniond(std::cos(s), 0.0, 0.0, std::sin(s));
    x.p_WB_W.x() = s;
    x.v_WB_W.y() = s;
    x.w_WB_W.z() = s;
    benchmark::DoNotOptimize(body.accelerations(x, f));
  }
}
BENCHMARK(BM_SimbodyRealisation);

}  // namespace

BENCHMARK_MAIN();
