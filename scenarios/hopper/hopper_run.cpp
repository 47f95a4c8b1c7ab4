// simulate_hopper: fill, settle with the gate closed, open the gate, discharge while sampling, classify.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "particles/bed.h"
#include "particles/bed_preparation.h"
#include "particles/hopper/drum_bed_transfer.h"
#include "particles/hopper/fill.h"
#include "particles/hopper/vessel_walls.h"
#include "scenarios/hopper/hopper.h"
#include "scenarios/report/vtk.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
namespace ph = particles::hopper;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The drum bed moved block by block into the vessel, up to the lattice fill's count.
particles::ParticleState drum_bed_fill(const HopperScenario& s, const ph::HopperGeometry& g, double density_kg_m3,
                                       HopperRunResult::DrumFill& f) {
  const HopperSpec& h = s.hopper;
  if (s.drum_bed.grains.empty())
    throw std::invalid_argument("hopper: fill = \"drum_bed\" but the scenario holds no drum bed (load it with load_hopper_scenario)");
  check_drum_bed_grains(s.drum_bed, h);
  check_drum_bed_material(s.drum_bed, s.material, h);
  const auto seed = static_cast<std::uint64_t>(h.seed);
  const auto max_particles = static_cast<std::size_t>(h.max_particles);
  const std::size_t target = ph::lattice_fill(g, density_kg_m3, seed, max_particles).size();
  std::vector<ph::SourceGrain> grains;
  grains.reserve(s.drum_bed.grains.size());
  for (const DrumBedGrain& q : s.drum_bed.grains) grains.push_back({q.x_m, q.y_m, q.z_m, q.radius_m});
  const ph::DrumBedTransfer tr = ph::transfer_drum_bed(grains, g, h.drum_bed_block_over_d * h.particle_diameter_m, seed, target);
  particles::ParticleState ps;
  for (std::size_t i = 0; i < tr.centres_m.size(); ++i) ps.add(tr.centres_m[i], tr.radii_m[i], density_kg_m3);
  f.source_grains = s.drum_bed.grains.size();
  f.transfer = tr.counts;
  return ps;
}

particles::ParticleState initial_fill(const HopperScenario& s, const ph::HopperGeometry& g, double density_kg_m3,
                                      HopperRunResult& res) {
  const HopperSpec& h = s.hopper;
  const auto seed = static_cast<std::uint64_t>(h.seed);
  const auto max_particles = static_cast<std::size_t>(h.max_particles);
  particles::ParticleState ps;
  switch (fill_kind(h)) {
    case ph::FillKind::drum_bed: ps = drum_bed_fill(s, g, density_kg_m3, res.drum_fill); break;
    case ph::FillKind::random:
      ps = ph::random_fill(g, density_kg_m3, h.random_fill_solid_fraction, seed, max_particles);
      break;
    case ph::FillKind::lattice: ps = ph::lattice_fill(g, density_kg_m3, seed, max_particles); break;
  }
  if (ps.size() == 0) throw std::invalid_argument("hopper: no particle fits the vessel (hopper.top_diameter_over_d too small)");
  return ps;
}

// The bed with the gate closed after settling (velocities zeroed, the run's material set).
particles::Bed settled_bed(const HopperScenario& s, const ph::HopperGeometry& g, const particles::Material& mat,
                           particles::DemParams dem, ph::VesselWalls& vessel, HopperRunResult& res) {
  const HopperSpec& h = s.hopper;
  particles::WallSet walls;
  vessel = ph::add_vessel_walls(walls, g);
  particles::ParticleState ps = initial_fill(s, g, mat.density_kg_m3, res);
  const double d = g.particle_diameter_m();
  const double side = g.top_radius_m() + 10.0 * d;
  dem.domain_lo_m = Eigen::Vector3d(-side, -side, g.removal_plane_z_m() - 20.0 * d);
  dem.domain_hi_m = Eigen::Vector3d(side, side, g.vessel_top_m() + 20.0 * d);
  // Settling: cohesion off for the lattice and random insertions (fresh grains poured in); ON for the
  // drum bed, whose cohesive clusters and loose packing are what the transfer carries over (turning
  // cohesion off would let them collapse; docs/hopper.md).
  particles::Material fill_mat = mat;
  if (fill_kind(h) != ph::FillKind::drum_bed) fill_mat.bond_number = 0.0;
  particles::Bed bed(std::move(walls), particles::DemEngine(fill_mat, dem, std::move(ps)));
  const particles::SettleParams settle{h.settle_ke_per_particle_J, 0.05, h.max_settle_time_s, "hopper"};
  res.settle_time_s = particles::settle_bed(bed, settle, mat).settle_time_s;
  return bed;
}

