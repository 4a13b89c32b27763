// hil run against a controller that is already running (on the board, or standalone on the bench):
// `hil run SCENARIO --controller external[=NODE_ID]`, or `harness.controller: external[=NODE_ID]`.
//
// execute_run() then starts no hil-controller. Before the plant's clock starts it does, through a
// ControllerLink (node 127) on the vehicle bus:
//   1. discovery: GetNodeInfo answered (asked at once, 3 tries of 0.5 s); without an answer, a
//      NodeStatus of the node within 3 s (the standard's offline timeout) means "not answering",
//      none means "missing";
//   2. identity: GetNodeInfo says "org.hil.controller" and this build's software version
//      (major.minor; a different VCS commit is reported, not refused), and hil.control.Session QUERY
//      gives this build's parameter table fingerprint;
//   3. session START: the controller resets everything but its parameters (refused in flight:
//      armed with IMU samples less than 1 s old, as the previous run may leave it; asked again
//      for up to 2 s);
//   4. parameters: every parameter is read by name; each whose value on the wire differs from the
//      scenario's (the table's defaults with the scenario's `controller:` overrides) is set with
//      GetSet (again in later passes while some succeed, so that the order of cross-parameter rules
//      does not matter), and each one set is read back by name;
//   5. after hil-plant is ready: Session QUERY, whose answer is followed by the controller's
//      NodeStatus, which starts the plant's clock (the lockstep start contract); the first ImuSample
//      on the bus marks the first simulated step.
// During the run it watches the controller's NodeStatus: uptime going back = the controller
// restarted; in real time, no NodeStatus for 3 s = it stopped answering (in lockstep the plant's
// stall bound names that: "controller stalled").
//
// Each way this can fail is a named end (ExternalEnd, mapped to RunEnd); none waits longer than the
// link's timeouts.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "vehicle/controller_link.hpp"

namespace hil::harness {

enum class ExternalEnd {
  kOk,
  kMissing,       ///< no NodeStatus of the node
  kMismatch,      ///< another program, software version or parameter table
  kRefused,       ///< a parameter (or the session start) refused, or a value that does not read back
  kRestarted,     ///< NodeStatus uptime went back
  kNotAnswering,  ///< a request unanswered, or (real time) no NodeStatus for 3 s
};

/// What happened with the external controller, for result.json and the summary.
struct ExternalReport {
  uint8_t node = 10;
  std::string bus;
  std::string name;          ///< GetNodeInfo name
  std::string version;       ///< its software version, "0.1 (commit 1a2b3c4d)"
  std::string this_version;  ///< this build's
  bool commit_differs = false;
  uint64_t fingerprint = 0;
  uint32_t session = 0;  ///< the session this run started
  std::size_t params_read = 0;
  std::vector<std::string> params_set;  ///< "vm.x.stiffness 14.4 -> 7.2"
  /// Seconds since execute_run started: node found, identified, session started, parameters pushed
  /// and read back, controller announced (after the plant was ready), first simulated step seen.
  double found_s = -1, identified_s = -1, session_s = -1, params_s = -1, announced_s = -1, clock_s = -1;
  std::vector<double> getset_rtt_us;  ///< every GetSet round trip of the set-up
};

struct ExternalStep {
  ExternalEnd end = ExternalEnd::kOk;
  std::string message;
  [[nodiscard]] bool ok() const { return end == ExternalEnd::kOk; }
};

/// Steps 1-4. `since_start` gives the seconds since execute_run started.
ExternalStep prepare_external(const Scenario& sc, ControllerLink& link, ExternalReport& rep,
                              const std::function<double()>& since_start);
/// Step 5 (the plant is ready): the announcing QUERY, then up to `clock_timeout_us` for the first
/// ImuSample (none: the plant's own start bound decides).
ExternalStep start_external(ControllerLink& link, ExternalReport& rep, int64_t clock_timeout_us,
                            const std::function<double()>& since_start);
/// During the run (called from the supervision loop): kOk, kRestarted, or (realtime) kNotAnswering.
ExternalStep watch_external(ControllerLink& link, bool realtime);

/// The wire text of a value ("7.2", "40", "true", "quadrotor", "empty").
[[nodiscard]] std::string value_text(const dronecan::ParamValue& v);

}  // namespace hil::harness
