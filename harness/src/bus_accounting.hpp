// The bus accounting of a run: were all frames that were sent recorded, was anything lost at a
// receiver, did lockstep have to recover a lost sample or reply, and what load the recorded frames
// put on each bus.
//
// - Sent against recorded, per bus and per process: every frame in bus.log is attributed to a
//   process by its DroneCAN source node (the controller's node ID on the vehicle bus is
//   hil-controller; a separate ground station's node is neither; everything else on the plant's
//   buses is hil-plant's), and compared with the `tx_frames` counter of that process's endpoint on
//   that bus (its --report). missing = sent - recorded.
// - Lost at a receiver: the recorder's overruns, each process's `rx_overrun` (SO_RXQ_OVFL, simbus
//   ring) and `err_rx_overflow` (a controller's CAN_ERR_CRTL_RX_OVERFLOW error frames), and what the
//   drivers counted during the run (rx_over_errors and rx_errors of every interface: RunOutcome::links).
// - Lockstep recovery: hil-plant's `imu_resends` (a sample unanswered for its reply timeout) and
//   hil-controller's `imu_resends_answered`.
// - Load: the bits on the wire of every recorded data frame, counted with worst-case bit stuffing
//   (the dronecan bus-load model's frame bits), per simulated second, against the bus's bit rate
//   (the driver's on a real controller; else the scenario's buses.bitrate; else 1 Mbit/s), beside
//   the model's figure for the vehicle schedule of the run's own configuration (its world's sensor
//   rates and controller parameters: bus_schedule.hpp; `hil bus-load SCENARIO`).
// The "record complete" check (report.cpp) fails on any frame missing, lost or resent.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hil/json/json_fwd.hpp"
#include "recorder.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace hil::harness {

struct BusAccount {
  std::string label, uri;
  uint64_t frames = 0;        ///< data frames recorded
  uint64_t error_frames = 0;  ///< error frames recorded (the controllers' reports, not sent by anyone)
  uint64_t from_plant = 0, from_controller = 0, from_others = 0;  ///< recorded, by sender
  std::optional<uint64_t> plant_sent, controller_sent;  ///< tx_frames of the processes (their reports)
  // Losses at the receivers of this bus.
  uint64_t recorder_overrun = 0;
  uint64_t plant_rx_overrun = 0, controller_rx_overrun = 0;
  uint64_t plant_rx_overflow = 0, controller_rx_overflow = 0;  ///< err_rx_overflow error frames
  uint64_t driver_rx_over_errors = 0, driver_rx_errors = 0;    ///< the drivers of its interfaces
  // Load.
  double bits = 0;                          ///< worst-case stuffed bits of the recorded data frames
  double seconds = 0;                       ///< simulated seconds they span (the run's)
  uint32_t bitrate = 0;                     ///< the bus's bit rate
  std::string bitrate_source;               ///< "driver", "scenario" or "assumed"
  std::optional<double> model_utilisation;  ///< the vehicle bus: `hil bus-load` of the run's scenario

  [[nodiscard]] double bits_per_s() const { return seconds > 0 ? bits / seconds : 0.0; }
  [[nodiscard]] double utilisation() const { return bitrate > 0 ? bits_per_s() / bitrate : 0.0; }
  [[nodiscard]] uint64_t missing() const;  ///< frames sent by a process and not recorded
  [[nodiscard]] uint64_t lost_at_receivers() const;
};

struct RunAccounting {
  bool computed = false;  ///< false: no frames in memory (the merge failed) or no run
  std::string note;       ///< why not, or what could not be compared (a missing report)
  std::vector<BusAccount> buses;
  uint64_t imu_resends = 0;           ///< hil-plant
  uint64_t imu_resends_answered = 0;  ///< hil-controller
  /// Of the resends, those whose first answer came after all: the controller answered the duplicate
  /// of a sample it had, and hil-plant received both answers (the second one dropped as a DroneCAN
  /// duplicate). Nothing was lost, the controller was only later than the reply timeout (a loaded
  /// machine); "record complete" fails on the others. 0 when a scenario fault duplicates frames.
  uint64_t imu_resends_late = 0;
  uint64_t plant_tx_queue_waits = 0, controller_tx_queue_waits = 0;
  uint64_t plant_tx_queue_wait_us = 0, controller_tx_queue_wait_us = 0;
  uint64_t plant_tx_buffer_full = 0, controller_tx_buffer_full = 0;
  double sim_seconds = 0;

  [[nodiscard]] uint64_t missing() const;
  [[nodiscard]] uint64_t lost() const;
  /// One line per problem ("vehicle: 3 frames of hil-plant missing from bus.log", ...); empty: none.
  [[nodiscard]] std::vector<std::string> problems() const;
};

/// Before the processes start: reads every SocketCAN interface of (role, URI) into out.links and
/// judges it (bus::check_can_link against `expected_bitrate`, 0 = any). Returns the refusals, one
/// line each (empty: go on); warnings go to out.link_warnings. simbus URIs are skipped.
std::vector<std::string> read_links_at_start(
    RunOutcome& out, const std::vector<std::pair<std::string, std::string>>& role_uris,
    uint32_t expected_bitrate, bus::CanLinkReader& reader);
/// After the processes stopped: the same interfaces again (their counters moved during the run).
void read_links_at_end(RunOutcome& out, bus::CanLinkReader& reader);

/// Accounts for the run from its frames in memory (RunOutcome::frames, before they are freed) and
/// the processes' reports. `controller_node`: the controller's node ID on the vehicle bus;
/// `external_gcs_node`: the node of a separate ground-station process (-1: none).
RunAccounting account_run(const RunOutcome& run, const Scenario& sc, int controller_node,
                          int external_gcs_node);

/// The accounting as the value of result.json's "accounting" key.
json::Json accounting_json(const RunAccounting& a);

}  // namespace hil::harness
