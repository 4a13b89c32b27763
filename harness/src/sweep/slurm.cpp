#include "sweep/slurm.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <sstream>

namespace hil::harness::sweep {
namespace {

bool to_int(std::string_view s, long long& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view l = trim(text.substr(start, nl - start));
    if (!l.empty()) out.push_back(l);
    start = nl + 1;
  }
  return out;
}

/// "CANCELLED by 0" -> "CANCELLED".
std::string state_word(std::string_view s) {
  s = trim(s);
  const auto sp = s.find(' ');
  return std::string(sp == std::string_view::npos ? s : s.substr(0, sp));
}

std::string header(const SlurmSpec& s) {
  std::string h;
  h += "# Written by `hil sweep --submit slurm` for the sweep " + s.sweep + " (fingerprint " + s.fingerprint +
       "): " + std::to_string(s.runs) + " runs in " + std::to_string(s.shards) + " shards.\n";
  h += "# It needs nothing but its output folder, OUT = " + s.out + ":\n";
  h += "#   OUT/input/       the sweep file and the scenario files it uses\n";
  h += "#   OUT/shards/K/    what shard K (array task K) writes; its log: OUT/slurm/shard-K.log\n";
  h += "#   OUT/report/      the merged report; its log: OUT/slurm/report.log\n";
  h += "# Submit by hand (from any folder): the array, then the report once every task has ended:\n";
  h += "#   jid=$(sbatch --parsable " + s.out + "/slurm/array.sbatch)\n";
  h += "#   sbatch --dependency=afterany:$jid " + s.out + "/slurm/report.sbatch\n";
  h += "# Shard K again: sbatch --array=K " + s.out + "/slurm/array.sbatch (then the report again).\n";
  h += "# Environment: HIL = the hil executable to run (default: hil on PATH); every node must run the\n";
  h += "# same build. sbatch passes the submitting environment on: HIL=<hil of the nodes> sbatch ...\n";
  return h;
}

std::string user_args(const SlurmSpec& s) {
  std::string t;
  for (const auto& a : s.sbatch_args) t += "#SBATCH " + a + "\n";
  return t;
}

}  // namespace

std::string unsafe_in_script(std::string_view path) {
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "a control character";
    if (c == ' ') return "a space";
    if (c == '%') return "'%' (Slurm's file name pattern)";
    if (c == '\'' || c == '"' || c == '\\' || c == '`' || c == '$') return std::string("'") + c + "'";
  }
  return {};
}

std::string bad_sbatch_arg(std::string_view a) {
  if (a.empty() || a.front() != '-') return "not an sbatch option (it must start with '-')";
  for (const char c : a)
    if (static_cast<unsigned char>(c) < 0x20) return "holds a control character";
  static constexpr std::array<std::string_view, 9> kOwn{
      "--array", "-a", "--dependency", "-d", "--output", "-o", "--wrap", "--parsable", "--wait"};
  const std::string_view name = a.substr(0, a.find_first_of("= "));
  for (const auto k : kOwn)
    if (name == k || (k.size() == 2 && a.size() > 2 && a.substr(0, 2) == k && a[1] != '-'))
      return "hil sweep sets " + std::string(k) + " itself";
  return {};
}

