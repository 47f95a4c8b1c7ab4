#include "particles/field_error.h"
#include "particles/walls.h"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btOptimizedBvh.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

static_assert(sizeof(btScalar) == sizeof(double), "vgdr requires Bullet built with BT_USE_DOUBLE_PRECISION");

namespace vgdr::particles {
namespace {

using detail::bad;

// Triangle in the wall body frame with its precomputed unit normal.
struct Tri {
  Eigen::Vector3d a, b, c, n;
};

// One penetrating-or-near closest point before reduction (body frame).
struct Candidate {
  double overlap_m;
  std::uint32_t triangle;
  TriangleRegion region;
  Eigen::Vector3d point_b;
  Eigen::Vector3d normal_b;
};

struct CollectCallback final : btNodeOverlapCallback {
  std::vector<std::uint32_t>* out = nullptr;
  void processNode(int /*subPart*/, int triangleIndex) override {
    out->push_back(static_cast<std::uint32_t>(triangleIndex));
  }
};

// Closest point with the face region computed by plane projection (more accurate than barycentric
// reconstruction for long sliver facets).
ClosestPointOnTriangle closest_point(const Eigen::Vector3d& p, const Tri& t) {
  ClosestPointOnTriangle r = closest_point_on_triangle(p, t.a, t.b, t.c);
  if (r.region == TriangleRegion::kFace) r.point_m = p - t.n * (p - t.a).dot(t.n);
  return r;
}

}  // namespace

ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (regions tested in order A, B, AB, C, AC, BC, face).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriangleRegion::kVertexA};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriangleRegion::kVertexB};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + (d1 / (d1 - d3)) * ab, TriangleRegion::kEdgeAB};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriangleRegion::kVertexC};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + (d2 / (d2 - d6)) * ac, TriangleRegion::kEdgeCA};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), TriangleRegion::kEdgeBC};
  }
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), TriangleRegion::kFace};
}

void validate(const WallOptions& o) {
  if (!(std::isfinite(o.merge_angle_deg) && o.merge_angle_deg >= 0.0 && o.merge_angle_deg <= 90.0)) {
    bad("merge_angle_deg", format_number(o.merge_angle_deg), "in [0, 90]");
  }
}

void validate(const WallSetParams& p) {
  if (!(std::isfinite(p.skin_m) && p.skin_m >= 0.0)) bad("skin_m", format_number(p.skin_m), "finite and >= 0");
  if (p.chunk_particles == 0) bad("chunk_particles", "0", "> 0");
}

namespace {

// A disc of the plane that a planar wall's mesh covers (body frame). For a sphere centre whose projection
// onto the plane lies within the disc, that projection is the closest point of the whole mesh, so its
// contact is the plane's (find_planar_disc says when a mesh has one).
struct PlanarDisc {
  bool valid = false;
  Eigen::Vector3d normal_b = Eigen::Vector3d::UnitZ();  // unit normal of every triangle (the solid-free side)
  Eigen::Vector3d centre_b = Eigen::Vector3d::Zero();   // a point of the plane: the disc's centre, m
  double radius_m = 0.0;  // every point of the plane this close to centre_b is on the mesh, m
};

struct Wall {
  std::string name;
  TriangleMesh mesh;
  WallOptions options;
  double cos_merge = 0.0;
  PlanarDisc disc;
  RigidMotion motion;
  std::vector<Tri> tris;
  // Per triangle: vertex ids after merging bit-identical positions (defines shared edges/vertices
  // even for unwelded triangle soups).
  std::vector<std::array<std::uint32_t, 3>> canon;
  // Bullet views our copies of the mesh; these buffers must not move after the shape is built.
  std::vector<int> bt_indices;
  std::vector<btScalar> bt_vertices;
  std::unique_ptr<btTriangleIndexVertexArray> bt_array;
  std::unique_ptr<btBvhTriangleMeshShape> bt_shape;
  const btOptimizedBvh* bvh = nullptr;

