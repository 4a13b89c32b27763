// Child processes of a run: started with their output in files, supervised, never orphaned.
//
// Each child runs in its own process group (so a terminal's Ctrl-C reaches only `hil`, which then
// stops the children in order) and with PR_SET_PDEATHSIG = SIGKILL (so a killed harness takes its
// children with it). The destructor of a still-running Child kills and reaps it.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hil::harness {

struct SpawnSpec {
  std::string exe;                                       ///< path of the program
  std::vector<std::string> args;                         ///< argv[1..]
  std::vector<std::pair<std::string, std::string>> env;  ///< added to (or replacing in) the environment
  std::string output_path;  ///< stdout and stderr go here (appended); empty: inherit
  int pass_fd = -1;         ///< if >= 0, the child gets this descriptor as fd 3
  int nice = 0;             ///< added to the child's nice value before exec (> 0: lower priority)
};

/// How a process ended.
struct ExitInfo {
  bool signaled = false;
  int code = 0;    ///< exit status when !signaled
  int signal = 0;  ///< terminating signal when signaled
  // Resource use of the process from wait4(2) (its own, not its children's).
  double user_s = 0.0;  ///< CPU time in user mode
  double sys_s = 0.0;   ///< CPU time in the kernel
  long max_rss_kb = 0;  ///< peak resident set size [KiB]
  [[nodiscard]] bool ok() const { return !signaled && code == 0; }
  [[nodiscard]] std::string describe() const;  ///< "exit 0", "exit 3", "killed by SIGSEGV"
};

class Child {
 public:
  Child() = default;
  /// Starts the program. Throws std::runtime_error naming it when it cannot be started.
  static Child spawn(const SpawnSpec& spec);
  Child(Child&& o) noexcept;
  Child& operator=(Child&& o) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child();

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running() const { return pid_ > 0 && !exit_; }
  [[nodiscard]] const std::optional<ExitInfo>& exit_info() const { return exit_; }
  /// Reaps the process if it has ended; returns its exit once known.
  const std::optional<ExitInfo>& poll();
  /// Waits up to timeout_ms for the process to end (woken by its exit; see wait_for_any_exit).
  const std::optional<ExitInfo>& wait_for(int64_t timeout_ms);
  /// Sends a signal if still running.
  void signal(int sig) const;
  /// SIGTERM, wait up to grace_ms, then SIGKILL and reap. Returns the exit.
  ExitInfo stop(int64_t grace_ms);

 private:
  friend bool wait_for_any_exit(std::initializer_list<const Child*> children, int64_t timeout_us);
  void close_pidfd() noexcept;
  pid_t pid_ = -1;
  int pidfd_ = -1;  ///< pidfd_open(2) of the child, -1 if the kernel has none
  std::optional<ExitInfo> exit_;
};

/// Sleeps until one of the running children exits or timeout_us passes; true if one exited (reap it
/// with poll()). Without pidfds (kernels before 5.3) it sleeps min(timeout, 2 ms) and returns false.
bool wait_for_any_exit(std::initializer_list<const Child*> children, int64_t timeout_us);

/// Finds a sibling program: next to the running executable, then in ../<subdir>/ of it (the build
/// tree layout), then on PATH. Returns "" when not found.
std::string find_program(const std::string& name, const std::string& build_subdir);

/// The number of CPUs this process may run on (sched_getaffinity), at least 1.
int available_cores();

}  // namespace hil::harness
