// Running one scenario: buses, the two processes, the recorder, supervision.
//
// execute_run() follows the start-up / lockstep / shutdown contract of docs/architecture.md: it creates the
// buses (private simbus buses in a fresh scope, or the SocketCAN interfaces the scenario names), opens the
// recorder on each, starts hil-plant and waits for its ready signal, starts hil-controller, and
// supervises both until the plant ends the run. Every way a run can end has a named outcome; no
// process outlives the run and no simbus segment is left behind.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "external.hpp"
#include "hil/bus/can_link.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "process.hpp"
#include "recorder.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// Defaults of RunOptions (docs/performance.md has the measurements behind them). The recorder's
/// clock also times a scenario's process faults (a kill goes out once the recorded bus time passes
/// its at_s), so runs with process faults poll 10 times as often.
inline constexpr int64_t kDefaultRecorderPollUs = 5000;
inline constexpr int64_t kProcessFaultRecorderPollUs = 500;
inline constexpr int kLockstepSpinUs = 100;

struct RunOptions {
  std::string out_dir;         ///< the run folder (created)
  std::string plant_exe;       ///< "" = find hil-plant next to hil or in the build tree
  std::string controller_exe;  ///< "" = find hil-controller likewise
  bool progress = false;       ///< a progress line on stderr (a terminal)
  /// How often the recorder looks for new frames on a simbus bus while it finds none [µs]. Lockstep
  /// senders are held for it (the ring never overruns it), so a long period only costs memory of
  /// the ring, never frames; a short one wakes it (and preempts a process) more often. -1 =
  /// automatic: kDefaultRecorderPollUs, or kProcessFaultRecorderPollUs when the scenario has
  /// process faults.
  int64_t recorder_poll_us = -1;
  /// Lockstep on private simbus buses: how long hil-plant and hil-controller busy-wait for each
  /// other's frames before they sleep on the futex (their --spin-us) [µs]. -1 = automatic:
  /// kLockstepSpinUs when this process may use at least 2 CPUs, else 0. Results do not depend on
  /// it (lockstep); only the wall time does. A --spin-us in plant_args/controller_args wins.
  int spin_us = -1;
  /// The ground station as its own process: `hil gcs --script world.yaml` plays the scenario's
  /// ground_station list (bus clock in lockstep, wall clock in real time) and the plant's scripted
  /// ground-station node is disabled (--disable-node). `hil_exe` is the hil to run ("" = this one).
  bool external_gcs = false;
  std::string hil_exe;
  /// Lockstep only: hil-plant and hil-controller run this many nice levels below the harness, so
  /// that the recorder's threads keep up when the cores are contended (parallel runs of a sweep).
  /// The simulation does not depend on it (lockstep); only its wall time may.
  int child_nice = 0;
  /// Lockstep on private simbus with a busy-wait (spin_us > 0): where hil-plant and hil-controller
  /// run. kAuto reserves two free CPUs of this process's set (bus/cpu_affinity.hpp: machine-wide, so
  /// concurrent runs take different ones) and pins one process to each (--cpu); with fewer than two
  /// free CPUs, or without a busy-wait, nothing is pinned. kExplicit pins to pin_plant and
  /// pin_controller (no reservation). A --cpu in plant_args/controller_args wins for that process.
  enum class Pin { kAuto, kOff, kExplicit } pin = Pin::kAuto;
  int pin_plant = -1, pin_controller = -1;
  /// SocketCAN: hil-controller's own interface on the vehicle bus ("" = the vehicle bus's): a second
  /// CAN controller wired to the same bus, as on the vehicle (hil-plant on can0, hil-controller on
  /// can1). The recorder listens on the vehicle bus's interface with its own socket.
  std::string controller_bus;
  /// SocketCAN: the bit rate every CAN controller of the run must run at (hil run --bitrate), or the
  /// run is refused before it starts; 0 = any. Default: the vehicle bus's nominal bit rate, the one
  /// the bus schedule was sized for (dronecan::BusTiming).
  uint32_t bitrate = dronecan::BusTiming{}.bitrate;
  std::vector<std::string> plant_args;       ///< appended to hil-plant's command line (benchmarks)
  std::vector<std::string> controller_args;  ///< appended to hil-controller's command line
};

/// How the run ended, from the harness's point of view.
enum class RunEnd {
  kCompleted,          ///< the plant reached the scenario's duration and exited 0
  kControllerStalled,  ///< lockstep: the controller stopped answering (plant exit 3)
  kControllerDied,     ///< the controller exited or crashed before the end
  kPlantFailed,        ///< the plant exited non-zero (other than a stall) or crashed
  kHung,               ///< no progress of simulated time within the stall bound (a stopped process)
  kWallTimeout,        ///< the whole run exceeded its wall-clock bound
  kInterrupted,        ///< SIGINT/SIGTERM to hil
  kSetupFailed,        ///< buses, files or processes could not be set up
  // An external controller (external.hpp):
  kControllerMissing,       ///< no NodeStatus of its node on the vehicle bus
  kControllerMismatch,      ///< another program, software version or parameter table
  kControllerRefused,       ///< it refused a parameter (or the session start)
  kControllerRestarted,     ///< its NodeStatus uptime went back
  kControllerNotAnswering,  ///< a request unanswered, or (real time) no NodeStatus for 3 s
};
const char* to_string(RunEnd e);
RunEnd external_end(ExternalEnd e);

