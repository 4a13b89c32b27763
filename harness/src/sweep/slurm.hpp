// A sweep on a Slurm cluster: the job scripts `hil sweep FILE --submit slurm` writes, and what it
// reads back from sbatch and squeue/sacct.
//
// The output folder OUT (absolute; the only path of the submitting machine in the scripts):
//   OUT/input/                the sweep file and its scenario files (bundle.hpp)
//   OUT/slurm/array.sbatch    a job array, task K of N runs
//                               $HIL sweep OUT/input/<sweep file> --shard K/N --out OUT/shards/K
//                                 --jobs $SLURM_CPUS_PER_TASK --no-plots
//   OUT/slurm/report.sbatch   $HIL report OUT/shards --out OUT/report, submitted with
//                             --dependency=afterany:<array job> (so a shard that failed or was
//                             cancelled shows in the report as failed or missing runs)
//   OUT/slurm/shard-K.log, report.log   what the jobs print
//   OUT/shards/sweep.json     the sweep (sweep.json): the report names every run of a shard that
//                             never ran
//   OUT/report/               the merged report (summary.hpp)
// HIL is the hil executable the jobs run (default: hil on PATH). N is written into the array script,
// so `sbatch --array=K OUT/slurm/array.sbatch` runs shard K again.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hil::harness::sweep {

struct SlurmSpec {
  std::string sweep;        ///< the sweep's name (job names)
  std::string fingerprint;  ///< for the header
  std::string out;          ///< the output folder, absolute
  std::string sweep_rel;    ///< the sweep file below OUT/input/
  std::size_t runs = 0;
  std::size_t shards = 1;
  int cpus_per_task = 2;                 ///< the array's default --cpus-per-task
  std::vector<std::string> sbatch_args;  ///< more #SBATCH options, in both scripts (after the defaults)
  bool report_plots = true;              ///< false: hil report --no-plots
};

/// The reason `path` cannot appear in a script (#SBATCH lines take no quoting; % is Slurm's
/// filename pattern), or "" when it can.
std::string unsafe_in_script(std::string_view path);

/// The reason an --slurm-arg cannot be an #SBATCH line, or "".
std::string bad_sbatch_arg(std::string_view arg);

std::string array_script(const SlurmSpec& s);
std::string report_script(const SlurmSpec& s);

/// `s` as one word for sh ('...' with ' escaped).
std::string sh_quote(std::string_view s);

/// The job id in what `sbatch --parsable` printed ("123" or "123;cluster"), or nullopt.
std::optional<std::string> parse_job_id(std::string_view sbatch_stdout);

/// One line of squeue or sacct: a job or an array task.
struct JobLine {
  std::string id;           ///< "123" (a job), "123_4" (task 4 of array 123), "123_[5-7]" (pending tasks)
  std::string state;        ///< PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, ... (without "by <uid>")
  std::optional<int> exit;  ///< the job's exit status; -signal when killed by one
  std::string reason;       ///< squeue: why it is pending ("Dependency", "Resources", ...)
};

/// `squeue -h -r --states=all -j A,R -O JobArrayID:48,State:24,exit_code:12,Reason:64`.
/// The exit_code column is a wait(2) status (768 = exit 3).
std::vector<JobLine> parse_squeue(std::string_view text);
/// `sacct -n -P -X -j A,R -o JobID,State,ExitCode` (ExitCode "3:0" = exit 3, "0:9" = signal 9).
std::vector<JobLine> parse_sacct(std::string_view text);

/// A state after which the job does not run again.
bool is_final_state(std::string_view state);

/// Follows an array job (N tasks) and its report job through successive squeue/sacct answers.
class SlurmWatch {
 public:
  SlurmWatch(std::string array_id, std::size_t tasks, std::string report_id);
  /// One answer (every line of it). A task or job listed before and missing now keeps its last
  /// state; one that was pending then (cancelled before it ran) counts as CANCELLED.
  void update(const std::vector<JobLine>& lines);
  [[nodiscard]] bool report_done() const;
  /// The report job's final state and exit status, once done.
  [[nodiscard]] std::string report_state() const;
  [[nodiscard]] std::optional<int> report_exit() const;
  /// "shards 1 pending, 1 running, 1 done, 0 failed; report PENDING (Dependency)".
  [[nodiscard]] std::string line() const;
  [[nodiscard]] std::size_t failed_tasks() const;

 private:
  struct Seen {
    JobLine last;
    bool listed = false;  ///< in the newest answer
  };
  std::string array_id_, report_id_;
  std::size_t tasks_;
  std::map<std::size_t, Seen> task_;
  std::optional<Seen> report_;
  std::size_t pending_ranges_ = 0;  ///< tasks shown as a pending range in the newest answer
  [[nodiscard]] static std::string effective_state(const Seen& s);
};

}  // namespace hil::harness::sweep
