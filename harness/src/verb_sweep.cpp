// hil sweep FILE: expands a sweep file into runs (sweep/expand.hpp), validates every run's scenario
// before running any, runs them in parallel as child `hil run` processes (sweep/runner.hpp), and ends
// with the merged summary of this invocation's runs (sweep/summary.hpp) in OUT/summary/.
// Exit 0 every run passed (and the sweep checks, when this invocation holds every run), 1 a run or a
// check failed, 2 bad input (nothing is written), 130 interrupted.
// With --submit slurm it runs nothing here: the runs go to a Slurm job array (sweep/submit.hpp).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "process.hpp"
#include "run.hpp"
#include "sweep/expand.hpp"
#include "sweep/metadata.hpp"
#include "sweep/runner.hpp"
#include "sweep/shard.hpp"
#include "sweep/submit.hpp"
#include "sweep/summary.hpp"
#include "sweep/sweep_file.hpp"
#include "verbs.hpp"
#include "yaml_reader.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;
using namespace hil::harness::sweep;

// Each run's hil-plant and hil-controller run this many nice levels below its hil run, whose
// recorder threads must keep up with a lockstep plant that never waits for them (RunOptions).
constexpr int kChildNice = 5;

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

std::string run_values(const SweepRun& r) {
  std::string s;
  for (const auto& v : r.values) s += v.param->label + "=" + value_text(v.value()) + "  ";
  return s + "seed=" + std::to_string(r.seed);
}

/// The output folder may be new, empty, or hold this same sweep (same fingerprint: a re-run, or
/// another shard writing to a shared folder). Anything else is refused before anything is written.
void check_out_dir(const std::string& out, const Expansion& ex, const std::vector<std::size_t>& selected) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throw InputError(out + ": exists and is not a folder");
  const fs::path sj = fs::path(out) / "sweep.json";
  if (fs::exists(sj)) {
    const SweepInfo info = read_sweep_json(sj.string());
    if (info.fingerprint != ex.fingerprint)
      throw InputError(out + ": holds another sweep (" + info.name + ", fingerprint " + info.fingerprint +
                       "; this one is " + ex.fingerprint + "): choose another --out or remove it");
  } else if (!fs::is_empty(out, ec)) {
    throw InputError(out + ": not empty and not a sweep's folder (no sweep.json): choose another --out");
  }
  for (const std::size_t i : selected) {
    const fs::path d = fs::path(out) / ex.runs[i].id;
    if (fs::exists(d) && !fs::exists(d / "sweep_run.json"))
      throw InputError(d.string() + ": exists and is not a run folder of this sweep (no sweep_run.json)");
  }
}

// What the command line asked for (verb_sweep's option table).
struct SweepArgs {
  std::string file, out, shard_text;
  int jobs = 0;
  bool dry = false, no_plots = false;
  std::string controller;
  std::string submit;
  SubmitOptions so_submit;
  [[nodiscard]] bool submits() const {
    return !submit.empty() || so_submit.shards > 0 || !so_submit.sbatch_args.empty() || so_submit.wait ||
           so_submit.scripts_only;
  }
};

// --submit: the sweep as a Slurm job array (sweep/submit.hpp). Returns the exit code.
int submit_sweep(const SweepArgs& a, const SweepSpec& spec, const Expansion& ex) {
  const char* clash = a.submit.empty() ? "--shards, --slurm-arg, --wait and --scripts-only need --submit"
                      : !a.shard_text.empty() ? "--submit runs every shard: --shard is for one"
                      : a.dry                 ? "--submit and --dry-run exclude each other"
                      : a.jobs > 0
                          ? "--submit: runs at a time per shard = its CPUs (--slurm-arg=--cpus-per-task=N), "
                            "not --jobs"
                          : nullptr;
  if (clash != nullptr) {
    spdlog::error("{}", clash);
    return 2;
  }
  for (const auto& r : ex.runs)
    if (!r.shared_bus.empty()) {
      spdlog::error(
          "--submit: run {} uses the bus {}, a kernel interface of one machine: run it here with --jobs 1",
          r.id.c_str(), r.shared_bus.c_str());
      return 2;
    }
  SubmitOptions so_submit = a.so_submit;
  so_submit.out = a.out.empty() ? default_out_dir(spec.name) : a.out;
  so_submit.plots = !a.no_plots;
  const char* hil_env = std::getenv("HIL");
  so_submit.hil_exe = hil_env != nullptr && *hil_env != '\0' ? std::string(hil_env) : self_exe();
  // A relative path with a folder in it would depend on the jobs' working folder.
  if (so_submit.hil_exe.find('/') != std::string::npos && fs::path(so_submit.hil_exe).is_relative())
    so_submit.hil_exe = fs::absolute(so_submit.hil_exe).lexically_normal().string();
  return submit_to_slurm(spec, ex, so_submit);
}

