// SPDX-License-Identifier: AGPL-3.0-or-later
// SurfaceShading, part 2: the smooth cut's corners on screen (issue 16): the roots a new capsule
// can change, the per-corner projection with the rim rule (the renderer-wide rim set), and the
// winding of folded triangles. Part 1 (surface_shading.cpp): roots, capsules and normals.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill::render {

namespace {

/// capsuleNormal's reach outside a capsule of radius `radius` (SurfaceShading::normalReach).
double normalReachOf(double radius, double maxLeaf) {
  return 2.0 * std::max(radius * kSphereBand + kSphereBandMm, maxLeaf);
}

/// The render cells of the root with vertices `rootPts` within `pad` of the capsule's axis
/// (0: none).
std::uint64_t cellsNearIn(const std::array<core::Vec3, 4>& rootPts, double pad,
                          const core::Capsule& capsule) {
  auto apart = [&](const std::array<core::Vec3, 4>& p) {
    for (int d = 0; d < 3; ++d) {
      double lo = p[0][d], hi = lo;
      for (int j = 1; j < 4; ++j) {
        lo = std::min(lo, p[j][d]);
        hi = std::max(hi, p[j][d]);
      }
      if (hi < std::min(capsule.a[d], capsule.b[d]) - pad ||
          lo > std::max(capsule.a[d], capsule.b[d]) + pad) {
        return true;
      }
    }
    // The tet lies in the ball around its centroid through its farthest vertex: apart when that
    // ball is farther than pad from the axis (the box test above keeps a corner region of the
    // padded capsule's box that the capsule does not reach).
    core::Vec3 c{0.0, 0.0, 0.0};
    for (const core::Vec3& q : p) c = core::add(c, core::scale(q, 0.25));
    double rad = 0.0;
    for (const core::Vec3& q : p) rad = std::max(rad, core::dist(q, c));
    return core::SmoothProjector::capsuleDistance(c, capsule) + capsule.radius > pad + rad;
  };
  if (apart(rootPts)) return 0;
  namespace sc = core::scheme;
  const auto root = sc::rootLattice();
  // The render cells (depth kRenderCellDepth = 2) within reach, with the first cell of each
  // group and cell 0: a shallow leaf's triangles are tagged with the first cell it covers,
  // so they are always dropped when the leaf is visited again.
  std::uint64_t mask = 0;
  for (int c1 = 0; c1 < 8; ++c1) {
    const auto l1 = sc::childLattice(root, c1);
    bool any = false;
    for (int c2 = 0; c2 < 8; ++c2) {
      const auto l2 = sc::childLattice(l1, c2);
      std::array<core::Vec3, 4> p{};
      for (int k = 0; k < 4; ++k) {
        for (int j = 0; j < 4; ++j) {
          const double w = static_cast<double>(l2[k][j]) / static_cast<double>(sc::kLatticeOne);
          for (int d = 0; d < 3; ++d) p[k][d] += w * rootPts[j][d];
        }
      }
      if (!apart(p)) {
        mask |= std::uint64_t{1} << (8 * c1 + c2);
        any = true;
      }
    }
    if (any) mask |= std::uint64_t{1} << (8 * c1);  // a depth-1 leaf's tag
  }
  return mask == 0 ? 0 : mask | 1u;
}

void rootsNearIn(const std::vector<std::array<core::Vec3, 4>>& rootPts, double guardReach,
                 double maxLeaf, const core::Capsule& capsule, std::vector<std::uint32_t>& roots,
                 std::vector<std::uint64_t>& cells) {
  // A corner's smooth position changes only where the capsule's signed distance is at most its
  // guard (<= guardReach), its capsule normal only within normalReachOf; the margin covers
  // rounding in the lattice points.
  const double reach = std::max(guardReach, normalReachOf(capsule.radius, maxLeaf));
  const double pad = capsule.radius + reach + 1e-6;
  for (std::uint32_t r = 0; r < rootPts.size(); ++r) {
    const std::uint64_t mask = cellsNearIn(rootPts[r], pad, capsule);
    if (mask == 0) continue;
    roots.push_back(r);
    cells.push_back(mask);
  }
}

}  // namespace

void SurfaceShading::rootsNear(const core::Capsule& capsule, std::vector<std::uint32_t>& roots,
                               std::vector<std::uint64_t>& cells) const {
  if (!smooth_) return;
  rootsNearIn(rootPts_, smooth_->guardBound(), maxLeafSize_, capsule, roots, cells);
}

