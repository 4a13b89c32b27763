#include "sweep/submit.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "sweep/bundle.hpp"
#include "sweep/command.hpp"
#include "sweep/metadata.hpp"
#include "sweep/shard.hpp"
#include "sweep/slurm.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

constexpr double kCommandTimeoutS = 120.0;  // sbatch retries a busy controller for a while itself
constexpr int kMaxQueryFailures = 30;       // --wait: give up after this many failed polls in a row

int fail(const std::string& msg) {
  spdlog::error("--submit slurm: {}", msg);
  return 2;
}

/// What this invocation wrote into the output folder; removed again unless kept.
class Written {
 public:
  Written(std::string out, bool created) : out_(std::move(out)), created_(created) {}
  Written(const Written&) = delete;
  Written& operator=(const Written&) = delete;
  ~Written() {
    if (keep_) return;
    std::error_code ec;
    if (created_) {
      fs::remove_all(out_, ec);
      return;
    }
    for (const char* d : {"input", "slurm", "shards"}) fs::remove_all(fs::path(out_) / d, ec);
  }
  void keep() { keep_ = true; }

 private:
  std::string out_;
  bool created_;
  bool keep_ = false;
};

std::string first_line(const std::string& s) {
  std::istringstream in(s);
  std::string l, all;
  while (std::getline(in, l))
    if (!l.empty()) all += (all.empty() ? "" : " / ") + l;
  return all.empty() ? std::string("(no message)") : all;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string elapsed(double s) {
  const long t = static_cast<long>(s);
  char b[32];
  std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

int wait_for(const std::string& name, const std::string& aid, const std::string& rid, std::size_t shards,
             const std::string& out, double poll_s) {
  SlurmWatch w(aid, shards, rid);
  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  const std::string ids = aid + "," + rid;
  std::string shown;
  int failures = 0;
  std::string last_error;
  while (true) {
    const CommandResult q = run_command({"squeue", "-h", "-r", "--states=all", "-j", ids, "-O",
                                         "JobArrayID:48,State:24,exit_code:12,Reason:64"},
                                        kCommandTimeoutS);
    bool got = false;
    if (q.ok()) {
      w.update(parse_squeue(q.out));
      got = true;
    } else {
      // squeue no longer knows the jobs (purged after MinJobAge): ask the accounting, if there is one.
      const CommandResult a =
          run_command({"sacct", "-n", "-P", "-X", "-j", ids, "-o", "JobID,State,ExitCode"}, kCommandTimeoutS);
      const auto lines = a.ok() ? parse_sacct(a.out) : std::vector<JobLine>{};
      if (!lines.empty()) {
        w.update(lines);
        got = true;
      } else {
        last_error = "squeue: " + q.describe() + ": " + first_line(q.err + q.out) +
                     (a.started ? "; sacct: " + first_line(a.err + a.out) : "");
      }
    }
    failures = got ? 0 : failures + 1;
    if (failures >= kMaxQueryFailures) {
      if (tty) std::fprintf(stderr, "\n");
      spdlog::error("cannot follow jobs {} ({}); they go on: squeue -j {}, the report in {}/report/", ids,
                    last_error, ids, out);
      return 2;
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string line = name + " on Slurm: " + w.line() + (got ? "" : " (squeue failed, retrying)");
    if (tty)
      std::fprintf(stderr, "\r\033[K%s, %s elapsed", line.c_str(), elapsed(t).c_str());
    else if (line != shown)
      std::fprintf(stderr, "[%s] %s\n", elapsed(t).c_str(), line.c_str());
    std::fflush(stderr);
    shown = line;
    if (w.report_done()) break;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  if (tty) std::fprintf(stderr, "\n");
  const std::string log = out + "/slurm/report.log";
  std::error_code ec;
  if (fs::exists(log, ec)) {
    std::printf("%s", read_text(log).c_str());
  }
  const std::string state = w.report_state();
  const auto code = w.report_exit();
  std::printf("hil sweep: report job %s %s%s: %s/report/\n", rid.c_str(), state.c_str(),
              code ? (" (exit " + std::to_string(*code) + ")").c_str() : "", out.c_str());
  if (w.failed_tasks() > 0)
    std::printf("hil sweep: %zu of %zu shards did not complete (their logs: %s/slurm/shard-K.log)\n",
                w.failed_tasks(), shards, out.c_str());
  if (state == "COMPLETED" && code && *code == 0) return 0;
  if (code && *code == 1)
    std::printf("hil sweep: the report fails: a run or a sweep check failed, or runs are missing (above)\n");
  if (!fs::exists(out + "/report/junit.xml", ec))
    std::printf("hil sweep: the report job wrote no report (see %s)\n", log.c_str());
  return 1;
}

// The checks before anything is written: the output folder (absolute, `clean`; new or empty:
// `existed` says whether it was there), the sbatch options, the Slurm tools. Returns "" or why not.
std::string check_submission(const SubmitOptions& opt, std::string& clean, bool& existed) {
  std::error_code ec;
  const std::string out = fs::absolute(opt.out, ec).lexically_normal().string();
  if (ec) return "--out " + opt.out + ": " + ec.message();
  clean = out.size() > 1 && out.back() == '/' ? out.substr(0, out.size() - 1) : out;
  if (const std::string why = unsafe_in_script(clean); !why.empty())
    return "--out " + clean + ": the job scripts cannot name a folder with " + why + " in its path";
  for (const auto& a : opt.sbatch_args)
    if (const std::string why = bad_sbatch_arg(a); !why.empty()) return "--slurm-arg '" + a + "': " + why;
  if (!opt.scripts_only) {
    if (find_on_path("sbatch").empty())
      return "sbatch not found on PATH (Slurm's client; on Debian the package slurm-client): run this on a "
             "machine that submits to the cluster, or write the scripts with --scripts-only and submit them "
             "there";
    if (opt.wait && find_on_path("squeue").empty()) return "--wait: squeue not found on PATH";
  }
  // The output folder: new or empty (to run a shard again: sbatch --array=K OUT/slurm/array.sbatch).
  existed = fs::exists(clean, ec);
  if (existed && (!fs::is_directory(clean, ec) || !fs::is_empty(clean, ec)))
    return "--out " + clean +
           ": exists and is not an empty folder (to run a shard of a submitted sweep again: sbatch "
           "--array=K " +
           clean + "/slurm/array.sbatch): choose another --out";
  return "";
}

// The sweep's files (a copy that expands to this very sweep), shards/sweep.json and the two job
// scripts. Returns "" or why they could not be written.
std::string write_submission(const SweepSpec& spec, const Expansion& ex, const Bundle& bundle,
                             const SlurmSpec& s, const std::string& array, const std::string& report) {
  const std::string& clean = s.out;
  try {
    fs::create_directories(clean + "/slurm");
    fs::create_directories(clean + "/shards");
    write_bundle(bundle, clean + "/input");
    // The copy must be this very sweep: expanded again, the same runs and scenarios.
    const SweepSpec again = load_sweep_file(clean + "/input/" + bundle.sweep_rel);
    const Expansion ex2 = expand_sweep(again);
    if (ex2.fingerprint != ex.fingerprint || again.name != spec.name)
      return "the copy of the sweep's files in " + clean + "/input/ expands to another sweep (" + again.name +
             ", fingerprint " + ex2.fingerprint + " instead of " + spec.name + ", " + ex.fingerprint +
             "): does a path in it go through a symbolic link?";
    write_file_atomically(clean + "/shards/sweep.json", sweep_json(spec, ex));
    write_file_atomically(array, array_script(s));
    write_file_atomically(report, report_script(s));
    fs::permissions(array, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
    fs::permissions(report, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  } catch (const InputError& e) {
    return std::string("the copy of the sweep's files does not load: ") + e.what();
  } catch (const std::exception& e) {
    return "cannot write " + clean + ": " + e.what();
  }
  return "";
}

void print_scripts_only(const std::string& header, const std::string& clean, const std::string& array,
                        const std::string& report) {
  std::printf("%s: job scripts in %s/slurm/, the sweep's files in %s/input/\n", header.c_str(), clean.c_str(),
              clean.c_str());
  std::printf("  submit: jid=$(sbatch --parsable %s)\n", array.c_str());
  std::printf("          sbatch --dependency=afterany:$jid %s\n", report.c_str());
  std::printf("  jobs run $HIL, else hil on PATH\n");
  std::printf("  report: %s/report/\n", clean.c_str());
}

// Submits the job array and the report job after it (the array is cancelled when the report job is
// refused). Returns "" with both job ids, or why not.
std::string submit_jobs(const SubmitOptions& opt, const std::string& array, const std::string& report,
                        std::string& aid_out, std::string& rid_out) {
  // HIL goes to the jobs through sbatch's own environment (--export=ALL: whatever SBATCH_EXPORT says).
  // Not --export=ALL,HIL=...: naming variables there makes slurmd load the user's login environment
  // first (seconds per job).
  const std::vector<std::pair<std::string, std::string>> env{{"HIL", opt.hil_exe}};
  const CommandResult a = run_command({"sbatch", "--parsable", "--export=ALL", array}, kCommandTimeoutS, env);
  const auto aid = a.ok() ? parse_job_id(a.out) : std::nullopt;
  if (!aid)
    return "sbatch refused the job array (" + a.describe() + "): " + first_line(a.err + a.out) +
           "; nothing was submitted";
  const CommandResult r =
      run_command({"sbatch", "--parsable", "--export=ALL", "--dependency=afterany:" + *aid, report},
                  kCommandTimeoutS, env);
  const auto rid = r.ok() ? parse_job_id(r.out) : std::nullopt;
  if (!rid) {
    const CommandResult c = run_command({"scancel", *aid}, kCommandTimeoutS);
    return "sbatch refused the report job (" + r.describe() + "): " + first_line(r.err + r.out) +
           (c.ok() ? "; the job array " + *aid + " was cancelled"
                   : "; cancel the job array yourself: scancel " + *aid + " (" + c.describe() + ")");
  }
  aid_out = *aid;
  rid_out = *rid;
  return "";
}

void print_submitted(const std::string& header, const SubmitOptions& opt, const SlurmSpec& s,
                     const std::string& aid, const std::string& rid, const std::string& array,
                     const std::string& report) {
  const std::string& clean = s.out;
  std::printf("%s, submitted to Slurm\n", header.c_str());
  std::printf("  array job:  %s (%zu tasks: %s)\n", aid.c_str(), s.shards, array.c_str());
  std::printf("  report job: %s (--dependency=afterany:%s: %s)\n", rid.c_str(), aid.c_str(), report.c_str());
  std::printf("  jobs run:   %s (HIL)\n", opt.hil_exe.c_str());
  std::printf("  shards:     %s/shards/K/, logs %s/slurm/shard-K.log\n", clean.c_str(), clean.c_str());
  std::printf(
      "  report:     %s/report/ (runs.csv, junit.xml, checks.csv, timing.csv), log %s/slurm/report.log\n",
      clean.c_str(), clean.c_str());
  std::printf("  follow:     squeue -j %s,%s\n", aid.c_str(), rid.c_str());
  std::fflush(stdout);
}

}  // namespace

int submit_to_slurm(const SweepSpec& spec, const Expansion& ex, const SubmitOptions& opt) {
  std::string clean;
  bool existed = false;
  if (const std::string why = check_submission(opt, clean, existed); !why.empty()) return fail(why);
  const std::size_t shards =
      opt.shards > 0 ? opt.shards : std::max<std::size_t>(1, std::min(ex.runs.size(), kDefaultMaxShards));
  Bundle bundle;
  try {
    bundle = plan_bundle(spec, ex);
  } catch (const InputError& e) {
    return fail(e.what());
  }
  SlurmSpec s;
  s.sweep = spec.name;
  s.fingerprint = ex.fingerprint;
  s.out = clean;
  s.sweep_rel = bundle.sweep_rel;
  s.runs = ex.runs.size();
  s.shards = shards;
  s.sbatch_args = opt.sbatch_args;
  s.report_plots = opt.plots;

  Written written(clean, !existed);
  const std::string array = clean + "/slurm/array.sbatch", report = clean + "/slurm/report.sbatch";
  if (const std::string why = write_submission(spec, ex, bundle, s, array, report); !why.empty())
    return fail(why);
  const std::string header = "hil sweep: " + spec.name + ": " + std::to_string(ex.runs.size()) + " runs in " +
                             std::to_string(shards) + " shards";
  if (opt.scripts_only) {
    written.keep();
    print_scripts_only(header, clean, array, report);
    return 0;
  }
  std::string aid, rid;
  if (const std::string why = submit_jobs(opt, array, report, aid, rid); !why.empty()) return fail(why);
  written.keep();
  print_submitted(header, opt, s, aid, rid, array, report);
  if (!opt.wait) return 0;
  return wait_for(spec.name, aid, rid, shards, clean, opt.poll_s);
}

}  // namespace hil::harness::sweep
