// Cost of hil-plant's loop per simulated second on plant/worlds/wall_contact.yaml (1 kHz physics,
// 500 Hz IMU, 100 Hz mocap, ESC status 4 × 20 Hz, wall and hand F/T at 500 Hz on an instrument bus):
//   BM_LoopSecond/0  physics only (Plant::step, with the hover command fed at 500 Hz)
//   BM_LoopSecond/1  + every node's frames encoded and sent (simbus, nobody reads)
//   BM_LoopSecond/2  + telemetry rows every 4 ms (to /dev/null)
// and the binary in lockstep with a scripted controller thread of this process (a real peer on
// the bus), per simulated second of a 5 s run, for spin bounds and pinning:
//   BM_Lockstep/plant_spin/ctl_spin/pinned   (spin bounds in µs of hil-plant --spin-us and of the
//   controller's endpoint; pinned: plant on CPU 0, controller on CPU 1)
//   counters: rtf, the physics-only rtf measured just before each run, their ratio, and hil-plant's
//   own split of its wall time per simulated second (physics, nodes, telemetry, waiting)
// and real time (BM_RealTime/<seconds>): command latency percentiles and deadline misses.
//
//   build/release/tests/plant/bench_plant_loop --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include "hil/json/json.hpp"
#include "hil/plant/world_file.hpp"
#include "hil/plant_app/loop.hpp"
#include "hil/plant_app/telemetry.hpp"
#include "plant_bin_util.hpp"