std::string sh_quote(std::string_view s) {
  std::string q = "'";
  for (const char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

std::string array_script(const SlurmSpec& s) {
  const std::string n = std::to_string(s.shards);
  std::string t = "#!/bin/sh\n";
  t += "# The shards of the sweep " + s.sweep + ": a Slurm job array, task K runs shard K/" + n +
       " of the sweep\n# (hil sweep --shard K/" + n + "), --cpus-per-task runs at a time.\n";
  t += header(s);
  t += "#SBATCH --job-name=" + s.sweep + "\n";
  t += "#SBATCH --array=0-" + std::to_string(s.shards - 1) + "\n";
  t += "#SBATCH --cpus-per-task=" + std::to_string(s.cpus_per_task) + "\n";
  t += "#SBATCH --output=" + s.out + "/slurm/shard-%a.log\n";
  t += user_args(s);
  t += "OUT=" + sh_quote(s.out) + "\n";
  t += "HIL=${HIL:-hil}\n";
  t += "shard=${SLURM_ARRAY_TASK_ID:?this is a Slurm job array script: submit it with sbatch}\n";
  t += "exec \"$HIL\" sweep \"$OUT/input/\"" + sh_quote(s.sweep_rel) + " --shard \"$shard/" + n +
       "\" --out \"$OUT/shards/$shard\" \\\n  --jobs \"${SLURM_CPUS_PER_TASK:-1}\" --no-plots\n";
  return t;
}

std::string report_script(const SlurmSpec& s) {
  std::string t = "#!/bin/sh\n";
  t += "# The report of the sweep " + s.sweep +
       ": hil report over every shard's folder (OUT/shards/) into OUT/report/\n"
       "# (runs.csv, junit.xml, checks.csv, timing.csv, plots). Submitted with "
       "--dependency=afterany:<array job>,\n# so it runs whatever the tasks' ends: a shard that failed "
       "or was cancelled shows as failed\n# or missing runs (exit 1), never as a pass.\n";
  t += header(s);
  t += "#SBATCH --job-name=" + s.sweep + "-report\n";
  t += "#SBATCH --cpus-per-task=1\n";
  t += "#SBATCH --output=" + s.out + "/slurm/report.log\n";
  t += user_args(s);
  t += "OUT=" + sh_quote(s.out) + "\n";
  t += "HIL=${HIL:-hil}\n";
  t += std::string("exec \"$HIL\" report \"$OUT/shards\" --out \"$OUT/report\"") +
       (s.report_plots ? "" : " --no-plots") + "\n";
  return t;
}

std::optional<std::string> parse_job_id(std::string_view out) {
  std::optional<std::string> id;
  for (const auto l : lines_of(out)) {
    const std::string_view head = l.substr(0, l.find(';'));
    long long x = 0;
    if (to_int(head, x) && x > 0) id = std::string(head);
  }
  return id;
}

std::vector<JobLine> parse_squeue(std::string_view text) {
  std::vector<JobLine> out;
  for (const auto l : lines_of(text)) {
    std::istringstream ss{std::string(l)};
    JobLine j;
    std::string code;
    if (!(ss >> j.id >> j.state)) continue;
    if (ss >> code) {
      long long st = 0;
      if (to_int(code, st)) {
        const int w = static_cast<int>(st);
        j.exit = WIFSIGNALED(w) ? -WTERMSIG(w) : WEXITSTATUS(w);
      }
    }
    std::string rest;
    std::getline(ss, rest);
    j.reason = std::string(trim(rest));
    out.push_back(std::move(j));
  }
  return out;
}

std::vector<JobLine> parse_sacct(std::string_view text) {
  std::vector<JobLine> out;
  for (const auto l : lines_of(text)) {
    const auto p1 = l.find('|');
    if (p1 == std::string_view::npos) continue;
    const auto p2 = l.find('|', p1 + 1);
    JobLine j;
    j.id = std::string(trim(l.substr(0, p1)));
    j.state =
        state_word(l.substr(p1 + 1, p2 == std::string_view::npos ? std::string_view::npos : p2 - p1 - 1));
    if (p2 != std::string_view::npos) {
      std::string_view code = trim(l.substr(p2 + 1));
      code = code.substr(0, code.find('|'));
      const auto colon = code.find(':');
      long long e = 0, sig = 0;
      if (colon != std::string_view::npos && to_int(code.substr(0, colon), e) &&
          to_int(code.substr(colon + 1), sig))
        j.exit = sig != 0 ? -static_cast<int>(sig) : static_cast<int>(e);
    }
    if (!j.id.empty() && !j.state.empty()) out.push_back(std::move(j));
  }
  return out;
}

bool is_final_state(std::string_view s) {
  static constexpr std::array<std::string_view, 10> kFinal{
      "COMPLETED", "FAILED",        "CANCELLED", "TIMEOUT",  "NODE_FAIL",
      "PREEMPTED", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE", "REVOKED"};
  return std::find(kFinal.begin(), kFinal.end(), s) != kFinal.end();
}

SlurmWatch::SlurmWatch(std::string array_id, std::size_t tasks, std::string report_id)
    : array_id_(std::move(array_id)), report_id_(std::move(report_id)), tasks_(tasks) {}

void SlurmWatch::update(const std::vector<JobLine>& lines) {
  for (auto& [k, s] : task_) s.listed = false;
  if (report_) report_->listed = false;
  pending_ranges_ = 0;
  const std::string prefix = array_id_ + "_";
  for (const auto& j : lines) {
    if (j.id == report_id_) {
      report_ = Seen{j, true};
      continue;
    }
    if (j.id.rfind(prefix, 0) != 0) continue;
    const std::string_view rest = std::string_view(j.id).substr(prefix.size());
    long long k = 0;
    if (to_int(rest, k)) {
      if (k >= 0 && static_cast<std::size_t>(k) < tasks_) task_[static_cast<std::size_t>(k)] = Seen{j, true};
      continue;
    }
    // "[0-3,5,7-9%2]": tasks still pending, shown together.
    if (rest.size() < 2 || rest.front() != '[' || rest.back() != ']') continue;
    std::string_view list = rest.substr(1, rest.size() - 2);
    list = list.substr(0, list.find('%'));
    while (!list.empty()) {
      const auto comma = list.find(',');
      const std::string_view item = list.substr(0, comma);
      const auto dash = item.find('-');
      long long a = 0, b = 0;
      if (dash == std::string_view::npos
              ? to_int(item, a) && to_int(item, b)
              : to_int(item.substr(0, dash), a) && to_int(item.substr(dash + 1), b))
        for (long long x = std::max(0LL, a); x <= b && static_cast<std::size_t>(x) < tasks_; ++x) {
          JobLine t = j;
          t.id = prefix + std::to_string(x);
          task_[static_cast<std::size_t>(x)] = Seen{t, true};
          ++pending_ranges_;
        }
      if (comma == std::string_view::npos) break;
      list.remove_prefix(comma + 1);
    }
  }
}

std::string SlurmWatch::effective_state(const Seen& s) {
  if (s.listed || is_final_state(s.last.state)) return s.last.state;
  // No longer listed: a pending job or task that was cancelled (Slurm forgets those at once), or
  // one whose record was purged before this watch saw it end.
  return s.last.state == "PENDING" ? "CANCELLED" : "GONE";
}

bool SlurmWatch::report_done() const {
  if (!report_) return false;
  const std::string st = effective_state(*report_);
  return is_final_state(st) || st == "GONE";
}

std::string SlurmWatch::report_state() const {
  return report_ ? effective_state(*report_) : "UNKNOWN";
}

std::optional<int> SlurmWatch::report_exit() const {
  if (!report_ || !is_final_state(report_->last.state)) return std::nullopt;
  return report_->last.exit;
}

std::size_t SlurmWatch::failed_tasks() const {
  std::size_t n = 0;
  for (const auto& [k, s] : task_) {
    const std::string st = effective_state(s);
    if ((is_final_state(st) && st != "COMPLETED") || st == "GONE") ++n;
  }
  return n;
}

std::string SlurmWatch::line() const {
  std::size_t pending = 0, running = 0, done = 0;
  for (std::size_t k = 0; k < tasks_; ++k) {
    const auto it = task_.find(k);
    const std::string st = it == task_.end() ? "PENDING" : effective_state(it->second);
    if (st == "COMPLETED")
      ++done;
    else if (is_final_state(st) || st == "GONE")
      continue;  // failed_tasks()
    else if (st == "PENDING" || st == "REQUEUED")
      ++pending;
    else
      ++running;
  }
  std::string t = "shards " + std::to_string(pending) + " pending, " + std::to_string(running) +
                  " running, " + std::to_string(done) + " done, " + std::to_string(failed_tasks()) +
                  " failed; report ";
  if (!report_) return t + "not listed yet";
  t += effective_state(*report_);
  if (report_->listed && report_->last.state == "PENDING" && !report_->last.reason.empty() &&
      report_->last.reason != "None")
    t += " (" + report_->last.reason + ")";
  return t;
}

}  // namespace hil::harness::sweep
