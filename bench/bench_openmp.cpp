// The OpenMP runtime's fixed costs on this machine, which bound what two threads can win per DEM step
// (docs/performance.md, "Two threads"): an empty parallel region (fork + join) and a barrier, for the
// team sizes the engine uses. Time per region / barrier is the benchmark's time per iteration.
#include <benchmark/benchmark.h>
#include <omp.h>

namespace {

void BM_OmpEmptyRegion(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  int sink = 0;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    {
      benchmark::DoNotOptimize(sink);
    }
  }
}

void BM_OmpBarrier(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr int kBarriersPerIteration = 1000;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    for (int b = 0; b < kBarriersPerIteration; ++b) {
#pragma omp barrier
    }
  }
  state.SetItemsProcessed(state.iterations() * kBarriersPerIteration);  // items/s = barriers per second
}

}  // namespace

BENCHMARK(BM_OmpEmptyRegion)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OmpBarrier)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
