// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool/bone contact (§3.2): a spatial hash of the border root tets gives the candidate set T near
// the tool; the active point's penetration is its radius minus its distance to the visible
// surface; passive points are tracked frame by frame and the segment between two positions is
// tested against the visible faces of T, so a fast tool cannot tunnel through a thin wall.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/spatial_hash.h"
#include "tetdrill/core/tool.h"

namespace tetdrill::core {

/// A visible triangle with its outward unit normal and its root tet.
struct ContactTriangle {
  Vec3 a{}, b{}, c{};
  Vec3 normal{};  ///< outward (a,b,c counter-clockwise seen from outside)
  std::uint32_t root = kNoTet;
};

/// Closest point of triangle (a,b,c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// Segment [p, q] against triangle: returns true and the segment parameter s in [0,1] of the
/// crossing (both sides of the face count).
bool segmentHitsTriangle(const Vec3& p, const Vec3& q, const ContactTriangle& tri, double& s);

/// Contact of the active (burr) point.
struct ActiveContact {
  bool inContact = false;
  double depth = 0.0;         ///< mm, > 0 when penetrating
  double distance = 0.0;      ///< distance from the burr centre to the closest visible point, mm
  bool centreInside = false;  ///< the centre itself is behind the closest face (deep penetration)
  Vec3 closestPoint{};        ///< on the visible surface
  Vec3 direction{};           ///< penetration direction (unit): from the centre towards the surface
                              ///< when outside; the force pushes along -direction
  std::uint32_t root = kNoTet;
};

/// A passive point that crossed (or stays behind) a visible face.
struct PassiveContact {
  std::uint32_t sample = 0;  ///< index in Tool::samples()
  Vec3 point{};              ///< on the face plane, where the segment crossed
  Vec3 normal{};             ///< outward face normal (the force direction)
  double depth = 0.0;        ///< current point's distance behind the face plane, mm
  std::uint32_t root = kNoTet;
};

/// Result of one collision query.
struct ContactResult {
  ActiveContact active;
  std::vector<PassiveContact> passive;
  std::size_t candidateRoots = 0;  ///< |T|
};

/// Parameters of contact detection. Defaults suit bone meshes in millimetres.
struct ContactParams {
  /// The active point searches the surface out to radius * (1 + searchFactor): a centre that went
  /// behind the surface by up to radius*searchFactor still gets a (large) depth.
  double searchFactor = 1.0;
  /// Hash cell size, mm; <= 0: the mean edge length of the root tets.
  double cellSizeMm = 0.0;
  /// Passive contacts deeper than this are released (the point is lost inside), mm.
  double maxPassiveDepthMm = 5.0;
};

/// The visible surface of the border root tets, per root, plus the spatial hash of their boxes.
/// Fed from a HierarchicalMesh (rebuild/update) or directly (setRootTriangles) for tests.
class BorderSurface {
 public:
  /// numRoots: root tets; rootBoxes: one box per root (the hash key box); cellSize in mm.
  BorderSurface(std::vector<Aabb> rootBoxes, double cellSizeMm);

  /// From a mesh: boxes of its root tets, every border root's visible triangles.
  static BorderSurface fromMesh(const HierarchicalMesh& mesh, double cellSizeMm = 0.0);
  /// Re-reads the visible triangles of the given roots (StepResult::changedRoots) and inserts or
  /// removes them from the hash as they become or stop being border roots.
  void update(const HierarchicalMesh& mesh, const std::vector<std::uint32_t>& changedRoots);
  /// Sets root r's triangles directly (empty: r is no longer a border root).
  void setRootTriangles(std::uint32_t root, std::vector<ContactTriangle> triangles);
  /// Replaces root r's triangles in the render cells `cells` (kRenderCellDepth) with
  /// `triangles`, the visible triangles of those cells as forEachVisibleTriangle gives them
  /// (an extraction made elsewhere, e.g. once per erosion step for collision and rendering);
  /// inserts r into or removes it from the hash as it becomes or stops being a border root.
  void replaceCells(std::uint32_t root, std::uint64_t cells,
                    std::span<const VisibleTriangle> triangles);

  [[nodiscard]] const std::vector<ContactTriangle>& triangles(std::uint32_t root) const {
    return tris_[root];
  }
  [[nodiscard]] std::size_t numRoots() const { return tris_.size(); }
  [[nodiscard]] std::size_t numBorderRoots() const { return hash_.size(); }
  [[nodiscard]] const SpatialHash& hash() const { return hash_; }
  /// Candidate border roots T whose boxes overlap `box`, sorted.
  void candidates(const Aabb& box, std::vector<std::uint32_t>& out) const { hash_.query(box, out); }

 private:
  std::vector<Aabb> boxes_;
  std::vector<std::vector<ContactTriangle>> tris_;
  std::vector<std::vector<std::uint8_t>> cells_;  ///< per root: each triangle's render cell
  SpatialHash hash_;
};

/// Converts triangles of a SurfaceMesh into ContactTriangles (degenerate ones dropped).
void appendContactTriangles(const SurfaceMesh& surface, std::vector<ContactTriangle>& out);

/// Nearest visible point to `centre` among `tris` (brute force over the given set): returns the
/// active contact of a point of radius `radius` searching out to `searchRadius`.
ActiveContact activeContactAgainst(const Vec3& centre, double radius, double searchRadius,
                                   const std::vector<const ContactTriangle*>& tris);

/// First crossing of segment [p, q] with any of `tris` (smallest parameter; ties: lowest root,
/// then first in the list). Returns false when none.
bool firstSegmentHit(const Vec3& p, const Vec3& q, const std::vector<const ContactTriangle*>& tris,
                     double& s, const ContactTriangle*& hit);

/// Collision detection between the tool and the border surface (§3.2).
class ContactDetector {
 public:
  explicit ContactDetector(ContactParams params = {}) : params_(params) {}

  /// Computes the active contact and tracks the passive points (segment previous -> current
  /// against T); sets the tool's i-flags. Allocation-free after warm-up.
  const ContactResult& query(const BorderSurface& surface, Tool& tool);
  [[nodiscard]] const ContactResult& last() const { return result_; }
  [[nodiscard]] const ContactParams& params() const { return params_; }

 private:
  struct Stuck {
    bool on = false;
    Vec3 point{}, normal{};
    std::uint32_t root = kNoTet;
  };
  ContactParams params_;
  ContactResult result_;
  std::vector<std::uint32_t> cand_;
  std::vector<const ContactTriangle*> triPtrs_;
  std::vector<Stuck> stuck_;
};

}  // namespace tetdrill::core
