// hil gcs: the operator's ground station, its own DroneCAN node (default ID 40) on a real or
// virtual vehicle bus.
//
//   hil gcs --bus URI [options] COMMAND [ARGS] [then COMMAND [ARGS]]...
//   hil gcs --bus URI [options] --script FILE
//
// Commands (each one is a new hil.interaction.Command content: sequence + 1):
//   arm                      action ARM (a level: later commands keep it), mode HOLD where the vehicle is
//   disarm                   action DISARM, mode IDLE (the controller always obeys it)
//   hover X Y Z [--yaw R]    mode HOLD at p_ref = (X, Y, Z) m NED, yaw R rad
//   hold                     mode HOLD where the vehicle is now (the controller's State p_v)
//   force FX FY FZ           mode INTERACTION, f_v = (FX, FY, FZ) N NED
//   ramp FX FY FZ --over S   mode INTERACTION, f_v linear from its current value to the target over S
//                            seconds (a new command at every repeat tick)
//   limit N                  contact-force limit N newtons (0 = none)
//   land                     mode LAND
//   watch                    no command: only the live view
//   wait S                   keep the current command S seconds before the next one of the list
// "Where the vehicle is": in idle, hold and land the controller's virtual mass follows the vehicle's
// estimate, so the State's p_v is the vehicle's position; the station waits up to 1 s for a State.
//
// The node: NodeStatus at 1 Hz (health OK, mode OPERATIONAL); answers GetNodeInfo
// ("org.hil.gcs"); the current command is re-sent unchanged (same sequence) at --repeat-hz (10) as the
// heartbeat the controller expects, until Ctrl-C (SIGINT/SIGTERM: exit 0) or --duration. A command
// list runs once, in order; the station then keeps the last content alive.
// Sequence numbers (hil.interaction.Command): +1 (mod 256) per new content, repeats keep it. The
// controller ignores a command with the sequence of the last one it accepted; a station started
// anew cannot know that number, so its first content goes out under two consecutive numbers (one of
// them is new to the controller; applying the same content twice changes nothing).
// Controller restart: if the controller's NodeStatus uptime goes back, the station prints a warning
// and switches to DISARM (a new command), so a restarted controller is never re-armed by the
// heartbeat of an old arm command.
//
// --script FILE plays the `ground_station:` list of a world or scenario file with the plant's
// GroundStationScript (plant/app/ground_station.hpp): the same contents, sequence numbers (first 1),
// send times (the first physics step boundary at or after each entry) and heartbeat as the plant's
// scripted node. Time: --clock wall (default) counts from the station's start on CLOCK_MONOTONIC; --clock
// bus follows the ImuSample timestamps on the bus (the plant's simulated time), for lockstep runs at
// any speed (the station's NodeStatus then also runs on that clock). With --clock bus a command
// reaches the controller after the IMU sample that showed its time was due, i.e. one IMU period (and
// the scheduling of the processes) later than the plant's own scripted node sends it.
//
// watch: a one-screen view of the controller's hil.interaction.State (mode, armed, failsafe reason
// and action, p_v, v_v, estimated force) and of the station's command, refreshed at 10 Hz on a
// terminal; plain lines otherwise (on every mode/armed/failsafe change, and once a second). Every gcs
// run shows it (`watch` is the run without a command). Without `wait`, a list's commands go out one
// after the other at once: `arm then hover 0 0 -1 then wait 8 then force 1 0 0`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/dronecan/hil_types.hpp"

namespace hil::harness {

struct GcsCommand {
  enum class Kind { kArm, kDisarm, kHover, kHold, kForce, kRamp, kLimit, kLand, kWatch, kWait };
  Kind kind = Kind::kWatch;
  std::array<float, 3> v{};  ///< hover point [m] or force [N]
  std::optional<float> yaw;  ///< hover --yaw [rad]
  double over_s = 0;         ///< ramp --over; wait S
  float limit_N = 0;         ///< limit
};

/// Parses "arm then hover 0 0 -1 --yaw 0.5 then force 1 0 0 ...". Throws std::invalid_argument with a
/// message naming the word.
std::vector<GcsCommand> parse_gcs_commands(std::span<const std::string> words);

/// The station's current command content and the rules above for changing it (pure).
class GcsContent {
 public:
  /// `first_sequence`: the sequence number of the first new content.
  explicit GcsContent(uint8_t first_sequence) : next_seq_(first_sequence) {}
  /// Applies a command (not ramp or watch); `vehicle_p` is the vehicle's position if known. Returns
  /// the new content (sequence + 1).
  const dronecan::InteractionCommand& apply(const GcsCommand& c,
                                            const std::optional<std::array<float, 3>>& vehicle_p);
  /// A new content with f_v replaced (ramp steps), mode INTERACTION.
  const dronecan::InteractionCommand& set_force(const std::array<float, 3>& f_v);
  /// The same content under the next sequence number.
  const dronecan::InteractionCommand& renew() { return bump(); }
  [[nodiscard]] const dronecan::InteractionCommand& current() const { return cmd_; }
  [[nodiscard]] bool any() const { return any_; }

 private:
  const dronecan::InteractionCommand& bump();
  dronecan::InteractionCommand cmd_{};
  uint8_t next_seq_;
  bool any_ = false;
};

struct GcsOptions {
  std::string bus;
  uint8_t node_id = 40;
  uint8_t controller = 10;
  double repeat_hz = 10.0;
  bool bus_clock = false;
  double duration_s = 0;  ///< 0: until Ctrl-C (or the script's world duration)
  bool fd = false;
  int ready_fd = -1;
  std::vector<GcsCommand> commands;
  std::string script;      ///< world or scenario file (its ground_station list)
  std::string script_dir;  ///< relative paths of the script resolve here ("": the script's folder)
};

/// Runs the station; returns the exit code (0 Ctrl-C/duration, 1 runtime bus error, 2 setup error).
int run_gcs(const GcsOptions& options);

}  // namespace hil::harness