  void query(const Eigen::Vector3d& p_b, double half_extent, std::vector<std::uint32_t>& out) const {
    out.clear();
    CollectCallback cb;
    cb.out = &out;
    const btVector3 lo(p_b.x() - half_extent, p_b.y() - half_extent, p_b.z() - half_extent);
    const btVector3 hi(p_b.x() + half_extent, p_b.y() + half_extent, p_b.z() + half_extent);
    bvh->reportAabbOverlappingNodex(&cb, lo, hi);
    std::sort(out.begin(), out.end());
  }
};

// Candidate cache, structures of arrays indexed by particle. Walls with the same pose form a frame group
// whose first wall (the leader) holds the group's query point and cube (FrameCache, sized only for
// leaders); every wall keeps its nearest-candidate distance and ranked list (WallCache).
struct FrameCache {
  std::vector<double> ref_x, ref_y, ref_z;    // body-frame centre at the last query, m
  std::vector<double> query_half_extent_m;    // half side of the cube queried then, m; < 0: invalid
  // Motion hint: the particle is skipped while the group's accumulated displacement bound
  // (Impl::travelled_m) is below this, m (0: screen it).
  std::vector<double> wake_at_m;
  void resize(std::size_t n);
};

struct CacheList {
  // Candidate triangles sorted by distance_m (exact distance from p_ref_b, m), ascending; only the
  // prefix with distance_m <= reach + |p_b - p_ref_b| can be within reach and needs the exact test.
  std::vector<std::uint32_t> candidates;
  std::vector<double> distance_m;
};

// The first kHead entries of a CacheList and the distance of the next one, in one cache line: the
// prefix within reach is nearly always this short (1-2 triangles), so the search reads the list's
// heap arrays only when the whole head is within the bound.
struct alignas(64) CacheHead {
  static constexpr std::uint32_t kHead = 4;
  std::uint32_t size = 0;                     // number of candidates in the list
  std::uint32_t candidates[kHead] = {};       // list.candidates[0 .. min(size, kHead))
  double distance_m[kHead + 1] = {};          // list.distance_m[0 .. min(size, kHead + 1)), +inf beyond
};
static_assert(sizeof(CacheHead) == 64);

struct WallCache {
  // Distance from the reference point to the nearest candidate triangle, m (+inf: no candidates).
  // By the triangle inequality every candidate is at least nearest_m - |p_b - p_ref_b| from p_b.
  std::vector<double> nearest_m;
  std::vector<CacheHead> heads;
  std::vector<CacheList> lists;
  void resize(std::size_t n);
};

// Fills the list's distances from p_ref_b, sorts both arrays by (distance, id) and copies the head;
// returns the nearest distance.
double rank_candidates(const Wall& w, const Eigen::Vector3d& p_ref_b, CacheList& e, CacheHead& head,
                       std::vector<std::pair<double, std::uint32_t>>& scratch) {
  scratch.clear();
  for (std::uint32_t t : e.candidates) {
    const ClosestPointOnTriangle cp = closest_point(p_ref_b, w.tris[t]);
    scratch.emplace_back((p_ref_b - cp.point_m).norm(), t);
  }
  std::sort(scratch.begin(), scratch.end());
  e.distance_m.resize(scratch.size());
  for (std::size_t k = 0; k < scratch.size(); ++k) {
    e.distance_m[k] = scratch[k].first;
    e.candidates[k] = scratch[k].second;
  }
  head.size = static_cast<std::uint32_t>(scratch.size());
  for (std::uint32_t k = 0; k <= CacheHead::kHead; ++k) {
    const bool have = k < scratch.size();
    head.distance_m[k] = have ? scratch[k].first : std::numeric_limits<double>::infinity();
    if (k < CacheHead::kHead) head.candidates[k] = have ? scratch[k].second : 0;
  }
  return scratch.empty() ? std::numeric_limits<double>::infinity() : scratch.front().first;
}

// Slack for rounding in the two distance computations (each ~1e-16 relative), m.
inline double distance_slack(double reach) { return 1e-12 + 1e-9 * reach; }

// Number of leading candidates that may be within `reach` of p_b (the rest are provably not); the
// head answers unless all of its kHead + 1 distances are within the bound.
std::size_t candidates_in_reach(const CacheHead& head, const CacheList& e, double displacement_m, double reach) {
  const double bound = reach + displacement_m + distance_slack(reach);
  std::size_t k = 0;
  while (k <= CacheHead::kHead && head.distance_m[k] <= bound) ++k;
  if (k <= CacheHead::kHead) return k;
  const auto it = std::upper_bound(e.distance_m.begin() + CacheHead::kHead + 1, e.distance_m.end(), bound);
  return static_cast<std::size_t>(it - e.distance_m.begin());
}

void FrameCache::resize(std::size_t n) {
  ref_x.resize(n);
  ref_y.resize(n);
  ref_z.resize(n);
  query_half_extent_m.resize(n, -1.0);  // new entries invalid
  wake_at_m.assign(n, 0.0);
}

void WallCache::resize(std::size_t n) {
  nearest_m.resize(n);
  heads.resize(n);
  lists.resize(n);
}

// What one (particle, wall) needs this step, decided by the screening pass.
enum class CacheAction : std::uint8_t {
  kNothing,   // cache valid and no candidate can be within reach
  kEvaluate,  // cache valid; test the candidates that may be within reach
  kQuery,     // cache invalid (or disabled): query the BVH again
};

struct ChunkScratch {
  std::vector<Candidate> candidates;
  std::vector<Candidate> accepted;
  std::vector<std::uint32_t> query;
  std::vector<std::pair<double, std::uint32_t>> ranked;
  std::vector<double> pb_x, pb_y, pb_z;      // [frame * chunk + k]: body-frame centres
  std::vector<double> displacement2_m2;       // [frame * chunk + k]: |p_b - p_ref_b|^2
  std::vector<std::uint8_t> valid;            // [frame * chunk + k]: the group's cache is valid
  std::vector<double> cube_slack_m;           // [frame * chunk + k]: half - reach - |p_b - p_ref_b|_inf, m
  std::vector<CacheAction> action;            // [wall * chunk + k]
  std::vector<std::uint32_t> awake;           // [frame * chunk + q]: chunk rows the group screens
  std::vector<std::size_t> n_awake;           // [frame]
  std::vector<std::uint8_t> mark;             // [k]: some group screens row k
  std::vector<std::uint32_t> rows;            // rows with any group awake, ascending
  // Sizes the per-chunk arrays for `walls` walls and `chunk` particles per chunk.
  void resize(std::size_t walls, std::size_t chunk);
};

void ChunkScratch::resize(std::size_t walls, std::size_t chunk) {
  pb_x.resize(walls * chunk);
  pb_y.resize(walls * chunk);
  pb_z.resize(walls * chunk);
  displacement2_m2.resize(walls * chunk);
  valid.resize(walls * chunk);
  cube_slack_m.resize(walls * chunk);
  action.resize(walls * chunk);
  awake.resize(walls * chunk);
  n_awake.resize(walls);
  mark.resize(chunk);
  rows.resize(chunk);
}

// The contact candidate of a sphere (centre p_b, radius, cohesion range; body frame) at the closest point
// `cp` of one triangle with unit normal `face_normal` (the solid-free side), or nothing when that point
// is beyond reach (radius + range) or, on a one-sided wall, reached from behind outside the face's prism.
// From behind inside the prism it is a deep contact pushing back along the face normal.
std::optional<Candidate> candidate_at(const Eigen::Vector3d& p_b, const ClosestPointOnTriangle& cp,
                                      const Eigen::Vector3d& face_normal, std::uint32_t triangle, double radius,
                                      double range, bool two_sided) {
  const double reach = radius + range;
  const Eigen::Vector3d d = p_b - cp.point_m;
  const double dist2 = d.squaredNorm();
  if (dist2 > reach * reach) return std::nullopt;
  const double dist = std::sqrt(dist2);
  const double side = d.dot(face_normal);
  Candidate c{0.0, triangle, cp.region, cp.point_m, face_normal};
  if (side >= 0.0 || two_sided) {
    c.overlap_m = radius - dist;
    if (dist > 0.0) c.normal_b = d / dist;
  } else {
    // One-sided wall, centre behind the face plane: only the closed face prism counts (closest
    // point = plane projection), reported as a deep contact pushing back along the face normal.
    if (-side < dist * (1.0 - 1e-12)) return std::nullopt;
    c.overlap_m = radius + dist;
  }
  if (!(c.overlap_m >= -range)) return std::nullopt;
  return c;
}

// Appends the world-frame contact of `a` (particle `particle` with wall `w`, id `wall_id`) to `out`.
void emit_contact(const Wall& w, std::uint32_t wall_id, std::uint32_t particle, const Candidate& a,
                  std::vector<WallContact>& out) {
  WallContact wc;
  wc.particle = particle;
  wc.wall = wall_id;
  wc.overlap_m = a.overlap_m;
  wc.normal = w.motion.rotation * a.normal_b;
  wc.point_m = w.motion.rotation * a.point_b + w.motion.translation_m;
  wc.wall_velocity_m_s = w.motion.velocity_at(wc.point_m);
  out.push_back(wc);
}

// Whether p_b (body frame) projects onto the plane within the wall's planar disc (then the plane's
// contact is the mesh's: evaluate_on_disc). A margin of 1e-9 of the radius keeps the projection off the
// disc's edge under rounding.
bool over_disc(const Wall& w, const Eigen::Vector3d& p_b) {
  if (!w.disc.valid) return false;
  const Eigen::Vector3d r = p_b - w.disc.centre_b;
  const Eigen::Vector3d in_plane = r - w.disc.normal_b * r.dot(w.disc.normal_b);
  const double lim = w.disc.radius_m * (1.0 - 1e-9);
  return in_plane.squaredNorm() <= lim * lim;
}

// The contact of a sphere over the wall's planar disc (over_disc(w, p_b)): the face contact at the plane
// projection, the one contact the exact triangle tests and their reduction give there (to rounding).
void evaluate_on_disc(const Wall& w, std::uint32_t wall_id, std::uint32_t particle, const Eigen::Vector3d& p_b,
                      double radius, double range, std::vector<WallContact>& out) {
  const Eigen::Vector3d& n = w.disc.normal_b;
  const ClosestPointOnTriangle cp{p_b - n * (p_b - w.disc.centre_b).dot(n), TriangleRegion::kFace};
  const std::optional<Candidate> c = candidate_at(p_b, cp, n, 0, radius, range, w.options.two_sided);
  if (c) emit_contact(w, wall_id, particle, *c, out);
}

// Exact tests over `tris`, then the contact-set reduction; appends reduced contacts to `out`.
void evaluate(const Wall& w, std::uint32_t wall_id, std::uint32_t particle, const Eigen::Vector3d& p_b,
              double radius, double range, const std::uint32_t* tri_ids, std::size_t n_tris, ChunkScratch& s,
              std::vector<WallContact>& out, std::uint64_t& tests) {
  s.candidates.clear();
  tests += n_tris;
  for (std::size_t k = 0; k < n_tris; ++k) {
    const Tri& t = w.tris[tri_ids[k]];
    const std::optional<Candidate> c =
        candidate_at(p_b, closest_point(p_b, t), t.n, tri_ids[k], radius, range, w.options.two_sided);
    if (c) s.candidates.push_back(*c);
  }
  const auto emit = [&](const Candidate& a) { emit_contact(w, wall_id, particle, a, out); };
  if (s.candidates.empty()) return;
  if (s.candidates.size() == 1) {  // nothing to sort or reduce (most contacts)
    emit(s.candidates.front());
    return;
  }
  std::sort(s.candidates.begin(), s.candidates.end(), [](const Candidate& l, const Candidate& r) {
    if (l.overlap_m != r.overlap_m) return l.overlap_m > r.overlap_m;
    return l.triangle < r.triangle;
  });
  // Reduction (docs/walls.md), in order of decreasing overlap:
  // 1. A candidate whose closest point is on an edge or vertex is dropped if an earlier candidate's
  //    triangle also contains that edge/vertex: that triangle's closest point is at least as close,
  //    so this point is either the same point found twice or not a local minimum of the distance.
  // 2. A survivor whose normal is within merge_angle_deg of an accepted contact is the same contact
  //    (facets of one tessellated smooth surface) and is dropped.
  s.accepted.clear();
  for (std::size_t k = 0; k < s.candidates.size(); ++k) {
    const Candidate& c = s.candidates[k];
    if (c.region != TriangleRegion::kFace) {
      const auto& cv = w.canon[c.triangle];
      std::uint32_t f0 = 0, f1 = 0;
      bool edge = true;
      switch (c.region) {
        case TriangleRegion::kEdgeAB: f0 = cv[0], f1 = cv[1]; break;
        case TriangleRegion::kEdgeBC: f0 = cv[1], f1 = cv[2]; break;
        case TriangleRegion::kEdgeCA: f0 = cv[2], f1 = cv[0]; break;
        case TriangleRegion::kVertexA: f0 = f1 = cv[0], edge = false; break;
        case TriangleRegion::kVertexB: f0 = f1 = cv[1], edge = false; break;
        default: f0 = f1 = cv[2], edge = false; break;
      }
      bool shadowed = false;
      for (std::size_t j = 0; j < k && !shadowed; ++j) {
        const auto& tv = w.canon[s.candidates[j].triangle];
        const auto has = [&](std::uint32_t v) { return tv[0] == v || tv[1] == v || tv[2] == v; };
        shadowed = has(f0) && (!edge || has(f1));
      }
      if (shadowed) continue;
    }
    bool merged = false;
    for (const Candidate& a : s.accepted) {
      if (c.normal_b.dot(a.normal_b) > w.cos_merge) {
        merged = true;
        break;
      }
    }
    if (!merged) s.accepted.push_back(c);
  }
  for (const Candidate& a : s.accepted) emit(a);
}

// The planar disc of a mesh (PlanarDisc), or an invalid one. The mesh qualifies when every triangle has
// the first triangle's normal (to 1e-12) and every vertex lies in its plane (to 1e-12 of the mesh's
// extent). The disc is centred on the triangles' area-weighted centroid, which must lie on a triangle;
// its radius is the distance from there to the nearest boundary edge: an edge (of the merged vertex ids)
// not shared by exactly two triangles lying on opposite sides of it. The union of the triangles has its
// boundary on such edges, so the open disc is covered (a mesh with T-junctions or overlaps only gets a
// smaller disc). Annuli (centroid in the hole) and curved meshes get none.
PlanarDisc find_planar_disc(const std::vector<Tri>& tris, const std::vector<std::array<std::uint32_t, 3>>& canon,
                            const std::vector<Eigen::Vector3d>& vertices_m) {
  PlanarDisc disc;
  if (tris.empty()) return disc;
  const Eigen::Vector3d n = tris.front().n, o = tris.front().a;
  double extent = 0.0;
  for (const auto& v : vertices_m) extent = std::max(extent, (v - o).norm());
  for (const Tri& t : tris)
    if ((t.n - n).norm() > 1e-12) return disc;
  for (const auto& v : vertices_m)
    if (std::abs((v - o).dot(n)) > 1e-12 * extent) return disc;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Tri& t : tris) {
    const double a = 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    centroid += a * (t.a + t.b + t.c) / 3.0;
    area += a;
  }
  centroid /= area;
  const bool on_mesh = std::any_of(tris.begin(), tris.end(), [&](const Tri& t) {
    return (closest_point_on_triangle(centroid, t.a, t.b, t.c).point_m - centroid).norm() <= 1e-12 * extent;
  });
  if (!on_mesh) return disc;
  // Per undirected edge (merged vertex ids): the triangles' third vertices, to tell shared from boundary.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<Eigen::Vector3d>> opposite;
  std::map<std::uint32_t, Eigen::Vector3d> position;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const Eigen::Vector3d p[3] = {tris[t].a, tris[t].b, tris[t].c};
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = canon[t][e], v = canon[t][(e + 1) % 3];
      position[u] = p[e];
      opposite[{std::min(u, v), std::max(u, v)}].push_back(p[(e + 2) % 3]);
    }
  }
  double radius = std::numeric_limits<double>::infinity();
  for (const auto& [edge, thirds] : opposite) {
    const Eigen::Vector3d a = position[edge.first], b = position[edge.second];
    const Eigen::Vector3d across = n.cross(b - a);  // in the plane, normal to the edge
    const bool shared = thirds.size() == 2 && across.dot(thirds[0] - a) * across.dot(thirds[1] - a) < 0.0;
    if (shared) continue;
    const double t = std::clamp((centroid - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    radius = std::min(radius, (centroid - (a + t * (b - a))).norm());
  }
  if (!(radius > 0.0 && std::isfinite(radius))) return disc;
  disc.valid = true;
  disc.normal_b = n;
  disc.centre_b = centroid - n * (centroid - o).dot(n);
  disc.radius_m = radius;
  return disc;
}

Eigen::Vector3d to_body(const Wall& w, const Eigen::Vector3d& p) {
  return w.motion.rotation.transpose() * (p - w.motion.translation_m);
}

}  // namespace