SurfaceShading::RootsNear SurfaceShading::rootsNearCopy() const {
  if (!smooth_) return {};
  auto pts = std::make_shared<const std::vector<std::array<core::Vec3, 4>>>(rootPts_);
  // The exact faces: the cells within the capsule normal's reach alone (no guards).
  const double reach = smoothOn_ ? smooth_->guardBound() : 0.0;
  const double maxLeaf = maxLeafSize_;
  return [pts, reach, maxLeaf](const core::Capsule& capsule, std::vector<std::uint32_t>& roots,
                               std::vector<std::uint64_t>& cells) {
    rootsNearIn(*pts, reach, maxLeaf, capsule, roots, cells);
  };
}

void SurfaceShading::cornerPositions(const core::VisibleTriangle& t, float out[9]) const {
  for (int k = 0; k < 3; ++k) {
    core::Vec3 p = t.corners[k];
    if (smoothOn_ && smooth_ && !eroded_.empty()) {
      // A corner is shared by about six triangles of one extraction: moved once (within one
      // root a position means one lattice point, so one constraint).
      CachedNormal& e = cacheSlot(p);
      if (!e.hasMoved) {
        // Exact lattice weights are exactly 0 off the corner's simplex; recomputed ones (a copy
        // from a device session) are snapped.
        std::array<double, 4> b = t.bary[k];
        for (double& w : b) {
          if (std::abs(w) < 1e-9) w = 0.0;
        }
        e.moved = p;
        moveCorner(e.moved, smooth_->constraintOf(t.root, b), nullptr);
        e.hasMoved = true;
      }
      p = e.moved;
    }
    for (int d = 0; d < 3; ++d) out[3 * k + d] = static_cast<float>(p[d]);
  }
}

std::uint8_t SurfaceShading::cornerSimplex(const core::VisibleTriangle& t, int k) {
  // As cornerPositions() snaps recomputed weights.
  std::uint8_t mask = 0;
  for (int j = 0; j < 4; ++j) {
    if (!(std::abs(t.bary[k][j]) < 1e-9)) mask |= static_cast<std::uint8_t>(1u << j);
  }
  return mask;
}

core::Vec3 SurfaceShading::smoothPoint(std::uint32_t root, const core::Vec3& x,
                                       std::uint8_t simplex, double& guard) const {
  // The constraint depends only on which weights are 0 (SmoothProjector::constraintOf).
  core::Vec3 p = x;
  // As cornerPositions(): with no capsule, move() leaves p (guard: the projector's reach).
  moveCorner(p, smooth_->constraintOfSimplex(root, simplex), &guard);
  return p;
}

void SurfaceShading::moveCorner(core::Vec3& p, const core::SurfaceConstraint& c,
                                double* guard) const {
  if (!rimFromCutFaces_) {
    smooth_->move(p, c, false, guard);
    return;
  }
  // A corner on the original surface outside the swept region moves onto the rim curve when a
  // cut face uses it (smoothSurface's rule); asked only for those (one look-up).
  struct Ask {
    const RimPoints* rim;
    core::Vec3 x;
  };
  const Ask ask{&rim_, p};
  smooth_->moveAsking(
      p, c,
      [](const void* a) {
        const auto* q = static_cast<const Ask*>(a);
        return q->rim->contains(q->x);
      },
      &ask, guard);
}

void SurfaceShading::noteRimCorners(const core::VisibleTriangle& t) const {
  const std::uint16_t on = t.root < rimSimplices_.size() ? rimSimplices_[t.root] : 0;
  if (on == 0) return;
  for (int k = 0; k < 3; ++k) {
    const std::uint8_t sx = cornerSimplex(t, k);
    if (!((on >> sx) & 1u)) continue;
    if (rim_.insert(t.corners[k])) newRim_.push_back({t.corners[k], t.root, sx});
  }
}

void SurfaceShading::noteRimCorners(const core::VisibleTriangle& t,
                                    CornerMemo* const memo[3]) const {
  // As above, from the memos: a corner whose memo has seen the current rim set is in it already
  // (or not on the original surface), so only a corner new to this set is looked up.
  const std::uint16_t on = t.root < rimSimplices_.size() ? rimSimplices_[t.root] : 0;
  if (on == 0) return;
  for (int k = 0; k < 3; ++k) {
    CornerMemo& m = *memo[k];
    if (m.rimGeneration == rimGeneration_) continue;
    m.rimGeneration = rimGeneration_;
    if (!((on >> m.simplex) & 1u)) continue;
    if (rim_.insert(t.corners[k])) newRim_.push_back({t.corners[k], t.root, m.simplex});
  }
}

