// SPDX-License-Identifier: AGPL-3.0-or-later
// Normals of the drilled bone's surface: the shading math of BoneScene in plain C++ (no VTK), so
// it can be checked against hand-computed values. Each triangle's corner normals depend on the
// triangle alone (doc/01-architecture.md, "Incremental rendering"):
// - a triangle on the original surface (mesh boundary) interpolates the smoothed normals of its
//   root face's corners (area-weighted, creases above kFeatureAngleDeg kept), so sub-triangles of
//   a refined face shade exactly like the unrefined face;
// - a triangle exposed by erosion takes, per corner, the normal of the capsule that cut it
//   (paper §4's drawback fixed: no jagged facets), blended with its own face normal across a band.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/render/rim_points.h"

namespace tetdrill::render {

/// Faces meeting at more than this angle keep separate normals (the cube's edges stay sharp,
/// the small facets of an eroded crater are smoothed).
inline constexpr double kFeatureAngleDeg = 60.0;
/// Width of the band around a drilled capsule whose vertices take the capsule's normal: this
/// fraction of its radius plus kSphereBandMm (about a deep sub-tet), and at least the size of the
/// root's deepest sub-tets (SurfaceShading::capsuleNormal).
inline constexpr double kSphereBand = 0.12;
inline constexpr double kSphereBandMm = 0.05;

/// Corner normals of a triangle surface whose normals depend on its neighbourhood: points merged
/// exactly, then every triangle corner gets the area-weighted mean of the normals of the
/// triangles around its vertex that lie within kFeatureAngleDeg of the corner's own triangle
/// (its own unit normal when that sum vanishes). Returns 9 values per triangle (corner k of
/// triangle t at 9t + 3k), unit length.
std::vector<float> smoothedCornerNormals(const core::SurfaceMesh& surface);

/// What shades the visible triangles of one HierarchicalMesh: per-root geometry, the smoothed
/// normals of the original surface, and the capsules that eroded the mesh (with a uniform grid
/// over them and a per-extraction cache of the normal at each distinct corner).
class SurfaceShading {
 public:
  /// Takes the root geometry and the smoothed corner normals of the mesh boundary from `mesh`
  /// (computed once per mesh). The recorded capsules stay.
  void setRoots(const core::HierarchicalMesh& mesh);
  /// Number of roots of the last setRoots() mesh.
  [[nodiscard]] std::size_t rootCount() const { return rootPts_.size(); }

  /// Records a capsule that eroded the mesh: corners on its boundary take its normal.
  void addCapsule(const core::Capsule& capsule);
  /// Forgets all but the first `count` capsules.
  void truncateCapsules(std::size_t count);
  /// The capsules recorded so far, oldest first.
  [[nodiscard]] std::span<const core::Capsule> capsules() const { return eroded_; }

  /// True cut surfaces (issue 16, core/smooth_surface.h), on by default: cornerPositions()
  /// moves the corners of the cut onto the boundary of the recorded capsules (rim corners within
  /// the original surface). Off: the exact sub-tet faces. Takes effect at the next extraction.
  void setSmoothCuts(bool on) {
    if (on != smoothOn_) clearRim();
    smoothOn_ = on;
  }
  [[nodiscard]] bool smoothCuts() const { return smoothOn_; }
  /// Appends the roots (of setRoots()) whose corners `capsule` may move, and per root the
  /// render cells that may hold them (boxes within its reach: radius plus the largest guard of
  /// a smooth corner, core::SmoothProjector::guardBound;
  /// with the first cell of each group and cell 0, see core::kRenderCellDepth).
  void rootsNear(const core::Capsule& capsule, std::vector<std::uint32_t>& roots,
                 std::vector<std::uint64_t>& cells) const;
  using RootsNear = std::function<void(const core::Capsule&, std::vector<std::uint32_t>&,
                                       std::vector<std::uint64_t>&)>;
  /// rootsNear() as a function that shares nothing with this object (a copy of the root
  /// geometry and the band), safe on another thread (a device session's collision thread);
  /// empty when smooth cuts are off.
  [[nodiscard]] RootsNear rootsNearCopy() const;
  /// The 3 corner positions of `t` (9 values), moved per core::SmoothProjector when smooth cuts
  /// are on (a function of each corner alone, so corners shared by triangles still meet).
  void cornerPositions(const core::VisibleTriangle& t, float out[9]) const;
  /// True when cornerPositions() moves corners (smooth cuts on, setRoots() called): then the
  /// smooth position of each corner is smoothCorner(), which renderers may cache (issue 16).
  [[nodiscard]] bool smoothCacheable() const { return smoothOn_ && smooth_ != nullptr; }
  /// The smooth position of corner k of `t`, as cornerPositions() gives it (in double), and the
  /// guard of core::SmoothProjector::move: a capsule added later changes it only where the
  /// capsule's signed distance at the exact corner is <= guard.
  [[nodiscard]] core::Vec3 smoothCorner(const core::VisibleTriangle& t, int k, double& guard) const;
  /// The root simplex corner k of `t` lies on, as a mask of its non-zero weights (bit j: vertex j
  /// of the root): with its root and exact position, all smoothCorner() depends on.
  [[nodiscard]] static std::uint8_t cornerSimplex(const core::VisibleTriangle& t, int k);
  /// smoothCorner() of a corner given by its root, exact position and cornerSimplex().
  [[nodiscard]] core::Vec3 smoothPoint(std::uint32_t root, const core::Vec3& x,
                                       std::uint8_t simplex, double& guard) const;