struct WallSet::Impl {
  WallSetParams params;
  std::vector<std::unique_ptr<Wall>> walls;
  std::vector<WallCache> cache;    // per wall
  std::vector<FrameCache> frames;  // per wall; sized only for frame leaders
  std::size_t cache_particles = 0;
  WallStats stats;
  std::vector<std::vector<WallContact>> chunk_out;
  std::vector<WallStats> chunk_stats;
  std::vector<std::uint32_t> frame_of;  // per wall: first wall with the same motion
  std::vector<std::uint32_t> cached_frame_of;  // the grouping the cache was built with
  // Motion hint state (ParticleMotionHint): the previous call, each leader's pose then, and each
  // leader's accumulated body-frame displacement bound since the sleeps were last reset, m.
  const void* last_source = nullptr;
  std::uint64_t last_call = 0;
  std::vector<RigidMotion> previous_motion;
  std::vector<double> travelled_m;
  std::vector<double> permute_scratch;

  // find_contacts in named steps. One call's particle arrays and constants, shared by its chunks.
  struct Search {
    const double *x, *y, *z, *radius;  // particle centres and radii, m
    std::size_t n;                     // particle count
    double range_m;                    // cohesion range, m
    std::size_t chunk;                 // particles per work chunk
    bool continuous;                   // the motion hint continues the previous call
  };
  // frame_of: each wall's frame leader (the first wall with the same pose).
  void group_frames();
  // Sizes the caches for n particles; true if they were rebuilt (invalid).
  bool fit_caches(std::size_t n);
  // Advances the motion-hint state; true if this call continues the previous one.
  bool advance_motion_hint(const ParticleMotionHint* hint, bool rebuilt, std::size_t n);
  // One chunk of particles: the steps below, into chunk_out[ch] and chunk_stats[ch].
  void search_chunk(const Search& q, std::size_t ch, ChunkScratch& s);
  std::size_t select_awake_rows(const Search& q, std::size_t b, std::size_t m, ChunkScratch& s, WallStats& st) const;
  void body_frame_centres(const Search& q, std::size_t b, ChunkScratch& s) const;
  void check_frame_caches(const Search& q, std::size_t b, ChunkScratch& s) const;
  void choose_cache_actions(const Search& q, std::size_t b, std::size_t m, ChunkScratch& s, WallStats& st) const;
  void schedule_sleeps(const Search& q, std::size_t b, ChunkScratch& s);
  void query_and_test(const Search& q, std::size_t b, std::size_t n_rows, ChunkScratch& s,
                      std::vector<WallContact>& co, WallStats& st);
  // Concatenates the chunks' contacts in chunk order into out and adds their stats.
  void gather_chunks(std::size_t n_chunks, std::vector<WallContact>& out);

