// Running a sweep's runs in parallel on this machine: each run is one child `hil run` process.
//
// Why processes and not threads calling execute_run(): a run's crash, hang or leak stays inside its
// own process and never touches the others; execute_run() sets HIL_SIMBUS_SCOPE in its process's
// environment, which threads would share. Each `hil run` makes its own private simbus scope
// ("run-<pid>-<random>"): two live processes never share a pid, so parallel runs on one machine
// cannot meet on a bus (tests/harness/sweep checks it with byte-identical logs of parallel copies).
//
// At most `jobs` children at a time, started in the order given; a run that fails (any exit) never
// stops the others. SIGINT/SIGTERM stop the running children (SIGTERM, which `hil run` turns into a
// clean stop of its own processes) and start no more.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace hil::harness::sweep {

struct Job {
  std::string id;
  std::vector<std::string> args;  ///< argv[1..] of the program
  std::string log_path;           ///< stdout and stderr of the child
};

struct JobResult {
  bool started = false;
  bool interrupted = false;  ///< stopped by the runner on SIGINT/SIGTERM, or never started because of it
  int exit = -1;             ///< exit status, or -signal
  double wall_s = 0.0;
  std::string error;  ///< could not start
};

struct RunnerOptions {
  std::string exe;  ///< the program every job runs (hil itself)
  int jobs = 1;
  bool tty = false;   ///< a progress bar (redrawn on one line) instead of one line per finished run
  std::string title;  ///< shown with the progress
  /// Called when a job ends; returns the line to print for it ("PASS 0003-...", "FAIL ...: why").
  std::function<std::string(std::size_t job, const JobResult&)> describe;
};

/// Runs every job; returns one result per job (same order). Progress goes to `out`.
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const RunnerOptions& opt, std::FILE* out);

/// True once SIGINT or SIGTERM arrived during run_jobs().
bool interrupted();

}  // namespace hil::harness::sweep
