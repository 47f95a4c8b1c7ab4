#include "particles/bed_preparation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vgdr::particles {
namespace {
[[noreturn]] void fail(const char* prefix, const char* field, double v, const std::string& allowed) {
  std::ostringstream os;
  os.precision(10);
  os << prefix << '.' << field << " = " << v << " is invalid: " << allowed;
  throw std::invalid_argument(os.str());
}
double drum_volume(const DrumGeometry& d) { return std::numbers::pi * d.radius_m * d.radius_m * d.length_m; }
}  // namespace

void validate(const BedPreparationParams& p, const char* prefix) {
  validate(p.drum);
  validate(p.sizes);
  if (!(p.fill_fraction > 0.0 && p.fill_fraction < 1.0))
    fail(prefix, "fill_fraction", p.fill_fraction, "must be in (0, 1): a fill >= 1 cannot fit in the drum");
  if (!(p.packing_fraction > 0.0 && p.packing_fraction <= 0.74))
    fail(prefix, "packing_fraction", p.packing_fraction, "must be in (0, 0.74]");
  if (!(p.lattice_gap_fraction >= 0.0)) fail(prefix, "lattice_gap_fraction", p.lattice_gap_fraction, "must be >= 0");
  if (!(p.jitter_fraction >= 0.0 && p.jitter_fraction <= 0.5 * p.lattice_gap_fraction))
    fail(prefix, "jitter_fraction", p.jitter_fraction, "must be in [0, lattice_gap_fraction / 2] (no overlaps)");
  if (!(p.settle_ke_per_particle_J > 0.0)) fail(prefix, "settle_ke_per_particle_J", p.settle_ke_per_particle_J, "must be > 0");
  if (!(p.min_settle_time_s >= 0.0)) fail(prefix, "min_settle_time_s", p.min_settle_time_s, "must be >= 0");
  if (!(p.max_settle_time_s > p.min_settle_time_s))
    fail(prefix, "max_settle_time_s", p.max_settle_time_s, "must be > min_settle_time_s");
  const double dmax = max_diameter(p.sizes);
  if (dmax >= 2.0 * p.drum.radius_m)
    fail("bed", "sizes.max_diameter", dmax, "the particle is larger than the drum (diameter " +
                                                std::to_string(2.0 * p.drum.radius_m) + " m)");
  if (!p.periodic_y && dmax >= p.drum.length_m)
    fail("bed", "sizes.max_diameter", dmax, "the particle is longer than the drum (length " +
                                                std::to_string(p.drum.length_m) + " m)");
}

std::size_t particle_count_for_fill(const BedPreparationParams& p) {
  validate(p);
  const double target = p.fill_fraction * drum_volume(p.drum) * p.packing_fraction;
  // Draw radii in the order sample_radii would and stop when the solid volume reaches the target.
  std::size_t guess = 16;
  while (true) {
    const std::vector<double> r = sample_radii(p.sizes, guess, p.seed);
    double v = 0.0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      v += 4.0 / 3.0 * std::numbers::pi * r[k] * r[k] * r[k];
      if (v >= target) return k + 1;
    }
    guess *= 2;
    if (guess > (std::size_t{1} << 28)) throw std::invalid_argument("bed: too many particles for the fill");
  }
}

double particle_count_estimate(const BedPreparationParams& p) {
  validate(p);
  const std::vector<double> r = sample_radii(p.sizes, kCountEstimateSamples, p.seed);
  double v = 0.0;
  for (double rk : r) v += 4.0 / 3.0 * std::numbers::pi * rk * rk * rk;
  return p.fill_fraction * drum_volume(p.drum) * p.packing_fraction / (v / static_cast<double>(r.size()));
}