// How many runs at a time (--jobs; one for an external controller or a shared SocketCAN bus).
// Returns 0, or 2 after saying why the request cannot be met.
int choose_jobs(const SweepArgs& a, const Expansion& ex, const std::vector<std::size_t>& selected,
                int& jobs) {
  HarnessOptions controller_choice;
  if (!a.controller.empty() && !parse_controller_choice(a.controller, controller_choice)) {
    spdlog::error("--controller: '{}' is not spawn, external or external=NODE_ID", a.controller.c_str());
    return 2;
  }
  if (controller_choice.external_controller) {
    if (jobs > 1) {
      spdlog::error("--controller {}: one controller serves the runs one at a time: use --jobs 1",
                    a.controller.c_str());
      return 2;
    }
    jobs = 1;
  }
  // Runs on a SocketCAN bus (vcan0, can0) would meet there: one at a time. simbus buses, named or
  // not, are private to each run (its HIL_SIMBUS_SCOPE).
  for (const std::size_t i : selected)
    if (!ex.runs[i].shared_bus.empty()) {
      if (jobs > 1) {
        spdlog::error("run {} uses the bus {}, which parallel runs would share: use --jobs 1",
                      ex.runs[i].id.c_str(), ex.runs[i].shared_bus.c_str());
        return 2;
      }
      jobs = 1;
    }
  if (jobs <= 0) jobs = available_cores();
  return 0;
}

// The sweep's folder (sweep.json, each run's scenario.yaml and sweep_run.json) and the hil run of
// each selected run. Throws InputError for a folder that is not this sweep's, else std::exception.
std::vector<Job> prepare_jobs(const SweepArgs& a, const std::string& out, const SweepSpec& spec,
                              const Expansion& ex, const std::vector<std::size_t>& selected, int jobs) {
  const std::string base_dir =
      fs::absolute(fs::path(spec.base_path).parent_path()).lexically_normal().string();
  // Parallel runs: the lockstep busy-wait pays only while each process has a CPU of its own (two
  // per run); past that, spinners would take the CPU their peers need, so runs sleep instead.
  const std::string spin = 2 * jobs <= available_cores() ? "-1" : "0";
  std::vector<Job> joblist;
  check_out_dir(out, ex, selected);
  fs::create_directories(out);
  write_file_atomically(out + "/sweep.json", sweep_json(spec, ex));
  for (const std::size_t i : selected) {
    const SweepRun& r = ex.runs[i];
    const std::string dir = out + "/" + r.id;
    fs::remove_all(dir);
    fs::create_directories(dir);
    write_file_atomically(dir + "/scenario.yaml", r.scenario_text);
    write_file_atomically(dir + "/sweep_run.json", run_json(spec, ex, r, std::nullopt));
    joblist.push_back({r.id,
                       {"run", dir + "/scenario.yaml", "--out", dir, "-q", "--scenario-dir", base_dir,
                        "--child-nice", std::to_string(kChildNice), "--spin-us", spin},
                       dir + "/hil-run.log"});
    if (!a.controller.empty())
      joblist.back().args.insert(joblist.back().args.end(), {"--controller", a.controller});
  }
  return joblist;
}

