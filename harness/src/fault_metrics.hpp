// Judging fault runs: counters of the processes' reports, metrics measured from a fault, and the
// run's events (failsafe engagements, disarm, motors off, touchdown, loss of control, a process
// death), so result.json names what happened and when.
//
// Counters. A path "plant.<keys>", "controller.<keys>" or "bus.<keys>" walks the JSON report of
// hil-plant, of hil-controller, or the bus summary of result.json (frames, transfers, messages,
// rejected, bad_lines, and the recorder's error_frames and recorder_overrun). Keys may contain dots (DroneCAN
// type names): at each level the longest key that matches the rest of the path wins. A list is indexed by
// number (plant.esc_timeouts.2). A value is a number (true/false count as 1/0).
//
// Fault-relative metrics (the metric registry, metrics.cpp, lists them) measure from the start of
// fault `fault`: its at_s; for a process fault, the simulated time at which the harness saw the
// controller die (lockstep cannot pass an unanswered sample, so that is within a sample of its last
// reply), else the time at which it sent the signal.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "evaluate.hpp"
#include "hil/control/failsafe.hpp"
#include "hil/json/json.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// What a run left besides its series: the outcome, the bus summary, the processes' reports.
struct RunFacts {
  const RunOutcome* run = nullptr;
  const BusLogSummary* bus = nullptr;
  json::Json plant_report;       ///< null when hil-plant wrote none (a crash)
  json::Json controller_report;  ///< null when hil-controller wrote none (killed)
};
/// Reads the processes' JSON reports (a missing or unreadable one stays null).
RunFacts load_run_facts(const RunOutcome& run, const BusLogSummary& bus);

/// The value of a counter path; nullopt with `why` set when it does not resolve to a number.
std::optional<double> lookup_counter(const RunFacts& facts, const std::string& path, std::string& why);

/// The start of fault k [µs of simulated time]; nullopt for a process fault that was never applied.
std::optional<int64_t> fault_start_us(const Scenario& sc, const RunFacts* facts, std::size_t k);

/// One of the fault-relative metrics (or controller_died_at) for expectation e.
MetricValue fault_metric(const Scenario& sc, const SeriesTable& s, const Expectation& e,
                         const RunFacts* facts);

/// The name of a failsafe reason code of hil.interaction.State ("imu_silence", ...; "reason N" for
/// a code nobody defines): the wire's table (hil/dronecan/failsafe_codes.hpp), which the controller
/// raises by.
std::string failsafe_reason_name(int code);
/// The code of a reason of that table, by its name; nullopt for another name.
std::optional<int> failsafe_reason_code(const std::string& name);
/// The code of a failsafe action of that table ("hold", "land", "disarm"; "none" excluded: no
/// failsafe waits for it), by its name; nullopt for another name.
std::optional<int> failsafe_action_code(const std::string& name);
/// The names failsafe_action_code() knows, comma-separated, in code order (for error messages).
std::string failsafe_action_names();

/// Something that happened in the run, in simulated time.
struct RunEvent {
  int64_t t_us = 0;
  std::string what;  ///< "failsafe mocap_silence (land)", "disarmed", "touchdown at 0.41 m/s", ...
};
/// The run's events in time order (each kind once per occurrence; State-derived ones on change).
std::vector<RunEvent> run_events(const Scenario& sc, const SeriesTable& s, const RunFacts& facts);

}  // namespace hil::harness
