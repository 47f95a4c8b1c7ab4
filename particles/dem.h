// The cohesive DEM engine: spheres with latching-spring normal, incrementally slipping tangential and
// square-well cohesive contacts (particles/contact_laws.h), Verlet leap-frog time stepping, a Verlet
// half neighbour list with skin, contact histories, per-wall loads and diagnostics.
// The engine does not know wall geometry: each step it asks a WallContactSource for the particle–wall
// contacts at the current positions (particles/bed.h adapts the Bullet-backed WallSet).
// SI units, world frame z up. Model and formulas: docs/dem-model.md.
// Code (particles/dem/): engine.cpp (set-up, observers), validation.cpp, neighbors.cpp (list rebuild,
// work chunks), wall_contacts.cpp, forces.cpp (contact loops), integration.cpp (step),
// checkpoint_io.cpp (save/load).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsp/units.h"
#include "particles/contact_batch.h"
#include "particles/contact_laws.h"
#include "particles/neighbor_list.h"
#include "particles/particle_state.h"
#include "particles/wall_contact.h"

namespace vgdr::particles {

// Supplies the particle–wall contacts at the particles' current positions.
class WallContactSource {
 public:
  virtual ~WallContactSource() = default;
  // Every contact with overlap_m > -cohesion_range_m; out is cleared first. The engine sorts the
  // result by (particle, wall) if it is not already (stable, so order within a pair is kept).
  virtual void find_contacts(const ParticleState& particles, double cohesion_range_m,
                             std::vector<WallContact>& out) = 0;
  // The same, told what the engine guarantees about the particles' motion since its previous call
  // (ParticleMotionHint). The engine calls this one; sources that can use the hint override it, and
  // their result must not depend on it.
  virtual void find_contacts_hinted(const ParticleState& particles, double cohesion_range_m,
                                    std::vector<WallContact>& out, const ParticleMotionHint& hint) {
    (void)hint;
    find_contacts(particles, cohesion_range_m, out);
  }
};

// No walls at all.
class NoWalls final : public WallContactSource {
 public:
  void find_contacts(const ParticleState&, double, std::vector<WallContact>& out) override { out.clear(); }
};

struct DemParams {
  double timestep_s = 1e-5;                                    // fixed dt, > 0
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0, 0, -kStandardGravity_m_s2);  // also sets the well
                                                  // depth K m |g|; a scenario sets it from dem.gravity_m_s2
  double skin_m = 0.5e-3;                                      // Verlet skin, > 0
  // Bounding box; a particle centre leaving it stops the run. Along y it is the periodic slice
  // [domain_lo_m.y, domain_hi_m.y) when periodic_y.
  Eigen::Vector3d domain_lo_m = Eigen::Vector3d(-1, -1, -1);
  Eigen::Vector3d domain_hi_m = Eigen::Vector3d(1, 1, 1);
  bool periodic_y = false;
  // dt must be <= timestep_safety_fraction * critical_timestep(K1, K2, min mass), in (0, 1].
  double timestep_safety_fraction = 0.1;
  bool allow_unsafe_timestep = false;
  // Number of work chunks (= OpenMP threads) of the force loop, >= 1; 0 = omp_get_max_threads() at
  // construction. Results are bit-identical for a given value, whatever OMP_NUM_THREADS says.
  int num_threads = 1;
  // Verification only: use the cohesive kernel even when bond_number == 0 (must change nothing).
  bool force_cohesive_kernel = false;
};

// Throws std::invalid_argument naming the field ("dem.timestep_s", ...).
void validate(const DemParams& params, const char* prefix = "dem");

// A run stopped because the state became invalid (NaN/Inf or a particle left the domain).
class DemRunError : public std::runtime_error {
 public:
  DemRunError(const std::string& what, std::uint32_t particle_id, std::uint64_t step)
      : std::runtime_error(what), particle_id_(particle_id), step_(step) {}
  std::uint32_t particle_id() const { return particle_id_; }
  std::uint64_t step() const { return step_; }
 private:
  std::uint32_t particle_id_;
  std::uint64_t step_;
};

// Load exerted BY the particles ON one wall.
struct WallLoad {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();           // world frame
  Eigen::Vector3d moment_origin_N_m = Eigen::Vector3d::Zero();  // about the world origin, sum p x F
};

