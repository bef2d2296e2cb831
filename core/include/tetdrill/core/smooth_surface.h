// SPDX-License-Identifier: AGPL-3.0-or-later
// True (smooth) cut surfaces (issue 16): the exact surface (visible faces of the frontier) with
// its cut vertices moved onto the boundary of the swept region, the union of the capsules that
// eroded the mesh. The exact surface stays the truth for collision, volume and the oracles; the
// smooth one is for display and export (STL for 3D printing).
//
// Rules, per vertex of the exact surface (SmoothProjector):
// - a vertex within `band` of the swept boundary (|signed distance| <= band, one limit sub-tet)
//   goes to the nearest point of that boundary;
// - a vertex on the original surface (the root mesh's boundary) moves only within it: in the
//   plane of its boundary face, along its boundary edge where two planes meet, not at all at a
//   root vertex of a curved surface; so the rim, where the cut meets the original surface,
//   lands on the intersection curve and cut and original surface close without spikes;
// - everything else stays (original surface away from cuts, carved surfaces, removed fragments).
// The rule is a function of the vertex alone (its position, the root-mesh simplex it lies on and
// the capsules), so renderers apply it per triangle corner and shared corners still meet.
// smoothSurface() then untangles what the projection folded (tangential smoothing on the swept
// boundary) and splits long cut edges so the surface follows the capsules closely.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// The boundary of a union of capsules: signed distance (negative inside) and projection, with a
/// uniform grid over the capsules so a query looks at nearby capsules only.
class SweptBoundary {
 public:
  /// `reach`: queries farther than this from every capsule answer "far" (mm, > 0).
  SweptBoundary(std::span<const Capsule> capsules, double reach);
  /// Adds a capsule (a renderer records each step's).
  void addCapsule(const Capsule& capsule);
  /// Keeps only the first `count` capsules (undo).
  void truncate(std::size_t count);
  [[nodiscard]] bool empty() const { return capsules_.empty(); }
  [[nodiscard]] std::size_t size() const { return capsules_.size(); }
  [[nodiscard]] double reach() const { return reach_; }
  /// min over capsules of (distance to the axis segment - radius), considering only capsules
  /// within `reach`; returns false (sd untouched) when none is. `grad`: unit gradient of the
  /// minimising capsule (outward from it).
  bool signedDistance(const Vec3& p, double& sd, Vec3* grad = nullptr) const;

