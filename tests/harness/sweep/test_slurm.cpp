// Unit tests of what `hil sweep --submit slurm` is made of: the sweep's files gathered for other
// machines (bundle.hpp), the job scripts (run here by sh with a stand-in hil), quoting, what sbatch,
// squeue and sacct print (read back from their real formats), following the jobs (SlurmWatch), the
// command runner, and the report of a sweep none of whose shards ran.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "sweep/bundle.hpp"
#include "sweep/command.hpp"
#include "sweep/expand.hpp"
#include "sweep/metadata.hpp"
#include "sweep/slurm.hpp"
#include "sweep/summary.hpp"
#include "sweep/sweep_file.hpp"
#include "yaml_reader.hpp"

using namespace hil::harness;
using namespace hil::harness::sweep;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hil-slurm-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A base scenario with a csv push, in scen/, and a sweep in sweeps/ that reaches it by "..".
const char* kBase = R"(name: bundled
duration_s: 3
pushes:
  - profile: csv
    csv: data/push.csv
    direction: [1, 0, 0]
)";
const char* kPush = "t_s,f_N\n0,0\n0.5,1\n1,0\n";

SlurmSpec spec_for_scripts() {
  SlurmSpec s;
  s.sweep = "fig3_stiffness_ratio";
  s.fingerprint = "0123456789abcdef";
  s.out = "/scratch/me/results/fig3";
  s.sweep_rel = "fig3_stiffness_ratio.yaml";
  s.runs = 3;
  s.shards = 3;
  s.sbatch_args = {"--partition=debug", "--time 0:30:00"};
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// The bundle: the sweep file, its base and its data files, at the same places relative to each other

TEST_F(TempDir, BundleKeepsRelativePlacesAndTheCopyIsTheSameSweep) {
  write(dir_ / "src/scen/base.yaml", kBase);
  write(dir_ / "src/scen/data/push.csv", kPush);
  write(dir_ / "src/scen/data/other.csv", "0,0\n1,2\n");
  write(dir_ / "src/scen/unused.csv", "0,0\n");
  write(dir_ / "src/sweeps/s.yaml", R"(sweep:
  name: bundled_sweep
  base: ../scen/base.yaml
  parameters:
    - key: pushes[0].csv
      label: profile
      values: [data/push.csv, data/other.csv]
)");
  const SweepSpec spec = load_sweep_file((dir_ / "src/sweeps/s.yaml").string());
  const Expansion ex = expand_sweep(spec);
  const Bundle b = plan_bundle(spec, ex);
  std::vector<std::string> rels;
  for (const auto& f : b.files) rels.push_back(f.rel);
  EXPECT_EQ(rels, (std::vector<std::string>{"sweeps/s.yaml", "scen/base.yaml", "scen/data/other.csv",
                                            "scen/data/push.csv"}));
  EXPECT_EQ(b.sweep_rel, "sweeps/s.yaml");
  write_bundle(b, (dir_ / "copy").string());
  EXPECT_EQ(read(dir_ / "copy/scen/data/push.csv"), kPush);
  EXPECT_FALSE(fs::exists(dir_ / "copy/scen/unused.csv"));
  // The copy alone (the original moved away) expands to the same sweep.
  fs::rename(dir_ / "src", dir_ / "gone");
  const SweepSpec again = load_sweep_file((dir_ / "copy/sweeps/s.yaml").string());
  EXPECT_EQ(expand_sweep(again).fingerprint, ex.fingerprint);
  EXPECT_EQ(again.name, "bundled_sweep");
}

TEST_F(TempDir, BundleOfASweepBesideItsBaseAndAnAbsoluteDataPath) {
  write(dir_ / "data/abs.csv", kPush);
  write(dir_ / "base.yaml", std::regex_replace(std::string(kBase), std::regex("data/push.csv"),
                                               (dir_ / "data/abs.csv").string()));
  write(dir_ / "fig.yaml", "sweep:\n  base: base.yaml\n  seeds: [1, 2]\n");
  const SweepSpec spec = load_sweep_file((dir_ / "fig.yaml").string());
  const Bundle b = plan_bundle(spec, expand_sweep(spec));
  ASSERT_EQ(b.files.size(), 2u);  // the absolute path stays as it is: not copied
  EXPECT_EQ(b.files[0].rel, "fig.yaml");
  EXPECT_EQ(b.files[1].rel, "base.yaml");
  EXPECT_EQ(spec.name, "fig");
}

TEST_F(TempDir, BundleOfASweepWithAnAbsoluteBaseIsTheSweepFileAlone) {
  write(dir_ / "elsewhere/base.yaml", "name: b\nduration_s: 2\n");
  write(dir_ / "sweeps/abs.yaml", "sweep:\n  base: " + (dir_ / "elsewhere/base.yaml").string() + "\n");
  const SweepSpec spec = load_sweep_file((dir_ / "sweeps/abs.yaml").string());
  const Bundle b = plan_bundle(spec, expand_sweep(spec));
  ASSERT_EQ(b.files.size(), 1u);
  EXPECT_EQ(b.sweep_rel, "abs.yaml");
}

// ---------------------------------------------------------------------------------------------------
// The job scripts

TEST(SlurmScripts, ArrayScriptHasTheArrayTheShardCountAndTheUserOptionsAfterTheDefaults) {
  const std::string t = array_script(spec_for_scripts());
  EXPECT_EQ(t.rfind("#!/bin/sh\n", 0), 0u);
  const auto pos = [&](const std::string& s) { return t.find(s); };
  ASSERT_NE(pos("#SBATCH --array=0-2\n"), std::string::npos) << t;
  ASSERT_NE(pos("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  ASSERT_NE(pos("#SBATCH --output=/scratch/me/results/fig3/slurm/shard-%a.log\n"), std::string::npos);
  ASSERT_NE(pos("#SBATCH --partition=debug\n#SBATCH --time 0:30:00\n"), std::string::npos);
  EXPECT_LT(pos("--cpus-per-task=2"), pos("--partition=debug"));  // a later #SBATCH line wins
  EXPECT_NE(pos("--shard \"$shard/3\""), std::string::npos);
  // Every #SBATCH line comes before the first command (sbatch stops reading them there).
  EXPECT_LT(t.rfind("#SBATCH"), pos("\nOUT="));
}

TEST(SlurmScripts, NoPathButTheOutputFolderAndTheShell) {
  for (const std::string& t : {array_script(spec_for_scripts()), report_script(spec_for_scripts())}) {
    const std::regex abs_path("(^|[\\s='\"(=])(/[A-Za-z0-9_./%-]*)");
    for (auto it = std::sregex_iterator(t.begin(), t.end(), abs_path); it != std::sregex_iterator(); ++it) {
      const std::string p = (*it)[2];
      EXPECT_TRUE(p == "/bin/sh" || p.rfind("/scratch/me/results/fig3", 0) == 0) << p << " in\n" << t;
    }
  }
}

TEST_F(TempDir, ScriptsRunHilWithTheShardAndTheFolders) {
  // A stand-in hil that records its arguments, one per line.
  const fs::path fake = dir_ / "bin/hil";
  write(fake, "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > \"$ARGS_FILE\"\n");
  fs::permissions(fake, fs::perms::owner_all);
  SlurmSpec s = spec_for_scripts();
  s.out = (dir_ / "out dir").string();  // sh quoting; a real one is refused (unsafe_in_script)
  s.sweep_rel = "sw eeps/it's.yaml";
  write(dir_ / "array.sh", array_script(s));
  write(dir_ / "report.sh", report_script(s));
  const std::string args = (dir_ / "args").string();
  setenv("ARGS_FILE", args.c_str(), 1);
  setenv("PATH", ((dir_ / "bin").string() + ":/usr/bin:/bin").c_str(), 1);
  unsetenv("HIL");
  setenv("SLURM_ARRAY_TASK_ID", "2", 1);
  setenv("SLURM_CPUS_PER_TASK", "4", 1);
  ASSERT_TRUE(run_command({"sh", (dir_ / "array.sh").string()}, 30).ok());
  EXPECT_EQ(read(args), "sweep\n" + s.out + "/input/sw eeps/it's.yaml\n--shard\n2/3\n--out\n" + s.out +
                            "/shards/2\n--jobs\n4\n--no-plots\n");
  ASSERT_TRUE(run_command({"sh", (dir_ / "report.sh").string()}, 30).ok());
  EXPECT_EQ(read(args), "report\n" + s.out + "/shards\n--out\n" + s.out + "/report\n");
  // HIL names another executable.
  const fs::path other = dir_ / "elsewhere/hil-1.2";
  fs::create_directories(other.parent_path());
  fs::copy_file(fake, other);
  setenv("HIL", other.c_str(), 1);
  fs::remove(args);
  fs::remove(fake);
  ASSERT_TRUE(run_command({"sh", (dir_ / "report.sh").string()}, 30).ok());
  EXPECT_TRUE(fs::exists(args));
  // Not an array task: a clear refusal.
  unsetenv("SLURM_ARRAY_TASK_ID");
  const CommandResult r = run_command({"sh", (dir_ / "array.sh").string()}, 30);
  EXPECT_NE(r.exit, 0);
  EXPECT_NE(r.err.find("Slurm job array"), std::string::npos) << r.err;
  unsetenv("HIL");
  unsetenv("SLURM_CPUS_PER_TASK");
}

TEST(SlurmScripts, ShQuoteSurvivesTheShell) {
  for (const std::string s : {"plain", "two words", "it's", "'", "$HOME `x` \"q\" \\ ;|&*?", ""}) {
    const CommandResult r = run_command({"sh", "-c", "printf %s " + sh_quote(s)}, 10);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.out, s);
  }
}

TEST(SlurmScripts, UnsafePathsAndOptions) {
  EXPECT_EQ(unsafe_in_script("/scratch/me/fig3-2024_01.v2"), "");
  EXPECT_NE(unsafe_in_script("/a b"), "");
  EXPECT_NE(unsafe_in_script("/a%b"), "");
  EXPECT_NE(unsafe_in_script("/a'b"), "");
  EXPECT_NE(unsafe_in_script("/a\nb"), "");
  EXPECT_EQ(bad_sbatch_arg("--partition=debug"), "");
  EXPECT_EQ(bad_sbatch_arg("-p debug"), "");
  EXPECT_EQ(bad_sbatch_arg("--account=x"), "");
  EXPECT_EQ(bad_sbatch_arg("-A x"), "");
  EXPECT_NE(bad_sbatch_arg("debug"), "");
  EXPECT_NE(bad_sbatch_arg("--array=0-9"), "");
  EXPECT_NE(bad_sbatch_arg("-a5"), "");
  EXPECT_NE(bad_sbatch_arg("--dependency=afterok:1"), "");
  EXPECT_NE(bad_sbatch_arg("--output=x"), "");
  EXPECT_NE(bad_sbatch_arg("--x\n#SBATCH --y"), "");
}

// ---------------------------------------------------------------------------------------------------
// What sbatch, squeue and sacct print (their formats as Slurm 22.05 prints them)

TEST(SlurmOutput, SbatchParsable) {
  EXPECT_EQ(parse_job_id("123\n"), "123");
  EXPECT_EQ(parse_job_id("4567;cluster2\n"), "4567");
  EXPECT_EQ(parse_job_id(""), std::nullopt);
  EXPECT_EQ(parse_job_id("sbatch: error: Batch job submission failed: Invalid partition name specified\n"),
            std::nullopt);
}

TEST(SlurmOutput, Squeue) {
  const auto j = parse_squeue(
      "6_0                                             COMPLETED               0           None\n"
      "6_2                                             FAILED                  768         NonZeroExitCode\n"
      "10                                              CANCELLED               36608       None\n"
      "11                                              FAILED                  9           None\n"
      "6_[3-5]                                         PENDING                 0           "
      "(ReqNodeNotAvail, UnavailableNodes:vm)\n");
  ASSERT_EQ(j.size(), 5u);
  EXPECT_EQ(j[0].id, "6_0");
  EXPECT_EQ(j[0].state, "COMPLETED");
  EXPECT_EQ(j[0].exit, 0);
  EXPECT_EQ(j[1].exit, 3);    // 768 = 3 << 8
  EXPECT_EQ(j[2].exit, 143);  // the shell's exit after SIGTERM
  EXPECT_EQ(j[3].exit, -9);   // killed by SIGKILL
  EXPECT_EQ(j[4].reason, "(ReqNodeNotAvail, UnavailableNodes:vm)");
}

TEST(SlurmOutput, Sacct) {
  const auto j = parse_sacct("123_0|COMPLETED|0:0\n123_1|CANCELLED by 0|0:15\n124|FAILED|1:0\n");
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[1].state, "CANCELLED");
  EXPECT_EQ(j[1].exit, -15);
  EXPECT_EQ(j[2].exit, 1);
}

TEST(SlurmWatch, FollowsTheArrayAndTheReport) {
  SlurmWatch w("6", 4, "7");
  EXPECT_EQ(w.line(), "shards 4 pending, 0 running, 0 done, 0 failed; report not listed yet");
  w.update(parse_squeue("6_[0-3] PENDING 0 None\n7 PENDING 0 Dependency\n"));
  EXPECT_EQ(w.line(), "shards 4 pending, 0 running, 0 done, 0 failed; report PENDING (Dependency)");
  EXPECT_FALSE(w.report_done());
  w.update(parse_squeue("6_0 RUNNING 0 None\n6_[1-3] PENDING 0 Resources\n7 PENDING 0 Dependency\n"));
  EXPECT_EQ(w.line(), "shards 3 pending, 1 running, 0 done, 0 failed; report PENDING (Dependency)");
  // Task 1 cancelled while pending: Slurm forgets it at once. Task 2 fails.
  w.update(
      parse_squeue("6_0 COMPLETED 0 None\n6_2 FAILED 256 NonZeroExitCode\n6_3 RUNNING 0 None\n"
                   "7 PENDING 0 Dependency\n"));
  EXPECT_EQ(w.line(), "shards 0 pending, 1 running, 1 done, 2 failed; report PENDING (Dependency)");
  w.update(
      parse_squeue("6_0 COMPLETED 0 None\n6_2 FAILED 256 None\n6_3 CANCELLED 36608 None\n"
                   "7 RUNNING 0 None\n"));
  EXPECT_FALSE(w.report_done());
  w.update(
      parse_squeue("6_0 COMPLETED 0 None\n6_2 FAILED 256 None\n6_3 CANCELLED 36608 None\n"
                   "7 FAILED 256 NonZeroExitCode\n"));
  EXPECT_TRUE(w.report_done());
  EXPECT_EQ(w.report_state(), "FAILED");
  EXPECT_EQ(w.report_exit(), 1);
  EXPECT_EQ(w.failed_tasks(), 3u);
}

TEST(SlurmWatch, AReportCancelledWhilePendingIsDoneWithoutAnExit) {
  SlurmWatch w("6", 1, "7");
  w.update(parse_squeue("6_0 RUNNING 0 None\n7 PENDING 0 Dependency\n"));
  w.update(parse_squeue("6_0 COMPLETED 0 None\n"));
  EXPECT_TRUE(w.report_done());
  EXPECT_EQ(w.report_state(), "CANCELLED");
  EXPECT_EQ(w.report_exit(), std::nullopt);
}

TEST(SlurmWatch, CompletedJobsForgottenBySqueueKeepTheirState) {
  SlurmWatch w("6", 2, "7");
  w.update(parse_squeue("6_0 COMPLETED 0 None\n6_1 RUNNING 0 None\n7 PENDING 0 Dependency\n"));
  w.update(parse_squeue("6_1 COMPLETED 0 None\n7 COMPLETED 0 None\n"));  // 6_0 purged
  EXPECT_EQ(w.line(), "shards 0 pending, 0 running, 2 done, 0 failed; report COMPLETED");
  EXPECT_EQ(w.report_exit(), 0);
}

// ---------------------------------------------------------------------------------------------------
// The command runner

TEST(Command, CapturesBothOutputsAndTheExit) {
  const CommandResult r = run_command({"sh", "-c", "echo out; echo err >&2; exit 3"}, 10);
  EXPECT_TRUE(r.started);
  EXPECT_EQ(r.exit, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_FALSE(r.ok());
  const CommandResult missing = run_command({"no-such-command-hil-test"}, 10);
  EXPECT_FALSE(missing.started);
  EXPECT_NE(missing.describe().find("not found on PATH"), std::string::npos);
  const CommandResult slow = run_command({"sh", "-c", "exec sleep 30"}, 0.2);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_EQ(slow.exit, -9);
}

// ---------------------------------------------------------------------------------------------------
// The report of a sweep whose shards never ran: every run missing, a failure, not "no run found"

TEST_F(TempDir, ReportOfASweepWithNoRunNamesEveryRunMissing) {
  write(dir_ / "base.yaml", "name: b\nduration_s: 2\n");
  write(dir_ / "none.yaml", "sweep:\n  base: base.yaml\n  seeds: [1, 2, 3]\n");
  const SweepSpec spec = load_sweep_file((dir_ / "none.yaml").string());
  const Expansion ex = expand_sweep(spec);
  write(dir_ / "shards/sweep.json", sweep_json(spec, ex));
  const Collection c = collect({(dir_ / "shards").string()});
  EXPECT_TRUE(c.runs.empty());
  SummaryOptions so;
  so.out_dir = (dir_ / "report").string();
  so.plots = false;
  const Summary s = write_summary(c, so);
  EXPECT_FALSE(s.pass());
  ASSERT_EQ(s.sweeps.size(), 1u);
  EXPECT_EQ(s.sweeps[0].missing.size(), 3u);
  EXPECT_NE(read(dir_ / "report/junit.xml").find("missing: 0000-seed1, 0001-seed2, 0002-seed3"),
            std::string::npos);
  // A folder with neither runs nor a sweep.json is still an error.
  fs::create_directories(dir_ / "empty");
  EXPECT_THROW(collect({(dir_ / "empty").string()}), InputError);
}