// The line the runner prints when job j ends: PASS, or FAIL with the run's first failures.
std::string describe_job(const std::string& out, const std::vector<Job>& joblist, std::size_t j,
                         const JobResult& jr) {
  char t[32];
  std::snprintf(t, sizeof t, " (%.1f s)", jr.wall_s);
  if (!jr.error.empty()) return "FAIL " + joblist[j].id + ": " + jr.error;
  if (jr.exit == 0) return "PASS " + joblist[j].id + t;
  std::string why = jr.exit < 0 ? "hil run killed by signal " + std::to_string(-jr.exit)
                                : "hil run exit " + std::to_string(jr.exit);
  try {
    const RunRecord rec = read_run_folder(out + "/" + joblist[j].id, joblist[j].id);
    const auto f = rec.failures();
    if (!f.empty()) {
      why += ": ";
      for (std::size_t k = 0; k < f.size() && k < 3; ++k) why += (k ? "; " : "") + f[k];
    }
  } catch (const std::exception&) {
  }
  return "FAIL " + joblist[j].id + t + ": " + why + " (see " + joblist[j].log_path + ")";
}

// Records each run's exit, then writes and prints the summary of this invocation's runs. Returns
// the exit code.
int write_sweep_summary(const SweepArgs& a, const std::string& out, const SweepSpec& spec,
                        const Expansion& ex, const Shard& shard, const std::vector<std::size_t>& selected,
                        const std::vector<JobResult>& results) {
  std::vector<RunRecord> records;
  try {
    for (std::size_t k = 0; k < selected.size(); ++k) {
      const SweepRun& r = ex.runs[selected[k]];
      const std::string dir = out + "/" + r.id;
      const JobResult& jr = results[k];
      if (jr.started) write_file_atomically(dir + "/sweep_run.json", run_json(spec, ex, r, jr.exit));
      if (jr.started) records.push_back(read_run_folder(dir, r.id));
    }
    std::vector<SweepInfo> infos{read_sweep_json(out + "/sweep.json")};
    const Collection c = assemble(std::move(records), std::move(infos));
    SummaryOptions so;
    so.out_dir = out + "/summary";
    so.partial = !shard.whole() || interrupted();
    so.plots = !a.no_plots;
    const Summary s = write_summary(c, so);
    std::printf("%s", summary_text(s, c).c_str());
    std::printf("  summary: %s/ (runs.csv, junit.xml, checks.csv, plots)\n", so.out_dir.c_str());
    if (interrupted()) return 130;
    return s.pass() ? 0 : 1;
  } catch (const std::exception& e) {
    spdlog::error("cannot write the summary: {}", e.what());
    return interrupted() ? 130 : 2;
  }
}

// The selected runs of the shard here, in parallel, and their summary. Returns the exit code.
int run_sweep_here(SweepArgs a, const SweepSpec& spec, const Expansion& ex, const Shard& shard) {
  std::vector<std::size_t> selected;
  for (const auto& r : ex.runs)
    if (shard.contains(r.index)) selected.push_back(r.index);
  const std::string shard_note = shard.whole() ? std::string()
                                               : " (shard " + std::to_string(shard.index) + "/" +
                                                     std::to_string(shard.count) + " from " + shard.source +
                                                     ": " + std::to_string(selected.size()) + " of " +
                                                     std::to_string(ex.runs.size()) + " runs)";
  if (a.dry) {
    std::printf("%s: %zu runs%s, fingerprint %s\n", spec.name.c_str(), ex.runs.size(), shard_note.c_str(),
                ex.fingerprint.c_str());
    for (const std::size_t i : selected)
      std::printf("%s  %s\n", ex.runs[i].id.c_str(), run_values(ex.runs[i]).c_str());
    return 0;
  }
  const std::string out = a.out.empty() ? default_out_dir(spec.name) : a.out;
  if (const int refused = choose_jobs(a, ex, selected, a.jobs); refused != 0) return refused;
  const std::string exe = self_exe();
  if (exe.empty()) {
    spdlog::error("cannot find its own executable (/proc/self/exe)");
    return 2;
  }
  std::vector<Job> joblist;
  try {
    joblist = prepare_jobs(a, out, spec, ex, selected, a.jobs);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("cannot prepare {}: {}", out.c_str(), e.what());
    return 2;
  }
  spdlog::info("{}: {} runs{}, {} at a time, into {}/", spec.name.c_str(), ex.runs.size(), shard_note.c_str(),
               a.jobs, out.c_str());
  RunnerOptions ro;
  ro.exe = exe;
  ro.jobs = a.jobs;
  ro.tty = isatty(STDERR_FILENO) != 0;
  ro.title = spec.name;
  ro.describe = [&](std::size_t j, const JobResult& jr) { return describe_job(out, joblist, j, jr); };
  const std::vector<JobResult> results = run_jobs(joblist, ro, stderr);
  return write_sweep_summary(a, out, spec, ex, shard, selected, results);
}

}  // namespace