  /// Moves p onto the swept boundary within the affine subspace p + span(basis[0..dims)) (dims 3:
  /// free, 2: a plane, 1: a line), at most `maxMove` away. Returns false (p untouched) when it
  /// does not converge. `guard` (optional): raised to at least the max over the points x it
  /// evaluated of (the value there, or the reach where no capsule is near) + |x - p|; see
  /// SmoothProjector::move.
  bool project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
               double* guard = nullptr) const;
  /// signedDistance(p) that also lists (ascending) every capsule whose signed distance at p is
  /// at most reach + `extra` (0 <= extra <= 2 reach): the only capsules that can be near any
  /// point within `extra` of p. project() given that list looks at those capsules only, with
  /// the same result bit for bit.
  bool nearCapsules(const Vec3& p, double extra, std::vector<std::uint32_t>& ids, double& sd) const;
  /// The same, and (when true) the gradient signedDistance() gives at p in `grad`.
  bool nearCapsules(const Vec3& p, double extra, std::vector<std::uint32_t>& ids, double& sd,
                    Vec3* grad) const;
  bool project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove, double* guard,
               std::span<const std::uint32_t> near) const;
  /// The same with the signed distance and gradient at p known (nearCapsules): not evaluated
  /// again, the same result bit for bit.
  bool project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove, double* guard,
               std::span<const std::uint32_t> near, double sdAtP, const Vec3& gradAtP) const;
  /// A capsule nearCapsules() lists, with its signed distance at the query point.
  struct NearCapsule {
    std::uint32_t id = 0;
    double distance = 0.0;
  };
  /// nearCapsules() that also gives each listed capsule's signed distance at p.
  bool nearCapsules(const Vec3& p, double extra, std::vector<NearCapsule>& near, double& sd,
                    Vec3* grad) const;
  /// project() given that list: at a point x it evaluates, a capsule whose distance at p minus
  /// |x - p| (a lower bound of its distance at x) exceeds the value of p's nearest capsule at x
  /// is not computed (it can neither be the minimum nor tie with it). The same result and guard
  /// bit for bit.
  bool project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove, double* guard,
               std::span<const NearCapsule> near, double sdAtP, const Vec3& gradAtP) const;

 private:
  [[nodiscard]] inline long long key(long long i, long long j, long long k) const;
  void insert(std::uint32_t id);
  [[nodiscard]] inline const std::vector<std::uint32_t>* cellOf(const Vec3& p) const;
  /// The minimising capsule of a scan, kept so that its unit gradient is computed only where a
  /// caller uses it (a converged projection does not): p - q for its closest axis point q, and
  /// |p - q| (the segment distance, the same bits as norm(p - q)).
  struct Nearest {
    std::uint32_t id = 0;
    Vec3 v{};
    double n = 0.0;
  };
  struct FirstMinimum;  // a scan's first minimum (smooth_surface_projection.cpp)
  /// The gradient signedDistance() gives from a scan's minimum.
  [[nodiscard]] inline Vec3 direction(const Nearest& nearest) const;
  /// signedDistance() over the capsules `ids` (ascending) only; `nearest` (optional): the
  /// minimising capsule.
  bool distanceAmong(const Vec3& p, std::span<const std::uint32_t> ids, double& sd,
                     Nearest* nearest) const;
  /// distanceAmong() at x, |x - p| = `r`, over `near` (listed at p with their distances there):
  /// the capsule near[seed] first, then only those whose bound distance - r does not exceed its
  /// value.
  inline bool distanceBounded(const Vec3& x, double r, std::span<const NearCapsule> near,
                              std::size_t seed, double& sd, Nearest* nearest) const;
  /// A value already known at the projection's start point.
  struct Eval0 {
    double f;
    Vec3 grad;
  };
  /// nearCapsules() calling `list(id, d)` for each listed capsule and its signed distance at p.
  template <class List>
  bool nearCapsulesWith(const Vec3& p, double extra, double& sd, Vec3* grad,
                        const List& list) const;
  template <class Eval>
  bool projectWith(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                   double* guard, const Eval& signedDist, const Eval0* first = nullptr) const;
  /// Grid cell (i, j, k) -> slot of grid_ (open addressing, linear probing, at most half full;
  /// a slot is free when its list is empty).
  [[nodiscard]] inline std::size_t slotOf(long long key) const;
  /// Per capsule, what its distance needs (one cache line): a, b - a and |b - a|^2, computed
  /// once as the distance computed them per query, so every result is the same bit for bit.
  struct alignas(64) Segment {
    Vec3 a{};
    Vec3 ab{};
    double l2 = 0.0;
    double radius = 0.0;
  };
  /// Distance from p to capsule `id`'s axis segment and the closest point (inlined where the
  /// .cpp defines it).
  [[nodiscard]] inline double segmentDistance(const Vec3& p, std::uint32_t id, Vec3& closest) const;
  std::vector<Capsule> capsules_;
  std::vector<Segment> segments_;
  /// Per capsule: the midpoint of its axis and half its length plus its radius, so
  /// |p - mid| - that is a lower bound of its signed distance at p (a cheap test that skips it).
  std::vector<std::array<double, 4>> bounds_;
  struct GridCell {
    long long key = 0;
    std::vector<std::uint32_t> ids;  ///< ascending; empty: a free slot
  };
  std::vector<GridCell> grid_;
  std::size_t gridUsed_ = 0;
  double cell_ = 1.0;
  double reach_ = 0.0;
};