  /// The rim of the smooth cut (issue 16), as smoothSurface() has it: a corner on the original
  /// surface that a cut face (a triangle not on the mesh boundary) uses slides within the
  /// original surface onto the rim curve even where it lies outside the swept region; one that
  /// only original-surface triangles use stays. A triangle alone does not tell, so the shading
  /// keeps the set of such corners renderer-wide (filled by cornerNormals() from every cut
  /// triangle it shades, emptied by setRoots(), truncateCapsules() and setSmoothCuts()), and
  /// smoothPoint() looks a corner up only where the answer matters. A corner that joins the set
  /// after it was moved and cached must be moved again in every root holding it
  /// (takeNewRim(), rootsSharing(); ChunkedSurface::updateRim).
  struct RimPoint {
    core::Vec3 x{};            ///< exact position
    std::uint32_t root = 0;    ///< the root whose cut triangle used it
    std::uint8_t simplex = 0;  ///< cornerSimplex() there
  };
  /// Moves the corners found on the rim since the last call into `out` (cleared first).
  void takeNewRim(std::vector<RimPoint>& out) const;
  /// The roots whose closed tet holds a point lying on simplex `simplex` of root `root` (the root
  /// itself first; those around a root edge or vertex), appended to `out`.
  void rootsSharing(std::uint32_t root, std::uint8_t simplex,
                    std::vector<std::uint32_t>& out) const;
  /// True when x is a rim corner (used by a cut face so far).
  [[nodiscard]] bool onRim(const core::Vec3& x) const { return rim_.contains(x); }
  /// For tests (negative control): false restores the rule of one triangle at a time (corners on
  /// the original surface outside the swept region stay, rim or not). Empties the rim set.
  void setRimFromCutFaces(bool on);

  /// A folded smooth triangle (issue 16): each corner moves on its own, so a small triangle can
  /// turn over, its winding against its corner normals (which point out of the cut). Seen from
  /// outside it is back-facing, and two-sided lighting negates its normals: a dark triangle in
  /// the groove. When on (default) and smooth cuts are on, the renderer winds such a triangle the
  /// other way (orientShown); positions and normals stay. A function of the shown triangle
  /// alone, so the incremental scene still equals a from-scratch one.
  void setOrientFolds(bool on) { orientFolds_ = on; }
  /// Swaps corners 1 and 2 of a shown triangle (positions pos9, normals nrm9) when its winding
  /// points against the sum of its corner normals and orienting folds is on; true when swapped.
  bool orientShown(float pos9[9], float nrm9[9]) const;
  /// orientShown's rule alone: the winding of pos9 against the sum of the normals nrm9.
  [[nodiscard]] static bool windsAgainstNormals(const float pos9[9], const float nrm9[9]);

  /// Starts shading the triangles of root `root` (one extraction): empties the corner cache and
  /// takes the root's deepest sub-tet size as the least band width. Call before cornerNormals().
  void beginRoot(std::uint32_t root) const;
  /// The unit normals of the 3 corners of `t` (9 values, corner k at 3k), per the rules above.
  void cornerNormals(const core::VisibleTriangle& t, float out[9]) const;

