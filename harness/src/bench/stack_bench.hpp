// hil bench: the whole stack's speed, measured the way a user runs it (docs/performance.md).
//
// One lockstep run = one `hil run SCENARIO` child process (the harness, hil-plant and
// hil-controller as in CI), timed from spawn to exit; its run folder then gives the split of the
// wall time (result.json: the harness's phases, every process's CPU time and peak RSS, the
// recorder threads' CPU time; plant.json: physics, node and telemetry work and the waits for the
// controller; controller.json: the controller's sampled busy time). The physics-only figure is
// measured in this process by replaying recorded ESC commands into a fresh Plant
// (bench/replay.hpp) twice around each run: just before it (the first run of the scenario's
// trajectory, which every run repeats) and right after it (the run's own, checked against its
// truth.csv), both on the CPU hil-plant ran on. A run's physics-only time is the mean of the two, so
// a change of the machine's speed during the run weighs on both sides of its ratio alike.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/replay.hpp"
#include "bench/round_trip.hpp"

namespace hil::harness::bench {

/// One way of running the stack (A/B comparisons alternate variants run by run).
struct Variant {
  std::string name = "default";
  std::string hil_exe;         ///< the `hil` that runs the scenario ("" = this one)
  std::string plant_exe;       ///< "" = the one next to that hil
  std::string controller_exe;  ///< likewise
  std::vector<std::string> plant_args, controller_args;
  std::vector<std::string> run_args;  ///< more arguments for `hil run` itself
};

/// Wall and CPU figures of one lockstep run. Durations in seconds (wall unless named _cpu).
struct RunFigures {
  std::string scenario, variant, dir;
  int index = 0;
  bool ok = false;      ///< ran to the end (whatever the verdict)
  bool pass = false;    ///< the verdict
  std::string problem;  ///< why !ok
  double sim_s = 0;
  double total = 0;             ///< `hil run` from spawn to exit
  double execute = 0;           ///< inside it: buses, processes, recording, merge (result.json wall_time_s)
  double plant_ready = 0;       ///< setup: buses, recorder, hil-plant started and ready
  double controller_start = 0;  ///< hil-plant waiting for hil-controller's first NodeStatus
  double loop = 0;              ///< hil-plant's lockstep loop: first sample to the end
  double truth = 0;             ///< hil-plant after its loop: truth.csv's text from the stored rows
  double steal = 0;             ///< share of the machine's CPU time the host took during the run
  double stop = 0;              ///< stopping hil-controller and the recorder
  double merge = 0;             ///< merging the per-bus logs into bus.log
  double judge = 0;             ///< decoding, judging, result.json, junit.xml, plots (total - execute)
  // Inside the loop (hil-plant's own clocks).
  double physics = 0, nodes = 0, telemetry = 0, wait = 0;
  uint64_t lockstep_waits = 0;
  // Concurrent with the loop (CPU time).
  double controller_busy = 0;      ///< sampled busy time of hil-controller (decode, control, encode, send)
  double controller_cycle_us = 0;  ///< mean cost of one control cycle's last frame
  double controller_cpu = 0, plant_cpu = 0, recorder_cpu = 0, hil_cpu = 0;
  long plant_rss_kB = 0, controller_rss_kB = 0, hil_rss_kB = 0;
  uint64_t cycles = 0;
  // How the handoffs were paid (transport counters of the two vehicle-bus endpoints).
  uint64_t plant_waits = 0, plant_spin_hits = 0, plant_sleeps = 0, plant_wakeups = 0;
  uint64_t ctl_waits = 0, ctl_spin_hits = 0, ctl_sleeps = 0, ctl_wakeups = 0;
  ReplayResult replay;         ///< physics only, right after the run (its own commands, checked)
  ReplayResult replay_before;  ///< physics only, just before the run (steps == 0: none, first run)
  int plant_cpu_index = -1;    ///< the CPU hil-plant was pinned to (result.json placement), -1: none
  int replay_cpu = -1;         ///< the CPU the replays ran on (the plant's), -1: not pinned
  bool same_bus_log = true;    ///< bus.log byte-identical to the first run of this scenario
  /// Physics-only wall (or CPU) time of the run's trajectory: the mean of the replays before and
  /// after the run, or the one after when there was none before.
  [[nodiscard]] double physics_only_s(bool cpu = false) const {
    const double after = cpu ? replay.cpu_s : replay.wall_s;
    if (replay_before.steps != replay.steps || replay_before.steps == 0) return after;
    return 0.5 * (after + (cpu ? replay_before.cpu_s : replay_before.wall_s));
  }
  [[nodiscard]] double physics_only_rtf(bool cpu = false) const {
    const double t = physics_only_s(cpu);
    return t > 0 ? replay.sim_s / t : 0;
  }
  [[nodiscard]] double loop_rtf() const { return loop > 0 ? sim_s / loop : 0; }
  [[nodiscard]] double total_rtf() const { return total > 0 ? sim_s / total : 0; }
};

/// The machine's CPU time so far from /proc/stat (all CPUs, in ticks): {steal, total}. On a VM,
/// steal is the time the host ran something else while this guest wanted the CPU.
std::pair<double, double> steal_and_total();

struct StackBenchOptions {
  std::vector<std::string> scenarios;
  std::vector<Variant> variants;
  int runs = 5;
  std::string out_dir = "bench";
  std::string bus;         ///< "" = private simbus; else VEHICLE[,INSTRUMENT] as `hil run --bus`
  double realtime_s = 60;  ///< 0 = no real-time run
  uint64_t round_trips = 20000;
  bool progress = true;
};

struct RealtimeFigures {
  bool ok = false;
  std::string problem, dir;
  double sim_s = 0;
  uint64_t commands = 0;
  double lat_median_us = 0, lat_p99_us = 0, lat_max_us = 0, lat_mean_us = 0;
  uint64_t deadline_misses = 0, steps = 0, unanswered = 0;
  RoundTripStats round_trip_before, round_trip_after;
};

struct StackBenchResult {
  std::vector<RunFigures> runs;
  std::optional<RealtimeFigures> realtime;
};

/// Runs everything; never throws for a failed run (it is reported in its figures).
StackBenchResult run_stack_bench(const StackBenchOptions& o);

}  // namespace hil::harness::bench