/// Where a point of the exact surface lies on the root mesh, for the rim rule: the original
/// surface's planes through it (0: interior; 1: on a boundary face; 2: on a crease or boundary
/// edge between two planes; 3: fixed).
struct SurfaceConstraint {
  int planes = 0;
  std::array<Vec3, 2> normal{};  ///< unit outward normals of the first two planes
};

/// The per-vertex rule above for one HierarchicalMesh and capsule list.
class SmoothProjector {
 public:
  /// `band` <= 0: the longest root edge / 2^dMax times 1.5 (about one limit sub-tet).
  SmoothProjector(const HierarchicalMesh& mesh, std::span<const Capsule> capsules,
                  double band = 0.0);
  [[nodiscard]] double band() const { return band_; }
  /// An upper bound of every finite guard of move(): 3 band.
  [[nodiscard]] double guardBound() const { return 3.0 * band_; }
  [[nodiscard]] const SweptBoundary& swept() const { return swept_; }
  /// The capsule list grows with each step (renderers); see SweptBoundary.
  void addCapsule(const Capsule& capsule) { swept_.addCapsule(capsule); }
  void truncateCapsules(std::size_t count) { swept_.truncate(count); }
  /// The constraint of a point of root `root` with barycentric weights `bary` (weights that
  /// are exactly 0, as the hierarchy's dyadic lattice gives them, pick the root simplex it lies
  /// on; use snapBary() for recomputed weights).
  [[nodiscard]] SurfaceConstraint constraintOf(std::uint32_t root,
                                               const std::array<double, 4>& bary) const;
  /// constraintOf() given the simplex as a mask (bit j: weight j is not 0), without the weights:
  /// the same constraint, bit for bit (constraintOf reads only which weights are 0).
  [[nodiscard]] SurfaceConstraint constraintOfSimplex(std::uint32_t root,
                                                      std::uint8_t simplex) const;
  /// Barycentric weights of p in root `root`, weights below 1e-9 set to exactly 0.
  [[nodiscard]] std::array<double, 4> snapBary(std::uint32_t root, const Vec3& p) const;
  /// Moves p per the rules (returns true when it moved). `rimOutside` false: a vertex on the
  /// original surface outside the swept region stays (smoothSurface passes false for the
  /// vertices on no cut face; a renderer, which sees one triangle at a time, always false).
  ///
  /// `guard` (optional, for caches of the result across added capsules): a capsule C added later
  /// leaves the result unchanged (bit for bit) when C's signed distance at the original p is
  /// greater than *guard. (The rule only evaluates the swept boundary at some points x; a capsule
  /// that is nowhere the strict minimum there changes nothing, and d_C(x) >= d_C(p) - |x - p|. So
  /// guard = the largest over the evaluated x of (the value at x, the reach where no capsule was
  /// near) + |x - p|; -infinity for a fixed vertex. It is at most 3 band: values are at most the
  /// reach, one band, and x is at most 2 band from p.) The guard stays valid while such capsules
  /// are added.
  bool move(Vec3& p, const SurfaceConstraint& c, bool rimOutside = true,
            double* guard = nullptr) const;
  /// move() with the rim decision asked rather than given: `rimOutside(ctx)` is called only
  /// where it changes the result (a vertex on the original surface, outside the swept region
  /// and within one band of it), so a renderer looks up whether a vertex is on the rim (used by a
  /// cut face) only for those. The same result and guard as move(p, c, rimOutside(ctx), guard).
  bool moveAsking(Vec3& p, const SurfaceConstraint& c, bool (*rimOutside)(const void* ctx),
                  const void* ctx, double* guard = nullptr) const;
  /// Signed distance of p to the capsule (distance to its axis segment minus its radius).
  [[nodiscard]] static double capsuleDistance(const Vec3& p, const Capsule& capsule);

