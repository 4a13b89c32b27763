// Sweep throughput: `hil sweep` of 8 short runs (bench_sweep.yaml: a 6 s hover, 8 seeds) with
// --jobs 1 .. the number of cores, and twice that. Each iteration is one whole sweep, timed on the
// wall clock; runs_per_min is the throughput. Repetitions of the different --jobs are interleaved at
// random (--benchmark_enable_random_interleaving, on by default here) so that a shared machine's
// load drifts into every case alike, and their medians can be compared as a ratio.
//   ./hil bench Sweep     or     build/release/tests/harness/sweep/bench_sweep --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "sweep/runner.hpp"

namespace {

constexpr int kRuns = 8;

void BM_SweepJobs(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const std::string out = std::string(HIL_BENCH_OUT) + "/jobs" + std::to_string(jobs);
  const std::string cmd = std::string("'") + HIL_EXE + "' sweep '" + HIL_BENCH_SWEEP +
                          "' --no-plots --out '" + out + "' --jobs " + std::to_string(jobs) + " > '" + out +
                          ".log' 2>&1";
  std::filesystem::create_directories(HIL_BENCH_OUT);
  double seconds = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(out);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc != 0) {
      state.SkipWithError(("hil sweep failed (see " + out + ".log)").c_str());
      break;
    }
  }
  // Runs per minute of wall time (a plain number: its median over repetitions is the figure).
  if (seconds > 0)
    state.counters["runs_per_min"] = kRuns * 60.0 * static_cast<double>(state.iterations()) / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  std::string interleave = "--benchmark_enable_random_interleaving=true";
  bool given = false;
  for (int i = 1; i < argc; ++i)
    given = given || std::string(argv[i]).rfind("--benchmark_enable_random_interleaving", 0) == 0;
  if (!given) args.insert(args.begin() + 1, interleave.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  const int cores = hil::harness::available_cores();
  auto* b = benchmark::RegisterBenchmark("BM_SweepJobs", BM_SweepJobs);
  for (int j = 1; j <= cores; ++j) b->Arg(j);
  b->Arg(2 * cores)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
