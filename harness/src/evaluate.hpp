// Judging a run: its record (the plant's ground truth CSV and the bus log) becomes named series, the
// series become metrics, the metrics are judged against the scenario's expectations.
//
// Series names (all times are simulated time):
// - every column of the plant's truth CSV under its own name (p_x_m, wall0_fn_N, push_x_N, ...);
// - from the bus log, decoded: the controller's hil.interaction.State as ctl_mode, ctl_armed,
//   ctl_failsafe_action, ctl_failsafe_reason, ctl_vm_{x,y,z}_m, ctl_vm_v{x,y,z}_m_s, ctl_fext_{x,y,z}_N;
//   the wall F/T sensor readings (node 50, then 52, 53, ... for further walls with a sensor) as
//   ft<i>_{fx,fy,fz}_N and ft<i>_{tx,ty,tz}_N_m (i = the index among walls with a sensor); the hand
//   tool's (node 51) as hand_{fx,fy,fz}_N; the ESC commands as esc_cmd{0..3}_bus.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hil/preset/nodes.hpp"
#include "recorder.hpp"
#include "scenario.hpp"
#include "series.hpp"

namespace hil::harness {

/// What the decoder found in the bus log.
struct BusLogSummary {
  uint64_t frames = 0;
  uint64_t transfers = 0;
  std::map<std::string, uint64_t> messages;  ///< per type name
  std::map<std::string, uint64_t> rejected;  ///< per reason (reassembly or decoding)
  uint64_t bad_lines = 0;
};

/// Reads a CSV with a header line whose first column is t_s; one series per other column. Throws
/// std::runtime_error naming file:line for a malformed line.
SeriesTable read_truth_csv(const std::string& path);

/// Decodes the bus log into series (names above); the controller's State is the one published by
/// node `controller_node`. Never throws on bad frames: they are counted.
SeriesTable decode_bus_series(const std::string& bus_log, BusLogSummary& summary,
                              uint8_t controller_node = preset::kControllerNode);
/// The same from the merged frames merge_lanes kept (`labels[lane]` names each frame's bus, as in
/// bus.log): the result equals decoding the bus.log those frames were written to.
SeriesTable decode_bus_series(const std::vector<MergedFrame>& frames, const std::vector<std::string>& labels,
                              BusLogSummary& summary, uint8_t controller_node = preset::kControllerNode);

struct MetricValue {
  std::string name;
  std::string unit;
  std::optional<double> value;  ///< nullopt when the run holds nothing to compute it from
  std::string note;             ///< how it was computed, or why it is missing
};

struct Verdict {
  const Expectation* expectation = nullptr;
  std::optional<double> value;
  bool pass = false;
  std::string detail;  ///< "mean of wall0_fn_N over [12, 20] s = 2.013 N, expected 2 ± 5%"
};

struct Judgement {
  std::vector<MetricValue> metrics;  ///< every built-in metric over the expectations' windows
  std::vector<Verdict> verdicts;
  [[nodiscard]] bool all_pass() const;
};

struct RunFacts;  // fault_metrics.hpp

/// Computes the built-in metrics (metrics.hpp, the registry) needed by the expectations (each over its
/// expectation's window) and judges every expectation. Counters and the fault metrics need `facts` (the
/// outcome and the processes' reports); without them those expectations have no value (and fail).
Judgement judge(const Scenario& sc, const SeriesTable& series, const RunFacts* facts);
Judgement judge(const Scenario& sc, const SeriesTable& series);

/// The first wall that has an F/T sensor: its index among all walls, and among the walls with a
/// sensor (the i of its ft<i>_ series).
struct SensedWall {
  std::size_t wall = 0;
  int sensor = 0;
};
std::optional<SensedWall> sensed_wall(const Scenario& sc);
/// The reference position the ground station commands at t (nullopt before the first p_ref_W_m).
std::optional<plant::Vec3> commanded_reference(const Scenario& sc, int64_t t_us);

/// Adds the series derived from the decoded ones: ctl_fext_normal_N, the controller's force estimate
/// along the normal of the first wall with an F/T sensor (what that sensor measures).
void add_derived_series(const Scenario& sc, SeriesTable& decoded);

/// True for the names of series decode_bus_series (and add_derived_series) produce: ctl_*, ft<i>_*,
/// hand_*, esc_cmd<i>_bus.
[[nodiscard]] bool is_bus_signal(std::string_view name);

/// The names decode_bus_series and add_derived_series give a run of this scenario: the controller's
/// State (ctl_*), the F/T sensors of the walls that have one (ft<i>_*) and of the hand tool (hand_*),
/// the ESC commands (esc_cmd<i>_bus), and ctl_fext_normal_N with a sensed wall.
[[nodiscard]] std::vector<std::string> bus_signal_names(const Scenario& sc);

/// What an expectation needs beyond a bus log (nullopt: the bus signals, the scenario and the bus
/// summary are enough): "the plant's ground truth", "a counter of the processes' reports", "the
/// run's fault record". hil judge lists those as not judgeable.
[[nodiscard]] std::optional<std::string> needs_beyond_bus(const Expectation& e);

/// The closed form of the steady contact force (K_p^r/K_p^v)|f_v| along the wall normal, for the
/// virtual force commanded at t, capped by the bound the controller applies (applied_force_bound);
/// nullopt without a wall or outside interaction mode.
std::optional<double> predicted_contact_force(const Scenario& sc, int64_t t_us);
/// How predicted_contact_force was made ("(K_p^r/K_p^v)|f_v| capped by ...").
std::string predicted_contact_force_note(const Scenario& sc, int64_t t_us);
/// The bound on the sustained contact force the controller applies at t [N] (0 = none): the
/// controller's rule, hil::control::applied_force_bound, on the parameters the harness gives it and
/// the ground station's force_limit_N in force at t.
double applied_force_bound(const Scenario& sc, int64_t t_us);

/// The closed form of the rest displacement after the pushes (docs/scenarios.md, "Metrics": integrating eq.
/// 20 over the push): Δ = I / (K_d^r + c + (K_p^r/K_p^v) K_d^v) along the push direction.
std::optional<double> predicted_rest_displacement(const Scenario& sc, const SeriesTable& series);
/// The same per world axis (an anchored axis does not move): the rest position after the push is the
/// position before it plus this offset.
std::optional<plant::Vec3> predicted_rest_offset(const Scenario& sc, const SeriesTable& series);

}  // namespace hil::harness