// Contact statistics of the last force evaluation.
struct ContactDiagnostics {
  std::size_t pair_contacts = 0;           // overlapping particle pairs
  std::size_t wall_contacts = 0;           // overlapping particle–wall contacts
  std::size_t cohesive_pair_contacts = 0;  // pairs inside the square well (bond_number > 0)
  std::size_t cohesive_wall_contacts = 0;  // wall contacts inside the square well (bond_number > 0)
  std::size_t sliding_contacts = 0;        // pair + wall contacts in the sliding state
  double coordination_number = 0.0;        // 2 pair_contacts / N (walls not counted)
  double max_overlap_over_diameter = 0.0;  // pairs: alpha/(r_i + r_j); walls: alpha/(2 r_i)
};

class DemEngine {
 public:
  // Validates material, params and particles (radius > 0, inside the domain, cohesion range <=
  // smallest radius, dt safe unless allowed). Throws std::invalid_argument.
  DemEngine(const Material& material, const DemParams& params, ParticleState particles);

  // One time step of dt: kick (dt/2), drift (dt), neighbour-list rebuild if any particle moved more
  // than skin/2, wall contacts from `walls` at the new positions (wall motions must already be
  // those of the new time), contact forces, kick (dt/2). The very first step first evaluates the
  // forces at the initial positions. Throws DemRunError on NaN/Inf or escape.
  void step(WallContactSource& walls);
  void run(std::size_t steps, WallContactSource& walls);

  const ParticleState& particles() const { return p_; }
  const Material& material() const { return material_; }
  const DemParams& params() const { return params_; }
  std::uint64_t step_count() const { return step_; }
  double time_s() const { return time_s_; }

  // Replaces the material (e.g. switch cohesion on after settling). Forces are re-evaluated at the
  // next step; histories are kept. Validated like the constructor.
  void set_material(const Material& material);
  // Overrides the particle–wall friction of one wall (e.g. the paper's frictionless end walls:
  // mu_s = mu_d = 0). Other walls use material.mu_s_pw / mu_d_pw. Requires 0 <= mu_d <= mu_s.
  void set_wall_friction(std::uint32_t wall, double mu_static, double mu_dynamic);
  // Changes the gravity vector from the next step on (e.g. a tilting-table test). The well depth
  // K m |g| follows |g|.
  void set_gravity(const Eigen::Vector3d& gravity_m_s2);
  // Sets all velocities and angular velocities to zero.
  void zero_velocities();
  // Removes the particles with keep[k] == 0 (k = current array index). Histories of removed particles
  // are dropped; the neighbour list is rebuilt at the next step.
  void remove_particles(const std::vector<std::uint8_t>& keep);
  // Moves the whole assembly rigidly: x -> rotation x + translation_m for every centre; velocities,
  // angular velocities, the forces and torques of the last evaluation, the tangential histories and
  // the wall-contact normals turn with it, and the last step's wall loads are carried along
  // (M_origin -> R M + t x R F). Contacts between particles are unchanged, so are those with walls that
  // the caller moves by the same motion before the next step (e.g. a bed settled in the drum at rest
  // placed in the rig's start pose). `rotation` must be orthonormal (|R^T R - I| <= 1e-12); with
  // periodic_y it must keep the y axis (R e_y = e_y, e_y^T R = e_y^T) and translation_m.y() == 0.
  // Throws std::invalid_argument, leaving the engine unchanged, for a bad motion or a centre it would
  // move out of the domain.
  void move_rigidly(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation_m);

  // Loads of the last step, indexed by wall id (size = largest wall id seen + 1).
  const std::vector<WallLoad>& wall_loads() const { return wall_loads_; }
  // Sums of wall_loads() over the steps since the last reset, and the number of those steps.
  const std::vector<WallLoad>& accumulated_wall_loads() const { return wall_load_sums_; }
  std::uint64_t accumulated_steps() const { return accumulated_steps_; }
  void reset_wall_load_accumulators();