// The settled fill: particle count, mass, bulk densities, Beverloo (x Rose-Tanaka) and Jenike.
void describe_fill(const HopperScenario& s, const ph::HopperGeometry& g, const particles::DemEngine& eng,
                   const particles::Material& mat, double g_m_s2, HopperRunResult& res) {
  res.initial_particles = eng.particles().size();
  res.initial_mass_kg = eng.total_mass_kg();
  const ph::FillDensities rho = ph::fill_densities(g, eng.particles(), res.initial_mass_kg);
  res.fill_height_m = rho.fill_height_m;
  res.bulk_density_kg_m3 = rho.bulk_density_kg_m3;
  res.interior_bulk_density_kg_m3 = rho.interior_bulk_density_kg_m3;
  res.beverloo_flat_rate_kg_s =
      ph::beverloo_rate_kg_s(res.interior_bulk_density_kg_m3, 2.0 * g.orifice_radius_m(), g.particle_diameter_m(), g_m_s2);
  res.beverloo_rate_kg_s = res.beverloo_flat_rate_kg_s * ph::rose_tanaka_factor(ph::half_angle_from_vertical_deg(g));
  res.jenike = ph::jenike_expectation(ph::half_angle_from_vertical_deg(g), g.flat_bottom(),
                                      s.hopper.effective_friction_angle_deg, mat.mu_d_pw);
}

// Removes the discharged particles; adds their mass to discharged_mass_kg (one by one, in index
// order) and counts those removed beside the vessel. Returns whether any was removed.
bool remove_discharged(particles::DemEngine& eng, const ph::HopperGeometry& g, double& discharged_mass_kg,
                       std::size_t& sideways) {
  const auto& p = eng.particles();
  std::vector<std::uint8_t> keep(p.size(), 1);
  bool any = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!ph::particle_discharged(g, p.x[i], p.y[i], p.z[i])) continue;
    keep[i] = 0;
    discharged_mass_kg += p.mass[i];
    any = true;
    if (!(p.z[i] < g.removal_plane_z_m())) ++sideways;
  }
  if (any) eng.remove_particles(keep);
  return any;
}

