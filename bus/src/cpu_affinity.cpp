#include "hil/bus/cpu_affinity.hpp"

#include <sched.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <utility>

namespace hil::bus {

std::vector<int> allowed_cpus() {
  std::vector<int> out;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return out;
  for (int i = 0; i < CPU_SETSIZE; ++i)
    if (CPU_ISSET(i, &set)) out.push_back(i);
  return out;
}

std::string cpu_list_text(const std::vector<int>& cpus) {
  std::string s;
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    if (i > 0) s.push_back(',');
    s.append(std::to_string(cpus[i]));
  }
  return s;
}

std::string pin_to_cpu(int cpu, const std::string& what) {
  const long n = sysconf(_SC_NPROCESSORS_CONF);
  if (cpu < 0 || cpu >= n || cpu >= CPU_SETSIZE)
    return what + ": this machine has CPUs 0.." + std::to_string(n - 1);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    return what + ": sched_setaffinity: " + std::strerror(errno) +
           " (is the CPU in this process's allowed set, e.g. a cgroup cpuset?)";
  return "";
}

std::string CpuReservation::name_of(int cpu) {
  return "hil-cpu-" + std::to_string(cpu);
}

CpuReservation CpuReservation::take(int count, const std::vector<int>& candidates) {
  CpuReservation r;
  for (int cpu : candidates) {
    if (static_cast<int>(r.cpus_.size()) == count) break;
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) break;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string name = name_of(cpu);
    std::memcpy(a.sun_path + 1, name.data(), name.size());  // sun_path[0] == 0: abstract
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), len) != 0) {
      ::close(fd);  // EADDRINUSE: another run holds it
      continue;
    }
    r.cpus_.push_back(cpu);
    r.fds_.push_back(fd);
  }
  if (static_cast<int>(r.cpus_.size()) != count) r.release();
  return r;
}

void CpuReservation::release() noexcept {
  for (int fd : fds_) ::close(fd);
  fds_.clear();
  cpus_.clear();
}

CpuReservation::~CpuReservation() {
  release();
}

CpuReservation::CpuReservation(CpuReservation&& o) noexcept
    : cpus_(std::exchange(o.cpus_, {})), fds_(std::exchange(o.fds_, {})) {}

CpuReservation& CpuReservation::operator=(CpuReservation&& o) noexcept {
  if (this != &o) {
    release();
    cpus_ = std::exchange(o.cpus_, {});
    fds_ = std::exchange(o.fds_, {});
  }
  return *this;
}

}  // namespace hil::bus