struct ProcessOutcome {
  std::string name;
  std::string log_path;     ///< its stdout+stderr
  std::string report_path;  ///< its --report JSON (may be missing after a crash)
  std::optional<ExitInfo> exit;
  bool stopped_by_harness = false;  ///< the harness sent SIGTERM/SIGKILL (normal for the controller)
};

/// A SocketCAN interface of the run as its driver reported it before the processes started and
/// after they stopped (bus/can_link.hpp).
struct LinkRecord {
  std::string role;    ///< "vehicle", "instrument" or "controller" (hil-controller's own interface)
  std::string ifname;  ///< e.g. "can0"
  bool have_start = false, have_end = false;
  bus::CanLinkInfo start, end;
  std::string error;  ///< why it could not be read
};

struct RunOutcome {
  RunEnd end = RunEnd::kSetupFailed;
  std::string message;  ///< one line: what happened, which process, when
  ProcessOutcome plant;
  ProcessOutcome controller;
  ProcessOutcome gcs;  ///< only with RunOptions::external_gcs
  std::vector<RecordedBus> buses;
  std::string controller_uri;     ///< the bus hil-controller was given (the vehicle bus, or --controller-bus)
  std::vector<LinkRecord> links;  ///< every SocketCAN interface of the run
  std::vector<std::string> link_warnings;  ///< what check_can_link warned about before the start
  std::vector<RecorderStats> recorder;
  std::string bus_log;  ///< the merged candump log of every bus
  /// bus.log's frames in memory, in its order (empty if the merge failed); frame_labels[lane] is
  /// each frame's bus as bus.log names it. The verbs judge from these, not from bus.log's text.
  std::vector<MergedFrame> frames;
  std::vector<std::string> frame_labels;
  std::string truth_csv;  ///< the plant's ground-truth telemetry
  /// Where the processes ran: the CPU each was pinned to (-1: not pinned) and why, one line.
  int plant_cpu = -1, controller_cpu = -1;
  std::string placement;
  int64_t sim_time_reached_us = -1;
  /// Process faults applied: (index into Scenario::process_faults, simulated time of the signal).
  std::vector<std::pair<std::size_t, int64_t>> faults_applied;
  /// Simulated time at which the harness saw hil-controller exit before the end (-1: it did not).
  int64_t controller_died_us = -1;
  double wall_s = 0.0;
  /// Where the wall time went (seconds since execute_run started): the plant reported ready, the
  /// run ended (finish began), the processes and the recorder were stopped, the logs were merged.
  struct Phases {
    double plant_ready_s = 0, ended_s = 0, stopped_s = 0, merged_s = 0;
  } phases;
  /// An external controller: what the set-up found and did (external.hpp).
  std::optional<ExternalReport> external;
  /// The run ended before the plant's clock started (hil run exits 2: nothing was simulated).
  bool before_clock = false;
  [[nodiscard]] bool ran_to_end() const { return end == RunEnd::kCompleted; }
};

/// Runs the scenario; never throws for what happens to the processes (that is the outcome), throws
/// InputError/std::runtime_error only for setup problems found before anything starts.
/// The file that marks a folder as a run folder (written by every run into its folder).
inline constexpr const char* kRunFolderMarker = ".hil-run";
/// True for the name of a file a run writes into its folder (world.yaml, bus.log, pushes-0.csv, ...).
[[nodiscard]] bool is_run_file_name(const std::string& name);
/// Makes `out_dir` the run folder: creates it, or takes an earlier run's folder (with the marker),
/// or a folder that holds none of the files a run writes; a folder that holds one of them but is no
/// run's is refused (a run never overwrites a file it did not create). Throws std::runtime_error.
void prepare_run_folder(const std::string& out_dir);
/// True when `path` resolves (symbolic links, "..", relative to the current folder) to a path at
/// or below `folder`: a comparison of resolved path components, never of strings.
[[nodiscard]] bool path_is_inside(const std::string& folder, const std::string& path);

RunOutcome execute_run(const Scenario& sc, const RunOptions& opt);

/// Installs SIGINT/SIGTERM handlers that make a running execute_run() stop cleanly.
void install_interrupt_handlers();

/// The default folder of a run or sweep called `name`: runs/<name>-<YYYYmmdd-HHMMSS>, with -2, -3,
/// ... appended when that folder already exists (two in the same second).
[[nodiscard]] std::string default_out_dir(const std::string& name);

/// Parses `hil run --pin` ("auto", "off" or "P,C": the CPUs of hil-plant and hil-controller) into
/// `opt`. Returns "" or the error message.
[[nodiscard]] std::string parse_pin(const std::string& text, RunOptions& opt);

}  // namespace hil::harness
