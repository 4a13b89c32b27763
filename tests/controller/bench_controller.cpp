// Control-step cost of the whole cascade (VehicleController::step, estimator to ESC commands), and of
// its stages for comparison, measured in one run. Run: ./hil bench controller
#include <benchmark/benchmark.h>

#include "hil/control/vehicle_controller.hpp"

using namespace hil::control;

namespace {

// A controller armed in the given mode, fed as on a stand: IMU at 500 Hz, mocap at 100 Hz.
struct Fixture {
  VehicleController ctl{make_config(ParamValues{})};
  int64_t t = 0;
  ImuSample imu{0, Vec3(0.01, -0.02, 0.003), Vec3(0.1, -0.05, -9.81)};

  explicit Fixture(Mode mode) {
    for (; t <= 2'500'000; t += 2000) feed();
    InteractionCommand c;
    c.source_node_id = 40;
    c.arm = true;
    c.mode = mode;
    c.p_ref_W_m = Vec3(0, 0, -1);
    c.f_v_W_N = Vec3(0.5, 0.2, 0.0);
    if (ctl.on_command(c) != CommandResult::kAccepted) throw std::runtime_error("arming failed");
  }
  void feed() {
    if (t % 10000 == 0) ctl.on_mocap({t, Vec3(0, 0, -1), Quat::Identity()});
    if (t % 50000 == 0)
      for (uint8_t i = 0; i < 4; ++i) ctl.on_esc_status({i, 0, 16.0f, 2.0f, 300.0f, 5000});
    if (t % 1000000 == 0)
      for (uint8_t id : {40, 30, 31, 20, 21, 22, 23}) ctl.on_node_status({id, 0, 0, 1});
    imu.t_us = t;
    benchmark::DoNotOptimize(ctl.step(imu));
  }
};

void BM_ControlStep(benchmark::State& state, Mode mode) {
  Fixture f(mode);
  for (auto _ : state) {
    f.t += 2000;
    f.feed();
  }
  if (f.ctl.mode() != mode) state.SkipWithError("left the mode");
}

void BM_VirtualMassStep(benchmark::State& state) {
  VirtualMass vm(
      {VirtualMassAxisParams{1.6, 14.4, 9.6, 0, 0}, {1.6, 14.4, 9.6, 0, 0}, {1.6, 25.6, 12.8, 0, 25.6}},
      Coupling::kQuadrotor);
  const VirtualMassInput in{Vec3(0.1, 0, -1), Vec3::Zero(), Vec3(0.5, 0, 0), Vec3(0, 0, -1)};
  for (auto _ : state) benchmark::DoNotOptimize(vm.step(in, 0.002));
}

void BM_EstimatorPropagate(benchmark::State& state) {
  Estimator est{EstimatorParams{}};
  est.fuse_mocap(0, Vec3(0, 0, -1), Quat::Identity());
  int64_t t = 0;
  for (auto _ : state) {
    t += 2000;
    benchmark::DoNotOptimize(est.propagate(t, Vec3(0.01, 0, 0), Vec3(0, 0, -9.81)));
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_ControlStep, interaction, Mode::kInteraction);
BENCHMARK_CAPTURE(BM_ControlStep, hold, Mode::kHold);
BENCHMARK(BM_VirtualMassStep);
BENCHMARK(BM_EstimatorPropagate);
BENCHMARK_MAIN();
