// hil-plant's command line and the run configuration derived from it and the world file.
//
//   hil-plant --bus URI [--instrument-bus URI] --world FILE [--seed N] [--realtime] [--duration S]
//             [--telemetry FILE.csv] [--telemetry-every-us N] [--report FILE.json] [--ready-fd FD]
//             [--controller-node ID] [--stall-timeout S] [--start-timeout S] [--fd]
//             [--latency-us N] [--bitrate BPS] [--data-bitrate BPS] [--spin-us N] [--gs-repeat-hz HZ]
//             [--disable-node ID]... [--node-health ID=LEVEL]...
//             [--faults FILE] [--latency-from-stamps]
//
// Every flag is documented in docs/plant.md ("hil-plant"). Everything is validated here, before any
// file is created or any bus is opened: a bad flag or world file is an exit-2 error that names the
// flag, or the world file's line and key.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hil/plant/world.hpp"
#include "hil/plant_app/fault_spec.hpp"

namespace hil::plant_app {

/// Exit codes of hil-plant.
inline constexpr int kExitOk = 0;            ///< the world's (or --duration's) run length was reached
inline constexpr int kExitRuntimeError = 1;  ///< bus failure during the run, telemetry write failure
inline constexpr int kExitUsage = 2;         ///< bad flags, bad world file, bus or file cannot be opened
inline constexpr int kExitStalled = 3;       ///< lockstep: the controller did not answer in time
inline constexpr int kExitNonFinite = 4;     ///< the plant's state became non-finite (physics diverged)
inline constexpr int kExitSignalBase = 128;  ///< + signal number: stopped by SIGINT (130) / SIGTERM (143)

/// The flags as given.
struct Options {
  std::string bus = "simbus:default";
  std::optional<std::string> instrument_bus;  ///< none: the F/T sensor nodes are disabled
  std::string world_path;
  std::optional<uint64_t> seed;  ///< overrides the world's `seed`
  bool realtime = false;
  std::optional<double> duration_s;  ///< overrides the world's `duration_s`; 0 = until stopped
  std::optional<std::string> telemetry_path;
  int64_t telemetry_every_us = 4000;  ///< row period; a multiple of physics.dt_us
  std::optional<std::string> report_path;
  int ready_fd = -1;
  int controller_node = 10;
  double stall_timeout_s = 2.0;
  std::optional<double> start_timeout_s;  ///< default: stall_timeout_s
  bool fd = false;                        ///< CAN FD frames on both buses
  std::optional<int64_t> latency_us;      ///< lockstep command latency; default from the bus-load model
  int64_t bitrate = 1'000'000;            ///< nominal bit rate of the latency model [bit/s]
  int64_t data_bitrate = 0;               ///< FD data-phase bit rate [bit/s]; 0 = nominal
  std::optional<int32_t> spin_us;         ///< simbus: spin before sleeping in receive (BusOptions::spin_us)
  std::optional<bool> spin_adaptive;      ///< simbus: SpinPolicy::kAdaptive instead of kFixed
  std::optional<int> cpu;                 ///< pin the process to this CPU (sched_setaffinity)
  double gs_repeat_hz = 10.0;             ///< ground-station heartbeat rate; 0 = no repeats
  /// Emulated nodes that do not exist in this run (bring-up and preflight tests; an external ground
  /// station in place of the scripted one): no NodeStatus, no messages, no GetNodeInfo answers.
  std::vector<int> disable_nodes;
  /// "ID=LEVEL" (ok, warning, error, critical): the NodeStatus health an emulated node reports.
  std::vector<std::string> node_health;
  std::optional<std::string> faults_path;  ///< fault schedule (fault_spec.hpp); none = no faults
  bool latency_from_stamps = false;        ///< a command acts from its frame's bus stamp (simbus model)
};

/// Default --spin-us in lockstep [µs]: 0, by measurement (docs/plant.md, "Cost"). Against the real
/// hil-controller (which sleeps between samples) a 50 µs spin made no run faster (median real-time
/// factor 65× with 0 against 49× with 50, 10 alternating runs) and it burns CPU that parallel runs
/// of a sweep need; against a minimal scripted peer it helped (49× against 31×). Real time: 0.
inline constexpr int32_t kDefaultLockstepSpinUs = 0;

/// A flag or world-file error; what() is the message to print (exit 2).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses argv. Returns the options, or throws ConfigError (bad flags). `--help` prints the usage
/// to stdout and returns std::nullopt (exit 0).
std::optional<Options> parse_options(int argc, const char* const* argv);

/// Everything the loop needs, in integer microseconds, checked against the world.
struct RunConfig {
  plant::World world;  ///< as loaded, with --seed/--duration applied, validated
  bool realtime = false;
  int64_t duration_us = 0;    ///< 0: until stopped
  int64_t latency_us = 0;     ///< as configured (before rounding to the step)
  int64_t latency_steps = 0;  ///< ceil(latency_us / dt_us)
  bool latency_from_bus_model = true;
  int64_t stall_timeout_us = 0;
  int64_t start_timeout_us = 0;
  int64_t telemetry_every_us = 0;
  int64_t gs_repeat_period_us = 0;  ///< 0: no repeats
  uint8_t controller_node = 10;
  bool fd = false;
  int32_t spin_us = 0;                                   ///< of the vehicle endpoint
  bool spin_adaptive = false;                            ///< its SpinPolicy: kAdaptive (true) or kFixed
  std::vector<uint8_t> disabled_nodes;                   ///< --disable-node, validated
  std::vector<std::pair<uint8_t, uint8_t>> node_health;  ///< --node-health (node ID, health code)
  FaultPlan faults;                  ///< plant-side faults (process entries are the harness's; ignored here)
  bool latency_from_stamps = false;  ///< effective time = max(t_k + latency, the RawCommand's stamp)
};

/// Loads the world file (errors carry file:line:column: key) and derives the run configuration;
/// throws ConfigError with a message naming the flag or the world key.
RunConfig make_run_config(const Options& options);

/// Default lockstep command latency [µs]: the worst-case bus time of one ImuSample transfer and one
/// RawCommand transfer (four ESCs) at the given bit rates (dronecan bus-load model).
int64_t default_command_latency_us(bool fd, int64_t bitrate, int64_t data_bitrate);

}  // namespace hil::plant_app
