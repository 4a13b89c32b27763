// The scripted ground station: the world file's `ground_station` entries as hil.interaction.Command
// messages in simulated time.
//
// Content. The station keeps one current command. Each world entry changes only the fields it
// names and is a new command: its sequence number is the previous one + 1 (mod 256); the first
// command has sequence 1. Before the first entry the content is: action none, mode idle, f_v = 0,
// p_ref = the world's initial position, yaw_ref = the initial yaw (z-y-x), no force limit.
// `arm: true` / `arm: false` set action arm / disarm, which stays until another entry changes it
// (the action is a level, repeated by the heartbeat, not an edge).
//
// Timing. An entry of time t is sent at the first physics step boundary at or after t (entries of
// one boundary in file order). Between new commands the current one is re-sent unchanged (same
// sequence) at every multiple of the repeat period, starting after the first command; nothing is
// sent before the first entry.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hil/dronecan/hil_types.hpp"
#include "hil/plant/world.hpp"

namespace hil::plant_app {

class GroundStationScript {
 public:
  /// repeat_period_us: heartbeat period (0 = no repeats), a multiple of world.dt_us.
  GroundStationScript(const plant::World& world, int64_t repeat_period_us);

  /// The commands to send at step boundary t (call once per boundary, t increasing). Never allocates.
  std::span<const dronecan::InteractionCommand> due(int64_t t_us) noexcept;

  /// All new commands with their send times, for tests and reports.
  struct Entry {
    int64_t send_us;
    dronecan::InteractionCommand command;
  };
  const std::vector<Entry>& script() const noexcept { return entries_; }
  uint64_t new_commands_sent() const noexcept { return new_sent_; }
  uint64_t repeats_sent() const noexcept { return repeats_sent_; }

 private:
  std::vector<Entry> entries_;
  std::vector<dronecan::InteractionCommand> flat_;  // the commands of entries_, contiguous
  std::size_t next_ = 0;
  int64_t repeat_period_us_;
  bool have_current_ = false;
  dronecan::InteractionCommand current_{};
  uint64_t new_sent_ = 0;
  uint64_t repeats_sent_ = 0;
};

}  // namespace hil::plant_app
