// A scenario file: what one `hil run` does and how it is judged.
//
// One YAML file holds two kinds of keys at its top level:
// - the harness's own keys: name, description, mode, buses, controller, expect, faults, harness;
// - every key of a plant world file (seed, duration_s, physics, vehicle, initial, walls, pushes,
//   hand_ft_sensor, imu, mocap, esc, ground_station, ...; docs/plant.md, "World file keys"). The
//   harness hands the whole text to the plant's own world loader, which skips the harness's keys, so
//   an error in any of them names the scenario file, line and column; the run's hil-plant reads the
//   same text (a copy in the run folder) with the same skipped keys. YAML is read as YAML: flow
//   style, anchors used across keys, a byte-order mark are fine; a second document is refused.
// The `controller` section overrides controller parameters (keys of `hil-controller --print-params`,
// nested as in controller/params/pelican.yaml); it is checked against the parameter table here.
//
// Every error is an InputError "file:line:col: key.path: message"; `hil check` and `hil run` exit 2
// on it and start nothing. Loading a scenario also runs what hil-plant and hil-controller check at
// set-up (the same library code, on the arguments the run gives them): the world's physics model,
// node IDs, the controller's parameter rules. A scenario that loads is one both processes accept.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hil/control/params.hpp"
#include "hil/plant/world.hpp"
#include "hil/plant_app/fault_spec.hpp"
#include "hil/preset/nodes.hpp"
#include "series.hpp"
#include "yaml_reader.hpp"

namespace hil::harness {

enum class RunMode { kLockstep, kRealtime };

/// A logical bus of the scenario. "simbus" (the default) is a private simbus of the run; anything
/// else is a bus URI (socketcan:vcan0, vcan0, can0, simbus:NAME). The instrument bus may be "vehicle":
/// the instrument nodes then share the vehicle bus.
struct BusSpec {
  std::string vehicle = "simbus";
  std::string instrument = "simbus";
  /// The simbus medium model (private simbus buses only; 0 = off): bit rate [bit/s] and FD data
  /// bit rate. With it on, frames are stamped with the end of their transmission and the plant
  /// applies a command from its stamp (a flood then delays control).
  uint32_t bitrate = 0;
  uint32_t data_bitrate = 0;
};

/// One judged expectation: a metric (a built-in one, or a statistic of a signal over a window), or a
/// counter of the run's reports, against bounds. At least one bound; `near` comes with a tolerance,
/// absolute or relative; `equals` is an exact bound, a number or another counter.
struct Expectation {
  std::string name;    ///< label in reports (defaults to a description of the metric)
  std::string metric;  ///< built-in metric name or signal name ("" for a counter)
  /// A counter: "plant.<path>", "controller.<path>" (their JSON reports) or "bus.<path>" (the bus
  /// summary of result.json); keys may contain dots (type names), the longest match wins.
  std::string counter;
  std::optional<double> equals;
  std::string equals_counter;  ///< `equals` naming another counter
  std::string reason;          ///< failsafe metrics: a failsafe reason (imu_silence, ...)
  std::string action;          ///< failsafe metrics: a failsafe action (hold, land, disarm)
  std::size_t fault = 0;       ///< fault-relative metrics: the index of the fault in `faults:`
  Stat stat = Stat::kMean;
  bool stat_given = false;
  int64_t t0_us = 0;
  int64_t t1_us = 0;
  std::optional<double> min;
  std::optional<double> max;
  std::optional<double> near;
  double tol = 0.0;
  bool relative = false;
  std::string where;  ///< file:line:col of the entry, for messages
};

/// A fault the harness itself injects: a signal to one of the processes once simulated time reaches
/// at_us (as seen on the bus). SIGKILL/SIGSEGV = a crash, SIGSTOP = a hang. One of the scenario's
/// `faults:` entries (Scenario::faults has them all; the others act inside hil-plant).
struct ProcessFault {
  int64_t at_us = 0;
  std::string process;  ///< "controller" or "plant"
  int signal = 9;
  std::string signal_name;  ///< "KILL", "STOP", ...
  std::string where;
  std::size_t index = 0;  ///< its position in Scenario::faults.entries
};

struct HarnessOptions {
  double stall_timeout_s = 5.0;     ///< wall clock: a lockstep reply that never comes
  double wall_timeout_s = 0.0;      ///< wall clock bound on the whole run (0: 60 s + 10 × duration)
  int64_t telemetry_period_us = 0;  ///< plant truth decimation (0: the plant's default)
  /// How the run is expected to end ("completed" by default; a fault scenario may expect e.g.
  /// "controller died"): the run check passes when the end matches. When it is "controller died",
  /// the plant runs on to the end without a controller once the controller has died.
  std::string expect_end = "completed";
  /// The controller: started by hil run (false, "spawn"), or one that is already running on the
  /// vehicle bus (true: "external" or "external=NODE_ID"; README docs/board-in-the-loop.md). Key
  /// harness.controller, or hil run --controller.
  bool external_controller = false;
  uint8_t controller_node = preset::kControllerNode;  ///< the external controller's node ID

