// The files a run leaves in its folder, besides the processes' own:
//   bus.log        every frame of every bus (candump), written by the recorder
//   telemetry.csv  the plant's truth joined with the controller's state and the F/T readings
//   result.json    outcome, every metric, every expectation with its verdict, the processes' counters
//   junit.xml      one testcase per expectation, plus "run completed" and "record complete"
//   positions.png, forces.png   the paper's Figure 8/9-style plots
#pragma once

#include <string>
#include <vector>

#include "bus_accounting.hpp"
#include "evaluate.hpp"
#include "fault_metrics.hpp"
#include "plot.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// Health checks of the run itself, judged like expectations (they are testcases in junit.xml).
struct RunCheck {
  std::string name;
  bool pass = false;
  std::string detail;
  /// A failed check that is an error of the run rather than a verdict on it (a process crashed,
  /// hung or stalled, the run could not be set up): JUnit <error>, not <failure>.
  bool error = false;
  double time_s = 0.0;  ///< wall time the check stands for (JUnit testcase time)
};
/// "run completed" (or, when the scenario expects another end, "run ended as expected") and "record
/// complete": nothing lost by the recorder, bus.log readable; and, with `accounting`, every frame a
/// process sent recorded, nothing lost at a receiver, no lockstep resend (what `accounting`,
/// bus_accounting.hpp, found).
std::vector<RunCheck> run_checks(const RunOutcome& run, const BusLogSummary& bus,
                                 const std::string& expect_end = "completed",
                                 const RunAccounting* accounting = nullptr);

struct Report {
  const Scenario* scenario = nullptr;
  const RunOutcome* run = nullptr;
  const BusLogSummary* bus = nullptr;
  const Judgement* judgement = nullptr;
  const RunAccounting* accounting = nullptr;  ///< null: not accounted (result.json says so)
  std::vector<RunCheck> checks;
  std::vector<RunEvent> events;  ///< what happened when (fault_metrics.hpp), for result.json and the summary
  [[nodiscard]] bool pass() const;
};

void write_result_json(const Report& r, const std::string& path);
void write_junit_xml(const Report& r, const std::string& path);
/// Joins the truth rows with the decoded series (each sampled at the row's time: last value at or
/// before it, empty before the first).
void write_telemetry_csv(const SeriesTable& truth, const SeriesTable& decoded, const std::string& path);
/// The table telemetry.csv holds, restricted to `columns` (names of its header; "t_s" is the time
/// in seconds), as records of columns.size() doubles, one per truth row: truth values as they are,
/// decoded series sampled at the row's time (last value at or before it; NaN before the first, and
/// for a name in neither table). Empty without truth rows.
[[nodiscard]] std::vector<double> telemetry_records(const SeriesTable& truth, const SeriesTable& decoded,
                                                    const std::vector<std::string>& columns);
/// The plots of a run (positions.png, forces.png), in two halves so that the caller writes its
/// reports while gnuplot draws: start_plots takes the plotted columns from the same joined table as
/// write_telemetry_csv (truth rows, decoded series sampled at each row's time) and starts gnuplot;
/// finish_plots waits and returns the PNG paths written (none without gnuplot; `note` says why).
struct PendingPlots {
  plot::Rendering rendering;
  std::vector<std::string> png_paths;
  std::string data_path;  ///< the binary data gnuplot reads (removed by finish_plots)
  std::string note;
};
[[nodiscard]] PendingPlots start_plots(const Report& r, const SeriesTable& truth, const SeriesTable& decoded,
                                       const std::string& dir);
std::vector<std::string> finish_plots(PendingPlots& p, std::string& note);
/// The one-screen summary printed at the end of a run.
std::string summary_text(const Report& r, const std::string& out_dir);

}  // namespace hil::harness
