// The hil-plant loop: physics, the emulated nodes and the handoff with the controller, in lockstep
// or in real time (docs/architecture.md, "How the processes meet"; docs/plant.md).
//
// Start-up (both modes): the loop waits for the controller's first NodeStatus (node
// RunConfig::controller_node) before simulated time starts, bounded by start_timeout_us (exit
// "stalled at t=0"). In lockstep the caller sets the bus time to 0 before it reports ready, so the
// controller's first NodeStatus is stamped 0 too.
//
// Lockstep, at each physics step boundary t:
//   1. if an ImuSample is outstanding, wait for the controller's RawCommand (wall-clock bound
//      stall_timeout_us; "controller stalled at t=... s"); it takes effect at t_k + latency_us, which
//      the plant rounds up to a step boundary;
//   2. handle whatever else arrived (GetNodeInfo requests, stray commands: counted, ignored);
//   3. set the bus time to t (simbus; kUnsupported elsewhere, ignored);
//   4. send the frames due at t, the ImuSample last (PlantNodes);
//   5. format the telemetry row of t if due (while the controller computes);
//   6. if the latency rounds to 0 steps, wait for the reply now (the command acts in this step);
//   7. step physics over [t, t + dt].
// The wait of 1. comes at the first boundary after the sample even when the command acts later
// (latency > one step): the controller's frames are stamped with the bus time, so letting the bus
// time advance before they are in would make the log depend on scheduling. The controller still
// computes while the plant integrates one step. The run ends at the boundary t = duration (after the
// wait of 1.): frames are sent for t < duration only, so every sample is answered within the run.
//
// Real time: boundary t is reached at wall time start + t (CLOCK_MONOTONIC). Until then the loop
// waits on the bus, applying each RawCommand at once (effective at t, the coming step) and taking
// its latency (IMU sample sent → RawCommand received, both CLOCK_MONOTONIC) into a histogram; then
// it sends the frames due at t, formats telemetry and steps. A step that finishes after the next
// boundary's deadline is a deadline miss (counted, with its lateness); the schedule is kept (the loop
// catches up, it does not re-anchor). The bus time is left to the wall clock.
//
// Per step: no allocation, no exception, no logging; a failure returns an ExitReason.
#pragma once

#include <csignal>
#include <cstdint>
#include <optional>
#include <string>

#include "hil/bus/transport.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant_app/faults.hpp"
#include "hil/plant_app/latency_stats.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/options.hpp"
#include "hil/plant_app/telemetry.hpp"

namespace hil::plant_app {

enum class ExitReason : uint8_t { kCompleted, kStalled, kSignal, kNonFinite, kBusError, kTelemetryError };
/// snake_case name for reports: "completed", "stalled", "signal", "nonfinite_state", "bus_error",
/// "telemetry_error".
const char* to_string(ExitReason r) noexcept;

struct StallInfo {
  bool stalled = false;
  bool at_start = false;     ///< no NodeStatus from the controller before simulated time started
  int64_t t_us = 0;          ///< simulated time reached
  int64_t sample_t_us = -1;  ///< the ImuSample left unanswered (-1 at start-up)
  int64_t waited_us = 0;     ///< wall-clock time waited
};

struct LoopStats {
  uint64_t physics_steps = 0;
  uint64_t imu_samples_sent = 0;
  uint64_t raw_commands_received = 0;     ///< complete RawCommands from the controller node
  uint64_t raw_commands_applied = 0;      ///< handed to the plant with every ESC value accepted
  uint64_t raw_commands_rejected = 0;     ///< the plant refused an ESC value (PlantCounters has why)
  uint64_t raw_commands_unsolicited = 0;  ///< no sample outstanding (lockstep: ignored; real time: applied)
  uint64_t raw_commands_other_node = 0;   ///< from a node that is not the controller: ignored
  uint64_t samples_unanswered = 0;        ///< real time: the next sample went out before the reply
  uint64_t controller_status_seen = 0;    ///< NodeStatus frames of the controller
  uint64_t lockstep_waits = 0;            ///< boundaries where the reply was not in yet
  uint64_t replies_lost_to_faults = 0;    ///< lockstep: a reply dropped or damaged by a receive fault
  uint64_t samples_after_controller_gone = 0;  ///< samples sent once told the controller is gone
  uint64_t telemetry_rows = 0;
  // Wall-clock split [ns] (informative; never feeds the simulation).
  int64_t wall_ns = 0, physics_ns = 0, nodes_ns = 0, telemetry_ns = 0, wait_ns = 0, start_wait_ns = 0;
  int64_t telemetry_finish_ns = 0;  ///< the CSV text of the truth rows, written after the loop
  // Real time.
  uint64_t deadline_misses = 0;
  LatencyStats command_latency_us;  ///< IMU sample sent → its RawCommand received
  LatencyStats miss_lateness_us;    ///< how late each missed step finished
  LatencyStats wakeup_late_us;      ///< how late the loop woke for each boundary
  /// Lockstep with --latency-from-stamps: the RawCommand's bus stamp minus its sample's time (the
  /// medium model's bus time of the sample, the controller's frames and any queue ahead of them).
  LatencyStats stamp_latency_us;
};

struct RunResult {
  ExitReason reason = ExitReason::kCompleted;
  int signal = 0;
  std::string message;  ///< one line for stderr (empty when completed)
  StallInfo stall;
  bus::Status bus_status = bus::Status::kOk;
};

class PlantLoop {
 public:
  /// `instrument` may be null (F/T nodes disabled) or &vehicle (one bus for both). `telemetry` may
  /// be null. `stop` (may be null) is polled each boundary: a non-zero value is the signal number
  /// that ends the run. Sets the receive filters of the endpoints. Throws on a bad configuration.
  PlantLoop(const RunConfig& config, bus::Transport& vehicle, bus::Transport* instrument,
            TelemetryWriter* telemetry, const volatile std::sig_atomic_t* stop);

