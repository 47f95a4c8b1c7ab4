// Thin composition of the Bullet-backed WallSet (particles/walls.h) with the DEM engine, plus the
// drum wall set (shell + two end discs about the world y axis) and its rotation.
#pragma once
#include <cstdint>
#include <vector>

#include "particles/dem.h"
#include "particles/mesh.h"
#include "particles/walls.h"

namespace vgdr::particles {

// Feeds WallSet::find_contacts to the engine. WallSet parallelises with the default OpenMP team;
// `threads` (> 0) caps that team during the call (its output does not depend on it), so a small bed
// is not slowed down by fork/join and spinning threads. 0 leaves the OpenMP default.
class WallSetContactSource final : public WallContactSource {
 public:
  explicit WallSetContactSource(WallSet& walls, int threads = 0) : walls_(&walls), threads_(threads) {}
  void find_contacts(const ParticleState& p, double cohesion_range_m, std::vector<WallContact>& out) override;
  void find_contacts_hinted(const ParticleState& p, double cohesion_range_m, std::vector<WallContact>& out,
                            const ParticleMotionHint& hint) override;
  void rebind(WallSet& walls) { walls_ = &walls; }
  void set_threads(int threads) { threads_ = threads; }

 private:
  void search(const ParticleState& p, double cohesion_range_m, std::vector<WallContact>& out,
              const ParticleMotionHint* hint);
  WallSet* walls_;
  int threads_;
};

// Cylindrical drum about the world y axis through the origin, y in [-length/2, +length/2].
struct DrumGeometry {
  double radius_m = 0.045;                            // inner radius, > 0
  double length_m = 0.01;                             // inner length, > 0
  double max_chord_error_m = kDefaultMaxChordErrorM;  // tessellation sagitta bound
  bool end_caps = true;                               // false: open ends (use a periodic y slice)
  bool frictionless_end_caps = true;                  // the paper's "frictionless side walls"
};
void validate(const DrumGeometry& g, const char* prefix = "drum");

struct DrumWallIds {
  std::uint32_t shell = 0;
  std::int64_t cap_front = -1;  // disc at y = -length/2 (normal +y); -1 if no caps
  std::int64_t cap_back = -1;   // disc at y = +length/2 (normal -y)
  std::vector<std::uint32_t> all() const;
};
DrumWallIds add_drum_walls(WallSet& walls, const DrumGeometry& g);

// Drum body rotated by angle_rad about +y (through the origin), spinning at omega_rad_s.
RigidMotion drum_motion(double angle_rad, double omega_rad_s);

// WallSet + DemEngine. The wall motions must be set to those of the NEW time before step().
class Bed {
 public:
  Bed(WallSet walls, DemEngine engine) : walls_(std::move(walls)), engine_(std::move(engine)), source_(walls_) {}
  Bed(Bed&& other) noexcept
      : walls_(std::move(other.walls_)), engine_(std::move(other.engine_)), source_(walls_) {}
  Bed& operator=(Bed&&) = delete;
  Bed(const Bed&) = delete;

  void step() {
    sync_threads();
    engine_.step(source_);
  }
  void run(std::size_t steps) {
    sync_threads();
    engine_.run(steps, source_);
  }
  // Steps with every wall in `drum_walls` rotating at omega about +y: before each step the walls are
  // set to angle = angle0 + omega (t + dt), where angle0 is the angle at the current time t.
  void run_rotating(std::size_t steps, const std::vector<std::uint32_t>& drum_walls, double omega_rad_s,
                    double& angle_rad);

  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  DemEngine& engine() { return engine_; }
  const DemEngine& engine() const { return engine_; }
  WallContactSource& contact_source() { return source_; }

 private:
  void sync_threads() { source_.set_threads(engine_.threads_in_use()); }

  WallSet walls_;
  DemEngine engine_;
  WallSetContactSource source_;
};

}  // namespace vgdr::particles