  const Wall& wall(std::uint32_t id) const {
    if (id >= walls.size()) {
      bad("wall", std::to_string(id), "an id < wall_count() = " + std::to_string(walls.size()));
    }
    return *walls[id];
  }
};

WallSet::WallSet(const WallSetParams& params) : impl_(std::make_unique<Impl>()) {
  validate(params);
  impl_->params = params;
}
WallSet::~WallSet() = default;
WallSet::WallSet(WallSet&&) noexcept = default;
WallSet& WallSet::operator=(WallSet&&) noexcept = default;

std::uint32_t WallSet::add_wall(std::string name, TriangleMesh body_mesh, const WallOptions& options) {
  validate(options);
  validate(body_mesh, "body_mesh");
  auto w = std::make_unique<Wall>();
  w->name = std::move(name);
  w->mesh = std::move(body_mesh);
  w->options = options;
  w->cos_merge = std::cos(options.merge_angle_deg * std::numbers::pi / 180.0);
  const TriangleMesh& m = w->mesh;
  w->tris.reserve(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    w->tris.push_back({m.vertices_m[tri[0]], m.vertices_m[tri[1]], m.vertices_m[tri[2]], m.triangle_normal(t)});
  }
  {
    std::map<std::array<double, 3>, std::uint32_t> ids;
    std::vector<std::uint32_t> canon_of(m.vertices_m.size());
    for (std::size_t v = 0; v < m.vertices_m.size(); ++v) {
      const auto& p = m.vertices_m[v];
      canon_of[v] = ids.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(ids.size()))
                        .first->second;
    }
    w->canon.reserve(m.triangles.size());
    for (const auto& tri : m.triangles) w->canon.push_back({canon_of[tri[0]], canon_of[tri[1]], canon_of[tri[2]]});
  }
  w->disc = find_planar_disc(w->tris, w->canon, m.vertices_m);
  w->bt_vertices.reserve(3 * m.vertices_m.size());
  for (const auto& v : m.vertices_m) w->bt_vertices.insert(w->bt_vertices.end(), {v.x(), v.y(), v.z()});
  w->bt_indices.reserve(3 * m.triangles.size());
  for (const auto& tri : m.triangles) {
    for (auto idx : tri) w->bt_indices.push_back(static_cast<int>(idx));
  }
  w->bt_array = std::make_unique<btTriangleIndexVertexArray>(
      static_cast<int>(m.triangles.size()), w->bt_indices.data(), static_cast<int>(3 * sizeof(int)),
      static_cast<int>(m.vertices_m.size()), w->bt_vertices.data(), static_cast<int>(3 * sizeof(btScalar)));
  w->bt_shape = std::make_unique<btBvhTriangleMeshShape>(w->bt_array.get(), /*useQuantizedAabbCompression=*/true,
                                                         /*buildBvh=*/true);
  // The margin is never used by our queries (we read the BVH directly and do exact tests), but set
  // it to zero so nothing derived from the shape can inflate contacts.
  w->bt_shape->setMargin(0.0);
  btOptimizedBvh* bvh = w->bt_shape->getOptimizedBvh();
  if (bvh == nullptr) throw std::runtime_error("Bullet did not build a BVH for wall '" + w->name + "'");
  // The stackless walkers update a global iteration statistic (a data race under OpenMP); the
  // recursive walker touches only its arguments.
  bvh->setTraversalMode(btQuantizedBvh::TRAVERSAL_RECURSIVE);
  w->bvh = bvh;
  impl_->walls.push_back(std::move(w));
  invalidate_cache();
  return static_cast<std::uint32_t>(impl_->walls.size() - 1);
}