  /// What shading a triangle computes from one of its corners alone, kept by a renderer that
  /// caches its corners per root across extractions (ChunkedSurface's smooth cache, issue 16):
  /// the capsule normal there (capsuleNormal) with the number of capsules it has seen, and
  /// whether the rim set has been told about the corner. A memo belongs to one root and one
  /// exact corner position; a new one is all zero but `simplex` (cornerSimplex()).
  struct CornerMemo {
    double weight = 0.0;                 ///< capsuleNormal()'s weight over the first `capsules`
    double normal[3] = {0.0, 0.0, 0.0};  ///< and its normal
    double best = -1.0;                  ///< and the score of the capsule that gave it
    std::uint32_t capsules = 0;          ///< capsules() seen (0: no normal yet)
    std::uint32_t rimGeneration = 0;     ///< rim set generation the corner was noted in (0: none)
    std::uint8_t simplex = 0;            ///< cornerSimplex()
    /// True when the capsule normal alone shades the corner (weight exactly 1, no component
    /// 0): then every triangle using it shows the corner normal `shown` (cornerNormals' blend
    /// and normalisation, done once here; the face normal does not enter).
    bool unit = false;
    float shown[3] = {0.0f, 0.0f, 0.0f};
  };
  /// cornerNormals() with memo[k] the memo of corner k (all of the same root as `t`), the same
  /// normals and the same rim set bit for bit: the capsule normal is computed once per memo and
  /// later only brought up to date with the capsules added since (capsuleNormal keeps the
  /// capsule of the highest score, the first of equal ones, so a newer capsule wins only with a
  /// higher score); a corner already noted in the current rim set is not looked up there again.
  void cornerNormals(const core::VisibleTriangle& t, float out[9], CornerMemo* const memo[3]) const;
  /// Brings the capsule normal of memo `m` (root `root`, exact corner x) up to date with every
  /// capsule, as cornerNormals() would; true when its weight or normal changed (then the cached
  /// triangles using the corner must be shaded again). A memo with no normal yet stays, unless
  /// `start` (then it gets one).
  bool refreshMemoNormal(std::uint32_t root, CornerMemo& m, const core::Vec3& x,
                         bool start = false) const;
  /// How far outside a capsule of radius `radius` its normal reaches (capsuleNormal's two
  /// bands, with the largest least band of any root): a capsule changes no corner normal farther.
  [[nodiscard]] double normalReach(double radius) const;
  /// The VisibleTriangle (cell 0) of a triangle of root `root` given by its corners (a copy made
  /// elsewhere, as appendVisibleTriangles writes them): barycentrics are recomputed from the
  /// root's vertices, and a triangle lying (to 1e-9) on a boundary face of the root is marked
  /// onBoundary with that face's weights set to exactly 0, so that it shades as the mesh's own.
  [[nodiscard]] core::VisibleTriangle triangleOfRoot(
      std::uint32_t root, const std::array<const double*, 3>& corners) const;

  /// Paper §4's drawback fixed: a vertex left by the erosion lies (up to a sub-tet) on the
  /// boundary of the capsule that cut it, so the capsule's own surface normal (towards its axis)
  /// is the normal of the cut, however jagged the sub-tet faces are. Returns the weight (1 inside
  /// the capsule and one band outside it, fading to 0 across a second band; 0 far from every
  /// capsule) and the unit normal in `n` (unchanged when the weight is 0 for lack of a capsule).
  /// The band is at least the size of the current root's deepest sub-tets (beginRoot()).
  double capsuleNormal(const double* x, double* n) const;