  const ContactDiagnostics& contact_diagnostics() const { return diag_; }
  // The particle–wall contacts of the last force evaluation that overlap (gap contacts of the cohesion
  // range excluded), in (particle, wall) order, particle indices into particles(). Kept through
  // save()/load(), array reorderings and remove_particles(); empty before the first step.
  std::vector<WallTouch> wall_touches() const;
  // Largest max_overlap_over_diameter since construction or the last reset.
  double peak_overlap_over_diameter() const { return peak_overlap_; }
  void reset_peak_overlap() { peak_overlap_ = 0.0; }

  Eigen::Vector3d center_of_mass_m() const;
  double total_mass_kg() const;
  // Moment of inertia of the assembly about the line through `point_m` along `direction`
  // (normalised internally): sum m_i d_i^2 + sum 2/5 m_i r_i^2 [kg m^2].
  double moment_of_inertia(const Eigen::Vector3d& point_m, const Eigen::Vector3d& direction) const;
  double translational_kinetic_energy_J() const;
  double rotational_kinetic_energy_J() const;
  double kinetic_energy_J() const { return translational_kinetic_energy_J() + rotational_kinetic_energy_J(); }
  // OpenMP threads the engine actually uses now (1 for small systems; see use_threads()).
  int threads_in_use() const { return use_threads() ? chunks_ : 1; }
  std::size_t neighbor_list_builds() const { return builds_; }
  std::size_t neighbor_pairs() const { return list_.pair_count(); }

  // FNV-1a over positions, velocities, angular velocities, forces, histories and the step counter.
  std::uint64_t state_hash() const;
  // Bytes held by particle arrays, neighbour list, histories and force buffers.
  std::size_t memory_bytes() const;

  // Full binary state (material, params, particles, neighbour list, histories, counters), with a
  // magic and version tag. A loaded engine continues bit-identically.
  void save(std::ostream& out) const;
  // Throws std::runtime_error on a bad magic/version or a truncated stream.
  static DemEngine load(std::istream& in);

 private:
  using PairHistory = PairListHistory;  // tangential force on the list's i particle [N], max overlap [m]
  struct WallHistory {
    std::uint32_t particle, wall;
    double tx, ty, tz, max_overlap_m;
    double nx, ny, nz;  // normal of the contact (to match contacts of one (particle, wall) pair)
    std::uint8_t sliding;
  };
  struct ChunkStats {
    std::size_t pair_contacts, wall_contacts, cohesive_pairs, cohesive_walls, sliding;
    double max_overlap;
  };

  // The engine's identity in ParticleMotionHint::source: moves with the engine's state, renewed on a
  // copy (a copy's wall calls do not continue the original's).
  struct HintIdentity {
    std::unique_ptr<char> token = std::make_unique<char>();
    HintIdentity() = default;
    HintIdentity(const HintIdentity&) : token(std::make_unique<char>()) {}
    HintIdentity& operator=(const HintIdentity&) {
      token = std::make_unique<char>();
      return *this;
    }
    HintIdentity(HintIdentity&&) noexcept = default;
    HintIdentity& operator=(HintIdentity&&) noexcept = default;
  };

