// The coupled bed + rig, short: the mean load-cell reading with powder equals the static moment
// balance of frame, counterweight and bed; the exchange is consistent in both directions.
#include <gtest/gtest.h>

#include <cmath>

#include "coupling/cosim.h"
#include "coupling/exchange.h"
#include "particles/bed_preparation.h"
#include "rig/rig_model.h"
#include "rig/statics.h"

namespace vgdr::coupling {
namespace {

// A bench-scale rig around the 9 cm x 1 cm drum, every noise source off.
rig::RigParams quiet_bench_rig() {
  rig::RigParams r;
  r.drum.outer_diameter_m = 0.096;
  r.drum.wall_thickness_m = 0.003;
  r.drum.depth_m = 0.016;
  r.drum.end_plate_thickness_m = 0.003;
  r.imperfection.enabled = false;
  r.base_vibration.enabled = false;
  r.floor_noise.enabled = false;
  r.load_cell.noise_sigma_N = 0.0;
  return r;
}

particles::Bed small_bed(std::uint64_t seed, double bond_number) {
  particles::BedPreparationParams p;
  p.drum.radius_m = 0.045;
  p.drum.length_m = 0.01;
  p.sizes.diameter_m = 4e-3;
  p.fill_fraction = 0.3;
  p.seed = seed;
  p.max_settle_time_s = 2.0;
  particles::Material m;
  m.bond_number = bond_number;
  m.restitution = 0.5;
  particles::DemParams d;
  d.timestep_s = 2e-5;
  return particles::prepare_bed(p, m, d);
}

struct CoupledRun {
  std::vector<rig::RigSample> samples;
  std::vector<TruthSample> truth;
  double static_load_N = 0.0;
  double bed_mass_kg = 0.0;
};

CoupledRun run_coupled(bool rotating, double duration_s, double interval_s, double bond_number) {
  particles::Bed bed = small_bed(3, bond_number);
  rig::RigParams r = quiet_bench_rig();
  r.drive.enabled = rotating;
  r.drive.speed_rpm = 15.0;
  const double mass = bed.engine().total_mass_kg();
  const auto initial = rig::static_bed_load(r, mass, bed.engine().center_of_mass_m());
  rig::RigModel model(r, 7, initial);
  std::vector<std::uint32_t> drum{0, 1, 2};
  CoSimulation cosim(bed, drum, {}, model, CouplingParams{interval_s}, 1.0);
  CoupledRun out;
  out.bed_mass_kg = mass;
  out.static_load_N = rig::static_load_N(r, initial);
  cosim.advance_to(duration_s, out.samples, out.truth);
  return out;
}

TEST(CouplingGrid, TimesSnapUpToWholeIntervalsAndMultiplesStay) {
  EXPECT_DOUBLE_EQ(ceil_to_coupling_interval_s(0.0, 5e-4), 0.0);
  EXPECT_NEAR(ceil_to_coupling_interval_s(60.0 / 7.0 * 0.25, 5e-4), 2.1430, 1e-12);  // 2.142857 s
  EXPECT_NEAR(ceil_to_coupling_interval_s(1.0, 5e-4), 1.0, 1e-12);       // a multiple stays
  EXPECT_NEAR(ceil_to_coupling_interval_s(10.0, 5e-4), 10.0, 1e-12);     // 20000 intervals, rounding-safe
  EXPECT_NEAR(ceil_to_coupling_interval_s(0.30000000001, 1e-2), 0.30, 1e-12);  // within 1e-9 intervals
  EXPECT_NEAR(ceil_to_coupling_interval_s(0.3001, 1e-2), 0.31, 1e-12);
}

TEST(CoSimulation, BedAtRestReadsTheStaticMomentBalance) {
  const CoupledRun run = run_coupled(false, 0.1, 5e-4, 0.0);
  ASSERT_EQ(run.samples.size(), 200u);
  ASSERT_EQ(run.truth.size(), run.samples.size());
  double mean = 0.0, wall = 0.0, weight = 0.0;
  for (std::size_t i = 100; i < run.samples.size(); ++i) {
    mean += run.samples[i].load_true_N / 100.0;
    wall += run.truth[i].wall_moment_about_pivot_Nm / 100.0;
    weight += run.truth[i].weight_moment_about_pivot_Nm / 100.0;
  }
  // A settled non-cohesive bed (switching cohesion on makes a settled bed ring for a while): its
  // wall loads are its weight, so the mean reading is the static moment balance of frame,
  // counterweight and bed. Tolerance: 1e-3 of the bed's share of the reading (the settled bed still
  // carries a little kinetic energy, ~1e-10 J per particle).
  const double bed_share_N = std::abs(weight) / 0.4;  // lever arm of the load cell ~0.4 m
  EXPECT_NEAR(mean, run.static_load_N, 1e-3 * bed_share_N) << "static balance " << run.static_load_N;
  EXPECT_NEAR(wall, weight, 2e-3 * std::abs(weight));
}

TEST(CoSimulation, RotatingBedLoadsTheDriveAndKeepsTheMeanBalance) {
  const CoupledRun run = run_coupled(true, 0.4, 5e-4, 20.0);
  ASSERT_EQ(run.samples.size(), 800u);
  // The drum turns: the bed's friction torque about the drum axis opposes the drive (sign of -omega).
  double torque = 0.0, weight_moment = 0.0, wall_moment = 0.0;
  for (std::size_t i = 400; i < run.truth.size(); ++i) {
    torque += run.truth[i].wall_torque_about_drum_axis_Nm;
    weight_moment += run.truth[i].weight_moment_about_pivot_Nm;
    wall_moment += run.truth[i].wall_moment_about_pivot_Nm;
  }
  EXPECT_GT(run.samples.back().drum_omega_rad_s, 1.0);
  EXPECT_NE(torque, 0.0);
  // Averaged over 0.2 s, the wall moment is the weight moment (inertial terms average out) within
  // 2 % of the bed weight times the drum radius.
  const double scale = run.bed_mass_kg * 9.81 * 0.045;
  EXPECT_NEAR(wall_moment / 400.0, weight_moment / 400.0, 0.02 * scale);
}

}  // namespace
}  // namespace vgdr::coupling

namespace vgdr::coupling {
namespace {

// The load-cell record converges as the coupling interval shrinks (rotating cohesive bed, 0.15 s,
// against dt_c = 1e-4 s). The errors are printed for docs/coupling.md.
TEST(CoSimulation, LoadCellRecordConvergesAsTheCouplingIntervalShrinks) {
  const double duration = 0.15;
  const CoupledRun ref = run_coupled(true, duration, 1e-4, 20.0);
  std::vector<double> errors;
  for (double dtc : {2e-3, 1e-3, 5e-4}) {
    const CoupledRun r = run_coupled(true, duration, dtc, 20.0);
    ASSERT_EQ(r.samples.size(), ref.samples.size());
    double se = 0.0;
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const double d = r.samples[i].load_true_N - ref.samples[i].load_true_N;
      se += d * d;
    }
    errors.push_back(std::sqrt(se / static_cast<double>(r.samples.size())));
    std::printf("coupling interval %.1e s: RMS load difference vs 1e-4 s: %.3e N\n", dtc, errors.back());
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

}  // namespace
}  // namespace vgdr::coupling
