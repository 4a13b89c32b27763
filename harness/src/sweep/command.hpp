// Running a short-lived command and capturing what it prints (sbatch, squeue, sacct, scancel for
// `hil sweep --submit slurm`). The command is looked up on PATH; its standard input is /dev/null.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hil::harness::sweep {

struct CommandResult {
  bool started = false;  ///< false: not found on PATH or could not be started (see error)
  bool timed_out = false;
  int exit = -1;  ///< exit status, or -signal
  std::string out, err;
  std::string error;  ///< why it did not start
  [[nodiscard]] bool ok() const { return started && !timed_out && exit == 0; }
  /// "exit 1", "killed by signal 9", "timed out after 60 s", "not found on PATH"
  [[nodiscard]] std::string describe() const;
};

/// The full path of `name` found on PATH (a name with a '/' is returned as it is when executable);
/// "" when there is none.
std::string find_on_path(const std::string& name);

/// Runs argv (argv[0] looked up on PATH) with this process's environment plus (or replaced by) `env`,
/// and waits for it, at most timeout_s seconds (then SIGKILL). Never throws; each output is kept up
/// to 1 MiB.
CommandResult run_command(const std::vector<std::string>& argv, double timeout_s,
                          const std::vector<std::pair<std::string, std::string>>& env = {});

}  // namespace hil::harness::sweep
