// The coupled bed + rig, short: the mean load-cell reading with powder equals the static moment
// balance of frame, counterweight and bed; the exchange is consistent in both directions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <vector>

#include "coupling/cosim.h"
#include "coupling/exchange.h"
#include "particles/bed_preparation.h"
#include "rig/rig_model.h"
#include "rig/statics.h"

namespace vgdr::coupling {
namespace {

// The default rig's frame, counterweight, load cell and drive (the full-size GDR's, not the lighter
// bench-scale preset of scenarios/rigs/bench_scale.toml, which the coupling library cannot read)
// around a 9 cm x 1 cm drum shell, every noise source off. The tests below compare the coupled run
// with this same rig's own static balance and bed-free drive, so the heavier frame only makes the
// bed a smaller share of the reading; their tolerances are set on the bed's share, not the total.
rig::RigParams quiet_rig_around_small_drum() {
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

// `rig_tolerance_factor` multiplies the rig integrator's tolerances (1: the defaults).
CoupledRun run_coupled(bool rotating, double duration_s, double interval_s, double bond_number,
                       double rig_tolerance_factor = 1.0) {
  particles::Bed bed = small_bed(3, bond_number);
  rig::RigParams r = quiet_rig_around_small_drum();
  r.integrator.rtol *= rig_tolerance_factor;
  r.integrator.atol *= rig_tolerance_factor;
  r.integrator.drive_rtol *= rig_tolerance_factor;
  r.integrator.drive_atol *= rig_tolerance_factor;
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

// The start-up jolt (issue 29): the rig starts at its static tilt, the bed was settled in the untilted
// drum. A soft load cell (frame mode 2.5 Hz) tilts this rig by about 1e-3 rad, which moves the drum
// centre by ~80 um, as the bench-scale rig of tests/data/tiny_gdr.toml does. Placed in the rig's pose
// first, the walls do not move at the first step: every particle keeps its distance to the drum axis,
// and the bed's largest overlap stays at the settled bed's over the first 10 ms (the drum turning up
// from the bed at rest adds a few per cent). Left where it settled, the walls jump by the tilt times
// the pivot distance and the overlaps change by much more.
struct StartUp {
  double drum_centre_shift_m = 0.0;     // |drum centre at the start| (the settle frame has it at the origin)
  double settled_overlap = 0.0;         // max overlap / diameter of the settled bed
  double largest_departure = 0.0;       // max over the first 10 ms of |max overlap / settled - 1|
  double axis_distance_change_m = 0.0;  // max change of a particle's distance to the drum axis on placement
};

StartUp start_up(const particles::Bed& settled, bool place_in_rig_pose) {
  particles::WallSet walls;
  particles::DrumGeometry drum;
  drum.radius_m = 0.045;
  drum.length_m = 0.01;
  particles::add_drum_walls(walls, drum);
  particles::Bed bed(std::move(walls), settled.engine());
  rig::RigParams r = quiet_rig_around_small_drum();
  r.drive.speed_rpm = 15.0;
  r.load_cell.target_mode_frequency_hz = 2.5;
  rig::RigModel model(r, 7, rig::static_bed_load(r, bed.engine().total_mass_kg(), bed.engine().center_of_mass_m()));
  CoSimulation cosim(bed, {0, 1, 2}, {}, model, CouplingParams{5e-4}, 1.0);
  StartUp s;
  const rig::DrumPose pose = model.drum_pose();
  s.drum_centre_shift_m = pose.drum_centre_m.norm();
  s.settled_overlap = bed.engine().contact_diagnostics().max_overlap_over_diameter;
  const auto axis_distances = [&](const Eigen::Vector3d& centre) {
    std::vector<double> d;
    const auto& p = bed.engine().particles();
    for (std::size_t i = 0; i < p.size(); ++i) d.push_back(std::hypot(p.x[i] - centre.x(), p.z[i] - centre.z()));
    return d;
  };
  const std::vector<double> before = axis_distances(Eigen::Vector3d::Zero());
  if (place_in_rig_pose) {
    cosim.place_settled_bed_in_rig_pose();
    const std::vector<double> after = axis_distances(pose.drum_centre_m);
    for (std::size_t i = 0; i < before.size(); ++i)
      s.axis_distance_change_m = std::max(s.axis_distance_change_m, std::abs(after[i] - before[i]));
  }
  std::vector<rig::RigSample> samples;
  std::vector<TruthSample> truth;
  constexpr int kIntervals = 20;  // 10 ms
  for (int k = 1; k <= kIntervals; ++k) {
    bed.engine().reset_peak_overlap();
    cosim.advance_to(k * 5e-4, samples, truth);
    for (const double o : {bed.engine().peak_overlap_over_diameter(),
                           bed.engine().contact_diagnostics().max_overlap_over_diameter}) {
      s.largest_departure = std::max(s.largest_departure, std::abs(o / s.settled_overlap - 1.0));
    }
  }
  return s;
}

TEST(CoSimulation, BedPlacedInTheRigsStartPoseStartsWithoutAJolt) {
  const particles::Bed settled = small_bed(3, 0.0);
  const StartUp jolt = start_up(settled, false), placed = start_up(settled, true);
  std::printf("drum centre at the start %.3g um from the settle frame's; largest departure of the max overlap "
              "from the settled bed's (%.4g) over the first 10 ms: %.3g not placed, %.3g placed\n",
              1e6 * placed.drum_centre_shift_m, placed.settled_overlap, jolt.largest_departure,
              placed.largest_departure);
  ASSERT_GT(placed.drum_centre_shift_m, 30e-6) << "the rig starts tilted (else there is nothing to test)";
  EXPECT_LT(placed.axis_distance_change_m, 1e-12);
  EXPECT_LT(placed.largest_departure, 0.1);
  EXPECT_GT(jolt.largest_departure, 0.1);
}

TEST(CouplingGrid, TimesSnapUpToWholeIntervalsAndMultiplesStay) {
  EXPECT_DOUBLE_EQ(ceil_to_coupling_interval_s(0.0, 5e-4), 0.0);
  EXPECT_NEAR(ceil_to_coupling_interval_s(60.0 / 7.0 * 0.25, 5e-4), 2.1430, 1e-12);  // 2.142857 s
  EXPECT_NEAR(ceil_to_coupling_interval_s(1.0, 5e-4), 1.0, 1e-12);       // a multiple stays
  EXPECT_NEAR(ceil_to_coupling_interval_s(10.0, 5e-4), 10.0, 1e-12);     // 20000 intervals, rounding-safe
  EXPECT_NEAR(ceil_to_coupling_interval_s(0.30000000001, 1e-2), 0.30, 1e-12);  // within 1e-9 intervals
  EXPECT_NEAR(ceil_to_coupling_interval_s(0.3001, 1e-2), 0.31, 1e-12);
}

TEST(CoSimulation, RefusesWallIdsOutsideTheBedsWallSet) {
  particles::Bed bed = small_bed(3, 0.0);
  const rig::RigParams r = quiet_rig_around_small_drum();
  rig::RigModel model(r, 7, rig::static_bed_load(r, bed.engine().total_mass_kg(), bed.engine().center_of_mass_m()));
  ASSERT_EQ(bed.walls().wall_count(), 3u);  // mantle and two end caps
  try {
    CoSimulation cosim(bed, {0, 1, 2}, {7}, model, CouplingParams{5e-4}, 1.0);
    FAIL() << "a frame wall id outside the wall set was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wall id 7 is not in the bed's wall set (3 walls)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(CoSimulation(bed, {0, 3}, {}, model, CouplingParams{5e-4}, 1.0), std::invalid_argument);
  try {
    CoSimulation cosim(bed, {0, 1}, {1, 2}, model, CouplingParams{5e-4}, 1.0);
    FAIL() << "a wall both turning with the drum and fixed to the frame was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wall id 1 is both a drum wall and a frame wall"), std::string::npos)
        << e.what();
  }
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

// Mean motor current over samples [from, end) of the same quiet rig turning with no bed at all.
double mean_current_without_bed_A(double duration_s, std::size_t from) {
  rig::RigParams r = quiet_rig_around_small_drum();
  r.drive.speed_rpm = 15.0;
  rig::RigModel model(r, 7);
  std::vector<rig::RigSample> samples;
  model.advance_to(duration_s, samples);
  double current = 0.0;
  for (std::size_t i = from; i < samples.size(); ++i) current += samples[i].motor_current_A;
  return current / static_cast<double>(samples.size() - from);
}

TEST(CoSimulation, RotatingBedLoadsTheDriveAndKeepsTheMeanBalance) {
  const CoupledRun run = run_coupled(true, 0.4, 5e-4, 20.0);
  ASSERT_EQ(run.samples.size(), 800u);
  double torque = 0.0, weight_moment = 0.0, wall_moment = 0.0, current = 0.0;
  for (std::size_t i = 400; i < run.truth.size(); ++i) {
    torque += run.truth[i].wall_torque_about_drum_axis_Nm / 400.0;
    weight_moment += run.truth[i].weight_moment_about_pivot_Nm / 400.0;
    wall_moment += run.truth[i].wall_moment_about_pivot_Nm / 400.0;
    current += run.samples[i].motor_current_A / 400.0;
  }
  const double omega = run.samples.back().drum_omega_rad_s;
  EXPECT_GT(omega, 1.0);
  // The lifted bed's torque about the drum axis opposes the drum's rotation. Convention (rig/rig_model.cpp):
  // BedLoad::torque_about_drum_axis_Nm adds to the drum's equation of motion about +y, and
  // drum_omega_rad_s is its rate about +y, so opposing means torque * omega < 0. Its size is that of
  // the bed's weight on a lever of a fraction of the radius (>= 2 % of m g R).
  const double scale = run.bed_mass_kg * kStandardGravity_m_s2 * 0.045;
  EXPECT_LT(torque * omega, 0.0) << "mean bed torque " << torque << " N m at omega " << omega << " rad/s";
  EXPECT_GT(std::abs(torque), 0.02 * scale) << torque;
  // The drive carries it: the mean motor current is higher than the same rig's with no bed, by about
  // the bed torque brought to the motor (|T| / (k_t n)).
  const double empty_current = mean_current_without_bed_A(0.4, 400);
  const rig::RigParams r = quiet_rig_around_small_drum();
  const double expected_excess = std::abs(torque) / (r.drive.motor.torque_constant_Nm_A * r.drive.gear_ratio);
  std::printf("mean motor current: with bed %.6e A, without %.6e A, excess %.3e A (|T|/(k n) = %.3e A)\n", current,
              empty_current, current - empty_current, expected_excess);
  EXPECT_GT(current, empty_current);
  EXPECT_NEAR(current - empty_current, expected_excess, 0.2 * expected_excess);
  // Averaged over 0.2 s, the wall moment is the weight moment (inertial terms average out) within
  // 2 % of the bed weight times the drum radius.
  EXPECT_NEAR(wall_moment, weight_moment, 0.02 * scale);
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

// The study behind docs/figures/coupling-convergence/ (disabled: run by hand, see docs/coupling.md):
// the same bed and rig as above over the same 0.15 s, coupling intervals 5 ms ... 0.1 ms against a
// reference coupled every DEM step (20 us), plus the sensitivity floor: a run with the reference's
// interval whose rig integrator tolerances are 1000 x tighter (a perturbation that is not a coupling
// error at all). Writes convergence.dat there: block 0, one row per interval (RMS and largest
// load_true_N difference over the record, RMS over its first third, CPU time of the run); block 1,
// the floor run's row. convergence.gp in the same folder turns it into convergence.png.
struct RecordDifference {
  double rms_N = 0.0;
  double max_N = 0.0;
  double rms_first_third_N = 0.0;
};

RecordDifference record_difference(const CoupledRun& a, const CoupledRun& b) {
  RecordDifference out;
  double se = 0.0, se_first = 0.0;
  const std::size_t n = a.samples.size(), first = n / 3;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = a.samples[i].load_true_N - b.samples[i].load_true_N;
    se += d * d;
    if (i < first) se_first += d * d;
    out.max_N = std::max(out.max_N, std::abs(d));
  }
  out.rms_N = std::sqrt(se / static_cast<double>(n));
  out.rms_first_third_N = std::sqrt(se_first / static_cast<double>(first));
  return out;
}

// The coupling-interval study behind docs/figures/coupling-convergence (docs/coupling.md): the RMS
// difference of the load-cell record against a reference coupled every DEM step falls as the
// interval shrinks, and at 1 ms is already within the rig integrator's own sensitivity (the
// reference with 1000 x tighter tolerances). Writes convergence.dat to $VGDR_FIGURE_DIR when set
// (the documented command), else to a scratch folder. ~11 s on one core.
TEST(CoSimulation, CouplingIntervalStudyConvergesToTheIntegratorFloor) {
  const double duration = 0.15, reference_interval_s = 2e-5;
  double total_cpu_s = 0.0;
  const auto timed = [&](double dtc, double tolerance_factor, double& cpu_s) {
    const std::clock_t c0 = std::clock();
    CoupledRun r = run_coupled(true, duration, dtc, 20.0, tolerance_factor);
    cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    total_cpu_s += cpu_s;
    return r;
  };
  double ref_cpu_s = 0.0;
  const CoupledRun ref = timed(reference_interval_s, 1.0, ref_cpu_s);
  const char* figure_dir = std::getenv("VGDR_FIGURE_DIR");
  const std::filesystem::path dir = figure_dir ? std::filesystem::path(figure_dir)
                                               : std::filesystem::temp_directory_path() / "vgdr_coupling_convergence";
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / "convergence.dat");
  ASSERT_TRUE(out) << dir;
  out << "# Coupling-interval convergence of the load-cell record (tests/coupling/cosim_test.cpp,\n"
         "# CoSimulation.CouplingIntervalStudyConvergesToTheIntegratorFloor): rotating cohesive bed\n"
         "# (~300 x 4 mm, K = 20, 15 rpm, 9 cm x 1 cm drum, noise off), 0.15 s = "
      << ref.samples.size() << " samples at 2000 Hz,\n"
      << "# load_true_N against a reference coupled every DEM step (dt_c = " << reference_interval_s
      << " s, CPU " << ref_cpu_s << " s).\n"
      << "# block 0: interval_s  rms_difference_N  max_difference_N  rms_first_third_N  cpu_s\n";
  const std::vector<double> intervals_s = {5e-3, 3e-3, 2e-3, 1e-3, 5e-4, 1e-4};
  std::vector<double> rms_N;
  for (double dtc : intervals_s) {
    double cpu_s = 0.0;
    const CoupledRun r = timed(dtc, 1.0, cpu_s);
    ASSERT_EQ(r.samples.size(), ref.samples.size());
    const RecordDifference d = record_difference(r, ref);
    rms_N.push_back(d.rms_N);
    out << dtc << ' ' << d.rms_N << ' ' << d.max_N << ' ' << d.rms_first_third_N << ' ' << cpu_s << '\n';
    std::printf("coupling interval %.1e s: RMS %.3e N, max %.3e N, RMS first third %.3e N (CPU %.2f s)\n", dtc,
                d.rms_N, d.max_N, d.rms_first_third_N, cpu_s);
  }
  double floor_cpu_s = 0.0;
  const CoupledRun tight = timed(reference_interval_s, 1e-3, floor_cpu_s);
  const RecordDifference f = record_difference(tight, ref);
  out << "\n\n# block 1: sensitivity floor: the reference interval with 1000 x tighter rig integrator tolerances\n"
      << "# interval_s  rms_difference_N  max_difference_N  rms_first_third_N  cpu_s\n"
      << reference_interval_s << ' ' << f.rms_N << ' ' << f.max_N << ' ' << f.rms_first_third_N << ' '
      << floor_cpu_s << '\n';
  std::printf("sensitivity floor (tolerances x 1e-3): RMS %.3e N, max %.3e N, RMS first third %.3e N\n", f.rms_N,
              f.max_N, f.rms_first_third_N);
  out << "# study CPU time " << total_cpu_s << " s (8 runs)\n";
  // Measured 2026-12-14 (docs/coupling.md): 4.4e-3, 1.3e-3, 6.2e-4, 2.4e-4, 1.7e-4, 6.7e-5 N; floor 2.2e-4 N.
  for (std::size_t i = 1; i < 4; ++i) EXPECT_LT(rms_N[i], rms_N[i - 1]) << "interval " << intervals_s[i];
  EXPECT_GT(rms_N[0], 10.0 * rms_N[3]);        // 5 ms -> 1 ms: an order of magnitude
  EXPECT_LT(rms_N[3], 2.0 * f.rms_N);          // 1 ms: at the integrator's sensitivity floor
  EXPECT_LT(rms_N[5], rms_N[3]);               // 0.1 ms: below it
  std::printf("study CPU time %.1f s; wrote %s\n", total_cpu_s, (dir / "convergence.dat").string().c_str());
  EXPECT_TRUE(out.good());
}

}  // namespace
}  // namespace vgdr::coupling
