// Rig alone: 100 s at 2000 Hz output with the bed input re-held every 0.5 ms (as the coupling
// does), default sources on. Target: < 2 s of CPU time on one core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "rig/rig_model.h"

namespace {

void run_held(benchmark::State& state, bool use_bdf) {
  const double duration_s = static_cast<double>(state.range(0));
  vgdr::rig::RigParams p;
  p.integrator.use_bdf = use_bdf;
  long steps = 0;
  for (auto _ : state) {
    vgdr::rig::RigModel model(p, 1);
    std::vector<vgdr::rig::RigSample> samples;
    samples.reserve(static_cast<std::size_t>(duration_s * 2000.0) + 1);
    const long holds = std::lround(duration_s / 5e-4);
    for (long k = 1; k <= holds; ++k) {
      vgdr::rig::BedLoad bed;  // a slowly varying avalanche-like moment and drive torque
      bed.moment_about_pivot_Nm = 0.05 * std::sin(0.003 * static_cast<double>(k));
      bed.torque_about_drum_axis_Nm = 0.01 * std::cos(0.002 * static_cast<double>(k));
      model.set_bed_load(bed);
      model.advance_to(static_cast<double>(k) * 5e-4, samples);
    }
    benchmark::DoNotOptimize(samples.data());
    steps = model.stats().steps;
  }
  state.counters["samples"] = duration_s * 2000.0;
  state.counters["steps_per_hold"] = static_cast<double>(steps) / (duration_s / 5e-4);
}

void BM_RigHeld_Adams(benchmark::State& state) { run_held(state, false); }
void BM_RigHeld_Bdf(benchmark::State& state) { run_held(state, true); }

}  // namespace

BENCHMARK(BM_RigHeld_Adams)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RigHeld_Bdf)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