 private:
  TetMesh roots_;  // a copy: renderers keep the projector, not the mesh
  SweptBoundary swept_;
  double band_ = 0.0;
  /// Distinct boundary planes through a vertex or an edge, the first three (constraintOfSimplex
  /// reads how many, at most 3, and the first two): no allocation per vertex and edge.
  struct PlaneSet {
    std::array<Vec3, 3> n{};
    int count = 0;
    /// Adds outward unit normal m unless a kept plane has it (coplanar faces merged) or 3 are.
    void add(const Vec3& m);
  };
  /// Boundary planes through each root-mesh vertex (by vertex) and edge (outward unit normals,
  /// coplanar faces merged); key of an edge: lo * numPoints + hi.
  std::vector<PlaneSet> vertexPlanes_;
  std::unordered_map<std::uint64_t, PlaneSet> edgePlanes_;
  std::vector<std::array<std::int8_t, 4>> boundaryFace_;  ///< per root, per face: 1 on boundary
  std::vector<Vec3> faceNormal_;                          ///< per root * 4 + face (outward)
};

/// Options of smoothSurface().
struct SmoothSurfaceParams {
  double band = 0.0;            ///< see SmoothProjector (0: automatic)
  int untangleIterations = 60;  ///< tangential smoothing passes at most
  int smoothingPasses = 3;      ///< passes on every moved vertex (quality), before untangling
  int subdivisions = 1;         ///< times each cut edge longer than `band` / 3 is halved (0..3)
  /// Rounds of moving the vertices of touching or crossing triangles (and folded ones) back
  /// towards their exact positions (0: none; the surface may then self-intersect).
  int separationRounds = 64;
};

/// What smoothSurface() did.
struct SmoothSurfaceStats {
  std::size_t movedVertices = 0;     ///< vertices of the exact surface that moved
  std::size_t rimVertices = 0;       ///< of them, on the original surface
  std::size_t flippedAfterMove = 0;  ///< triangles folded by the projection
  /// Folded after untangling (against the swept boundary's normal), before the separation
  /// below, which moves what still touches or crosses back towards the exact faces.
  std::size_t flippedAtEnd = 0;
  std::size_t addedTriangles = 0;  ///< by subdivision
  /// Triangle pairs that touched or crossed, plus folded triangles, before the separation.
  std::size_t offendingBefore = 0;
  std::size_t offendingAtEnd = 0;   ///< the same after it (0 when all went well)
  std::size_t relaxedVertices = 0;  ///< vertices it moved back towards their exact position
};

/// The smooth surface of `mesh` cut by `capsules` (every capsule that eroded it, oldest first):
/// visibleSurface() with the vertices moved (rules above), folds untangled, long cut edges
/// split (new points on the swept boundary). Closed and consistently oriented as the exact
/// surface is, and manifold: an edge where two sub-tets of material touch (in four triangles) gets
/// one midpoint per material wedge, moved a little into it. Free of self-intersections: where two
/// triangles still cross or come within 1e-4 band without sharing an edge or corner (two sheets
/// pressed onto one piece of the swept boundary), their vertices go back towards their exact
/// positions in steps of 1/16 until none do (the exact surface, with its pinched edges opened, has
/// none; stats->offendingAtEnd counts what is left). Vertex ids of `exact` are kept (new vertices
/// follow); rootId is kept per triangle.
SurfaceMesh smoothSurface(const HierarchicalMesh& mesh, std::span<const Capsule> capsules,
                          const SmoothSurfaceParams& params = {},
                          SmoothSurfaceStats* stats = nullptr);
/// The same from an exact surface already extracted from `mesh`.
SurfaceMesh smoothSurface(const HierarchicalMesh& mesh, const SurfaceMesh& exact,
                          std::span<const Capsule> capsules, const SmoothSurfaceParams& params = {},
                          SmoothSurfaceStats* stats = nullptr);

}  // namespace tetdrill::core
