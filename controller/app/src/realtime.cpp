#include "hil/controller_node/realtime.hpp"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hil/bus/cpu_affinity.hpp"

namespace hil::controller_node {
namespace {

std::string limit_text(rlim_t v) {
  return v == RLIM_INFINITY ? "unlimited" : std::to_string(v);
}

}  // namespace

std::string apply_realtime(const RealtimeOptions& o) {
  if (o.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      spdlog::info("memory locked (mlockall MCL_CURRENT | MCL_FUTURE)");
    } else {
      const int err = errno;
      rlimit lim{};
      getrlimit(RLIMIT_MEMLOCK, &lim);
      spdlog::warn(
          "memory NOT locked: mlockall: {} (RLIMIT_MEMLOCK soft {} / hard {} bytes; raise it, e.g. "
          "systemd LimitMEMLOCK=infinity or ulimit -l unlimited, or run with CAP_IPC_LOCK); going on "
          "unlocked",
          std::strerror(err), limit_text(lim.rlim_cur), limit_text(lim.rlim_max));
    }
  }
  if (o.cpu) {
    if (std::string err = bus::pin_to_cpu(*o.cpu, "--cpu " + std::to_string(*o.cpu)); !err.empty())
      return err;
    spdlog::info("pinned to CPU {}", *o.cpu);
  }
  if (o.rt_priority) {
    const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    if (*o.rt_priority < lo || *o.rt_priority > hi)
      return "--rt-priority " + std::to_string(*o.rt_priority) + ": SCHED_FIFO priorities are " +
             std::to_string(lo) + ".." + std::to_string(hi);
    sched_param p{};
    p.sched_priority = *o.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      const int err = errno;
      rlimit lim{};
      getrlimit(RLIMIT_RTPRIO, &lim);
      std::string msg = "--rt-priority " + std::to_string(*o.rt_priority) +
                        ": sched_setscheduler(SCHED_FIFO): " + std::strerror(err);
      if (err == EPERM)
        msg += " (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= " + std::to_string(*o.rt_priority) +
               "; RLIMIT_RTPRIO is " + limit_text(lim.rlim_cur) +
               ": run as root, setcap cap_sys_nice+ep on the binary, or systemd "
               "LimitRTPRIO=)";
      return msg;
    }
    spdlog::info("scheduling SCHED_FIFO at priority {}", *o.rt_priority);
  }
  return "";
}

}  // namespace hil::controller_node
