// hil sweep FILE --submit slurm: writes the sweep's inputs and its two job scripts into the output
// folder (slurm.hpp has the layout), submits the job array and the report job after it
// (sbatch --parsable; the report with --dependency=afterany:<array>), prints the job ids and where
// the report will be, and with --wait follows both jobs (squeue, else sacct) until the report ends.
//
// Exit: 0 submitted (with --wait: the report passed: every run and sweep check, every run present);
// 1 with --wait: the report failed or never ran; 2 bad input, sbatch missing or refusing (then
// nothing is left in the output folder and nothing stays submitted).
#pragma once

#include <string>
#include <vector>

#include "sweep/expand.hpp"
#include "sweep/sweep_file.hpp"

namespace hil::harness::sweep {

struct SubmitOptions {
  std::string out;                       ///< the output folder (made absolute)
  std::size_t shards = 0;                ///< 0: one per run, at most kDefaultMaxShards
  std::vector<std::string> sbatch_args;  ///< --slurm-arg, each one #SBATCH line of both scripts
  bool wait = false;
  bool scripts_only = false;  ///< write everything, submit nothing (print the sbatch commands)
  bool plots = true;          ///< the report's overlay plots
  std::string hil_exe;        ///< what the jobs run: $HIL of the submitting environment, else this hil
  double poll_s = 2.0;        ///< --wait: squeue every this many seconds
};

/// Shards when --shards is not given: one per run, at most this many.
inline constexpr std::size_t kDefaultMaxShards = 100;

/// Runs the submission; returns the exit status. Prints to stdout (ids, report) and stderr (progress).
int submit_to_slurm(const SweepSpec& spec, const Expansion& ex, const SubmitOptions& opt);

}  // namespace hil::harness::sweep
