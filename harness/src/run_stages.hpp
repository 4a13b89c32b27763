// `hil run` as a pipeline of named stages:
//
//   validate → prepare → start → loop → stop → merge → judge → report
//
// validate (the command line's values become a scenario and run options), prepare (the run folder
// and the files the processes read, the plan of buses and paths), start (buses, recorder, the
// processes), loop (supervision until the run ends), stop (the processes and the recorder), merge
// (the recorder's lanes become bus.log), judge (the record becomes series, metrics, verdicts and
// run checks), report (result.json, junit.xml, telemetry.csv, the plots, the summary, the exit
// code). execute_run() (run.hpp) is prepare..merge in that order; verb_run is validate,
// execute_run, judge, report. Each stage is a function with its inputs and outputs as arguments and
// results; those that start no process (validate, prepare, merge, judge, report) run alone in the
// tests. docs/architecture.md ("The stages of hil run") lists them.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bus_accounting.hpp"
#include "evaluate.hpp"
#include "external.hpp"
#include "fault_metrics.hpp"
#include "hil/bus/cpu_affinity.hpp"
#include "hil/bus/simbus.hpp"
#include "process.hpp"
#include "recorder.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace hil::harness {

// ---- validate ----------------------------------------------------------------------------------

/// What `hil run`'s command line asked for, as parsed (verb_run.cpp's option table), before any of
/// it is checked against the scenario.
struct RunRequest {
  std::string file;                 ///< SCENARIO
  std::string out;                  ///< --out ("" = default_out_dir)
  std::optional<std::string> seed;  ///< --seed, as typed
  std::string bus_override;         ///< --bus VEHICLE[,INSTRUMENT]
  bool realtime = false, lockstep = false, quiet = false, gcs_script = false;
  std::string plant_exe, controller_exe;
  std::string controller;    ///< --controller (spawn | external[=NODE])
  std::string scenario_dir;  ///< --scenario-dir
  int child_nice = 0;
  int spin_us = -1;
  int64_t recorder_poll_us = -1;
  std::string pin = "auto";
  std::vector<std::string> plant_args, controller_args;
  std::string controller_bus;
  uint32_t bitrate = RunOptions{}.bitrate;
  bool progress = false;  ///< a progress line (stderr is a terminal and not --quiet)
};

/// A request that passed validation: the scenario as loaded with the overrides, the run's options.
struct ValidatedRun {
  Scenario scenario;
  RunOptions options;
  bool quiet = false;
  bool gcs_script = false;
};

/// A request refused by validation: the message names the option or the scenario's file, line and
/// key; `hil run` prints it and exits 2.
struct RunRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// validate. Input: the parsed command line. Output: the scenario loaded with the command line's
/// overrides (seed, mode, buses, controller, scenario folder) and the RunOptions of the run (the
/// run folder defaulted to runs/<scenario>-<time>). Nothing is created or started. Failure: throws
/// RunRefused for an option out of range or in conflict with another or with the scenario (the
/// same checks, in the same order, as the command line has always made), and for a scenario that
/// does not load (InputError's message) or that hil-plant's set-up would refuse with --plant-arg.
[[nodiscard]] ValidatedRun validate_run(const RunRequest& req);

// ---- prepare -----------------------------------------------------------------------------------

/// What prepare decided: the programs, the folder's files, the buses and where each is recorded.
struct RunPlan {
  std::string dir;  ///< the run folder
  std::string plant_exe;
  std::string controller_exe;  ///< "-" for an external controller (nothing to start)
  bool external = false;       ///< the controller runs already (external.hpp)
  std::string scope;           ///< the run's simbus scope (HIL_SIMBUS_SCOPE)
  std::string vehicle_uri, instrument_uri;
  std::string instrument_name;  ///< the instrument bus's simbus name when it is private
};

/// prepare. Inputs: the scenario and the run options. Output: the run folder made ready
/// (prepare_run_folder's rules), the files the processes read written into it (world.yaml,
/// params.yaml, faults.yaml, pushes-<i>.csv), `plan` filled, and in `out` the process names, the
/// recorded buses (label, URI, lane file) and the controller's bus. Starts nothing. Failure: throws
/// std::runtime_error for a folder that cannot be the run folder or a push file that cannot be
/// copied into it; returns false (out.message says which, out.end stays kSetupFailed) when
/// hil-plant or hil-controller cannot be found.
[[nodiscard]] bool prepare_run(const Scenario& sc, const RunOptions& opt, RunPlan& plan, RunOutcome& out);

// ---- start -------------------------------------------------------------------------------------

/// The live parts of a run between start and stop. Members in the order they are made: they go in
/// the reverse order (the processes first, the buses last).
struct RunSession {
  explicit RunSession(std::chrono::steady_clock::time_point start) : wall_start(start) {}
  std::chrono::steady_clock::time_point wall_start;
  std::vector<std::unique_ptr<bus::SimbusOwner>> owners;  ///< the run's own simbus buses
  std::unique_ptr<ControllerLink> link;                   ///< an external controller's link
  bool link_sets_time = false;  ///< the link set the bus time (lockstep on simbus; cleared at the end)
  std::unique_ptr<Recorder> recorder;
  std::vector<std::pair<std::string, std::string>> env;  ///< the children's environment
  int spin_us = -1;                                      ///< lockstep_spin_us of the run
  bus::CpuReservation cpu_reservation;                   ///< held until the run ends
  Child plant, controller, gcs;
  [[nodiscard]] double since_start() const;
};

