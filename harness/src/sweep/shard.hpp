// Shards: a deterministic K-th of a sweep's runs, so that a batch system can spread one sweep over
// many machines. Run i (its index in the expansion, expand.hpp) belongs to shard i mod N; K is
// 0-based. Every machine expands the same sweep file to the same runs, so the N shards partition
// the sweep exactly, whatever N (shards beyond the number of runs are empty).
//
// --shard auto reads the index and count that a batch system gives each task, first found wins:
//   HIL_SHARD_INDEX, HIL_SHARD_COUNT            set by hand (any system; 0-based)
//   SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT
//                                               a Slurm job array (contiguous: --array=0-N-1)
//   JOB_COMPLETION_INDEX, HIL_SHARD_COUNT       a Kubernetes Indexed Job (Kubernetes sets no
//                                               count: put completions in HIL_SHARD_COUNT)
//   CI_NODE_INDEX - 1, CI_NODE_TOTAL            GitLab CI `parallel: N` (its index is 1-based)
// GitHub Actions sets nothing of the kind: pass --shard ${{ matrix.shard }}/N.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace hil::harness::sweep {

struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  std::string source;  ///< where K/N came from ("--shard 2/8", "SLURM_ARRAY_TASK_ID=..."), for messages
  [[nodiscard]] bool contains(std::size_t run_index) const { return run_index % count == index; }
  [[nodiscard]] bool whole() const { return count == 1; }
};

/// "K/N" with 0 <= K < N, 1 <= N <= 1000000. Throws std::invalid_argument with the reason.
Shard parse_shard(std::string_view text);

/// Returns the value of an environment variable or nullptr (std::getenv in the CLI, a map in tests).
using GetEnv = std::function<const char*(const char*)>;

/// --shard auto. Throws std::invalid_argument naming the variables when none (or a bad one) is set.
Shard shard_from_environment(const GetEnv& getenv);

}  // namespace hil::harness::sweep
