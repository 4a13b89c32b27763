// bench_controller_node: what one IMU sample costs from frame in to frame out.
//
//   bench_controller_node [benchmark flags]     (./hil bench ControllerNode)
//
// In process (no bus): the node of hil-controller, armed in hold or interaction, fed the default
// schedule (IMU 500 Hz, mocap 100 Hz, ESC Status 4 x 20 Hz, NodeStatus 7 x 1 Hz, ground station 10 Hz):
// - BM_NodeImuToRawCommand: the IMU sample's 3 frames -> reassembly, decoding, one control step,
//   State/NodeStatus when due, RawCommand encoded. Manual time per sample; p50/p99 counters.
// - BM_NodePeriod: everything the node receives in one 2 ms period (the sample plus its share of
//   the other traffic), per period.
// Through the real binary on a private simbus (two processes):
// - BM_BinaryRoundTrip/ctl_spin/plant_spin/placement/gap: this process plays the plant: it sends
//   (timed) the frames of one boundary in one burst, as hil-plant does (the period's other frames,
//   the IMU sample last), and waits for the RawCommand that answers it; then it busy-waits `gap`
//   µs (untimed) as the plant's physics would before the next sample. hil-controller runs with --spin-us
//   ctl_spin, this endpoint spins plant_spin. placement: 0 = left to the scheduler, 1 = pinned to different
//   cores (plant CPU 0, controller CPU 1), 2 = both pinned to CPU 0.
// - BM_BareSimbusRoundTrip/...: the same handoff (3 frames out, 1 frame back after the third) with
//   a forked echo peer instead of the controller: the bus's share, measured in the same run.
#include <benchmark/benchmark.h>
#include <sched.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "controller_stub.hpp"
#include "node_harness.hpp"

namespace hil::controller_test {
namespace {

using Clock = std::chrono::steady_clock;
using Action = dc::InteractionCommand::Action;
using Mode = dc::InteractionMode;

void percentiles(benchmark::State& state, std::vector<double>& ns) {
  if (ns.empty()) return;
  std::sort(ns.begin(), ns.end());
  state.counters["p50_ns"] = ns[ns.size() / 2];
  state.counters["p99_ns"] = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)];
}

// The frames of `periods` consecutive IMU periods from t, with the ground station's command.
struct Batch {
  std::vector<Schedule::Period> periods;
  std::size_t next = 0;
};
Batch make_batch(Encoder& enc, int64_t& t, std::size_t periods, const dc::InteractionCommand& cmd) {
  Batch b;
  b.periods.reserve(periods);
  for (std::size_t i = 0; i < periods; ++i, t += 2000) b.periods.push_back(Schedule::period(enc, t, &cmd));
  return b;
}

dc::InteractionCommand bench_command(Mode mode) {
  auto c = Schedule::command(1, Action::kArm, mode);
  c.f_v_W = {1.0f, 0.5f, 0.0f};
  return c;
}

// A node armed in `mode` after 1.5 s of the default schedule.
struct InProcess {
  NodeHarness h;
  Encoder enc;
  int64_t t = 0;
  dc::InteractionCommand cmd;
  explicit InProcess(Mode mode) : cmd(bench_command(mode)) {
    for (; t < 1'500'000; t += 2000) {
      const auto p = Schedule::period(enc, t, t >= 1'200'000 ? &cmd : nullptr);
      for (const auto& f : p.before) (void)h.node.on_frame(f);
      for (const auto& f : p.imu) (void)h.node.on_frame(f);
    }
  }
};

void BM_NodeImuToRawCommand(benchmark::State& state, Mode mode) {
  InProcess n(mode);
  if (!n.h.node.controller().armed()) {
    state.SkipWithError("did not arm");
    return;
  }
  Batch b = make_batch(n.enc, n.t, 5000, n.cmd);
  std::vector<double> ns;
  ns.reserve(1 << 20);
  std::size_t out = 0;
  for (auto _ : state) {
    if (b.next == b.periods.size()) b = make_batch(n.enc, n.t, 5000, n.cmd);  // untimed (manual time)
    const Schedule::Period& p = b.periods[b.next++];
    for (const auto& f : p.before) (void)n.h.node.on_frame(f);
    const auto t0 = Clock::now();
    for (const auto& f : p.imu) out += n.h.node.on_frame(f).size();
    const auto t1 = Clock::now();
    const double d = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(d);
    if (ns.size() < ns.capacity()) ns.push_back(d * 1e9);
  }
  benchmark::DoNotOptimize(out);
  if (n.h.node.controller().mode() != static_cast<control::Mode>(mode)) state.SkipWithError("left the mode");
  percentiles(state, ns);
}