namespace {

using namespace hil;
using namespace hil::plant_app;

const std::string kWorld = std::string(HIL_PLANT_WORLDS_DIR) + "/wall_contact.yaml";

RunConfig config_of(const std::vector<std::string>& flags) {
  std::vector<const char*> argv{"hil-plant", "--world", kWorld.c_str()};
  for (const auto& f : flags) argv.push_back(f.c_str());
  return make_run_config(*parse_options(static_cast<int>(argv.size()), argv.data()));
}

std::array<int32_t, 4> hover() {
  const int32_t h = test::pelican_hover_command();
  return {h, h, h, h};
}

void BM_LoopSecond(benchmark::State& state) {
  const int part = static_cast<int>(state.range(0));
  test::TestDir dir;
  bus::SimbusOwner v_owner("v"), i_owner("i");
  auto vehicle = bus::open_bus(v_owner.uri());
  auto instrument = bus::open_bus(i_owner.uri());
  const RunConfig c = config_of({});
  PlantLoop loop(c, *vehicle, instrument.get(), nullptr, nullptr);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  TelemetryWriter telemetry(null_fd, loop.plant().world());
  if (part >= 2) loop.set_telemetry(&telemetry);
  const auto cmd = hover();
  bus::Status worst;
  // Each part timed on its own (two clock reads, ~50 ns, per part and step), so the split comes
  // from one run rather than from differences between runs.
  int64_t ns[3] = {0, 0, 0};
  auto now = [] {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  };
  for (auto _ : state) {
    for (int k = 0; k < 1000; ++k) {
      const int64_t t = loop.plant().time_us();
      const int64_t a = now();
      if (part >= 1) benchmark::DoNotOptimize(loop.emit_due(worst));
      const int64_t b = now();
      if (part >= 2) benchmark::DoNotOptimize(loop.record_telemetry());
      const int64_t c = now();
      if (t % 2000 == 0) (void)loop.plant().set_esc_commands(cmd, t + 1000);
      benchmark::DoNotOptimize(loop.step_physics());
      const int64_t d = now();
      ns[0] += d - c;
      ns[1] += b - a;
      ns[2] += c - b;
    }
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["physics_us"] = static_cast<double>(ns[0]) / 1e3 / it;  // per simulated second
  state.counters["nodes_us"] = static_cast<double>(ns[1]) / 1e3 / it;
  state.counters["telemetry_us"] = static_cast<double>(ns[2]) / 1e3 / it;
  uint64_t frames = 0;
  for (uint64_t f : loop.vehicle_port().counters.tx_frames) frames += f;
  for (uint64_t f : loop.instrument_port()->counters.tx_frames) frames += f;
  state.counters["frames_per_sim_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kAvgIterations);
  ::close(null_fd);
}
BENCHMARK(BM_LoopSecond)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// Physics only, in this process, for `sim_s` simulated seconds: wall seconds.
double physics_only_wall_s(double sim_s) {
  plant::Plant p(plant::load_world_file(kWorld));
  const auto cmd = hover();
  const int64_t steps = static_cast<int64_t>(sim_s * 1e6) / p.dt_us();
  const int64_t t0 = test::mono_us();
  for (int64_t k = 0; k < steps; ++k) {
    if (p.time_us() % 2000 == 0) (void)p.set_esc_commands(cmd, p.time_us() + 1000);
    (void)p.step();
  }
  return static_cast<double>(test::mono_us() - t0) * 1e-6;
}

void pin_this_thread(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (cpu < 0) {
    for (int i = 0; i < CPU_SETSIZE; ++i) CPU_SET(i, &set);
  } else {
    CPU_SET(cpu, &set);
  }
  sched_setaffinity(0, sizeof set, &set);
}

void BM_Lockstep(benchmark::State& state) {
  const int32_t spin = static_cast<int32_t>(state.range(0));      // hil-plant --spin-us
  const int32_t ctl_spin = static_cast<int32_t>(state.range(1));  // the controller's endpoint
  const bool pinned = state.range(2) != 0;
  constexpr double kSimS = 5.0;
  double rtf_sum = 0, phys_sum = 0, ratio_sum = 0, physics_s = 0, nodes_s = 0, tel_s = 0, wait_s = 0;
  int n = 0;
  for (auto _ : state) {
    const double phys_wall = physics_only_wall_s(kSimS);
    test::TestDir dir;
    bus::SimbusOwner v_owner("vehicle"), i_owner("instrument");
    const std::string report = dir.file("report.json");
    if (pinned) pin_this_thread(0);  // the plant process inherits CPU 0
    test::PlantProcess plant({"--bus", v_owner.uri(), "--instrument-bus", i_owner.uri(), "--world", kWorld,
                              "--duration", "5", "--telemetry", "/dev/null", "--report", report, "--ready-fd",
                              "3", "--spin-us", std::to_string(spin)},
                             dir.file("stderr.txt"));
    if (pinned) pin_this_thread(-1);
    if (!plant.wait_ready()) {
      state.SkipWithError("hil-plant did not start");
      return;
    }
    test::ControllerScript s;
    const auto cmd = hover();
    s.answer = [cmd](const dronecan::ImuSample&) { return std::optional<std::array<int32_t, 4>>(cmd); };
    s.spin_us = ctl_spin;
    s.cpu = pinned ? 1 : -1;
    test::ScriptedController ctl(v_owner.uri(), s);
    const auto code = plant.wait_exit(120'000);
    ctl.stop();
    if (code != std::optional<int>(0)) {
      state.SkipWithError(("hil-plant failed: " + plant.stderr_text()).c_str());
      return;
    }
    hil::json::Json r = hil::json::parse(test::read_text(report), "report");
    const double wall = r["timing"]["wall_s"].get<double>() - r["timing"]["start_wait_s"].get<double>();
    state.SetIterationTime(wall / kSimS);  // per simulated second
    rtf_sum += kSimS / wall;
    phys_sum += kSimS / phys_wall;
    ratio_sum += phys_wall / wall;
    physics_s += r["timing"]["physics_s"].get<double>() / kSimS;
    nodes_s += r["timing"]["nodes_s"].get<double>() / kSimS;
    tel_s += r["timing"]["telemetry_s"].get<double>() / kSimS;
    wait_s += r["timing"]["wait_s"].get<double>() / kSimS;
    ++n;
  }
  if (n == 0) return;
  state.counters["rtf"] = rtf_sum / n;
  state.counters["physics_only_rtf"] = phys_sum / n;
  state.counters["ratio"] = ratio_sum / n;
  state.counters["physics_ms"] = 1e3 * physics_s / n;  // per simulated second, inside hil-plant
  state.counters["nodes_ms"] = 1e3 * nodes_s / n;
  state.counters["telemetry_ms"] = 1e3 * tel_s / n;
  state.counters["wait_ms"] = 1e3 * wait_s / n;
}
BENCHMARK(BM_Lockstep)
    ->ArgNames({"plant_spin", "ctl_spin", "pinned"})
    ->Args({0, 0, 0})
    ->Args({10, 0, 0})
    ->Args({20, 0, 0})
    ->Args({50, 0, 0})
    ->Args({100, 0, 0})
    ->Args({0, 200, 0})
    ->Args({50, 200, 0})
    ->Args({0, 0, 1})
    ->Args({50, 0, 1})
    ->Args({50, 200, 1})
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

// Real time: hil-plant --realtime for range(0) seconds against the scripted controller (spin 0 on
// both sides, as the defaults are). Time = wall per simulated second (≈ 1 s); counters from the
// report: command latency (IMU sample sent → RawCommand received) and deadline misses.
void BM_RealTime(benchmark::State& state) {
  const int64_t seconds = state.range(0);
  for (auto _ : state) {
    test::TestDir dir;
    bus::SimbusOwner v_owner("vehicle"), i_owner("instrument");
    const std::string report = dir.file("report.json");
    test::PlantProcess plant({"--bus", v_owner.uri(), "--instrument-bus", i_owner.uri(), "--world", kWorld,
                              "--duration", std::to_string(seconds), "--realtime", "--telemetry", "/dev/null",
                              "--report", report, "--ready-fd", "3"},
                             dir.file("stderr.txt"));
    if (!plant.wait_ready()) {
      state.SkipWithError("hil-plant did not start");
      return;
    }
    test::ControllerScript s;
    const auto cmd = hover();
    s.answer = [cmd](const dronecan::ImuSample&) { return std::optional<std::array<int32_t, 4>>(cmd); };
    test::ScriptedController ctl(v_owner.uri(), s);
    const auto code = plant.wait_exit(seconds * 1000 + 60'000);
    ctl.stop();
    if (code != std::optional<int>(0)) {
      state.SkipWithError(("hil-plant failed: " + plant.stderr_text()).c_str());
      return;
    }
    hil::json::Json r = hil::json::parse(test::read_text(report), "report");
    hil::json::Json rt = r["realtime"];
    state.SetIterationTime((r["timing"]["wall_s"].get<double>() - r["timing"]["start_wait_s"].get<double>()) /
                           static_cast<double>(seconds));
    state.counters["lat_median_us"] = rt["command_latency_us"]["median"].get<double>();
    state.counters["lat_p99_us"] = rt["command_latency_us"]["p99"].get<double>();
    state.counters["lat_max_us"] = rt["command_latency_us"]["max"].get<double>();
    state.counters["commands"] = rt["command_latency_us"]["count"].get<double>();
    state.counters["deadline_misses"] = rt["deadline_misses"].get<double>();
    state.counters["wakeup_late_p99_us"] = rt["wakeup_late_us"]["p99"].get<double>();
    state.counters["unanswered"] = r["samples_unanswered"].get<double>();
  }
}
BENCHMARK(BM_RealTime)->Arg(10)->Arg(60)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