ParticleState insert_particles(const BedPreparationParams& p, const Material& material) {
  validate(p);
  validate(material);
  const std::size_t n = particle_count_for_fill(p);
  const std::vector<double> radii = sample_radii(p.sizes, n, p.seed);
  const double dmax = max_diameter(p.sizes), rmax = 0.5 * dmax;
  const double s = dmax * (1.0 + p.lattice_gap_fraction), jit = p.jitter_fraction * dmax;
  const double R = p.drum.radius_m, half_L = 0.5 * p.drum.length_m;
  const double rho_max = R - rmax - jit - 1e-9 * R;
  std::vector<double> ys;
  double y_pitch = 0.0;  // m, spacing of a periodic slice's sites along y (L / ny)
  if (p.periodic_y) {
    const auto ny = static_cast<std::size_t>(std::floor(p.drum.length_m / s));
    y_pitch = p.drum.length_m / double(ny);
    for (std::size_t k = 0; k < ny; ++k) ys.push_back(-half_L + (double(k) + 0.5) * p.drum.length_m / double(ny));
  } else {
    for (double y = -half_L + rmax + jit + 1e-9 * half_L; y <= half_L - rmax - jit; y += s) ys.push_back(y);
  }
  // Periodic slice: every (x, z) column of sites gets its own random phase along y, its sites keeping
  // their spacing L / ny (neighbouring columns are s > d_max apart in x or z, so nothing overlaps).
  // Without it the sites lie in ny exact planes a gap L / ny - d_max apart that no force crosses at
  // first (no y jitter, mantle normals have no y part): the bed settles as stacked 2-D layers at a
  // solid fraction of about 0.44 and compacts only later, while it turns (docs/dem-model.md).
  Rng phase_rng(p.seed ^ 0x2545f4914f6cdd1dULL);
  std::vector<Eigen::Vector3d> sites;
  const auto nxz = static_cast<int>(std::floor(2.0 * rho_max / s)) + 1;
  for (int iz = 0; iz < nxz; ++iz)
    for (int ix = 0; ix < nxz; ++ix) {
      const double x = -rho_max + ix * s, z = -rho_max + iz * s;
      if (std::hypot(x, z) > rho_max) continue;
      const double phase = p.periodic_y ? phase_rng.uniform(0.0, y_pitch) : 0.0;
      for (const double y0 : ys) {
        double y = y0 + phase;
        if (y >= half_L) y -= p.drum.length_m;  // wrap into the slice [-L/2, L/2)
        sites.emplace_back(x, y, z);
      }
    }
  if (sites.size() < n) {
    std::ostringstream os;
    os << "bed.fill_fraction = " << p.fill_fraction << " cannot fit: " << n
       << " particles are needed but the insertion lattice (spacing " << s << " m) holds only " << sites.size()
       << "; lower fill_fraction or lattice_gap_fraction";
    throw std::invalid_argument(os.str());
  }
  // Sites are in bottom-up order (z major). Take the lowest n.
  Rng rng(p.seed ^ 0x5bd1e9955bd1e995ULL);
  ParticleState ps;
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3d x = sites[k];
    x.x() += rng.uniform(-jit, jit);
    x.z() += rng.uniform(-jit, jit);
    if (!p.periodic_y) x.y() += rng.uniform(-jit, jit);
    ps.add(x, radii[k], material.density_kg_m3);
  }
  return ps;
}

SettleReport settle_bed(Bed& bed, const SettleParams& p, const Material& material_after) {
  const double dt = bed.engine().params().timestep_s;
  const auto block = static_cast<std::size_t>(std::max(1.0, std::round(0.005 / dt)));  // 5 ms
  const std::size_t n = bed.engine().particles().size();
  double ke = 0.0;
  while (true) {
    bed.run(block);
    ke = bed.engine().kinetic_energy_J() / double(n);
    const double t = bed.engine().time_s();
    if (t >= p.min_settle_time_s && ke < p.settle_ke_per_particle_J) break;
    if (t >= p.max_settle_time_s) {
      std::ostringstream os;
      os << p.key_prefix << ": the bed did not settle within " << p.key_prefix << ".max_settle_time_s = " << p.max_settle_time_s
         << " s (KE per particle " << ke << " J > " << p.key_prefix << ".settle_ke_per_particle_J = " << p.settle_ke_per_particle_J << ")";
      throw std::runtime_error(os.str());
    }
  }
  const SettleReport r{bed.engine().time_s(), ke};
  bed.engine().zero_velocities();
  bed.engine().set_material(material_after);
  return r;
}

Bed prepare_bed(const BedPreparationParams& p, const Material& material, DemParams dem,
                BedPreparationReport* report) {
  validate(p);
  ParticleState ps = insert_particles(p, material);
  const double R = p.drum.radius_m, half_L = 0.5 * p.drum.length_m, margin = 0.1 * R;
  dem.periodic_y = p.periodic_y;
  dem.domain_lo_m = Eigen::Vector3d(-R - margin, p.periodic_y ? -half_L : -half_L - margin, -R - margin);
  dem.domain_hi_m = Eigen::Vector3d(R + margin, p.periodic_y ? half_L : half_L + margin, R + margin);
  DrumGeometry drum = p.drum;
  if (p.periodic_y) drum.end_caps = false;
  WallSet walls;
  const DrumWallIds ids = add_drum_walls(walls, drum);
  Material fill_material = material;
  if (!p.cohesion_during_fill) fill_material.bond_number = 0.0;
  DemEngine engine(fill_material, dem, std::move(ps));
  if (drum.frictionless_end_caps) {
    for (const std::int64_t cap : {ids.cap_front, ids.cap_back})
      if (cap >= 0) engine.set_wall_friction(static_cast<std::uint32_t>(cap), 0.0, 0.0);
  }
  Bed bed(std::move(walls), std::move(engine));
  const std::size_t n = bed.engine().particles().size();
  const SettleReport settled = settle_bed(bed, {p.settle_ke_per_particle_J, p.min_settle_time_s, p.max_settle_time_s, "bed"}, material);
  const double settle_time = settled.settle_time_s;
  const double ke = settled.ke_per_particle_J;
  if (report) {
    const auto& q = bed.engine().particles();
    report->particle_count = n;
    report->settle_time_s = settle_time;
    report->ke_per_particle_J = ke;
    report->solid_volume_m3 = 0.0;
    report->free_surface_height_m = -R;
    for (std::size_t i = 0; i < n; ++i) {
      report->solid_volume_m3 += 4.0 / 3.0 * std::numbers::pi * std::pow(q.radius[i], 3);
      report->free_surface_height_m = std::max(report->free_surface_height_m, q.z[i] + q.radius[i]);
    }
    report->nominal_fill_fraction = report->solid_volume_m3 / (p.packing_fraction * drum_volume(p.drum));
  }
  return bed;
}

}  // namespace vgdr::particles
