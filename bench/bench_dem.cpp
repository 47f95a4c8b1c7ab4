// DEM engine throughput: 2 mm spheres in a 9 cm drum at ~40 % fill rotating at 15 rpm, dt = 1e-5 s,
// skin 0.5 mm, latching-spring normal + tangential history.
//   BM_Drum/<N>/<threads>/<variant>          real WallSet walls (Bullet BVH + exact triangles)
//   BM_DrumAnalytic/<N>/<threads>/<variant>  analytic cylinder + end planes (engine cost alone)
// variant 0: e = 0.9, mu_s/mu_d = 0.5/0.4, frictionless end caps (the paper's drum); 1: the same with
// cohesion K = 60; 2: matched to the meshed-cap peer decks of bench/peers (e = 0.6, mu = 0.5 static and
// dynamic on particles and on every wall, end caps included; compare_drum.sh's liggghts-1r/-2r,
// lammps-1r/-2r); 3: the same material with frictionless end caps (mu = 0.5 on particles and the
// mantle only), matched to the plane-wall peer decks (liggghts-plane-*, lammps-plane-*), the case
// compare_drum.sh times by default.
// N = 3600: 1 cm long drum; N = 20000: 5.5 cm long drum. The settled bed is cached in
// $TMPDIR/vgdr_bench_dem_<N>.ckpt (delete it to re-prepare). Counters: particle_steps/s, coordination
// (pair contacts per particle), wall_contacts/particle_step (BM_Drum), max_overlap/d,
// bytes_per_particle (engine), wall_fraction (share of the step spent finding wall contacts).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "particles/bed.h"
#include "particles/bed_preparation.h"
#include "tests/particles/dem_test_support.h"

namespace vp = vgdr::particles;

namespace {

double drum_length(int n) { return n <= 4000 ? 0.01 : 0.055; }

enum class Variant { kPaperDrum = 0, kCohesive = 1, kPeerMatched = 2, kPeerMatchedFreeCaps = 3 };

Variant variant_of(std::int64_t arg) {
  if (arg < 0 || arg > 3) throw std::invalid_argument("bench_dem: variant must be 0, 1, 2 or 3");
  return static_cast<Variant>(arg);
}

bool peer_material(Variant v) { return v == Variant::kPeerMatched || v == Variant::kPeerMatchedFreeCaps; }

vp::Material bench_material(Variant v) {
  vp::Material m;  // K1 = 2000 N/m, e = 0.9, 2500 kg/m^3: dt = 1e-5 s is 0.69 x the safe limit
  m.mu_s_pp = 0.5;
  m.mu_d_pp = 0.4;
  m.mu_s_pw = 0.5;
  m.mu_d_pw = 0.4;
  m.bond_number = v == Variant::kCohesive ? 60.0 : 0.0;
  if (peer_material(v)) {  // the peers' e = 0.6 and mu = 0.5 (K2 = K1 / e^2 is larger: see engine_for)
    m.restitution = 0.6;
    m.mu_d_pp = 0.5;
    m.mu_d_pw = 0.5;
  }
  return m;
}

// End caps frictionless except in variant 2 (the meshed-cap peer decks give every wall friction).
void set_cap_friction(vp::DemEngine& eng, std::uint32_t front, std::uint32_t back, Variant v) {
  if (v == Variant::kPeerMatched) return;
  eng.set_wall_friction(front, 0.0, 0.0);
  eng.set_wall_friction(back, 0.0, 0.0);
}

vp::BedPreparationParams bench_bed(int n) {
  vp::BedPreparationParams p;
  p.drum.radius_m = 0.045;
  p.drum.length_m = drum_length(n);
  p.drum.max_chord_error_m = 2e-6;
  p.seed = 2024;
  p.min_settle_time_s = 0.15;
  p.max_settle_time_s = 0.6;
  p.settle_ke_per_particle_J = 1e-9;
  return p;
}

// Settled bed (cached on disk): the engine checkpoint; the walls are rebuilt deterministically.
vp::DemEngine settled_engine(int n) {
  const char* tmp = std::getenv("TMPDIR");
  const std::filesystem::path path =
      std::filesystem::path(tmp ? tmp : "/tmp") / ("vgdr_bench_dem_" + std::to_string(n) + ".ckpt");
  if (std::ifstream in(path, std::ios::binary); in) {
    try {
      return vp::DemEngine::load(in);
    } catch (const std::exception&) {
      // Written by an older engine (checkpoint version changed): prepare the bed again.
    }
  }
  vp::DemParams dem;
  vp::Bed bed = vp::prepare_bed(bench_bed(n), bench_material(Variant::kPaperDrum), dem);
  std::ofstream out(path, std::ios::binary);
  bed.engine().save(out);
  return std::move(bed.engine());
}

vp::DemEngine engine_for(int n, int threads, Variant v) {
  const vp::DemEngine settled = settled_engine(n);
  std::stringstream buf;
  settled.save(buf);
  vp::DemEngine e = vp::DemEngine::load(buf);
  // Re-create with the requested thread count (chunks) and material.
  vp::DemParams prm = e.params();
  prm.num_threads = threads;
  // The peers' dt = 1e-5 s is 0.104 x the critical step of e = 0.6's unloading stiffness K2 = K1 / 0.36,
  // just above the engine's safe fraction of 0.1 (stable, 9.6x below the critical step itself).
  prm.allow_unsafe_timestep = peer_material(v);
  vp::DemEngine fresh(bench_material(v), prm, e.particles());
  return fresh;
}

class TimedSource final : public vp::WallContactSource {
 public:
  explicit TimedSource(vp::WallContactSource& inner) : inner_(inner) {}
  void find_contacts(const vp::ParticleState& p, double range, std::vector<vp::WallContact>& out) override {
    timed([&] { inner_.find_contacts(p, range, out); });
  }
  void find_contacts_hinted(const vp::ParticleState& p, double range, std::vector<vp::WallContact>& out,
                            const vp::ParticleMotionHint& hint) override {
    timed([&] { inner_.find_contacts_hinted(p, range, out, hint); });
  }
  double seconds = 0.0;