  DemEngine() = default;
  void check_setup() const;
  void configure_grid();
  void rebuild_neighbor_list();
  // Chunk row boundaries (chunk_row_begin_) by estimated work: neighbour-list entries and wall contacts.
  void compute_chunk_rows();
  // From chunk_row_begin_: each chunk's write range and force buffers.
  void partition_chunks();
  // Forces and torques at the current state (particles/dem/forces.cpp), in steps: the wall contacts
  // (query_wall_contacts, assign_wall_contacts_to_chunks), each chunk's wall histories and pair and
  // wall forces into its buffer (chunk_forces), the fixed-order sum of the buffers, the diagnostics.
  // With reduce = false the sum is left to the caller (add_chunk_buffers over every row, e.g. fused
  // with the half kick that follows): p_.f then holds chunk 0's part only.
  void compute_forces(WallContactSource& walls, bool reduce = true);
  // The contacts from `walls` with the motion hint, sorted by (particle, wall) and checked; sizes
  // the wall loads (particles/dem/wall_contacts.cpp).
  void query_wall_contacts(WallContactSource& walls);
  // wall_hist_ of the chunk's wall contacts from wall_hist_prev_: each contact takes the history of
  // the same (particle, wall) contact whose normal turned least (by less than 60 degrees).
  // Preconditions: assign_wall_contacts_to_chunks done, wall_hist_ sized to the contacts.
  void match_wall_histories(int chunk);
  // chunk_wall_begin_: the wall contacts of each chunk's rows.
  void assign_wall_contacts_to_chunks();
  void chunk_forces(int chunk, ChunkStats& s);
  template <bool Cohesive, bool PeriodicY>
  void pair_forces(int chunk, double* f[6], ChunkStats& s);
  template <bool Cohesive>
  void wall_forces(int chunk, double* f[6], ChunkStats& s, std::vector<WallLoad>& loads);
  // F += F_c over rows [begin, end) for chunks c = 1, 2, ... in order (the fixed-order reduction).
  void add_chunk_buffers(std::size_t begin, std::size_t end);
  // diag_, wall_loads_ and peak_overlap_ from the chunks' statistics and loads.
  void collect_contact_diagnostics(const std::vector<ChunkStats>& stats);
  // Calls f(begin, end, chunk) for each force chunk's rows [chunk_row_begin_[c], chunk_row_begin_[c+1]):
  // chunk c on thread c when par, so that a chunk's particles stay in the cache of the core that
  // computes their forces; else every chunk in order on this thread. Precondition: the list is valid.
  template <class F>
  void for_chunk_rows(bool par, F&& f) const;
  [[noreturn]] void report_bad_state() const;
  // Threads are used only with >= 512 particles per chunk (results do not depend on it).
  bool use_threads() const { return chunks_ > 1 && p_.size() >= 512u * static_cast<std::size_t>(chunks_); }
  bool cohesive_kernel() const { return material_.bond_number > 0.0 || params_.force_cohesive_kernel; }

  Material material_;
  DemParams params_;
  ParticleState p_;
  double K2_N_m_ = 0.0, set_factor_ = 0.0, kT_N_m_ = 0.0, g_mag_ = 0.0;
  int chunks_ = 1;
  double slip_dt_ = 0.0;  // dt of the tangential slip increment (0 for a pure re-evaluation)

  CellGrid grid_;
  HalfNeighborList list_;
  std::vector<PairHistory> pair_hist_;
  std::vector<std::uint8_t> pair_sliding_;
  std::vector<double> x_ref_, y_ref_, z_ref_;  // positions at the last list build
  bool list_valid_ = false;
  bool forces_valid_ = false;
  std::vector<std::uint32_t> chunk_row_begin_;  // chunks_ + 1 row boundaries
  std::vector<std::uint32_t> chunk_write_end_;  // one past the largest index a chunk writes
  std::vector<std::vector<double>> buffers_;    // per chunk >= 1: 6 * N force/torque accumulators

  // Motion since the last wall-contact call (ParticleMotionHint): continuous unless particles were
  // added or removed; the largest displacement bound, m; the permutation of the arrays since then.
  HintIdentity hint_identity_;
  std::uint64_t wall_calls_ = 0;
  bool wall_hint_continuous_ = false;
  double wall_hint_displacement_m_ = 0.0;
  bool wall_hint_permuted_ = false;
  std::vector<std::uint32_t> wall_hint_order_;
  std::vector<std::uint8_t> wrapped_;  // periodic: rows wrapped in y by the last drift (current index)

  std::vector<WallContact> wall_contacts_;
  std::vector<WallHistory> wall_hist_, wall_hist_prev_;
  std::vector<std::int64_t> wall_match_;  // index into wall_hist_prev_ per contact, -1 none
  std::vector<std::uint32_t> chunk_wall_begin_;

  std::vector<WallLoad> wall_loads_, wall_load_sums_;
  std::vector<double> wall_mu_s_, wall_mu_d_;  // per-wall overrides; NaN = use the material
  std::vector<std::vector<WallLoad>> chunk_wall_loads_;
  std::uint64_t accumulated_steps_ = 0;
  ContactDiagnostics diag_;
  double peak_overlap_ = 0.0;
  std::uint64_t step_ = 0;
  double time_s_ = 0.0;
  std::size_t builds_ = 0;
};

}  // namespace vgdr::particles
