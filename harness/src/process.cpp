#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace hil::harness {

std::string ExitInfo::describe() const {
  if (!signaled) return "exit " + std::to_string(code);
  const char* name = sigabbrev_np(signal);
  return std::string("killed by SIG") + (name ? name : std::to_string(signal).c_str());
}

Child Child::spawn(const SpawnSpec& spec) {
  if (access(spec.exe.c_str(), X_OK) != 0)
    throw std::runtime_error("cannot run " + spec.exe + ": " + std::strerror(errno));
  // Everything the child needs is prepared before fork(): after it only async-signal-safe calls.
  std::vector<std::string> argv_s{spec.exe};
  argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
  if (spdlog::should_log(spdlog::level::debug)) {  // -v: the exact command line of each child
    std::string line;
    for (const std::string& a : argv_s) line += (line.empty() ? "" : " ") + a;
    spdlog::debug("starting {}{}", line,
                  spec.output_path.empty() ? "" : " (output in " + spec.output_path + ")");
  }
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    const std::string key = kv.substr(0, kv.find('='));
    bool replaced = false;
    for (const auto& [k, v] : spec.env) replaced = replaced || k == key;
    if (!replaced) env_s.push_back(kv);
  }
  for (const auto& [k, v] : spec.env) env_s.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  int out_fd = -1;
  if (!spec.output_path.empty()) {
    out_fd = ::open(spec.output_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (out_fd < 0) throw std::runtime_error("cannot open " + spec.output_path + ": " + std::strerror(errno));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    if (out_fd >= 0) ::close(out_fd);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl
    if (out_fd >= 0) {
      dup2(out_fd, STDOUT_FILENO);
      dup2(out_fd, STDERR_FILENO);
    }
    if (spec.pass_fd >= 0) {
      if (spec.pass_fd == 3) {
        const int fl = fcntl(3, F_GETFD);
        fcntl(3, F_SETFD, fl & ~FD_CLOEXEC);
      } else {
        dup2(spec.pass_fd, 3);
      }
    }
    if (spec.nice != 0) (void)::nice(spec.nice);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  if (out_fd >= 0) ::close(out_fd);
  Child c;
  c.pid_ = pid;
  // A descriptor that becomes readable when the child exits (Linux 5.3+), so waits end at once; -1
  // where the kernel has none (waits then poll every few ms).
  c.pidfd_ = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  return c;
}

Child::Child(Child&& o) noexcept : pid_(o.pid_), pidfd_(o.pidfd_), exit_(o.exit_) {
  o.pid_ = -1;
  o.pidfd_ = -1;
}

Child& Child::operator=(Child&& o) noexcept {
  if (this != &o) {
    if (running()) (void)stop(0);
    close_pidfd();
    pid_ = o.pid_;
    pidfd_ = o.pidfd_;
    exit_ = o.exit_;
    o.pid_ = -1;
    o.pidfd_ = -1;
  }
  return *this;
}

void Child::close_pidfd() noexcept {
  if (pidfd_ >= 0) ::close(pidfd_);
  pidfd_ = -1;
}

bool wait_for_any_exit(std::initializer_list<const Child*> children, int64_t timeout_us) {
  pollfd fds[8];
  nfds_t n = 0;
  bool all_have_fd = true;
  for (const Child* c : children) {
    if (c == nullptr || !c->running()) continue;
    if (c->pidfd_ < 0) {
      all_have_fd = false;
      continue;
    }
    if (n < 8) fds[n++] = {c->pidfd_, POLLIN, 0};
  }
  if (!all_have_fd) {  // no pidfd: look again in 2 ms at the latest
    ::usleep(static_cast<useconds_t>(std::min<int64_t>(timeout_us, 2000)));
    return false;
  }
  if (n == 0) {  // nothing running: just the timeout
    ::usleep(static_cast<useconds_t>(timeout_us));
    return false;
  }
  const timespec ts{static_cast<time_t>(timeout_us / 1'000'000),
                    static_cast<long>(timeout_us % 1'000'000) * 1000};
  return ::ppoll(fds, n, &ts, nullptr) > 0;
}

namespace {
void set_usage(ExitInfo& e, const rusage& ru) {
  e.user_s = static_cast<double>(ru.ru_utime.tv_sec) + static_cast<double>(ru.ru_utime.tv_usec) * 1e-6;
  e.sys_s = static_cast<double>(ru.ru_stime.tv_sec) + static_cast<double>(ru.ru_stime.tv_usec) * 1e-6;
  e.max_rss_kb = ru.ru_maxrss;
}
}  // namespace

Child::~Child() {
  if (running()) (void)stop(0);
  close_pidfd();
}

const std::optional<ExitInfo>& Child::poll() {
  if (pid_ <= 0 || exit_) return exit_;
  int st = 0;
  rusage ru{};
  const pid_t r = wait4(pid_, &st, WNOHANG, &ru);
  if (r == pid_) {
    ExitInfo e;
    set_usage(e, ru);
    if (WIFSIGNALED(st)) {
      e.signaled = true;
      e.signal = WTERMSIG(st);
    } else {
      e.code = WEXITSTATUS(st);
    }
    exit_ = e;
  }
  return exit_;
}

const std::optional<ExitInfo>& Child::wait_for(int64_t timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!poll()) {
    const auto left =
        std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    (void)wait_for_any_exit({this}, std::min<int64_t>(left.count(), 100'000));
  }
  return exit_;
}

void Child::signal(int sig) const {
  if (pid_ > 0 && !exit_) ::kill(pid_, sig);
}

ExitInfo Child::stop(int64_t grace_ms) {
  if (!running()) return exit_.value_or(ExitInfo{});
  signal(SIGTERM);
  signal(SIGCONT);  // a stopped process handles its SIGTERM only once it runs again
  if (grace_ms > 0 && wait_for(grace_ms)) return *exit_;
  signal(SIGKILL);
  int st = 0;
  rusage ru{};
  while (wait4(pid_, &st, 0, &ru) < 0 && errno == EINTR) {
  }
  if (!exit_) {
    ExitInfo e;
    set_usage(e, ru);
    e.signaled = WIFSIGNALED(st);
    e.signal = e.signaled ? WTERMSIG(st) : 0;
    e.code = e.signaled ? 0 : WEXITSTATUS(st);
    exit_ = e;
  }
  return *exit_;
}

std::string find_program(const std::string& name, const std::string& build_subdir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = self.parent_path();
    for (const fs::path& p : {dir / name, dir.parent_path() / build_subdir / name})
      if (access(p.c_str(), X_OK) == 0) return p.string();
  }
  if (const char* path = std::getenv("PATH")) {
    std::string_view ps(path);
    while (!ps.empty()) {
      const auto c = ps.find(':');
      const fs::path p = fs::path(std::string(ps.substr(0, c))) / name;
      if (access(p.c_str(), X_OK) == 0) return p.string();
      if (c == std::string_view::npos) break;
      ps.remove_prefix(c + 1);
    }
  }
  return "";
}

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

}  // namespace hil::harness