void BM_NodePeriod(benchmark::State& state, Mode mode) {
  InProcess n(mode);
  Batch b = make_batch(n.enc, n.t, 5000, n.cmd);
  std::size_t out = 0;
  for (auto _ : state) {
    if (b.next == b.periods.size()) {
      state.PauseTiming();
      b = make_batch(n.enc, n.t, 5000, n.cmd);
      state.ResumeTiming();
    }
    const Schedule::Period& p = b.periods[b.next++];
    for (const auto& f : p.before) out += n.h.node.on_frame(f).size();
    for (const auto& f : p.imu) out += n.h.node.on_frame(f).size();
  }
  benchmark::DoNotOptimize(out);
  if (n.h.node.controller().mode() != static_cast<control::Mode>(mode)) state.SkipWithError("left the mode");
}

// ---- two processes on simbus -----------------------------------------------------------------

// Placement of the two processes (see the top of the file).
struct Placement {
  int code = 0;
  [[nodiscard]] std::vector<int> peer_cpus() const {
    return code == 1 ? std::vector<int>{1} : code == 2 ? std::vector<int>{0} : std::vector<int>{};
  }
  [[nodiscard]] std::string label() const { return code == 1 ? " cores 0|1" : code == 2 ? " one core" : ""; }
};

void pin_to(const std::vector<int>& cpus) {
  if (cpus.empty()) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  sched_setaffinity(0, sizeof set, &set);
}
void pin_self(bool pin, int cpu) {
  if (!pin) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof set, &set);
}
void unpin_self() {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &set);
  sched_setaffinity(0, sizeof set, &set);
}

bool is_raw_command_from(const CanFrame& f, uint8_t node) {
  if (!f.extended()) return false;
  const dc::CanId id = dc::parse_can_id(f.id);
  return id.kind == dc::TransferKind::kMessage && id.source_node_id == node &&
         id.data_type_id == dc::RawCommand::kDefaultDtid;
}

// Waits for the RawCommand of node 10 (other frames are skipped); false after 2 s.
bool wait_raw(bus::Transport& bus, CanFrame& f) {
  for (;;) {
    if (bus.receive(f, 2'000'000) != bus::Status::kOk) return false;
    if (is_raw_command_from(f, 10)) return true;
  }
}

// The plant's physics between two samples, as busy CPU time.
void busy_wait_us(int64_t us) {
  if (us <= 0) return;
  const auto end = Clock::now() + std::chrono::microseconds(us);
  while (Clock::now() < end) {
  }
}

struct RoundTripArgs {
  int ctl_spin, plant_spin;
  Placement place;
  int64_t gap_us;
  explicit RoundTripArgs(const benchmark::State& s)
      : ctl_spin(static_cast<int>(s.range(0))),
        plant_spin(static_cast<int>(s.range(1))),
        place{static_cast<int>(s.range(2))},
        gap_us(s.range(3)) {}
  [[nodiscard]] std::string label() const {
    return "spin " + std::to_string(ctl_spin) + "/" + std::to_string(plant_spin) + place.label() + " gap " +
           std::to_string(gap_us);
  }
};

// As the plant does: the frames of one boundary in one burst.
bool send_all(bus::Transport& bus, const std::vector<CanFrame>& fs) {
  std::size_t sent = 0;
  return bus.send_burst(fs, sent) == bus::Status::kOk && sent == fs.size();
}
std::vector<CanFrame> boundary(const Schedule::Period& p) {
  std::vector<CanFrame> v = p.before;
  v.insert(v.end(), p.imu.begin(), p.imu.end());
  return v;
}

void BM_BinaryRoundTrip(benchmark::State& state) {
  const RoundTripArgs a(state);
  const std::string scope = unique_scope("bench");
  ::setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
  bus::SimbusOwner owner("vehicle");
  bus::BusOptions o;
  o.spin_us = a.plant_spin;
  auto bus = bus::open_bus(owner.uri(), o);
  const std::string out = (std::filesystem::temp_directory_path() / (scope + ".out")).string();
  ControllerProcess proc(
      {"--bus", owner.uri(), "--node-id", "10", "--params", HIL_SOURCE_DIR "/controller/params/pelican.yaml",
       "--spin-us", std::to_string(a.ctl_spin)},
      out, a.place.peer_cpus());
  pin_self(a.place.code != 0, 0);
  CanFrame f;
  if (bus->receive(f, 10'000'000) != bus::Status::kOk) {  // the start-up NodeStatus
    state.SkipWithError("controller did not start");
    unpin_self();
    return;
  }
  Encoder enc;
  const dc::InteractionCommand cmd = bench_command(Mode::kHold);
  int64_t t = 0;
  bool ok = true;
  for (; t < 1'500'000 && ok; t += 2000) {  // warm-up: healthy, then armed
    const auto p = Schedule::period(enc, t, t >= 1'200'000 ? &cmd : nullptr);
    ok = send_all(*bus, boundary(p)) && wait_raw(*bus, f);
  }
  dc::RawCommand raw;
  if (!ok || dc::decode(std::span<const uint8_t>(f.data.data(), f.len - 1U), raw) != dc::DecodeStatus::kOk ||
      raw.count != 4 || raw.cmd[0] <= 0) {
    state.SkipWithError("controller did not answer or did not arm");
    unpin_self();
    return;
  }
  Batch b = make_batch(enc, t, 5000, cmd);
  std::vector<double> ns;
  ns.reserve(1 << 20);
  for (auto _ : state) {
    if (b.next == b.periods.size()) b = make_batch(enc, t, 5000, cmd);
    const std::vector<CanFrame> frames = boundary(b.periods[b.next++]);
    const auto t0 = Clock::now();
    if (!send_all(*bus, frames) || !wait_raw(*bus, f)) ok = false;
    const auto t1 = Clock::now();
    if (!ok) break;
    const double d = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(d);
    if (ns.size() < ns.capacity()) ns.push_back(d * 1e9);
    busy_wait_us(a.gap_us);
  }
  unpin_self();
  if (!ok) state.SkipWithError("round trip failed");
  proc.signal(SIGTERM);
  (void)proc.wait_exit(10'000'000);
  ::unlink(out.c_str());
  percentiles(state, ns);
  state.SetLabel(a.label());
}

