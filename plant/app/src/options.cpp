#include "hil/plant_app/options.hpp"

#include <fcntl.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <sstream>

#include "hil/bus/can_link.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/input/numbers.hpp"
#include "hil/plant/world_file.hpp"
#include "hil/plant_app/faults.hpp"
#include "hil/plant_app/nodes.hpp"

namespace hil::plant_app {
namespace {

constexpr const char* kDescription =
    "hil-plant: the emulated quadrotor world (Simbody) with its ESC, IMU, mocap, ground-station and\n"
    "F/T sensor nodes on a DroneCAN bus, in lockstep with the controller (default) or in real time.\n"
    "Exit codes: 0 done, 1 runtime error, 2 bad flags/world/setup, 3 controller stalled,\n"
    "4 non-finite plant state, 128+N stopped by signal N (130 SIGINT, 143 SIGTERM).";

int64_t seconds_to_us(double s, const char* flag) {
  if (!std::isfinite(s) || s < 0.0 || s > 1e9)
    throw ConfigError(std::string(flag) + ": must be a time in [0, 1e9] s");
  return static_cast<int64_t>(std::llround(s * 1e6));
}

// "ID=LEVEL" of --node-health.
std::pair<uint8_t, uint8_t> parse_node_health(const std::string& s) {
  const auto eq = s.find('=');
  const std::string level = eq == std::string::npos ? "" : s.substr(eq + 1);
  int id = 0;
  try {
    std::size_t used = 0;
    id = std::stoi(s.substr(0, eq), &used);
    if (used != eq) id = 0;
  } catch (const std::exception&) {
    id = 0;
  }
  static constexpr const char* kLevels[] = {"ok", "warning", "error", "critical"};
  for (uint8_t h = 0; h < 4; ++h)
    if (level == kLevels[h] && id >= 1 && id <= 127) return {static_cast<uint8_t>(id), h};
  throw ConfigError("--node-health: '" + s +
                    "' is not ID=LEVEL with ID in 1..127 and LEVEL ok, warning, error "
                    "or critical");
}

}  // namespace

std::optional<Options> parse_options(int argc, const char* const* argv) {
  Options o;
  CLI::App app(kDescription, "hil-plant");
  app.option_defaults()->always_capture_default();
  app.add_option("--bus", o.bus, "vehicle bus URI (simbus:NAME, socketcan:IF, IF)");
  app.add_option(
      "--instrument-bus", o.instrument_bus,
      "instrument bus URI for the F/T sensor nodes; the same URI as --bus puts them on the vehicle "
      "bus; without it the F/T nodes are disabled");
  app.add_option("--world", o.world_path, "world file (YAML)")->required();
  app.add_option(
      "--world-dir", o.world_dir,
      "resolve the world's relative paths (push CSV files) against DIR, not the world file's folder");
  app.add_option("--world-skip-key", o.world_skip_keys,
                 "a top-level key of the world file that belongs to another reader (a scenario's harness "
                 "keys): skipped (repeatable)");
  std::string seed_text;
  app.add_option("--seed", seed_text, "noise seed, 0..18446744073709551615 (overrides the world's seed)");
  app.add_flag("--realtime", o.realtime, "pace physics to CLOCK_MONOTONIC, never wait for the controller");
  app.add_option("--duration", o.duration_s,
                 "run length [s] (overrides the world's duration_s; 0 = until stopped)");
  app.add_option("--telemetry", o.telemetry_path, "ground-truth telemetry CSV to write");
  app.add_option("--telemetry-every-us", o.telemetry_every_us,
                 "telemetry row period [us], a multiple of physics.dt_us");
  app.add_option("--report", o.report_path, "JSON report to write at exit (atomically)");
  app.add_option("--ready-fd", o.ready_fd, "write \"ready\\n\" to this descriptor once the buses are open");
  app.add_option("--controller-node", o.controller_node, "node ID of the controller (1..127)");
  app.add_option("--stall-timeout", o.stall_timeout_s, "lockstep: wall-clock bound on a reply [s]");
  app.add_option("--reply-timeout", o.reply_timeout_s,
                 "lockstep: resend an ImuSample unanswered this long [s] (a frame lost on a real bus); 0 = "
                 "never; default 0.25 on SocketCAN or with a 'lose' fault, else 0");
  app.add_option("--start-timeout", o.start_timeout_s,
                 "bound on the wait for the controller's first NodeStatus [s] (default: --stall-timeout)");
  app.add_flag("--fd", o.fd, "send CAN FD frames");
  app.add_option("--latency-us", o.latency_us,
                 "lockstep command latency [us] (default: bus time of the ImuSample and RawCommand frames)");
  app.add_option("--bitrate", o.bitrate, "nominal bit rate of the latency model [bit/s]");
  app.add_option("--data-bitrate", o.data_bitrate,
                 "CAN FD data bit rate of the latency model [bit/s] (0 = nominal)");
  app.add_option("--spin-us", o.spin_us,
                 "simbus: spin this long before sleeping in a receive [us] (default 0)");
  app.add_option("--spin-adaptive", o.spin_adaptive,
                 "simbus: spin only while the peer runs on another CPU, about as long as recent waits "
                 "(BusOptions::spin_policy; true/false)");
  app.add_option("--cpu", o.cpu,
                 "pin the process to this CPU (sched_setaffinity; hil run pins hil-plant and hil-controller "
                 "to two CPUs of their own in lockstep)");
  app.add_option("--gs-repeat-hz", o.gs_repeat_hz, "ground-station command heartbeat rate [Hz] (0 = none)");
  app.add_option("--disable-node", o.disable_nodes,
                 "an emulated node (ESC 20..23, IMU 30, mocap 31, ground station 40, F/T 50..) that does not "
                 "exist in this run (repeatable)");
  app.add_option(
      "--node-health", o.node_health,
      "ID=LEVEL: NodeStatus health of an emulated node: ok, warning, error, critical (repeatable)");
  app.add_option("--faults", o.faults_path,
                 "fault schedule (a YAML file with a 'faults' list; docs/faults.md)");
  app.add_flag(
      "--latency-from-stamps", o.latency_from_stamps,
      "a RawCommand acts from its bus stamp when that is later than t_k + latency (simbus bitrate model)");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil-plant");  // --version, -q/-v
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --version
      (void)app.exit(e);
      return std::nullopt;
    }
    throw ConfigError(cli::parse_error_text(app, e));
  }
  if (!seed_text.empty() || app.count("--seed") > 0) {
    try {
      o.seed = input::parse_seed(seed_text, "--seed");
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  if (o.controller_node < 1 || o.controller_node > 127)
    throw ConfigError("--controller-node: must be in 1..127");
  if (o.spin_us && (*o.spin_us < 0 || *o.spin_us > 1'000'000))
    throw ConfigError("--spin-us: must be in [0, 1000000]");
  if (o.bitrate < 10'000 || o.bitrate > 1'000'000)
    throw ConfigError("--bitrate: must be in [10000, 1000000]");
  if (o.data_bitrate != 0 && (o.data_bitrate < o.bitrate || o.data_bitrate > 16'000'000))
    throw ConfigError("--data-bitrate: must be 0 or in [--bitrate, 16000000]");
  if (o.latency_us && (*o.latency_us < 0 || *o.latency_us > 10'000'000))
    throw ConfigError("--latency-us: must be in [0, 10000000]");
  if (o.telemetry_every_us <= 0) throw ConfigError("--telemetry-every-us: must be > 0");
  if (!std::isfinite(o.gs_repeat_hz) || o.gs_repeat_hz < 0.0)
    throw ConfigError("--gs-repeat-hz: must be >= 0");
  if (o.ready_fd >= 0 && fcntl(o.ready_fd, F_GETFD) < 0)
    throw ConfigError("--ready-fd: descriptor " + std::to_string(o.ready_fd) + " is not open");
  if (o.ready_fd < -1) throw ConfigError("--ready-fd: must be a descriptor >= 0");
  for (const int id : o.disable_nodes)
    if (id < 1 || id > 127)
      throw ConfigError("--disable-node: " + std::to_string(id) + " is not a node ID (1..127)");
  return o;
}

int64_t default_command_latency_us(bool fd, int64_t bitrate, int64_t data_bitrate) {
  const dronecan::Transport t = fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  std::array<uint8_t, 64> buf{};
  const std::size_t imu_bytes = dronecan::encode(dronecan::ImuSample{}, buf, t);
  dronecan::RawCommand cmd;
  cmd.count = 4;
  const std::size_t cmd_bytes = dronecan::encode(cmd, buf, t);
  const dronecan::BusTiming timing{static_cast<uint32_t>(bitrate), static_cast<uint32_t>(data_bitrate)};
  const double us =
      dronecan::transfer_time_us(imu_bytes, t, timing) + dronecan::transfer_time_us(cmd_bytes, t, timing);
  return static_cast<int64_t>(std::ceil(us));
}

RunConfig make_run_config(const Options& o) {
  plant::World world;
  try {
    plant::WorldFileOptions wo;
    wo.base_dir = o.world_dir;
    wo.foreign_keys = o.world_skip_keys;
    world = plant::load_world_file(o.world_path, wo);
  } catch (const plant::WorldFileError& e) {
    throw ConfigError(e.what());
  } catch (const plant::WorldError& e) {
    throw ConfigError(o.world_path + ": " + e.what());
  }
  std::optional<FaultPlan> faults;
  if (o.faults_path) {
    try {
      faults = load_faults_file(
          *o.faults_path, o.duration_s ? seconds_to_us(*o.duration_s, "--duration") : world.duration_us);
    } catch (const FaultSpecError& e) {
      throw ConfigError(std::string("--faults: ") + e.what());
    }
  }
  RunConfig c = make_run_config(o, std::move(world), std::move(faults));
  check_setup(c, o.instrument_bus.has_value());
  return c;
}

RunConfig make_run_config(const Options& o, plant::World world, std::optional<FaultPlan> faults) {
  RunConfig c;
  c.world = std::move(world);
  plant::World& w = c.world;
  if (o.seed) w.seed = *o.seed;
  if (o.duration_s) w.duration_us = seconds_to_us(*o.duration_s, "--duration");
  try {
    plant::validate_world(w);
  } catch (const plant::WorldError& e) {
    throw ConfigError(o.world_path + ": " + e.what());
  }
  const int64_t dt = w.dt_us;
  c.realtime = o.realtime;
  // The run ends at the first step boundary at or after the duration.
  c.duration_us = (w.duration_us + dt - 1) / dt * dt;
  c.fd = o.fd;
  c.spin_us = o.spin_us.value_or(o.realtime ? 0 : kDefaultLockstepSpinUs);
  c.spin_adaptive = o.spin_adaptive.value_or(false);
  c.controller_node = static_cast<uint8_t>(o.controller_node);
  c.latency_from_bus_model = !o.latency_us.has_value();
  c.latency_us = o.latency_us ? *o.latency_us : default_command_latency_us(o.fd, o.bitrate, o.data_bitrate);
  c.latency_steps = (c.latency_us + dt - 1) / dt;
  c.stall_timeout_us = seconds_to_us(o.stall_timeout_s, "--stall-timeout");
  if (c.stall_timeout_us < 1000) throw ConfigError("--stall-timeout: must be at least 0.001 s");
  c.start_timeout_us =
      o.start_timeout_s ? seconds_to_us(*o.start_timeout_s, "--start-timeout") : c.stall_timeout_us;
  if (c.start_timeout_us < 1000) throw ConfigError("--start-timeout: must be at least 0.001 s");
  if (o.telemetry_every_us % dt != 0)
    throw ConfigError("--telemetry-every-us: " + std::to_string(o.telemetry_every_us) +
                      " is not a multiple of physics.dt_us (" + std::to_string(dt) + ")");
  c.telemetry_every_us = o.telemetry_every_us;
  for (const int id : o.disable_nodes) c.disabled_nodes.push_back(static_cast<uint8_t>(id));
  for (const std::string& s : o.node_health) c.node_health.push_back(parse_node_health(s));
  c.latency_from_stamps = o.latency_from_stamps;
  if (faults) {
    try {
      c.faults = std::move(*faults);
      WorldShape shape;
      shape.walls = static_cast<int>(w.walls.size());
      for (const auto& wall : w.walls) shape.wall_has_sensor.push_back(wall.ft_sensor.has_value());
      shape.hand_sensor = w.hand_ft.has_value();
      shape.dt_us = dt;
      check_against_world(c.faults, shape);
    } catch (const FaultSpecError& e) {
      throw ConfigError(std::string("--faults: ") + e.what());
    }
  }
  // Where frames can be lost (a real bus, or a fault that loses them) a lost sample or reply is
  // resent after the reply timeout; simbus loses nothing, so there the wait is the stall bound alone.
  bool loses_frames = !bus::socketcan_interface(o.bus).empty();
  for (const FaultEntry& e : c.faults.entries)
    loses_frames = loses_frames || (e.kind == FaultKind::kFrames && e.frames.action == FrameAction::kLose);
  c.reply_timeout_us = seconds_to_us(o.reply_timeout_s.value_or(loses_frames ? kDefaultReplyTimeoutS : 0.0),
                                     "--reply-timeout");
  if (c.reply_timeout_us < 0) throw ConfigError("--reply-timeout: must be >= 0");
  if (o.gs_repeat_hz > 0.0) {
    try {
      c.gs_repeat_period_us = plant::period_us_for(o.gs_repeat_hz, dt, "--gs-repeat-hz");
    } catch (const plant::WorldError& e) {
      throw ConfigError(std::string(e.what()) + " (the ground station repeats its command at " +
                        std::to_string(o.gs_repeat_hz) + " Hz)");
    }
  }
  return c;
}

void check_setup(const RunConfig& c, bool instrument_bus) {
  // The physics model, built as the loop builds it (Simbody's own checks included).
  try {
    const plant::Plant probe(c.world);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("world: the physics model cannot be built: ") + e.what());
  }
  NodeIds ids;
  ids.controller = c.controller_node;
  const std::vector<PlantNodeId> nodes = plant_node_ids(c.world, ids, instrument_bus);
  if (const uint8_t dup = duplicate_node_id(nodes, ids); dup != 0)
    throw ConfigError("node ID " + std::to_string(dup) + " is used twice (--controller-node " +
                      std::to_string(c.controller_node) + " and the emulated nodes)");
  auto played = [&](uint8_t id) {
    for (const PlantNodeId& n : nodes)
      if (n.id == id) return true;
    return false;
  };
  for (const uint8_t id : c.disabled_nodes)
    if (!played(id)) throw ConfigError("--disable-node: node " + std::to_string(id) + " is not played here");
  for (const auto& [id, health] : c.node_health)
    if (!played(id)) throw ConfigError("--node-health: node " + std::to_string(id) + " is not played here");
  if (c.faults.has_plant_faults())
    if (const std::string why = fault_node_clash(c.faults, c.world, ids); !why.empty())
      throw ConfigError("--faults: " + why);
}

}  // namespace hil::plant_app
