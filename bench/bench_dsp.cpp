// Benchmarks of the dsp pipeline on a paper-sized record (2000 Hz x 100 s = 200000 samples).
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>

#include <unistd.h>

#include "dsp/analysis.h"
#include "dsp/filter_study.h"
#include "dsp/filter_study_seeds.h"
#include "dsp/recording.h"

namespace {
using namespace vgdr::dsp;

Recording paper_record() {
  Recording r;
  r.sample_rate_hz = 2000.0;
  r.speed_rpm = 15.0;
  std::mt19937_64 rng(2006);
  std::normal_distribution<double> noise(0.0, 0.05);
  r.load.resize(200000);
  for (std::size_t j = 0; j < r.load.size(); ++j) {
    const double t = j / r.sample_rate_hz;
    const double w = 2 * std::numbers::pi;
    r.load[j] = 65.0 + std::sin(w * 0.2 * t) + 0.5 * std::sin(w * 2 * t) + 0.3 * std::sin(w * 20 * t) +
                0.2 * std::sin(w * 180 * t) + noise(rng);
  }
  return r;
}

// The main target: analyze() of an in-memory record, plans reused across iterations.
void BM_AnalyzeBrickwall(benchmark::State& state) {
  const Recording rec = paper_record();
  FftPlanCache cache(state.range(0) ? FftPlanning::measure : FftPlanning::estimate);
  AnalysisOptions o;
  o.bed_weight_N = 25.0;
  analyze(rec, o, cache);  // plan outside the timed loop
  for (auto _ : state) benchmark::DoNotOptimize(analyze(rec, o, cache));
  state.SetLabel(state.range(0) ? "FFTW_MEASURE" : "FFTW_ESTIMATE");
}
BENCHMARK(BM_AnalyzeBrickwall)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_AnalyzeButterworth(benchmark::State& state) {
  const Recording rec = paper_record();
  FftPlanCache cache;
  AnalysisOptions o;
  o.bed_weight_N = 25.0;
  o.filter = FilterKind::butterworth;
  analyze(rec, o, cache);
  for (auto _ : state) benchmark::DoNotOptimize(analyze(rec, o, cache));
}
BENCHMARK(BM_AnalyzeButterworth)->Unit(benchmark::kMillisecond);

// One r2c transform of 200000 samples, ESTIMATE (0) vs MEASURE (1) plans.
void BM_Fft200k(benchmark::State& state) {
  FftPlanCache cache(state.range(0) ? FftPlanning::measure : FftPlanning::estimate);
  auto fft = cache.acquire(200000);
  for (std::size_t j = 0; j < 200000; ++j) fft->real()[j] = std::sin(0.001 * j);
  for (auto _ : state) {
    fft->forward();
    benchmark::DoNotOptimize(fft->spectrum().data());
  }
  state.SetLabel(state.range(0) ? "FFTW_MEASURE" : "FFTW_ESTIMATE");
}
BENCHMARK(BM_Fft200k)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Planning cost of a 200000-point r2c + c2r pair from scratch: FFTW's accumulated wisdom is
// forgotten before each plan (FFTW_MEASURE times candidate algorithms: tens of seconds here).
void BM_Plan200k(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    fftw_forget_wisdom();
    state.ResumeTiming();
    FftPlanCache cache(state.range(0) ? FftPlanning::measure : FftPlanning::estimate);
    benchmark::DoNotOptimize(&*cache.acquire(200000));
  }
  state.SetLabel(state.range(0) ? "FFTW_MEASURE" : "FFTW_ESTIMATE");
}
BENCHMARK(BM_Plan200k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

// Loading a 200000-line CSV (time_s, load_N) from a temporary file.
void BM_LoadCsv200k(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgdr_bench_dsp_" + std::to_string(::getpid()) + ".csv");
  write_recording_csv(path, paper_record());
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  for (auto _ : state) benchmark::DoNotOptimize(load_recording(path));
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadCsv200k)->Unit(benchmark::kMillisecond);

void BM_WriteCsv200k(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgdr_bench_dsp_w_" + std::to_string(::getpid()) + ".csv");
  const Recording rec = paper_record();
  for (auto _ : state) write_recording_csv(path, rec);
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteCsv200k)->Unit(benchmark::kMillisecond);

// A filter-study run of the paper's length (the record above as the load, its 0.2 and 2 Hz tones as the
// truth): what the study computes once per finished run and keeps in filter_evaluation.json.
StudyRun paper_study_run() {
  const Recording rec = paper_record();
  StudyRun run;
  run.material = "bench";
  run.speed_rpm = rec.speed_rpm;
  run.sample_rate_hz = rec.sample_rate_hz;
  run.load_N = rec.load;
  run.truth.resize(rec.load.size());
  for (std::size_t j = 0; j < run.truth.size(); ++j) {
    const double t = j / rec.sample_rate_hz, w = 2 * std::numbers::pi;
    run.truth[j] = std::sin(w * 0.2 * t) + 0.5 * std::sin(w * 2 * t);
  }
  run.truth_to_load_factor = 1.0;
  run.bed_weight_N = 25.0;
  run.structure = {20.0, 180.0, 0.5};
  return run;
}

// Every band of the default grid and both filters (dsp::evaluate_study_run), 1 thread.
void BM_FilterStudyEvaluateRun(benchmark::State& state) {
  const StudyRun run = paper_study_run();
  FilterStudyOptions o;
  o.threads = 1;
  const BandGrid grid = make_band_grid(o.grid);
  FftPlanCache cache;
  evaluate_study_run(run, o, grid, cache);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_study_run(run, o, grid, cache));
}
BENCHMARK(BM_FilterStudyEvaluateRun)->Unit(benchmark::kMillisecond);

// The summary's second pass over the signals (dsp::run_signal_extras: lines, blocks, the 160-point RSD
// profile for both filters).
void BM_FilterStudyRunSignalExtras(benchmark::State& state) {
  const StudyRun run = paper_study_run();
  FilterStudyOptions o;
  o.threads = 1;
  FftPlanCache cache;
  const RunEvaluation ev = evaluate_study_run(run, o, make_band_grid(o.grid), cache);
  const SeedSummaryOptions so;
  for (auto _ : state) benchmark::DoNotOptimize(run_signal_extras(ev.info, run, o, so, cache));
}
BENCHMARK(BM_FilterStudyRunSignalExtras)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
