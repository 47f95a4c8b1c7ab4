// WallSet: rigid triangle-mesh walls for the DEM. Candidate triangles come from a Bullet BVH
// (btBvhTriangleMeshShape, quantized, zero margin) queried in each wall's body frame; the contact
// itself is an exact sphere-triangle closest-point test (Ericson, Real-Time Collision Detection
// 5.1.5) followed by a reduction to the true contact set. Candidate lists are cached per particle and
// wall with a skin (like a Verlet list), tracked in the wall body frame, so rotating walls work. A planar
// mesh (e.g. a drum's end cap) also gets the disc of its plane that it covers: a sphere over that disc
// has the plane's contact, found without triangle tests.
// See docs/walls.md. SI units; world frame as in wall_contact.h.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "particles/mesh.h"
#include "particles/wall_contact.h"

namespace vgdr::particles {

// Voronoi region of a triangle in which the closest point lies.
enum class TriangleRegion : std::uint8_t { kFace, kEdgeAB, kEdgeBC, kEdgeCA, kVertexA, kVertexB, kVertexC };

struct ClosestPointOnTriangle {
  Eigen::Vector3d point_m;   // closest point on the (closed) triangle
  TriangleRegion region;     // feature the point lies on
};

// Exact closest point of triangle (a, b, c) to point p (Ericson 5.1.5). Pure; any frame.
// Precondition: the triangle is not degenerate.
ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c);

struct WallOptions {
  std::uint32_t material_id = 0;      // for the engine's material table; not used by WallSet
  // One-sided (false): only the side the triangle normals point to is solid-free; a sphere centre
  // behind a face (within the face's prism) is reported as a deep contact pushing it back along the
  // face normal, and edge/vertex features are ignored from behind. Two-sided (true): both sides.
  bool two_sided = false;
  // Contact-set reduction: two candidate contacts on this wall whose normals differ by less than this
  // angle are the same contact (the closer one is kept). deg, in [0, 90].
  double merge_angle_deg = 30.0;
};
void validate(const WallOptions& options);

struct WallSetParams {
  // Candidate-cache skin, m (>= 0). Candidates are all triangles whose AABB meets the sphere's AABB
  // inflated by skin_m; the list is reused while the particle's body-frame displacement since the
  // query stays within skin_m (minus any growth of radius + cohesion range). 0 disables caching.
  double skin_m = 0.5e-3;
  // Particles per OpenMP work chunk in find_contacts (> 0). Output does not depend on it.
  std::uint32_t chunk_particles = 256;
};
void validate(const WallSetParams& params);

struct WallStats {
  std::uint64_t bvh_queries = 0;      // Bullet BVH AABB queries issued
  std::uint64_t cache_hits = 0;       // (particle, wall) evaluations served from the candidate cache
  std::uint64_t triangle_tests = 0;   // exact closest-point tests
  std::uint64_t contacts = 0;         // contacts reported after reduction
  std::uint64_t skipped = 0;          // (particle, pose group) screenings skipped by the motion hint
  std::uint64_t disc_evaluations = 0;  // (particle, wall) evaluations answered by the wall's planar disc
};

// Upper bound, m, on how far a point moves in a wall's body frame (p_b = R^T (p - t)) between two
// poses, when it moved at most max_world_displacement_m in the world and lay inside the world box
// [box_lo_m, box_hi_m] at the first pose. Preconditions: rotations orthonormal (set_motion's
// tolerance), max_world_displacement_m >= 0.
double body_frame_displacement_bound(const RigidMotion& before, const RigidMotion& now,
                                     double max_world_displacement_m, const Eigen::Vector3d& box_lo_m,
                                     const Eigen::Vector3d& box_hi_m);

class WallSet {
 public:
  explicit WallSet(const WallSetParams& params = {});
  ~WallSet();
  WallSet(WallSet&&) noexcept;
  WallSet& operator=(WallSet&&) noexcept;
  WallSet(const WallSet&) = delete;
  WallSet& operator=(const WallSet&) = delete;

  // Adds a wall with the given body-frame mesh (validated) and identity motion; returns its id
  // (0, 1, 2, ... in order of addition). Invalidates the candidate cache.
  std::uint32_t add_wall(std::string name, TriangleMesh body_mesh, const WallOptions& options = {});

  // Sets the wall's pose and velocity (world_point = rotation * body_point + translation_m). The caller
  // composes rotations about any axis; the mesh is never re-centred. Throws std::invalid_argument if
  // the id is unknown or rotation is not orthonormal with det +1 (tolerance 1e-9).
  void set_motion(std::uint32_t wall, const RigidMotion& motion);

  // All contacts of spheres (x[i], y[i], z[i]; radius[i]), i < n, with every wall whose overlap
  // is >= -cohesion_range_m (touching, or gap <= cohesion_range_m). Output (out is cleared first)
  // is ordered by particle, then wall, then by decreasing overlap within a wall, and is
  // bit-identical to find_contacts_uncached and independent of the number of OpenMP threads.
  // Parallelised internally with OpenMP over fixed particle chunks; not reentrant (it updates the
  // candidate cache) — do not call concurrently on one WallSet. Particle arrays may be reordered
  // between calls: cache validity is purely geometric.
  // With a `hint` that continues this wall set's previous call (ParticleMotionHint), a particle whose
  // screening found every wall of a pose group out of reach by a margin s is skipped until the
  // displacement bound accumulated since (hint displacements plus the group's own motion over the
  // hint's box) reaches s; the output is the same as without the hint.
  void find_contacts(const double* x, const double* y, const double* z, const double* radius,
                     std::size_t n, double cohesion_range_m, std::vector<WallContact>& out,
                     const ParticleMotionHint* hint = nullptr);

  // Same result without the cache (a fresh BVH query per particle and wall, AABB = sphere + range).
  // Const and thread-safe; stats are not updated.
  void find_contacts_uncached(const double* x, const double* y, const double* z, const double* radius,
                              std::size_t n, double cohesion_range_m, std::vector<WallContact>& out) const;

  std::size_t wall_count() const;
  const std::string& name(std::uint32_t wall) const;
  const WallOptions& options(std::uint32_t wall) const;
  const RigidMotion& motion(std::uint32_t wall) const;
  const TriangleMesh& body_mesh(std::uint32_t wall) const;
  // Mesh vertices transformed by the current motion (for VTK output); same triangles as body_mesh.
  std::vector<Eigen::Vector3d> world_vertices(std::uint32_t wall) const;

  const WallSetParams& params() const;
  const WallStats& stats() const;
  void reset_stats();
  // Drops all cached candidate lists (next find_contacts re-queries everything).
  void invalidate_cache();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vgdr::particles