  /// The node ID the run's controller publishes from: the external controller's, or the spawned
  /// hil-controller's (the preset's).
  [[nodiscard]] uint8_t controller_node_id() const noexcept {
    return external_controller ? controller_node : preset::kControllerNode;
  }
};

/// Parses "spawn", "external" or "external=NODE_ID" (1..127) into `h`; false if it is none of them.
[[nodiscard]] bool parse_controller_choice(std::string_view text, HarnessOptions& h);

struct Scenario {
  std::string file;     ///< as given
  std::string dir;      ///< directory of the file (relative paths inside resolve against it)
  std::string dir_abs;  ///< the same, absolute (what hil-plant is given: --world-dir)
  std::string name;
  std::string description;
  RunMode mode = RunMode::kLockstep;
  BusSpec buses;
  HarnessOptions harness;

  /// The world part: the scenario text (hil-plant reads it, skipping the harness's keys), and its
  /// parsed, validated form.
  std::string world_text;
  plant::World world;

  /// Effective controller parameters (defaults + scenario overrides), and the overrides as written.
  control::ParamValues params;
  std::vector<std::pair<std::string, double>> param_overrides;

  std::vector<Expectation> expect;
  /// Every fault of the scenario (plant_app/fault_spec.hpp), in file order; process_faults are the
  /// harness's own (a signal at a time), the rest go to hil-plant in faults_text.
  plant_app::FaultPlan faults;
  std::vector<ProcessFault> process_faults;
  /// The scenario text when it has plant-side faults (else empty): the faults file hil-plant reads
  /// (its `faults` key), so its messages name the scenario's lines too.
  std::string faults_text;

  [[nodiscard]] int64_t duration_us() const { return world.duration_us; }
};

/// What a caller may override on top of the file (sweeps, the CLI).
struct ScenarioOverrides {
  std::optional<uint64_t> seed;
  std::optional<RunMode> mode;
  std::optional<std::string> vehicle_bus;
  std::optional<std::string> instrument_bus;
  /// harness.controller as hil run --controller gives it ("spawn", "external", "external=N").
  std::optional<std::string> controller;
  /// Folder that relative paths in the file resolve against (default: the file's own folder); a
  /// sweep's run scenarios live in the run folder but name files beside the base scenario.
  std::optional<std::string> base_dir;
};

/// Loads and validates a scenario file completely. Throws InputError.
Scenario load_scenario(const std::string& path, const ScenarioOverrides& overrides = {});
/// The same from text (tests, sweeps); `file` names it in messages, `dir` resolves relative paths.
Scenario parse_scenario(const std::string& text, const std::string& file, const std::string& dir,
                        const ScenarioOverrides& overrides = {});

/// The scenario's own top-level keys (the rest are the plant's world keys).
std::span<const std::string_view> scenario_harness_keys();

/// The arguments of hil-plant that follow from the scenario (world keys to skip, world folder,
/// seed, stall timeout, mode, telemetry period, the medium model; --disable-node of the ground
/// station with an external one): execute_run passes them, check_plant_setup checks them.
std::vector<std::string> plant_setup_args(const Scenario& sc, bool external_gcs);
/// Runs hil-plant's set-up checks (plant_app::make_run_config and check_setup) on the scenario's
/// world and faults with plant_setup_args plus `extra_args` (hil run --plant-arg). Throws
/// InputError. parse_scenario calls it with no extra arguments.
void check_plant_setup(const Scenario& sc, const std::vector<std::string>& extra_args);

/// Every signal a run of the scenario records: the plant's truth columns (telemetry.csv) and the
/// bus signals (bus_signal_names, evaluate.hpp). An expectation may name one of them or a metric.
[[nodiscard]] std::vector<std::string> run_signal_names(const Scenario& sc);

/// The controller parameter file text for a scenario: every parameter, nested as the loader expects.
[[nodiscard]] std::string params_yaml(const control::ParamValues& values);

}  // namespace hil::harness
