#include "plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

extern char** environ;

namespace hil::harness::plot {

namespace {

struct RunResult {
  bool started = false;
  int exit_code = -1;
  std::string err;
};

// A gnuplot child that has its whole script on stdin (stdin closed) and is still running.
struct Started {
  pid_t pid = -1;
  int err_fd = -1;  // its stderr
  RunResult r;      // started / err when it could not start
};

// Starts `gnuplot` (found on PATH) with `input` on its stdin. The scripts are a few kB, far less
// than a pipe holds, so the write returns while gnuplot still reads.
Started start_gnuplot(const std::string& input) {
  Started s;
  int in_pipe[2], err_pipe[2];
  if (pipe2(in_pipe, O_CLOEXEC) != 0) return s;
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(in_pipe[0]);
    close(in_pipe[1]);
    return s;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_pipe[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  const int rc = posix_spawnp(&s.pid, "gnuplot", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  close(in_pipe[0]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(in_pipe[1]);
    close(err_pipe[0]);
    s.r.err = std::string("cannot start gnuplot: ") + std::strerror(rc);
    return s;
  }
  s.r.started = true;
  s.err_fd = err_pipe[0];
  const char* p = input.data();
  size_t left = input.size();
  while (left > 0) {
    const ssize_t n = write(in_pipe[1], p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;  // gnuplot died; its stderr says why
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  close(in_pipe[1]);
  return s;
}

// Collects the stderr of a started gnuplot and waits for it to exit.
RunResult finish_gnuplot(Started& s) {
  if (!s.r.started) return s.r;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(s.err_fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    s.r.err.append(buf, static_cast<size_t>(n));
  }
  close(s.err_fd);
  int status = 0;
  while (waitpid(s.pid, &status, 0) < 0 && errno == EINTR) {
  }
  s.r.exit_code =
      WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return s.r;
}

// Runs `gnuplot` with `input` on its stdin; collects its stderr.
RunResult run_gnuplot(const std::string& input) {
  Started s = start_gnuplot(input);
  return finish_gnuplot(s);
}

}  // namespace

std::string quote(std::string_view s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "''";
    else
      out += c;
  }
  return out + "'";
}

std::string script(const Figure& fig, std::string_view terminal, const std::string& output_path) {
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line, "set terminal %.*s size %d,%d%s\n", static_cast<int>(terminal.size()),
                terminal.data(), fig.width_px, fig.height_px,
                terminal == "pngcairo" ? " noenhanced font 'Sans,10'" : "");
  s += line;
  s += "set output " + quote(output_path) + "\n";
  s += "set datafile separator ','\nset grid\n";
  s += "set key inside right top samplen 2 spacing 0.9 box opaque width 1\n";
  // Margins in pixels turned into screen fractions: room for the tick labels and the y label on the
  // left, the figure title on top, the x tick labels and x label at the bottom.
  const double w = std::max(fig.width_px, 100), h = std::max(fig.height_px, 100);
  const double left = 80.0 / w, right = 1.0 - 20.0 / w, bottom = 50.0 / h, top = 1.0 - 35.0 / h;
  const double gap = 12.0 / h;
  std::snprintf(line, sizeof line,
                "set multiplot layout %zu,1 margins %.4f,%.4f,%.4f,%.4f spacing 0,%.4f title %s\n",
                fig.panels.size(), left, right, bottom, top, gap, quote(fig.title).c_str());
  s += line;
  if (fig.x_range) {
    std::snprintf(line, sizeof line, "set xrange [%.17g:%.17g]\n", fig.x_range->first, fig.x_range->second);
    s += line;
  } else {
    s += "set autoscale xfix\n";
  }
  for (size_t k = 0; k < fig.panels.size(); ++k) {
    const Panel& p = fig.panels[k];
    const bool bottom_panel = k + 1 == fig.panels.size();
    s += "set label 1 " + quote(p.title) + " at graph 0.01, graph 0.93 left front\n";
    s += "set ylabel " + quote(p.y_label) + "\n";
    if (bottom_panel)
      s += "set format x '%g'\nset xlabel " + quote(p.x_label) + "\n";
    else
      s += "set format x ''\nunset xlabel\n";
    if (p.y_range) {
      std::snprintf(line, sizeof line, "set yrange [%.17g:%.17g]\nset offsets 0, 0, 0, 0\n", p.y_range->first,
                    p.y_range->second);
      s += line;
    } else {
      // Headroom above the data for the panel's title and key, so that neither hides a line.
      std::snprintf(line, sizeof line, "set autoscale y\nset offsets 0, 0, graph %.2f, graph 0.03\n",
                    p.key ? 0.12 + 0.07 * static_cast<double>(p.series.size()) : 0.1);
      s += line;
    }
    s += p.key ? "set key\n" : "unset key\n";
    s += "plot ";
    for (size_t i = 0; i < p.series.size(); ++i) {
      const Series& r = p.series[i];
      char source[64] = " every ::1";
      if (r.binary_doubles > 0)
        std::snprintf(source, sizeof source, " binary format='%%%ddouble'", r.binary_doubles);
      char y[128];
      if (r.mask_column > 0)
        std::snprintf(y, sizeof y, "($%d>0.5?$%d*%.17g:NaN)", r.mask_column, r.y_column, r.y_scale);
      else
        std::snprintf(y, sizeof y, "($%d*%.17g)", r.y_column, r.y_scale);
      if (r.reference)
        std::snprintf(line, sizeof line, "%s using %d:%s with lines lw 2 lc black dt 3 ", source, r.x_column,
                      y);
      else
        std::snprintf(line, sizeof line, "%s using %d:%s with lines lw 1.5 lc %d dt %d ", source, r.x_column,
                      y, r.color, r.dashed ? 2 : 1);
      s += (i ? ", \\\n     " : "") + quote(r.csv_path) + line +
           (r.title.empty() ? std::string("notitle") : "title " + quote(r.title));
    }
    s += "\n";
  }
  s += "unset multiplot\nset output\n";
  return s;
}

Result render(const Figure& fig) {
  Result res;
  const std::string tmp = fig.png_path + ".tmp";
  for (const char* term : {"pngcairo", "png"}) {
    const RunResult r = run_gnuplot(script(fig, term, tmp));
    if (!r.started) {
      res.error = r.err;
      return res;
    }
    std::error_code ec;
    if (r.exit_code == 0 && std::filesystem::file_size(tmp, ec) > 0 && !ec) {
      std::filesystem::rename(tmp, fig.png_path, ec);
      if (ec) {
        res.error = "cannot rename " + tmp + ": " + ec.message();
        return res;
      }
      res.ok = true;
      res.terminal = term;
      res.error = r.err;  // warnings, if any
      return res;
    }
    std::filesystem::remove(tmp, ec);
    res.error = r.err.empty() ? "gnuplot exited with status " + std::to_string(r.exit_code) : r.err;
  }
  return res;
}

namespace {

// Collects the gnuplots of one pass (terminal `term`) over the figures `todo`; false if gnuplot could
// not be started at all (no second pass then).
bool collect(const std::vector<Figure>& figs, const std::vector<std::size_t>& todo,
             std::vector<Started>& running, const char* term, std::vector<Result>& res) {
  bool cannot_start = false;
  for (std::size_t k = 0; k < todo.size(); ++k) {
    const std::size_t i = todo[k];
    const RunResult r = finish_gnuplot(running[k]);
    if (!r.started) {
      res[i].error = r.err;
      cannot_start = true;
      continue;
    }
    const std::string tmp = figs[i].png_path + ".tmp";
    std::error_code ec;
    if (r.exit_code == 0 && std::filesystem::file_size(tmp, ec) > 0 && !ec) {
      std::filesystem::rename(tmp, figs[i].png_path, ec);
      if (ec) {
        res[i].error = "cannot rename " + tmp + ": " + ec.message();
        continue;
      }
      res[i].ok = true;
      res[i].terminal = term;
      res[i].error = r.err;
    } else {
      std::filesystem::remove(tmp, ec);
      res[i].error = r.err.empty() ? "gnuplot exited with status " + std::to_string(r.exit_code) : r.err;
    }
  }
  running.clear();
  return !cannot_start;
}

std::vector<Started> start_pass(const std::vector<Figure>& figs, const std::vector<std::size_t>& todo,
                                const char* term) {
  std::vector<Started> running;
  for (const std::size_t i : todo)
    running.push_back(start_gnuplot(script(figs[i], term, figs[i].png_path + ".tmp")));
  return running;
}

}  // namespace

struct Rendering::Impl {
  std::vector<Figure> figs;
  std::vector<std::size_t> todo;
  std::vector<Started> running;
};

Rendering::Rendering() = default;
Rendering::Rendering(Rendering&&) noexcept = default;
Rendering& Rendering::operator=(Rendering&& o) noexcept {
  if (this != &o) {
    (void)finish();
    impl_ = std::move(o.impl_);
  }
  return *this;
}
Rendering::~Rendering() {
  (void)finish();
}

Rendering Rendering::start(std::vector<Figure> figs) {
  Rendering r;
  r.impl_ = std::make_unique<Impl>();
  r.impl_->figs = std::move(figs);
  for (std::size_t i = 0; i < r.impl_->figs.size(); ++i) r.impl_->todo.push_back(i);
  r.impl_->running = start_pass(r.impl_->figs, r.impl_->todo, "pngcairo");
  return r;
}

std::vector<Result> Rendering::finish() {
  if (!impl_) return {};
  Impl& m = *impl_;
  std::vector<Result> res(m.figs.size());
  // Where pngcairo is missing or fails, a second pass with the plain png terminal.
  if (collect(m.figs, m.todo, m.running, "pngcairo", res)) {
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < m.figs.size(); ++i)
      if (!res[i].ok) todo.push_back(i);
    if (!todo.empty()) {
      std::vector<Started> again = start_pass(m.figs, todo, "png");
      (void)collect(m.figs, todo, again, "png", res);
    }
  }
  impl_.reset();
  return res;
}

std::vector<Result> render_all(const std::vector<Figure>& figs) {
  // One gnuplot per figure, all running at once: most of a gnuplot's time is its own start-up and
  // the cairo terminal's, which the processes then spend on separate cores.
  return Rendering::start(figs).finish();
}

std::vector<double> min_max_decimate(const std::vector<double>& rec, std::size_t width, std::size_t buckets) {
  if (width == 0 || buckets == 0) return rec;
  const std::size_t rows = rec.size() / width;
  if (rows <= 2 * buckets) return rec;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out;
  out.reserve(2 * buckets * width);
  std::vector<double> lo(width), hi(width);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t first = b * rows / buckets, last = (b + 1) * rows / buckets;  // [first, last)
    std::fill(lo.begin(), lo.end(), nan);
    std::fill(hi.begin(), hi.end(), nan);
    for (std::size_t r = first; r < last; ++r)
      for (std::size_t c = 1; c < width; ++c) {
        const double v = rec[r * width + c];
        if (std::isnan(v)) continue;
        if (std::isnan(lo[c]) || v < lo[c]) lo[c] = v;
        if (std::isnan(hi[c]) || v > hi[c]) hi[c] = v;
      }
    lo[0] = rec[first * width];
    hi[0] = rec[(last - 1) * width];
    out.insert(out.end(), lo.begin(), lo.end());
    out.insert(out.end(), hi.begin(), hi.end());
  }
  return out;
}

bool gnuplot_available() {
  const RunResult r = run_gnuplot("exit\n");
  return r.started && r.exit_code == 0;
}

}  // namespace hil::harness::plot