// The option table reads best in one piece; the work after parsing is submit_sweep or run_sweep_here.
int verb_sweep(int argc, char** argv) {
  CLI::App app{"Expand a sweep file into runs and run them in parallel (shardable); summary at the end",
               "hil sweep"};
  SweepArgs a;
  app.add_option("FILE", a.file, "sweep file (YAML with a top-level sweep: key)")->required();
  app.add_option("--out", a.out,
                 "output folder (default runs/<sweep>-<time>/): OUT/<run id>/ per run, OUT/summary/");
  app.add_option("-j,--jobs", a.jobs, "runs at a time on this machine (default: the number of cores)")
      ->check(CLI::Range(1, 4096));
  app.add_option(
      "--shard", a.shard_text,
      "only shard K of N: K/N, 0-based, run i belongs to shard i mod N; or auto (from HIL_SHARD_INDEX/"
      "HIL_SHARD_COUNT, SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX or CI_NODE_INDEX)");
  app.add_option("--controller", a.controller,
                 "spawn (default), or external[=NODE_ID]: every run uses the controller already running on "
                 "the vehicle bus (one run at a time; hil run --controller)");
  app.add_flag("--dry-run", a.dry, "list the expanded runs (of the shard) and exit; writes nothing");
  app.add_flag("--no-plots", a.no_plots, "no overlay plots in the summary");
  app.add_option("--submit", a.submit,
                 "slurm: run the sweep as a Slurm job array (one task per shard) and a report job after it; "
                 "writes the job scripts into --out, submits them with sbatch, prints the job ids")
      ->check(CLI::IsMember({"slurm"}));
  app.add_option("--shards", a.so_submit.shards,
                 "with --submit: shards (array tasks); default one per run, at most " +
                     std::to_string(kDefaultMaxShards))
      ->check(CLI::Range(1, 1000000));
  app.add_option(
      "--slurm-arg", a.so_submit.sbatch_args,
      "with --submit slurm: one more sbatch option for both job scripts, written as an #SBATCH line "
      "(repeatable; --slurm-arg=--partition=debug, --slurm-arg=--cpus-per-task=8)");
  app.add_flag("--wait", a.so_submit.wait,
               "with --submit: follow the jobs (squeue, else sacct) until the report job ends; print the "
               "report; exit as it does");
  app.add_flag("--scripts-only", a.so_submit.scripts_only,
               "with --submit: write the job scripts and the sweep's files into --out, submit nothing");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil sweep");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }

  SweepSpec spec;
  Expansion ex;
  Shard shard;
  try {
    spec = load_sweep_file(a.file);
    ex = expand_sweep(spec);
    if (a.shard_text == "auto")
      shard = shard_from_environment([](const char* n) { return std::getenv(n); });
    else if (!a.shard_text.empty())
      shard = parse_shard(a.shard_text);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  if (a.submits()) return submit_sweep(a, spec, ex);
  return run_sweep_here(a, spec, ex, shard);
}

}  // namespace hil::harness
