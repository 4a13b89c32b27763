// The files a run leaves in its folder, besides the processes' own:
//   bus.log        every frame of every bus (candump), written by the recorder
//   telemetry.csv  the plant's truth joined with the controller's state and the F/T readings
//   result.json    outcome, every metric, every expectation with its verdict, the processes' counters
//   junit.xml      one testcase per expectation, plus "run completed" and "record complete"
//   positions.png, forces.png   the paper's Figure 8/9-style plots
#pragma once

#include <string>
#include <vector>

#include "evaluate.hpp"
#include "fault_metrics.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// Health checks of the run itself, judged like expectations (they are testcases in junit.xml).
struct RunCheck {
  std::string name;
  bool pass = false;
  std::string detail;
};
/// "run completed" (or, when the scenario expects another end, "run ended as expected") and "record
/// complete".
std::vector<RunCheck> run_checks(const RunOutcome& run, const BusLogSummary& bus,
                                 const std::string& expect_end = "completed");

struct Report {
  const Scenario* scenario = nullptr;
  const RunOutcome* run = nullptr;
  const BusLogSummary* bus = nullptr;
  const Judgement* judgement = nullptr;
  std::vector<RunCheck> checks;
  std::vector<RunEvent> events;  ///< what happened when (fault_metrics.hpp), for result.json and the summary
  [[nodiscard]] bool pass() const;
};

void write_result_json(const Report& r, const std::string& path);
void write_junit_xml(const Report& r, const std::string& path);
/// Joins the truth rows with the decoded series (each sampled at the row's time: last value at or
/// before it, empty before the first).
void write_telemetry_csv(const SeriesTable& truth, const SeriesTable& decoded, const std::string& path);
/// Renders the plots; returns the PNG paths written (none without gnuplot; `note` says why).
std::vector<std::string> write_plots(const Report& r, const std::string& telemetry_csv, const std::string& dir,
                                     std::string& note);
/// The one-screen summary printed at the end of a run.
std::string summary_text(const Report& r, const std::string& out_dir);

}  // namespace hil::harness
