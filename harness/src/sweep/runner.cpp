#include "sweep/runner.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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

// The jobs at work, their results so far and the progress line.
class Pool {
 public:
  Pool(const std::vector<Job>& jobs, const RunnerOptions& opt, std::FILE* out)
      : jobs_(jobs),
        opt_(opt),
        out_(out),
        res_(jobs.size()),
        width_(std::max<std::size_t>(1, static_cast<std::size_t>(opt.jobs))),
        t_start_(Clock::now()),
        last_draw_(t_start_ - std::chrono::seconds(1)),
        digits_(static_cast<int>(std::to_string(jobs.size()).size())) {}

  [[nodiscard]] bool all_done() const { return done_ >= jobs_.size(); }
  std::vector<JobResult>& results() { return res_; }

  /// Stops the running jobs and marks them and those not started as interrupted.
  void stop_all() {
    for (auto& a : active_) {
      const ExitInfo e = a.child.stop(5000);
      res_[a.job].exit = e.signaled ? -e.signal : e.code;
      res_[a.job].interrupted = true;
      res_[a.job].wall_s = std::chrono::duration<double>(Clock::now() - a.t0).count();
    }
    active_.clear();
    for (std::size_t j = next_; j < jobs_.size(); ++j) res_[j].interrupted = true;
  }

  /// Starts jobs until `width` run.
  void start_more() {
    while (active_.size() < width_ && next_ < jobs_.size()) {
      const std::size_t j = next_++;
      SpawnSpec spec;
      spec.exe = opt_.exe;
      spec.args = jobs_[j].args;
      spec.output_path = jobs_[j].log_path;
      try {
        active_.push_back({j, Child::spawn(spec), Clock::now()});
        res_[j].started = true;
      } catch (const std::exception& e) {
        res_[j].error = e.what();
        finished(j);
      }
    }
  }

  /// Collects the jobs that ended.
  void reap() {
    for (std::size_t k = 0; k < active_.size();) {
      const auto& e = active_[k].child.poll();
      if (!e) {
        ++k;
        continue;
      }
      const std::size_t j = active_[k].job;
      res_[j].exit = e->signaled ? -e->signal : e->code;
      res_[j].wall_s = std::chrono::duration<double>(Clock::now() - active_[k].t0).count();
      active_.erase(active_.begin() + static_cast<std::ptrdiff_t>(k));
      finished(j);
    }
  }

  void draw(bool force) {
    if (!opt_.tty) return;
    const auto now = Clock::now();
    if (!force && now - last_draw_ < std::chrono::milliseconds(200)) return;
    last_draw_ = now;
    std::fprintf(out_, "\r\033[K%s", bar().c_str());
    std::fflush(out_);
  }

  /// The last progress line, kept on the terminal.
  void end_line() {
    if (!opt_.tty) return;
    std::fprintf(out_, "\r\033[K%s\n", bar().c_str());
    std::fflush(out_);
  }

 private:
  std::string bar() const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start_).count();
    const std::size_t total = jobs_.size();
    constexpr int kWidth = 24;
    const int filled = total ? static_cast<int>(kWidth * done_ / total) : kWidth;
    std::string b = "  " + opt_.title + " [" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
    char s[200];
    std::snprintf(
        s, sizeof s, "%zu/%zu runs, %zu failed, %zu running, %s elapsed, ETA %s", done_, total, failed_,
        active_.size(), mmss(elapsed).c_str(),
        done_ > 0 ? mmss(elapsed / static_cast<double>(done_) * static_cast<double>(total - done_)).c_str()
                  : "--:--");
    return b + s;
  }

  void finished(std::size_t j) {
    ++done_;
    if (res_[j].exit != 0) ++failed_;
    const std::string line = opt_.describe ? opt_.describe(j, res_[j]) : jobs_[j].id;
    if (opt_.tty)
      std::fprintf(out_, "\r\033[K  %s\n", line.c_str());
    else
      std::fprintf(out_, "[%*zu/%zu] %s\n", digits_, done_, jobs_.size(), line.c_str());
    std::fflush(out_);
    draw(true);
  }

  const std::vector<Job>& jobs_;
  const RunnerOptions& opt_;
  std::FILE* out_;
  std::vector<JobResult> res_;
  std::vector<Active> active_;
  std::size_t width_;
  std::size_t next_ = 0, done_ = 0, failed_ = 0;
  Clock::time_point t_start_, last_draw_;
  int digits_;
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

  Pool pool(jobs, opt, out);
  while (!pool.all_done()) {
    if (g_stop.load() != 0) {
      pool.stop_all();
      break;
    }
    pool.start_more();
    pool.reap();
    pool.draw(false);
    ::usleep(10000);
  }
  pool.end_line();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return std::move(pool.results());
}

}  // namespace hil::harness::sweep