void WallSet::set_motion(std::uint32_t wall, const RigidMotion& motion) {
  impl_->wall(wall);
  const Eigen::Matrix3d& r = motion.rotation;
  if (!r.allFinite() || !((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9) ||
      !(std::abs(r.determinant() - 1.0) <= 1e-9)) {
    bad("motion.rotation", "not a rotation", "orthonormal with det +1 (tolerance 1e-9)");
  }
  if (!motion.translation_m.allFinite()) bad("motion.translation_m", "non-finite", "finite");
  if (!motion.angular_velocity_rad_s.allFinite()) bad("motion.angular_velocity_rad_s", "non-finite", "finite");
  if (!motion.velocity_m_s.allFinite()) bad("motion.velocity_m_s", "non-finite", "finite");
  impl_->walls[wall]->motion = motion;
}

double body_frame_displacement_bound(const RigidMotion& before, const RigidMotion& now,
                                     double max_world_displacement_m, const Eigen::Vector3d& box_lo_m,
                                     const Eigen::Vector3d& box_hi_m) {
  // p_b' - p_b = R'^T (p' - p) - R'^T (t' - t) + (R' - R)^T (p - t), with |R'^T v| = |v| (to the 1e-9
  // orthonormality tolerance of set_motion) and ||(R' - R)^T||_2 <= its Frobenius norm.
  Eigen::Vector3d far;
  for (int a = 0; a < 3; ++a) {
    far[a] = std::max(std::abs(box_lo_m[a] - before.translation_m[a]), std::abs(box_hi_m[a] - before.translation_m[a]));
  }
  const double rotation_change = (now.rotation - before.rotation).norm();
  const double bound = max_world_displacement_m + (now.translation_m - before.translation_m).norm() +
                       rotation_change * far.norm();
  return bound * (1.0 + 1e-8) + 1e-12;  // orthonormality tolerance and rounding
}

void WallSet::find_contacts(const double* x, const double* y, const double* z, const double* radius,
                            std::size_t n, double cohesion_range_m, std::vector<WallContact>& out,
                            const ParticleMotionHint* hint) {
  if (!(std::isfinite(cohesion_range_m) && cohesion_range_m >= 0.0)) {
    bad("cohesion_range_m", format_number(cohesion_range_m), "finite and >= 0");
  }
  out.clear();
  Impl& im = *impl_;
  const std::size_t nw = im.walls.size();
  if (n == 0 || nw == 0) return;
  const std::size_t chunk = im.params.chunk_particles;
  const std::size_t n_chunks = (n + chunk - 1) / chunk;
  im.chunk_out.resize(std::max(im.chunk_out.size(), n_chunks));
  im.chunk_stats.assign(n_chunks, WallStats{});
  im.group_frames();
  const bool rebuilt = im.fit_caches(n);
  const Impl::Search q{x, y, z, radius, n, cohesion_range_m, chunk, im.advance_motion_hint(hint, rebuilt, n)};
  // Static schedule: a thread gets the same contiguous particles at every call, so their positions
  // and candidate caches stay in its core's cache (the engine's threads own contiguous rows too).
#pragma omp parallel if (n_chunks > 1)
  {
    ChunkScratch s;
    s.resize(nw, chunk);
#pragma omp for schedule(static)
    for (std::size_t ch = 0; ch < n_chunks; ++ch) im.search_chunk(q, ch, s);
  }
  im.gather_chunks(n_chunks, out);
}

void WallSet::Impl::group_frames() {
  // Walls with the same pose (e.g. a drum's shell and end caps) share one body-frame transform and
  // one cache validity: the group's first wall (its frame leader) holds the query point and cube for
  // all of them, and they are queried together.
  const std::size_t nw = walls.size();
  frame_of.resize(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    frame_of[wi] = static_cast<std::uint32_t>(wi);
    for (std::size_t wj = 0; wj < wi; ++wj) {
      const RigidMotion& a = walls[wi]->motion;
      const RigidMotion& b = walls[wj]->motion;
      if (a.rotation == b.rotation && a.translation_m == b.translation_m) {
        frame_of[wi] = frame_of[wj];
        break;
      }
    }
  }
}

bool WallSet::Impl::fit_caches(std::size_t n) {
  // A change of the frame grouping invalidates every cache.
  const std::size_t nw = walls.size();
  const bool regrouped = frame_of != cached_frame_of;
  const bool rebuilt = regrouped || cache_particles != n || cache.size() != nw;
  if (!rebuilt) return false;
  cache.resize(nw);
  frames.resize(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    cache[wi].resize(n);
    frames[wi].resize(frame_of[wi] == wi ? n : 0);
    std::vector<double>& half = frames[wi].query_half_extent_m;
    if (regrouped) std::fill(half.begin(), half.end(), -1.0);
  }
  cached_frame_of = frame_of;
  cache_particles = n;
  return true;
}

bool WallSet::Impl::advance_motion_hint(const ParticleMotionHint* hint, bool rebuilt, std::size_t n) {
  // A call that continues the previous one advances each group's displacement bound (sleeps permuted
  // with the particles, jumped particles woken); any other call wakes everything.
  const std::size_t nw = walls.size();
  const bool continuous = hint != nullptr && hint->source != nullptr && !rebuilt && last_source == hint->source &&
                          last_call == hint->previous_call && previous_motion.size() == nw &&
                          std::isfinite(hint->max_displacement_m) && hint->max_displacement_m >= 0.0;
  travelled_m.resize(nw, 0.0);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    if (frame_of[wi] != wi) continue;
    std::vector<double>& wake = frames[wi].wake_at_m;
    if (!continuous) {
      travelled_m[wi] = 0.0;
      std::fill(wake.begin(), wake.end(), 0.0);
      continue;
    }
    if (hint->order != nullptr) {
      permute_scratch.assign(wake.begin(), wake.end());
      for (std::size_t k = 0; k < n; ++k) wake[k] = permute_scratch[hint->order[k]];
    }
    if (hint->jumped != nullptr) {
      for (std::size_t k = 0; k < n; ++k)
        if (hint->jumped[k] != 0) wake[k] = 0.0;
    }
    travelled_m[wi] += body_frame_displacement_bound(previous_motion[wi], walls[wi]->motion, hint->max_displacement_m,
                                                     hint->box_lo_m, hint->box_hi_m);
  }
  previous_motion.resize(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) previous_motion[wi] = walls[wi]->motion;
  last_source = hint != nullptr ? hint->source : nullptr;
  last_call = hint != nullptr ? hint->call : 0;
  return continuous;
}

