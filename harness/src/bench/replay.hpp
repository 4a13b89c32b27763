// Physics-only replay of a recorded lockstep run: the plant model stepping the same trajectory with
// no bus, no controller and no harness, timed. This is the "physics-only" figure of hil bench and the
// denominator of the stack's ratio (docs/performance.md).
//
// The trajectory of a lockstep run depends on the world, the seed and the ESC commands only (noise
// never feeds the physics). The commands are in the run's bus.log: each hil.sensors.ImuSample the
// plant sent is answered by the first uavcan.equipment.esc.RawCommand from the controller after it,
// stamped with the bus time of the sample (t_k). hil-plant applies that command at the first step
// boundary after the sample (at t_k itself when the command latency is 0 steps), effective from
// t_k + latency. The replay makes the same calls at the same plant times, so it reproduces the run's
// trajectory exactly; replay_physics() checks this against the run's truth.csv (last row: position
// and attitude compared as exact doubles, which the CSV's shortest round-trip text preserves).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hil/plant/world.hpp"

namespace hil::harness::bench {

struct RecordedCommand {
  int64_t sample_t_us = 0;       ///< time of the ImuSample it answers (t_k)
  std::array<int32_t, 4> cmd{};  ///< ESC commands 0..3
  int count = 0;                 ///< ESCs in the message (at most 4 are applied)
};

struct ReplayInput {
  plant::World world;  ///< the run's world.yaml with the run's seed
  int64_t latency_us = 0;
  int64_t latency_steps = 1;
  std::vector<RecordedCommand> commands;  ///< in bus order
  std::string truth_csv;                  ///< the run's truth.csv ("" = no check)
};

/// Reads a run folder written by execute_run: world.yaml, plant.json (seed, latency, fd) and
/// bus.log (the vehicle bus's interface `vehicle_label`). Throws std::runtime_error naming the file.
ReplayInput load_replay(const std::string& run_dir, const std::string& vehicle_label);

struct ReplayResult {
  int64_t steps = 0;
  double sim_s = 0.0;
  double wall_s = 0.0;   ///< steady clock around the stepping loop
  double cpu_s = 0.0;    ///< this thread's CPU time over the same loop
  bool checked = false;  ///< truth.csv was there and had a row at the end time
  bool matches = false;  ///< the final state equals the run's (exact doubles)
  std::string mismatch;  ///< what differed, when !matches
  [[nodiscard]] double rtf() const { return wall_s > 0 ? sim_s / wall_s : 0.0; }
};

/// Steps a fresh Plant over the run's duration with the recorded commands. Only Plant::step and
/// the command calls are inside the timed loop.
ReplayResult replay_physics(const ReplayInput& in);

}  // namespace hil::harness::bench