 private:
  template <class F>
  void timed(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  vp::WallContactSource& inner_;
};

constexpr double kOmega = 15.0 * 2.0 * std::numbers::pi / 60.0;

void BM_Drum(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const Variant v = variant_of(state.range(2));
  vp::WallSet walls;
  vp::DrumGeometry g = bench_bed(n).drum;
  const vp::DrumWallIds ids = vp::add_drum_walls(walls, g);
  vp::DemEngine eng = engine_for(n, threads, v);
  set_cap_friction(eng, static_cast<std::uint32_t>(ids.cap_front), static_cast<std::uint32_t>(ids.cap_back), v);
  vp::WallSetContactSource src(walls, eng.threads_in_use());
  TimedSource timed(src);
  double angle = 0.0;
  const double dt = eng.params().timestep_s;
  auto advance = [&](int steps) {
    for (int s = 0; s < steps; ++s) {
      angle += kOmega * dt;
      for (std::uint32_t w : ids.all()) walls.set_motion(w, vp::drum_motion(angle, kOmega));
      eng.step(timed);
    }
  };
  advance(2000);  // warm-up: flow starts, lists and caches fill
  timed.seconds = 0.0;
  walls.reset_stats();
  const int steps = 200;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    advance(steps);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["particle_steps/s"] =
      benchmark::Counter(double(eng.particles().size()) * steps * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes_per_particle"] = double(eng.memory_bytes()) / double(eng.particles().size());
  state.counters["particles"] = double(eng.particles().size());
  state.counters["wall_fraction"] = timed.seconds / total;
  state.counters["coordination"] = eng.contact_diagnostics().coordination_number;
  state.counters["max_overlap/d"] = eng.peak_overlap_over_diameter();
  const double evaluations = double(eng.particles().size()) * steps * double(state.iterations());
  const vp::WallStats& ws = walls.stats();
  state.counters["tri_tests/particle_step"] = double(ws.triangle_tests) / evaluations;
  state.counters["wall_contacts/particle_step"] = double(ws.contacts) / evaluations;
  state.counters["bvh_queries/particle_step"] = double(ws.bvh_queries) / evaluations;
  state.counters["skipped/particle_step"] = double(ws.skipped) / evaluations;
}

void BM_DrumAnalytic(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const Variant v = variant_of(state.range(2));
  vp::DemEngine eng = engine_for(n, threads, v);
  set_cap_friction(eng, 1, 2, v);
  vp::testing::CylinderWall cyl(0.045, 0.5 * drum_length(n), kOmega);
  TimedSource timed(cyl);
  eng.run(2000, timed);
  timed.seconds = 0.0;
  const int steps = 200;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    eng.run(steps, timed);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["particle_steps/s"] =
      benchmark::Counter(double(eng.particles().size()) * steps * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes_per_particle"] = double(eng.memory_bytes()) / double(eng.particles().size());
  state.counters["particles"] = double(eng.particles().size());
  state.counters["wall_fraction"] = timed.seconds / total;
  state.counters["coordination"] = eng.contact_diagnostics().coordination_number;
}

}  // namespace

BENCHMARK(BM_DrumAnalytic)->ArgsProduct({{3600}, {1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Drum)->ArgsProduct({{3600}, {1, 2}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DrumAnalytic)->ArgsProduct({{20000}, {1, 2}, {0}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Drum)->ArgsProduct({{20000}, {1, 2}, {0, 2, 3}})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