void WallSet::Impl::search_chunk(const Search& q, std::size_t ch, ChunkScratch& s) {
  // Filled in a thread-local vector and swapped in at the end: the chunks' vector headers share
  // cache lines, so pushing into them directly would false-share between threads.
  std::vector<WallContact> co;
  co.swap(chunk_out[ch]);
  co.clear();
  WallStats st;  // local: chunks' stats share cache lines (false sharing between threads)
  const std::size_t b = ch * q.chunk, m = std::min(q.n, b + q.chunk) - b;
  const std::size_t n_rows = select_awake_rows(q, b, m, s, st);
  body_frame_centres(q, b, s);
  check_frame_caches(q, b, s);
  choose_cache_actions(q, b, m, s, st);
  if (q.continuous) schedule_sleeps(q, b, s);
  query_and_test(q, b, n_rows, s, co, st);
  chunk_stats[ch] = st;
  chunk_out[ch].swap(co);
}

std::size_t WallSet::Impl::select_awake_rows(const Search& q, std::size_t b, std::size_t m, ChunkScratch& s,
                                             WallStats& st) const {
  // Per frame group, the rows it screens (those whose sleep ended); returns the number of rows any
  // group screens (listed in s.rows).
  std::fill(s.mark.begin(), s.mark.begin() + static_cast<std::ptrdiff_t>(m), std::uint8_t{0});
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    if (frame_of[wi] != wi) continue;
    std::uint32_t* __restrict aw = s.awake.data() + wi * q.chunk;
    std::uint8_t* __restrict mark = s.mark.data();
    const double travelled = travelled_m[wi];
    const double* __restrict wake = frames[wi].wake_at_m.data() + b;
    std::size_t na = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const bool screen = !(travelled < wake[k]);
      aw[na] = static_cast<std::uint32_t>(k);
      na += screen ? 1u : 0u;
      mark[k] |= screen ? 1u : 0u;
    }
    s.n_awake[wi] = na;
    st.skipped += m - na;
  }
  std::size_t n_rows = 0;
  for (std::size_t k = 0; k < m; ++k) {
    s.rows[n_rows] = static_cast<std::uint32_t>(k);
    n_rows += s.mark[k];
  }
  return n_rows;
}