void SurfaceShading::takeNewRim(std::vector<RimPoint>& out) const {
  out.clear();
  out.swap(newRim_);
}

void SurfaceShading::setRimFromCutFaces(bool on) {
  rimFromCutFaces_ = on;
  clearRim();
}

void SurfaceShading::rootsSharing(std::uint32_t root, std::uint8_t simplex,
                                  std::vector<std::uint32_t>& out) const {
  out.push_back(root);
  const int count = std::popcount(static_cast<unsigned>(simplex));
  if (count >= 3 || root >= rootVerts_.size()) return;  // a face: a boundary face has one root
  std::array<std::uint32_t, 2> v{};
  int c = 0;
  for (int j = 0; j < 4 && c < count; ++j)
    if ((simplex >> j) & 1u) v[c++] = rootVerts_[root][j];
  if (c == 0) return;
  for (std::uint32_t i = vertexRootStart_[v[0]]; i < vertexRootStart_[v[0] + 1]; ++i) {
    const std::uint32_t r = vertexRoots_[i];
    if (r == root) continue;
    if (count == 2) {
      const auto& tv = rootVerts_[r];
      if (tv[0] != v[1] && tv[1] != v[1] && tv[2] != v[1] && tv[3] != v[1]) continue;
    }
    out.push_back(r);
  }
}

core::Vec3 SurfaceShading::smoothCorner(const core::VisibleTriangle& t, int k,
                                        double& guard) const {
  return smoothPoint(t.root, t.corners[k], cornerSimplex(t, k), guard);
}

bool SurfaceShading::refreshMemoNormal(std::uint32_t root, CornerMemo& m, const core::Vec3& x,
                                       bool start) const {
  if ((m.capsules == 0 && !start) || m.capsules == eroded_.size()) return false;
  const CornerMemo before = m;
  minBand_ = leafSize_[root];  // as beginRoot(): the band of the corner's root
  updateMemoNormal(m, x);
  return std::memcmp(&before.weight, &m.weight, sizeof m.weight) != 0 ||
         std::memcmp(before.normal, m.normal, sizeof m.normal) != 0;
}

double SurfaceShading::normalReach(double radius) const {
  return normalReachOf(radius, maxLeafSize_);
}

namespace {

// SurfaceShading::windsAgainstNormals, inlined into orientShown (called for every smooth
// triangle shaded).
[[gnu::always_inline]] inline bool windsAgainst(const float pos9[9], const float nrm9[9]) {
  const double u[3] = {static_cast<double>(pos9[3]) - pos9[0],
                       static_cast<double>(pos9[4]) - pos9[1],
                       static_cast<double>(pos9[5]) - pos9[2]};
  const double v[3] = {static_cast<double>(pos9[6]) - pos9[0],
                       static_cast<double>(pos9[7]) - pos9[1],
                       static_cast<double>(pos9[8]) - pos9[2]};
  const double g[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  double s = 0.0;
  for (int d = 0; d < 3; ++d)
    s += g[d] * (static_cast<double>(nrm9[d]) + nrm9[3 + d] + nrm9[6 + d]);
  return s < 0.0;
}

}  // namespace

bool SurfaceShading::windsAgainstNormals(const float pos9[9], const float nrm9[9]) {
  return windsAgainst(pos9, nrm9);
}

namespace {

// orientShown past its switches: the winding inlined, one call per triangle (a call of its own
// from orientShown keeps the exact faces' early return cheap; the shading pointer, unused, keeps
// the arguments in orientShown's registers, so the call is a plain jump).
#if defined(__GNUC__) && !defined(__clang__)
#define TETDRILL_NO_IPA __attribute__((noipa))  // keeps the unused argument (no clone)
#else
#define TETDRILL_NO_IPA __attribute__((noinline))
#endif
TETDRILL_NO_IPA bool orientWinding(const SurfaceShading* /*shading*/, float pos9[9],
                                   float nrm9[9]) {
  if (!windsAgainst(pos9, nrm9)) return false;
  for (int d = 0; d < 3; ++d) {
    std::swap(pos9[3 + d], pos9[6 + d]);
    std::swap(nrm9[3 + d], nrm9[6 + d]);
  }
  return true;
}

}  // namespace

bool SurfaceShading::orientShown(float pos9[9], float nrm9[9]) const {
  if (!orientFolds_ || !smoothOn_) return false;
  return orientWinding(this, pos9, nrm9);
}

}  // namespace tetdrill::render
