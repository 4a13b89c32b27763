#include "sweep/runner.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <optional>

#include "process.hpp"

namespace hil::harness::sweep {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<int> g_stop{0};

void on_signal(int sig) {
  g_stop.store(sig);
}

std::string mmss(double s) {
  if (!(s >= 0) || s > 360000) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

struct Active {
  std::size_t job;
  Child child;
  Clock::time_point t0;
};

}  // namespace

bool interrupted() {
  return g_stop.load() != 0;
}

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const RunnerOptions& opt, std::FILE* out) {
  g_stop.store(0);
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  std::vector<JobResult> res(jobs.size());
  std::vector<Active> active;
  const std::size_t width = std::max<std::size_t>(1, static_cast<std::size_t>(opt.jobs));
  std::size_t next = 0, done = 0, failed = 0;
  const auto t_start = Clock::now();
  auto last_draw = t_start - std::chrono::seconds(1);
  const int digits = static_cast<int>(std::to_string(jobs.size()).size());

  auto bar = [&]() {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
    const std::size_t total = jobs.size();
    constexpr int kWidth = 24;
    const int filled = total ? static_cast<int>(kWidth * done / total) : kWidth;
    std::string b = "  " + opt.title + " [" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
    char s[200];
    std::snprintf(s, sizeof s, "%zu/%zu runs, %zu failed, %zu running, %s elapsed, ETA %s", done, total,
                  failed, active.size(), mmss(elapsed).c_str(),
                  done > 0
                      ? mmss(elapsed / static_cast<double>(done) * static_cast<double>(total - done)).c_str()
                      : "--:--");
    return b + s;
  };
  auto draw = [&](bool force) {
    if (!opt.tty) return;
    const auto now = Clock::now();
    if (!force && now - last_draw < std::chrono::milliseconds(200)) return;
    last_draw = now;
    std::fprintf(out, "\r\033[K%s", bar().c_str());
    std::fflush(out);
  };
  auto finished = [&](std::size_t j) {
    ++done;
    if (res[j].exit != 0) ++failed;
    const std::string line = opt.describe ? opt.describe(j, res[j]) : jobs[j].id;
    if (opt.tty)
      std::fprintf(out, "\r\033[K  %s\n", line.c_str());
    else
      std::fprintf(out, "[%*zu/%zu] %s\n", digits, done, jobs.size(), line.c_str());
    std::fflush(out);
    draw(true);
  };

  while (done < jobs.size()) {
    if (g_stop.load() != 0) {
      for (auto& a : active) {
        const ExitInfo e = a.child.stop(5000);
        res[a.job].exit = e.signaled ? -e.signal : e.code;
        res[a.job].interrupted = true;
        res[a.job].wall_s = std::chrono::duration<double>(Clock::now() - a.t0).count();
      }
      active.clear();
      for (std::size_t j = next; j < jobs.size(); ++j) res[j].interrupted = true;
      break;
    }
    while (active.size() < width && next < jobs.size()) {
      const std::size_t j = next++;
      SpawnSpec spec;
      spec.exe = opt.exe;
      spec.args = jobs[j].args;
      spec.output_path = jobs[j].log_path;
      try {
        active.push_back({j, Child::spawn(spec), Clock::now()});
        res[j].started = true;
      } catch (const std::exception& e) {
        res[j].error = e.what();
        finished(j);
      }
    }
    for (std::size_t k = 0; k < active.size();) {
      const auto& e = active[k].child.poll();
      if (!e) {
        ++k;
        continue;
      }
      const std::size_t j = active[k].job;
      res[j].exit = e->signaled ? -e->signal : e->code;
      res[j].wall_s = std::chrono::duration<double>(Clock::now() - active[k].t0).count();
      active.erase(active.begin() + static_cast<std::ptrdiff_t>(k));
      finished(j);
    }
    draw(false);
    ::usleep(10000);
  }
  if (opt.tty) {
    std::fprintf(out, "\r\033[K%s\n", bar().c_str());
    std::fflush(out);
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return res;
}

}  // namespace hil::harness::sweep
