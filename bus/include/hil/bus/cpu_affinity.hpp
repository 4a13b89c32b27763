// CPU placement of the processes of a lockstep run.
//
// In lockstep both hil-plant and hil-controller busy-wait for each other's frames (simbus spin); each
// wants a CPU of its own for the whole run. Left to the scheduler, the controller is often woken
// onto the plant's CPU, and until the load balancer moves one of them (tens of milliseconds) every
// handoff costs a whole spin bound. hil run therefore pins the two to two CPUs it has reserved
// (docs/performance.md, "The defaults and why").
//
// A reservation is machine-wide and needs no clean-up: CPU k is held by binding the abstract Unix
// socket "hil-cpu-k" (Linux's abstract namespace: no file, released by the kernel when the holder
// exits, however it exits). Concurrent runs (ctest -j, hil sweep --jobs) thus never pin onto the same
// CPU; a run that finds too few free CPUs is not pinned.
#pragma once

#include <string>
#include <vector>

namespace hil::bus {

/// The CPUs this process may run on (sched_getaffinity), ascending.
std::vector<int> allowed_cpus();

/// The same list as text, "0,1" (for reports).
std::string cpu_list_text(const std::vector<int>& cpus);

/// Pins the calling process (all its threads created later) to `cpu` alone. Returns "" on success,
/// else a message naming the option `what` (e.g. "--cpu 3: this machine has CPUs 0..1").
std::string pin_to_cpu(int cpu, const std::string& what);

/// CPUs held for the lifetime of this object (see the header comment). Not copyable; movable.
class CpuReservation {
 public:
  CpuReservation() = default;
  ~CpuReservation();
  CpuReservation(CpuReservation&& o) noexcept;
  CpuReservation& operator=(CpuReservation&& o) noexcept;
  CpuReservation(const CpuReservation&) = delete;
  CpuReservation& operator=(const CpuReservation&) = delete;

  /// Tries to hold `count` CPUs from `candidates`, in the order given. All or nothing: on failure
  /// the returned reservation is empty and holds none.
  static CpuReservation take(int count, const std::vector<int>& candidates);

  [[nodiscard]] bool empty() const noexcept { return cpus_.empty(); }
  [[nodiscard]] const std::vector<int>& cpus() const noexcept { return cpus_; }
  void release() noexcept;

  /// The abstract socket name that holds CPU k (without the leading NUL).
  static std::string name_of(int cpu);

 private:
  std::vector<int> cpus_;
  std::vector<int> fds_;
};

}  // namespace hil::bus