void WallSet::Impl::body_frame_centres(const Search& q, std::size_t b, ChunkScratch& s) const {
  // Once per distinct wall pose, for the rows the group screens.
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    if (frame_of[wi] != wi) continue;
    const Wall& w = *walls[wi];
    double* __restrict bx = s.pb_x.data() + wi * q.chunk;
    double* __restrict by = s.pb_y.data() + wi * q.chunk;
    double* __restrict bz = s.pb_z.data() + wi * q.chunk;
    const std::uint32_t* __restrict aw = s.awake.data() + wi * q.chunk;
    for (std::size_t r = 0, na = s.n_awake[wi]; r < na; ++r) {
      const std::size_t k = aw[r];
      const Eigen::Vector3d p_b = to_body(w, Eigen::Vector3d(q.x[b + k], q.y[b + k], q.z[b + k]));
      bx[k] = p_b.x(), by[k] = p_b.y(), bz[k] = p_b.z();
    }
  }
}

void WallSet::Impl::check_frame_caches(const Search& q, std::size_t b, ChunkScratch& s) const {
  // Per frame group (screening over arrays): the cache validity, the cube slack and the squared
  // body-frame displacement since the group's query.
  const double skin = params.skin_m;
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    if (frame_of[wi] != wi) continue;
    const FrameCache& c = frames[wi];
    const double* __restrict bx = s.pb_x.data() + wi * q.chunk;
    const double* __restrict by = s.pb_y.data() + wi * q.chunk;
    const double* __restrict bz = s.pb_z.data() + wi * q.chunk;
    const double* __restrict rx = c.ref_x.data() + b;
    const double* __restrict ry = c.ref_y.data() + b;
    const double* __restrict rz = c.ref_z.data() + b;
    const double* __restrict half = c.query_half_extent_m.data() + b;
    const double* __restrict rad = q.radius + b;
    double* __restrict d2 = s.displacement2_m2.data() + wi * q.chunk;
    std::uint8_t* __restrict valid = s.valid.data() + wi * q.chunk;
    double* __restrict cube_slack = s.cube_slack_m.data() + wi * q.chunk;
    const std::uint32_t* __restrict aw = s.awake.data() + wi * q.chunk;
    for (std::size_t r = 0, na = s.n_awake[wi]; r < na; ++r) {
      const std::size_t k = aw[r];
      const double reach = rad[k] + q.range_m;
      const double dx = bx[k] - rx[k], dy = by[k] - ry[k], dz = bz[k] - rz[k];
      const double linf = std::max(std::max(std::abs(dx), std::abs(dy)), std::abs(dz));
      // Valid iff the ball B(p_b, reach) lies inside the cube queried last time.
      valid[k] = skin > 0.0 && half[k] >= 0.0 && linf + reach <= half[k];
      cube_slack[k] = half[k] - reach - linf;
      d2[k] = dx * dx + dy * dy + dz * dz;
    }
  }
}

void WallSet::Impl::choose_cache_actions(const Search& q, std::size_t b, std::size_t m, ChunkScratch& s,
                                         WallStats& st) const {
  // Per wall whether any candidate can be within reach (kNothing, kEvaluate) or the cache must be
  // queried again (kQuery).
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const std::size_t f = frame_of[wi] * q.chunk;
    const double* __restrict near = cache[wi].nearest_m.data() + b;
    const double* __restrict rad = q.radius + b;
    const double* __restrict d2 = s.displacement2_m2.data() + f;
    const std::uint8_t* __restrict valid = s.valid.data() + f;
    CacheAction* __restrict act = s.action.data() + wi * q.chunk;
    std::fill(act, act + m, CacheAction::kNothing);  // sleeping rows
    const std::uint32_t* __restrict aw = s.awake.data() + f;
    std::uint64_t hits = 0;
    for (std::size_t r = 0, na = s.n_awake[frame_of[wi]]; r < na; ++r) {
      const std::size_t k = aw[r];
      const double reach = rad[k] + q.range_m;
      // Nothing within reach unless nearest_m - |p_b - p_ref_b| <= reach (+ slack).
      const double margin = near[k] - reach - distance_slack(reach);
      const bool far = margin > 0.0 && margin * margin > d2[k];
      act[k] = !valid[k] ? CacheAction::kQuery : (far ? CacheAction::kNothing : CacheAction::kEvaluate);
      hits += valid[k];
    }
    st.cache_hits += hits;
  }
}

void WallSet::Impl::schedule_sleeps(const Search& q, std::size_t b, ChunkScratch& s) {
  // With a continuing hint: a screened row whose group has every wall out of reach and a valid cube
  // may skip screening until the group's displacement bound grows by its margin: the smaller of the
  // cube slack (half - reach - |d|_inf) and, per wall, nearest - reach - |d|.
  const std::size_t nw = walls.size();
  for (std::size_t wi = 0; wi < nw; ++wi) {
    if (frame_of[wi] != wi) continue;
    FrameCache& fc = frames[wi];
    const double travelled = travelled_m[wi];
    const std::uint32_t* __restrict aw = s.awake.data() + wi * q.chunk;
    for (std::size_t r = 0, na = s.n_awake[wi]; r < na; ++r) {
      const std::size_t k = aw[r], i = b + k, f = wi * q.chunk + k;
      if (!s.valid[f]) continue;
      const double reach = q.radius[i] + q.range_m;
      double slack = s.cube_slack_m[f];
      const double d = std::sqrt(s.displacement2_m2[f]);
      for (std::size_t wj = wi; wj < nw && slack > 0.0; ++wj) {
        if (frame_of[wj] != wi) continue;
        if (s.action[wj * q.chunk + k] != CacheAction::kNothing) slack = 0.0;
        else slack = std::min(slack, cache[wj].nearest_m[i] - reach - distance_slack(reach) - d);
      }
      slack -= distance_slack(reach);
      if (slack > 0.0) fc.wake_at_m[i] = travelled + slack;
    }
  }
}

