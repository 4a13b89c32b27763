// The merged report of many runs: `hil report DIR...` and the end of `hil sweep`.
//
// Input: folders searched recursively. A run folder holds result.json (hil run) and, when a sweep
// made it, sweep_run.json; a sweep's output folder holds sweep.json (metadata.hpp). Runs of a sweep
// are named by their sweep and id ("fig3_stiffness_ratio/0001-kpv14.4-seed8"), other runs by their
// folder (the DIR argument's name, then the path below it).
//
// Output, in the --out folder. The first three hold no time, wall-clock figure or absolute path, and
// rows are sorted by (sweep, run id), so the report of a sweep run in shards on many machines is byte
// for byte the report of the same sweep run in one go:
//   runs.csv    one row per run: run_id, sweep, scenario, seed, every parameter (by label), pass, end,
//               failed (what failed), every metric (metric:NAME) and every expectation (expect:NAME)
//   junit.xml   one testsuite per run (a testcase per run check and expectation), one per sweep
//               ("SWEEP (sweep)": every run present, then each sweep check)
//   checks.csv  the sweep checks: sweep, check, judged, pass, value, detail
//   timing.csv  wall time and real-time factor per run (these differ from run to run)
//   GROUP_positions.png, GROUP_forces.png   overlays of every run of a sweep (or of a scenario):
//               vehicle (solid) and virtual mass (dashed) along the plot axis; the force column
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sweep/checks.hpp"
#include "sweep/metadata.hpp"

namespace hil::harness::sweep {

struct RunItem {
  std::string name;
  std::optional<double> value;
  bool pass = false;
  std::string detail;
};

struct RunRecord {
  std::string sweep;  ///< empty: a run not made by a sweep
  std::string fingerprint;
  std::string id;
  std::string scenario;
  std::optional<uint64_t> seed;
  std::vector<std::pair<std::string, std::string>> params;  ///< label, value text
  bool has_result = false;
  bool pass = false;
  std::string end;                    ///< result.json's outcome.end, or "no result"
  std::vector<RunItem> checks;        ///< the run's own health checks (run completed, record complete)
  std::vector<RunItem> expectations;  ///< every expectation with its value and verdict
  std::vector<RunItem> metrics;       ///< every built-in metric computed (detail = how)
  std::optional<int> hil_run_exit;    ///< sweep runs: the exit of hil run
  double wall_s = 0.0;
  double real_time_factor = 0.0;
  std::string folder;  ///< on disk (telemetry for the plots); never written to the compared files
  [[nodiscard]] std::string full_id() const { return sweep.empty() ? id : sweep + "/" + id; }
  /// Names of what failed ("run completed", an expectation's name, "no result.json (hil run exit 2)").
  [[nodiscard]] std::vector<std::string> failures() const;
};

struct Collection {
  std::vector<RunRecord> runs;    ///< sorted by (sweep, id)
  std::vector<SweepInfo> sweeps;  ///< sorted by name
};

/// Reads one run folder; `plain_id` names it when it holds no sweep_run.json. Throws InputError when
/// result.json or sweep_run.json is unreadable, or when the folder holds neither.
RunRecord read_run_folder(const std::string& folder, const std::string& plain_id);

/// Every run folder and sweep.json under `dirs`. Throws InputError: a folder that does not exist, an
/// unreadable file, the same run twice, one sweep in two versions (fingerprints), neither a run nor a
/// sweep.json.
Collection collect(const std::vector<std::string>& dirs);

/// Sorts, and checks for the same run twice and sweeps in two versions. Throws InputError.
Collection assemble(std::vector<RunRecord> runs, std::vector<SweepInfo> sweeps);

struct SweepVerdict {
  std::string sweep;
  std::size_t present = 0;
  std::size_t expected = 0;  ///< run ids sweep.json lists (0: sweep.json not found)
  std::vector<std::string> missing;
  bool judged = false;  ///< the checks were judged (every run present)
  std::vector<CheckResult> checks;
};

struct SummaryOptions {
  std::string out_dir;
  /// The runs of one shard: a sweep with runs missing is not judged, and that is not a failure.
  bool partial = false;
  bool plots = true;
};

struct Summary {
  std::size_t runs = 0;
  std::size_t failed_runs = 0;
  std::size_t failed_checks = 0;  ///< sweep checks that failed (or could not be judged, unless partial)
  std::vector<SweepVerdict> sweeps;
  std::vector<std::string> files;  ///< written
  std::vector<std::string> notes;  ///< plots not drawn, and why
  [[nodiscard]] bool pass() const { return failed_runs == 0 && failed_checks == 0; }
};

/// Judges the sweep checks and writes the report files. Throws std::runtime_error when a file cannot
/// be written.
Summary write_summary(const Collection& c, const SummaryOptions& opt);

/// The summary for the terminal: failed runs with what failed, the sweep checks, the totals.
std::string summary_text(const Summary& s, const Collection& c);

}  // namespace hil::harness::sweep