// The discharge after the gate opened: steps, removal every ~1 ms, a sample every
// hopper.sample_interval_s, the stop rules, VTK snapshots; fills res.samples and the speed map.
void discharge(const HopperScenario& s, const ph::HopperGeometry& g, particles::Bed& bed, const ph::VesselWalls& vessel,
               double g_m_s2, const fs::path& vtk_dir, bool quiet, HopperRunResult& res) {
  const HopperSpec& h = s.hopper;
  auto& eng = bed.engine();
  const double dt = eng.params().timestep_s;
  const double t_open = eng.time_s();
  ph::open_gate(bed.walls(), vessel);
  ph::SpeedMap map = ph::make_speed_map(g);
  const double v_stag = h.stagnant_speed_fraction * std::sqrt(g_m_s2 * 2.0 * g.orifice_radius_m());
  const std::size_t steps_per_sample = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(h.sample_interval_s / dt)));
  const std::size_t removal_every = std::max<std::size_t>(1, std::min<std::size_t>(steps_per_sample, static_cast<std::size_t>(std::lround(1e-3 / dt))));
  const double omega = 2.0 * std::numbers::pi * h.vibration_frequency_Hz;
  const bool vib = h.vibration_amplitude_m > 0.0;
  const bool vtk = !vtk_dir.empty() && h.vtk_interval_s > 0.0;
  double discharged = 0.0, last_discharge_t = 0.0, next_vtk = 0.0;
  int vtk_index = 0;
  if (vtk) fs::create_directories(vtk_dir);
  res.samples.push_back({0.0, 0.0, kNaN, kNaN, 0.0, kNaN});
  for (std::uint64_t k = 1;; ++k) {
    if (vib) {
      const double t_new = eng.time_s() + dt - t_open;
      ph::displace_vessel(bed.walls(), vessel, h.vibration_amplitude_m * std::sin(omega * t_new),
                          h.vibration_amplitude_m * omega * std::cos(omega * t_new));
    }
    bed.step();
    const double t = eng.time_s() - t_open;
    if (k % removal_every == 0 && remove_discharged(eng, g, discharged, res.discharged_sideways)) last_discharge_t = t;
    if (k % steps_per_sample == 0) {
      const bool flowing = res.samples.back().discharged_mass_kg < discharged;
      res.samples.push_back(ph::measure_flow_sample(g, eng.particles(), t, discharged, v_stag));
      if (flowing) ph::accumulate_speeds(map, eng.particles());
      const bool empty = (res.initial_mass_kg - discharged) < h.empty_fraction * res.initial_mass_kg;
      if (!quiet && res.samples.size() % 20 == 0)
        std::cerr << "\rhopper: t = " << t << " s, discharged " << 100.0 * discharged / res.initial_mass_kg << " %   " << std::flush;
      // Run a little past "empty" so the last stragglers are counted, but stop on a stall.
      if (empty && eng.particles().size() == 0) break;
      if (empty && t - last_discharge_t >= h.arch_window_s) break;
      if (t >= h.discharge_time_s) break;
      if (t - last_discharge_t >= h.stall_stop_s) break;
    }
    if (vtk && t >= next_vtk) {
      write_vtk_snapshot(vtk_dir, vtk_index++, bed, t);
      next_vtk += h.vtk_interval_s;
    }
  }
  if (!quiet) std::cerr << "\n";
  res.map_nr = map.nr;
  res.map_nz = map.nz;
  res.map_dr_m = map.dr_m;
  res.map_dz_m = map.dz_m;
  res.map_mean_speed = ph::mean_speeds(map);
}

}  // namespace

HopperRunResult simulate_hopper(const HopperScenario& s, const fs::path& vtk_dir, bool quiet) {
  const HopperSpec& h = s.hopper;
  validate(h);
  const auto wall_t0 = std::chrono::steady_clock::now();
  const ph::HopperGeometry g = hopper_geometry(h);
  particles::Material mat = dem_material_for(s.material, h.particle_diameter_m);  // K rescaled to d
  particles::validate(mat);
  const particles::DemParams dem = dem_params(s.dem);
  const double g_m_s2 = dem.gravity_m_s2.norm();
  HopperRunResult res;
  ph::VesselWalls vessel;
  particles::Bed bed = settled_bed(s, g, mat, dem, vessel, res);
  describe_fill(s, g, bed.engine(), mat, g_m_s2, res);
  discharge(s, g, bed, vessel, g_m_s2, vtk_dir, quiet, res);
  ph::ClassificationRule rule;
  rule.initial_mass_kg = res.initial_mass_kg;
  rule.arch_window_s = h.arch_window_s;
  rule.empty_fraction = h.empty_fraction;
  rule.mass_flow_velocity_ratio = h.mass_flow_velocity_ratio;
  rule.mass_flow_max_stagnant_fraction = h.mass_flow_max_stagnant_fraction;
  res.stats = ph::classify_hopper_flow(res.samples, rule);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_t0).count();
  return res;
}

}  // namespace vgdr::scenarios