void WallSet::Impl::query_and_test(const Search& q, std::size_t b, std::size_t n_rows, ChunkScratch& s,
                                   std::vector<WallContact>& co, WallStats& st) {
  // BVH queries and exact tests, in particle-then-wall order (the output order).
  const double skin = params.skin_m;
  for (std::size_t r = 0; r < n_rows; ++r) {
    const std::size_t k = s.rows[r];
    const std::size_t i = b + k;
    const double reach = q.radius[i] + q.range_m;
    for (std::size_t wi = 0; wi < walls.size(); ++wi) {
      const CacheAction a = s.action[wi * q.chunk + k];
      if (a == CacheAction::kNothing) continue;
      const Wall& w = *walls[wi];
      const std::size_t f = frame_of[wi] * q.chunk + k;
      const Eigen::Vector3d p_b(s.pb_x[f], s.pb_y[f], s.pb_z[f]);
      WallCache& c = cache[wi];
      CacheHead& head = c.heads[i];
      double displacement = 0.0;
      if (a == CacheAction::kQuery) {
        if (frame_of[wi] == wi) {  // the leader records the group's query point and cube
          FrameCache& fc = frames[wi];
          fc.ref_x[i] = p_b.x(), fc.ref_y[i] = p_b.y(), fc.ref_z[i] = p_b.z();
          fc.query_half_extent_m[i] = reach + skin;
        }
        CacheList& list = c.lists[i];
        w.query(p_b, reach + skin, list.candidates);
        c.nearest_m[i] = rank_candidates(w, p_b, list, head, s.ranked);
        ++st.bvh_queries;
      } else {
        displacement = std::sqrt(s.displacement2_m2[f]);
      }
      if (head.size == 0) continue;
      if (over_disc(w, p_b)) {  // the plane's contact: no triangle test (same decision in find_contacts_uncached)
        ++st.disc_evaluations;
        const std::size_t before = co.size();
        evaluate_on_disc(w, static_cast<std::uint32_t>(wi), static_cast<std::uint32_t>(i), p_b, q.radius[i],
                         q.range_m, co);
        st.contacts += co.size() - before;
        continue;
      }
      const std::size_t in_reach = candidates_in_reach(head, c.lists[i], displacement, reach);
      if (in_reach == 0) continue;
      const std::uint32_t* ids = in_reach <= CacheHead::kHead ? head.candidates : c.lists[i].candidates.data();
      const std::size_t before = co.size();
      evaluate(w, static_cast<std::uint32_t>(wi), static_cast<std::uint32_t>(i), p_b, q.radius[i], q.range_m, ids,
               in_reach, s, co, st.triangle_tests);
      st.contacts += co.size() - before;
    }
  }
}

void WallSet::Impl::gather_chunks(std::size_t n_chunks, std::vector<WallContact>& out) {
  std::size_t total = 0;
  for (std::size_t ch = 0; ch < n_chunks; ++ch) total += chunk_out[ch].size();
  out.reserve(total);
  for (std::size_t ch = 0; ch < n_chunks; ++ch) {
    out.insert(out.end(), chunk_out[ch].begin(), chunk_out[ch].end());
    stats.bvh_queries += chunk_stats[ch].bvh_queries;
    stats.cache_hits += chunk_stats[ch].cache_hits;
    stats.triangle_tests += chunk_stats[ch].triangle_tests;
    stats.contacts += chunk_stats[ch].contacts;
    stats.skipped += chunk_stats[ch].skipped;
    stats.disc_evaluations += chunk_stats[ch].disc_evaluations;
  }
}

void WallSet::find_contacts_uncached(const double* x, const double* y, const double* z, const double* radius,
                                     std::size_t n, double cohesion_range_m, std::vector<WallContact>& out) const {
  if (!(std::isfinite(cohesion_range_m) && cohesion_range_m >= 0.0)) {
    bad("cohesion_range_m", format_number(cohesion_range_m), "finite and >= 0");
  }
  out.clear();
  const Impl& im = *impl_;
  ChunkScratch s;
  std::uint64_t tests = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(x[i], y[i], z[i]);
    for (std::size_t wi = 0; wi < im.walls.size(); ++wi) {
      const Wall& w = *im.walls[wi];
      const Eigen::Vector3d p_b = to_body(w, p);
      if (over_disc(w, p_b)) {
        evaluate_on_disc(w, static_cast<std::uint32_t>(wi), static_cast<std::uint32_t>(i), p_b, radius[i],
                         cohesion_range_m, out);
        continue;
      }
      w.query(p_b, radius[i] + cohesion_range_m, s.query);
      evaluate(w, static_cast<std::uint32_t>(wi), static_cast<std::uint32_t>(i), p_b, radius[i], cohesion_range_m,
               s.query.data(), s.query.size(), s, out, tests);
    }
  }
}

std::size_t WallSet::wall_count() const { return impl_->walls.size(); }
const std::string& WallSet::name(std::uint32_t wall) const { return impl_->wall(wall).name; }
const WallOptions& WallSet::options(std::uint32_t wall) const { return impl_->wall(wall).options; }
const RigidMotion& WallSet::motion(std::uint32_t wall) const { return impl_->wall(wall).motion; }
const TriangleMesh& WallSet::body_mesh(std::uint32_t wall) const { return impl_->wall(wall).mesh; }

std::vector<Eigen::Vector3d> WallSet::world_vertices(std::uint32_t wall) const {
  const Wall& w = impl_->wall(wall);
  std::vector<Eigen::Vector3d> out;
  out.reserve(w.mesh.vertices_m.size());
  for (const auto& v : w.mesh.vertices_m) out.push_back(w.motion.rotation * v + w.motion.translation_m);
  return out;
}

const WallSetParams& WallSet::params() const { return impl_->params; }
const WallStats& WallSet::stats() const { return impl_->stats; }
void WallSet::reset_stats() { impl_->stats = WallStats{}; }

void WallSet::invalidate_cache() {
  impl_->cache.clear();
  impl_->frames.clear();
  impl_->cached_frame_of.clear();
  impl_->cache_particles = 0;
}

}  // namespace vgdr::particles