 private:
  struct CachedNormal {
    core::Vec3 x{};
    double weight = 0.0;
    double normal[3] = {0.0, 0.0, 0.0};
    bool hasMoved = false;  ///< `moved` is the smooth position (cornerPositions)
    core::Vec3 moved{};
  };
  CachedNormal& cacheSlot(const core::Vec3& x) const;
  /// The capsule normal of one distinct exact corner of an extraction (cachedCapsuleNormal):
  /// one cache line, the generation stamp inside, so that a probe reads one line.
  struct alignas(64) ExactNormal {
    double x[3] = {0.0, 0.0, 0.0};
    double normal[3] = {0.0, 0.0, 0.0};
    double weight = 0.0;
    std::uint32_t stamp = 0;
  };
  /// capsuleNormal() that also gives the winning score (-1: none).
  double capsuleNormalScored(const double* x, double* n, double& best) const;
  /// The memo's capsule normal at x, over every capsule (see CornerMemo).
  void updateMemoNormal(CornerMemo& m, const core::Vec3& x) const;
  /// CornerMemo::unit and shown from the memo's weight and normal.
  static void setShownNormal(CornerMemo& m);
  /// One capsule's turn in capsuleNormal() (band at least minBand).
  void foldCapsuleNormal(const double* x, std::uint32_t id, double minBand, double& best,
                         double& bestW, double* n) const;
  void clearRim() {
    rim_.clear();
    newRim_.clear();
    // A memo's rimGeneration names the set it was noted in; 0 is never a generation.
    if (++rimGeneration_ == 0) rimGeneration_ = 1;
  }
  template <bool kMemo>
  void shadeCorners(const core::VisibleTriangle& t, float out[9], CornerMemo* const memo[3]) const;
  void noteRimCorners(const core::VisibleTriangle& t, CornerMemo* const memo[3]) const;
  static long long cellKey(long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  }
  void rebuildGrid();
  void insertIntoGrid(std::uint32_t id);
  void newNormalCache() const;
  const ExactNormal& cachedCapsuleNormal(const core::Vec3& x) const;
  void growNormalCache() const;
  void growExactCache() const;
  void newExactCache() const;

  /// Capsules drilled so far and a uniform grid over them (cell -> capsule ids).
  std::vector<core::Capsule> eroded_;
  /// Per capsule: the midpoint of its axis and half its length (capsuleNormal skips a capsule
  /// whose midpoint is beyond its reach plus that).
  std::vector<std::array<double, 4>> erodedBounds_;
  std::unordered_map<long long, std::vector<std::uint32_t>> erodedGrid_;
  double gridCell_ = 0.0;

  bool smoothOn_ = true;
  std::shared_ptr<core::SmoothProjector> smooth_;  ///< from setRoots(), with eroded_

  std::vector<std::array<core::Vec3, 4>> rootPts_;
  /// Per root face (4 r + f): index into boundaryNormals_, -1 when the face has a neighbour.
  std::vector<std::int32_t> boundaryFaceOf_;
  /// Per boundary face: the smoothed normal at each of the root's 4 vertex slots (the slot
  /// opposite the face unused).
  std::vector<std::array<std::array<float, 3>, 4>> boundaryNormals_;
  /// Per root: the size of its deepest sub-tets (longest root edge / 2^dMax). A vertex of a cut
  /// lies within about that distance of the capsule that cut it (a limit leaf is erased by its
  /// centroid), so the shading band is at least that wide; minBand_ is the current root's.
  std::vector<double> leafSize_;
  /// Rim (see RimPoint): the set, the points added since takeNewRim(), per root the simplex
  /// masks (cornerSimplex) on the original surface (bit s: simplex s has planes > 0), and the
  /// roots around each root-mesh vertex (CSR).
  void noteRimCorners(const core::VisibleTriangle& t) const;
  /// SmoothProjector::move with the rim rule above.
  void moveCorner(core::Vec3& p, const core::SurfaceConstraint& c, double* guard) const;
  bool rimFromCutFaces_ = true;
  bool orientFolds_ = true;
  mutable RimPoints rim_;
  mutable std::vector<RimPoint> newRim_;
  std::uint32_t rimGeneration_ = 1;  ///< changes whenever rim_ is emptied (CornerMemo)
  std::vector<std::uint16_t> rimSimplices_;
  std::vector<std::uint32_t> vertexRootStart_, vertexRoots_;
  std::vector<std::array<std::uint32_t, 4>> rootVerts_;
  double maxLeafSize_ = 0.0;
  mutable double minBand_ = 0.0;

  // capsuleNormal per distinct corner of one extraction (a vertex is shared by about six
  // triangles): an open-addressing table keyed by the exact coordinates, emptied between
  // extractions by a generation stamp rather than by clearing.
  mutable std::vector<CachedNormal> normalSlots_;
  mutable std::vector<std::uint32_t> normalStamp_;
  mutable std::uint32_t normalGen_ = 0;
  mutable std::size_t normalCount_ = 0;
  // cachedCapsuleNormal's own table (the exact faces' shading, and the smooth cut's without
  // memos): the same rule, keyed by the exact corner as well, emptied by beginRoot(); a slot
  // is (hash * golden) >> exactShift_.
  mutable std::vector<ExactNormal> exactSlots_;
  mutable std::uint32_t exactGen_ = 0;
  mutable std::size_t exactCount_ = 0;
  mutable int exactShift_ = 64;
};

}  // namespace tetdrill::render
