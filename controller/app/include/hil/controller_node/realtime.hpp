// Real-time set-up of the hil-controller process on the vehicle (before the event loop starts):
//   --rt-priority N   SCHED_FIFO at priority N (1..99) through sched_setscheduler(0, ...). Needs
//                     CAP_SYS_NICE or an RLIMIT_RTPRIO >= N (systemd: LimitRTPRIO=); without it the
//                     start fails with a message saying so (exit 2): a controller that was asked to
//                     run real-time never silently runs without it.
//   --cpu K           sched_setaffinity to CPU K alone (exit 2 if K does not exist or is not allowed).
//   --lock-memory     mlockall(MCL_CURRENT | MCL_FUTURE): no page fault of the control path ever waits
//                     for the disk. If RLIMIT_MEMLOCK forbids it (systemd: LimitMEMLOCK=infinity), a
//                     warning names the limit and the controller runs on unlocked.
// Each step logs what it did. Nothing here runs per frame.
#pragma once

#include <optional>
#include <string>

namespace hil::controller_node {

struct RealtimeOptions {
  std::optional<int> rt_priority;
  std::optional<int> cpu;
  bool lock_memory = false;
};

/// Applies the options; returns "" on success, else the error message (the caller exits 2).
/// Warnings (memory lock refused) go to the log.
[[nodiscard]] std::string apply_realtime(const RealtimeOptions& options);

}  // namespace hil::controller_node