/// Why a run ended (or ends now): the outcome's `end` and its one-line message.
struct RunStop {
  RunEnd end = RunEnd::kSetupFailed;
  std::string message;
};

/// What start left: the processes run (kRunning: go on to loop), the run ended while starting
/// (kEnded: `stop` says why; go on to stop, the recorder runs), or nothing was started (kNotStarted:
/// no recorder, no process; `stop` says why and the run ends here).
struct StartResult {
  enum class State { kRunning, kEnded, kNotStarted } state = State::kNotStarted;
  RunStop stop;
};

/// start. Inputs: the scenario, the options, the plan. Output: in `s` the buses (the run's simbus
/// scope, its own buses with the scenario's bit rate), an external controller's link, the recorder
/// (started), and the processes in the order of the start-up contract (docs/architecture.md):
/// hil-plant, its ready signal, `hil gcs` with RunOptions::external_gcs, an external controller's
/// session, hil-controller; in `out` the SocketCAN links read at the start, the placement of the
/// processes, the plant's ready time, an external controller's report. Failure: kNotStarted when a
/// bus, the link or the recorder cannot be opened or a CAN interface is not ready; kEnded with
/// kSetupFailed (a process that cannot be spawned or sends no ready signal) or an external
/// controller's end.
[[nodiscard]] StartResult start_run(const Scenario& sc, const RunOptions& opt, const RunPlan& plan,
                                    RunSession& s, RunOutcome& out);

// ---- loop --------------------------------------------------------------------------------------

/// loop. Inputs: the scenario, the options, the plan, the running session. Output: the reason the
/// run ended (the plant's exit, the controller's death, a hang, the wall-clock bound, an interrupt,
/// an external controller's failure), and in `out` the process faults applied and when the
/// controller died. On the way it unlinks the run's simbus buses once every process is attached,
/// applies the scenario's process faults at their simulated times and draws the progress line.
/// Never throws for what the processes do: every end is a RunStop.
[[nodiscard]] RunStop supervise_run(const Scenario& sc, const RunOptions& opt, const RunPlan& plan,
                                    RunSession& s, RunOutcome& out);

// ---- stop --------------------------------------------------------------------------------------

/// stop. Inputs: the session, the reason's message. Output: the processes stopped (`hil gcs`,
/// hil-controller, hil-plant: SIGTERM, SIGKILL after 3 s), their exits and whether the harness
/// stopped them, truth.csv recovered from a crashed plant's rows file (said in `message`), the
/// recorder stopped with its statistics and the simulated time reached, the SocketCAN links read
/// again; out.phases.ended_s and stopped_s. Never throws.
void stop_run(RunSession& s, RunOutcome& out, std::string& message);

// ---- merge -------------------------------------------------------------------------------------

/// merge. Inputs: out.buses (their lane files) and the run folder. Output: `dir`/bus.log, the merged
/// frames in out.frames and each lane's label in out.frame_labels, the lane files removed. Failure:
/// a lane that cannot be read leaves out.frames empty (the run is then judged from bus.log's text)
/// and appends the reason to `message`; never throws.
void merge_run(const std::string& dir, RunOutcome& out, std::string& message);

// ---- judge -------------------------------------------------------------------------------------

/// What judging found. Not movable: `facts` points into it (its bus summary).
struct JudgedRun {
  JudgedRun() = default;
  JudgedRun(const JudgedRun&) = delete;
  JudgedRun& operator=(const JudgedRun&) = delete;
  BusLogSummary bus;
  SeriesTable truth;    ///< truth.csv's columns
  SeriesTable decoded;  ///< the bus's series and those derived from them
  RunAccounting accounting;
  std::optional<RunFacts> facts;  ///< made once, in place (judge_run)
  Judgement judgement;
  std::vector<RunCheck> checks;
  std::vector<RunEvent> events;
  /// The Report of the run (pointers into this, `sc` and `run`).
  [[nodiscard]] Report report(const Scenario& sc, const RunOutcome& run) const;
};

/// judge. Inputs: the scenario, the run's outcome (truth.csv, the merged frames or bus.log, the
/// processes' reports) and whether the ground station was a process of its own (its node is
/// accounted apart). Output: `j` filled: the bus accounting, the decoded and derived series, the
/// verdicts of every expectation, the run checks, the events of a fault scenario; run.frames is
/// freed. Failure: an unreadable truth.csv or bus.log becomes a failed "record readable" check;
/// never throws.
void judge_run(const Scenario& sc, RunOutcome& run, bool gcs_script, JudgedRun& j);

// ---- report ------------------------------------------------------------------------------------

/// report, its files. Inputs: the report, the judged series, the run folder. Output: telemetry.csv,
/// result.json, junit.xml and the plots in `dir`; returns the plots' note ("" or why some were not
/// drawn, gnuplot's messages in gnuplot.log). Failure: throws std::runtime_error when a file cannot
/// be written (`hil run` exits 2).
[[nodiscard]] std::string write_run_report(const Report& rep, const JudgedRun& j, const std::string& dir);

/// report, the terminal. Inputs: the report, the judged run, the folder, the plots' note, --quiet.
/// Output: the summary (or the verdict line) on stdout and, for a failed run, its reason on stderr.
void print_run_summary(const Report& rep, const JudgedRun& j, const std::string& dir,
                       const std::string& plot_note, bool quiet);

/// report, the exit code of `hil run`: 130 interrupted, 2 nothing was simulated (an external
/// controller that was not there or not usable), 0 pass, 1 an expectation or a run check failed.
[[nodiscard]] int run_exit_code(const RunOutcome& run, bool pass);

}  // namespace hil::harness
