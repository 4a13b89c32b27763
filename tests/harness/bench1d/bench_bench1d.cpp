// Steps per second of the 1-D model (real mass + wall + the controller library's virtual mass and
// impedance), both schemes. Run: ./hil bench Bench1d
#include <benchmark/benchmark.h>

#include "bench1d/bench1d.hpp"

using namespace hil::harness::bench1d;

namespace {

void BM_Bench1dSteps(benchmark::State& state, Scheme scheme) {
  Params p;
  p.scheme = scheme;
  State s{};
  const int64_t n = 10000;
  for (auto _ : state) {
    s = advance(p, State{}, n);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * n);  // items/s = steps per second
}

}  // namespace

BENCHMARK_CAPTURE(BM_Bench1dSteps, zoh, Scheme::kZoh);
BENCHMARK_CAPTURE(BM_Bench1dSteps, rk4, Scheme::kRk4);
BENCHMARK_MAIN();