  /// Start-up handshake, then lockstep or real time until the duration, a stall, a signal or an error.
  RunResult run();

  // The pieces of one boundary, public for the benchmark (bench_plant_loop) and tests.
  /// Sends the frames due at the current time (through the fault layer, if any); returns the
  /// number of ImuSample transfers that went out (each is answered by one RawCommand).
  uint32_t emit_due(bus::Status& worst) noexcept;
  /// Formats the telemetry row of the current time if one is due; false on a write error.
  bool record_telemetry() noexcept;
  plant::StepStatus step_physics() noexcept;

  /// `gone` (may be null) is polled while waiting for a reply: non-zero means the controller is gone
  /// (the harness saw it die and sends SIGUSR1), so lockstep stops waiting and physics runs on
  /// without commands (the ESCs then stop the motors after their timeout).
  void set_controller_gone_flag(const volatile std::sig_atomic_t* gone) noexcept { gone_ = gone; }
  /// The fault layer, when the run has plant-side faults (RunConfig::faults).
  const FaultInjector* faults() const noexcept { return faults_ ? &*faults_ : nullptr; }

  /// Sets (or clears) the telemetry writer; the caller creates the file only once the loop exists.
  void set_telemetry(TelemetryWriter* telemetry) noexcept { telemetry_ = telemetry; }
  const TelemetryWriter* telemetry() const noexcept { return telemetry_; }

  plant::Plant& plant() noexcept { return plant_; }
  const plant::Plant& plant() const noexcept { return plant_; }
  PlantNodes& nodes() noexcept { return nodes_; }
  const PlantNodes& nodes() const noexcept { return nodes_; }
  BusPort& vehicle_port() noexcept { return vehicle_port_; }
  const BusPort& vehicle_port() const noexcept { return vehicle_port_; }
  const BusPort* instrument_port() const noexcept {
    return instrument_port_ ? &*instrument_port_ : (shared_instrument_ ? &vehicle_port_ : nullptr);
  }
  const LoopStats& stats() const noexcept { return stats_; }
  const RunConfig& config() const noexcept { return config_; }

 private:
  BusPort* instrument_port_ptr() noexcept {
    return instrument_port_ ? &*instrument_port_ : (shared_instrument_ ? &vehicle_port_ : nullptr);
  }
  bool wait_for_controller(RunResult& r);
  RunResult run_lockstep();
  RunResult run_realtime();
  bool wait_for_reply(RunResult& r);
  bool wait_until(int64_t deadline_ns, RunResult& r);
  bool drain(BusPort& port, RunResult& r);
  bool handle_status(BusPort& port, bus::Status st, const bus::CanFrame& f, RunResult& r);
  void handle_frame(BusPort& port, const bus::CanFrame& f) noexcept;
  void handle_frame(BusPort& port, const bus::CanFrame& f, int64_t extra_delay_us) noexcept;
  void apply(const dronecan::RawCommand& cmd, int64_t effective_us) noexcept;
  bool stop_requested(RunResult& r) const noexcept;
  bool fail_bus(bus::Status st, const char* what, RunResult& r);
  void set_bus_time(int64_t t_us) noexcept;
  bool after_emit(uint32_t imu_count, bus::Status worst, RunResult& r);
  bool controller_gone() const noexcept { return gone_ != nullptr && *gone_ != 0; }

  RunConfig config_;
  plant::Plant plant_;
  BusPort vehicle_port_;
  std::optional<BusPort> instrument_port_;
  bool shared_instrument_ = false;
  PlantNodes nodes_;
  std::optional<FaultInjector> faults_;
  TelemetryWriter* telemetry_;
  const volatile std::sig_atomic_t* stop_;
  const volatile std::sig_atomic_t* gone_ = nullptr;
  LoopStats stats_;

  bool controller_seen_ = false;
  uint32_t outstanding_ = 0;         // ImuSamples on the wire awaiting their RawCommand
  int64_t outstanding_t_us_ = 0;     // the boundary they went out at
  int64_t outstanding_sent_ns_ = 0;  // real time: CLOCK_MONOTONIC when it went out
};

}  // namespace hil::plant_app
