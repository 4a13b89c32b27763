#include "sweep/shard.hpp"

#include <charconv>
#include <stdexcept>

namespace hil::harness::sweep {
namespace {

constexpr long long kMaxShards = 1000000;

bool to_int(std::string_view s, long long& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

Shard make(long long k, long long n, std::string source) {
  if (n < 1 || n > kMaxShards)
    throw std::invalid_argument(source + ": the shard count must be in [1, " + std::to_string(kMaxShards) +
                                "]");
  if (k < 0 || k >= n)
    throw std::invalid_argument(source + ": the shard index must be in [0, " + std::to_string(n - 1) +
                                "] (0-based: K/N with K < N)");
  Shard s;
  s.index = static_cast<std::size_t>(k);
  s.count = static_cast<std::size_t>(n);
  s.source = std::move(source);
  return s;
}

long long need_int(const GetEnv& env, const char* name, const std::string& context) {
  const char* v = env(name);
  long long x = 0;
  if (v == nullptr) throw std::invalid_argument(context + ": " + name + " is not set");
  if (!to_int(v, x)) throw std::invalid_argument(context + ": " + name + "='" + v + "' is not an integer");
  return x;
}

}  // namespace

Shard parse_shard(std::string_view t) {
  const auto slash = t.find('/');
  long long k = 0, n = 0;
  const std::string source = "--shard " + std::string(t);
  if (slash == std::string_view::npos || !to_int(t.substr(0, slash), k) || !to_int(t.substr(slash + 1), n))
    throw std::invalid_argument(source +
                                ": expected K/N (e.g. 0/4: the first of 4 shards; K is 0-based) or auto");
  return make(k, n, source);
}

Shard shard_from_environment(const GetEnv& env) {
  auto has = [&](const char* n) { return env(n) != nullptr && *env(n) != '\0'; };
  if (has("HIL_SHARD_INDEX")) {
    const std::string ctx = "--shard auto (HIL_SHARD_INDEX)";
    return make(need_int(env, "HIL_SHARD_INDEX", ctx), need_int(env, "HIL_SHARD_COUNT", ctx),
                "HIL_SHARD_INDEX=" + std::string(env("HIL_SHARD_INDEX")) +
                    "/HIL_SHARD_COUNT=" + std::string(env("HIL_SHARD_COUNT")));
  }
  if (has("SLURM_ARRAY_TASK_ID")) {
    const std::string ctx = "--shard auto (Slurm job array)";
    const long long id = need_int(env, "SLURM_ARRAY_TASK_ID", ctx);
    const long long count = need_int(env, "SLURM_ARRAY_TASK_COUNT", ctx);
    const long long min = has("SLURM_ARRAY_TASK_MIN") ? need_int(env, "SLURM_ARRAY_TASK_MIN", ctx) : 0;
    if (has("SLURM_ARRAY_TASK_STEP") && need_int(env, "SLURM_ARRAY_TASK_STEP", ctx) != 1)
      throw std::invalid_argument(ctx +
                                  ": the array has a step (SLURM_ARRAY_TASK_STEP != 1); use --array=0-N-1 "
                                  "or pass --shard K/N");
    if (has("SLURM_ARRAY_TASK_MAX") && need_int(env, "SLURM_ARRAY_TASK_MAX", ctx) - min + 1 != count)
      throw std::invalid_argument(ctx +
                                  ": the array is not contiguous (MAX - MIN + 1 != COUNT); use "
                                  "--array=0-N-1 or pass --shard K/N");
    return make(id - min, count,
                "SLURM_ARRAY_TASK_ID=" + std::to_string(id) + " (min " + std::to_string(min) + ", count " +
                    std::to_string(count) + ")");
  }
  if (has("JOB_COMPLETION_INDEX")) {
    const std::string ctx = "--shard auto (Kubernetes Indexed Job)";
    if (!has("HIL_SHARD_COUNT"))
      throw std::invalid_argument(ctx +
                                  ": Kubernetes sets no shard count; set HIL_SHARD_COUNT to the Job's "
                                  "completions");
    return make(need_int(env, "JOB_COMPLETION_INDEX", ctx), need_int(env, "HIL_SHARD_COUNT", ctx),
                "JOB_COMPLETION_INDEX=" + std::string(env("JOB_COMPLETION_INDEX")) +
                    "/HIL_SHARD_COUNT=" + std::string(env("HIL_SHARD_COUNT")));
  }
  if (has("CI_NODE_INDEX")) {
    const std::string ctx = "--shard auto (GitLab parallel)";
    const long long idx = need_int(env, "CI_NODE_INDEX", ctx);
    return make(idx - 1, need_int(env, "CI_NODE_TOTAL", ctx),
                "CI_NODE_INDEX=" + std::to_string(idx) +
                    " (1-based)/CI_NODE_TOTAL=" + std::string(env("CI_NODE_TOTAL")));
  }
  throw std::invalid_argument(
      "--shard auto: no shard in the environment (HIL_SHARD_INDEX/HIL_SHARD_COUNT, SLURM_ARRAY_TASK_ID/"
      "SLURM_ARRAY_TASK_COUNT, JOB_COMPLETION_INDEX/HIL_SHARD_COUNT or CI_NODE_INDEX/CI_NODE_TOTAL)");
}

}  // namespace hil::harness::sweep