[[noreturn]] void echo_peer(const std::string& uri, int spin, const std::vector<int>& cpus) {
  pin_to(cpus);
  bus::BusOptions o;
  o.spin_us = spin;
  auto bus = bus::open_bus(uri, o);
  CanFrame f = CanFrame::make_ext(0x100, std::array<uint8_t, 1>{0});
  (void)bus->send(f);  // hello
  int n = 0;
  for (;;) {
    if (bus->receive(f, -1) != bus::Status::kOk) continue;
    if (f.id == 0x7FF) _exit(0);
    if (++n == 3) {
      n = 0;
      f.id = 0x101;
      f.len = 8;
      (void)bus->send(f);
    }
  }
}

void BM_BareSimbusRoundTrip(benchmark::State& state) {
  const RoundTripArgs a(state);
  const std::string scope = unique_scope("bare");
  ::setenv("HIL_SIMBUS_SCOPE", scope.c_str(), 1);
  bus::SimbusOwner owner("vehicle");
  bus::BusOptions o;
  o.spin_us = a.plant_spin;
  auto bus = bus::open_bus(owner.uri(), o);
  const pid_t pid = ::fork();
  if (pid == 0) echo_peer(owner.uri(), a.ctl_spin, a.place.peer_cpus());
  pin_self(a.place.code != 0, 0);
  CanFrame f;
  bool ok = bus->receive(f, 5'000'000) == bus::Status::kOk;
  // Three frames of an IMU sample's size, in one burst as the plant sends them.
  Encoder enc;
  const std::vector<CanFrame> sample = enc.frames(Schedule::hover_imu(0), 30);
  std::vector<double> ns;
  ns.reserve(1 << 20);
  for (auto _ : state) {
    if (!ok) break;
    const auto t0 = Clock::now();
    ok = send_all(*bus, sample);
    while (ok && !(bus->receive(f, 2'000'000) == bus::Status::kOk && f.id == 0x101)) {
    }
    const auto t1 = Clock::now();
    const double d = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(d);
    if (ns.size() < ns.capacity()) ns.push_back(d * 1e9);
    busy_wait_us(a.gap_us);
  }
  unpin_self();
  if (!ok) state.SkipWithError("round trip failed");
  (void)bus->send(CanFrame::make_ext(0x7FF, std::array<uint8_t, 1>{0}));
  ::waitpid(pid, nullptr, 0);
  percentiles(state, ns);
  state.SetLabel(a.label());
}

BENCHMARK_CAPTURE(BM_NodeImuToRawCommand, hold, Mode::kHold)->UseManualTime();
BENCHMARK_CAPTURE(BM_NodeImuToRawCommand, interaction, Mode::kInteraction)->UseManualTime();
BENCHMARK_CAPTURE(BM_NodePeriod, interaction, Mode::kInteraction);
// {controller spin, plant spin, placement, physics gap [µs]}. 0/0 with the gap is the project's
// default (hil-controller and hil-plant both 0); the others show what spinning in the controller buys
// (it must outlast the plant's physics between samples) and costs (on a shared core).
#define HIL_ROUND_TRIP_ARGS   \
  ->Args({0, 0, 0, 0})        \
      ->Args({0, 0, 0, 20})   \
      ->Args({0, 50, 0, 20})  \
      ->Args({50, 50, 0, 20}) \
      ->Args({0, 50, 1, 20})  \
      ->Args({50, 50, 1, 20}) \
      ->Args({0, 50, 2, 20})  \
      ->Args({50, 50, 2, 20}) \
      ->UseManualTime()       \
      ->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_BareSimbusRoundTrip) HIL_ROUND_TRIP_ARGS;
BENCHMARK(BM_BinaryRoundTrip) HIL_ROUND_TRIP_ARGS;

}  // namespace
}  // namespace hil::controller_test

BENCHMARK_MAIN();
