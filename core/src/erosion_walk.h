// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the frontier walk of one erosion step (paper §3.2), shared by the serial
// step (erosion.cpp) and the planning pass of the parallel one (erosion_parallel.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "erosion.h"
#include "erosion_children.h"
#include "erosion_planes.h"

namespace tetdrill::core::hierarchy::frontier {

inline double maxFaceArea(const std::array<Vec3, 4>& p) {
  double m = 0.0;
  for (int f = 0; f < 4; ++f) {
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    const Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                         sub(p[scheme::faceSlotToVertex(f, 2)], q0));
    m = std::max(m, 0.5 * std::sqrt(dot(n, n)));
  }
  return m;
}

// §3.2: "the refinement ends when ... d_max has been reached or when their surface area is
// lower than a given threshold a_min" (the largest face area here).
inline bool refinable(const ErosionParams& params, int depth, const std::array<Vec3, 4>& p) {
  if (depth >= params.dMax) return false;
  return params.aMin <= 0.0 || maxFaceArea(p) >= params.aMin;
}

// The settle of a node at the end of its visit (FrontierWalk::settle, and the serial apply pass
// of a parallel step): a node whose 8 children are all erased collapses (when the strategy
// collapses), else its kMayShow hint learns about its children.
inline void settleNode(HierarchyState& h, std::uint64_t slot, bool allErased, bool collapses) {
  StateVector& pool = h.pool;
  if (allErased && collapses) {
    // Collapse a fully erased subtree: same region, less memory.
    h.freeBlocks.push_back(pool[slot] & kBlockMask);
    pool[slot] = kErased;
  } else if (!(pool[slot] & kMayShow)) {
    const std::uint64_t base = h.blockBase(pool[slot]);
    for (int c = 0; c < 8; ++c) {
      if (mayShow(pool[base + c])) {
        pool[slot] |= kMayShow;
        break;
      }
    }
  }
}

// Plan mode (kPlan, the parallel pass of erosion_parallel.cpp): the same walk over one root,
// read-only on the shared state. Every change it would make is written to a PlanBuffer in walk
// order instead; the nodes it would create are "virtual" slots (kVirtual | 8 v + c: child c of
// the v-th block this root's walk refines), whose states live in the buffer. The walk's
// decisions depend only on the root's own tree structure (internal / erased bits, never on
// visible bits that other roots' erasures set), so applying the plans in root order does exactly
// what the serial walk does.
inline constexpr std::uint64_t kVirtual = std::uint64_t{1} << 63;

template <class Strategy, bool kPlan = false>
class FrontierWalk {
 public:
  FrontierWalk(HierarchyState& h, const CapsuleQuery& tool, Strategy& strategy,
               const SweepSkip& skip, PlanBuffer* plan = nullptr, bool planes = false)
      : h_(h), tool_(tool), strategy_(strategy), skip_(skip), plan_(plan), planes_(planes) {
    if (planes_) {
      double mag = 1.0 + tool.radius + h.planeRange;
      for (int j = 0; j < 3; ++j) mag += std::max(std::abs(tool.a[j]), std::abs(tool.b[j]));
      margin_ = 1e-8 * mag;
      step_ = planeStep(h);
      invStep_ = 1.0 / step_;
      slack_ = h.params.planeTestSlackMm;
    }
    // The rounding scale of the tests near the limit: 1 + radius + per coordinate the largest |x|
    // of the tool's ends and of every node's points (coordBound bounds them all), so at least
    // what a per-node scale would be: the margins it sets are only wider.
    mag_ = 1.0 + tool.radius;
    for (int j = 0; j < 3; ++j) {
      mag_ += std::max({std::abs(tool.a[j]), std::abs(tool.b[j]), h.coordBound});
    }
    const double far = tool.radius + 1e-9 * mag_;
    far2_ = far * far;
    skipClear_ = skipClearance(skip, h.coordBound);
  }

  // Whether root r (internal) holds no leaf this step can change (its plane separates it: only
  // a node whose children are at the limit has such a plane).
  [[nodiscard]] bool rootSeparated(std::uint32_t r) const {
    const std::uint32_t s = h_.pool[r];
    return planes_ && limitParentAt(0) && isInternal(s) && separated(h_.planes[s & kBlockMask]);
  }
  // Whether a node at `depth` has its children at the limit (visitLimitChildren): its plane holds
  // all of it; a node above holds only its live leaf children (visitChildren).
  [[nodiscard]] bool limitParentAt(int depth) const {
    return depth + 1 >= h_.params.dMax && h_.params.aMin <= 0.0;
  }

  std::uint64_t visited = 0;  // nodes classified or tested (StepResult::visitedNodes)
  // Visits settled because every child left was skipped by a plane (visitChildren; a test
  // counter, HierarchyState::planeSettledVisits).
  std::uint64_t planeSettled = 0;

  // One node already classified as not outside (§3.2): erode it when inside, else refine a
  // crossing leaf and recur into the children that are not outside. Returns whether the node is
  // erased afterwards (plan mode; the serial walk reads the pool).
  bool visit(Classification cls, std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
             const std::array<Vec3, 4>& p, LazyRefs& lr) {
    const std::uint32_t s = state(slot);
    std::uint64_t base = 0;
    if (!isInternal(s)) {
      if (s & kErased) return true;
      if (cls == Classification::kInside) {
        if (free(p)) return take(r, slot, idx, depth, p, lr);
        // Protected (protection.h): refined like a crossing leaf, kept at the limit.
        if (!refinable(h_.params, depth, p)) {
          keep();
          return false;
        }
      } else if (!refinable(h_.params, depth, p)) {
        // A crossing leaf at the limit is eroded iff its centroid is inside the capsule.
        if (segDist2(tool_, centroid(p)) <= tool_.radius * tool_.radius) {
          if (free(p)) return take(r, slot, idx, depth, p, lr);
          keep();
        }
        return false;
      }
      base = refineNode(r, slot, idx, depth, lr);
    } else {
      if (cls == Classification::kInside && free(p)) return take(r, slot, idx, depth, p, lr);
      base = h_.blockBase(s);
    }
    return visitChildren(r, slot, base, idx, depth, p, lr);
  }

 private:
  // A node's state: the pool's, or (plan mode) a virtual node's from the buffer.
  [[nodiscard]] std::uint32_t state(std::uint64_t slot) const {
    if constexpr (kPlan) {
      if (slot & kVirtual) return plan_->virt[slot & ~kVirtual];
    }
    return h_.pool[slot];
  }

  bool take(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
            const std::array<Vec3, 4>& p, LazyRefs& lr) {
    if constexpr (kPlan) {
      plan_->add(PlanOp::kTake, slot, idx, depth, &lr.get(r));
      return true;
    } else {
      strategy_.take(h_, tool_, ErodeHit{r, slot, idx, depth, p, lr});
      return isErased(h_.pool[slot]);
    }
  }

  // Refine of leaf `slot`; returns the base of its new children.
  std::uint64_t refineNode(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
                           LazyRefs& lr) {
    if constexpr (kPlan) {
      plan_->add(PlanOp::kRefine, slot, idx, depth, &lr.get(r));
      const std::uint64_t v = plan_->virt.size();
      plan_->virt.resize(v + 8, 0);  // 8 live leaves (their visible bits do not matter here)
      if (slot & kVirtual) plan_->virt[slot & ~kVirtual] = kInternal;
      return kVirtual | v;
    } else {
      refine(h_, r, slot, idx, lr.get(r));
      h_.markCells(r, cellsOfIndex(idx, depth));
      return h_.blockBase(h_.pool[slot]);
    }
  }

  // Whether the centroids of all 8 children of the node with corners p are certainly outside the
  // capsule. They lie in the node scaled by 1/2 about its centroid g (an inner child's centroid
  // has barycentric coordinates of at least 1/8, like every point of the scaled tet): true when
  // a plane normal to the direction from the nearest axis point to g separates that tet from the
  // capsule with a margin far above rounding. (This plane test holds whenever the ball of half
  // the circumradius about g clears the capsule, the test it once came after: the scaled tet
  // lies in that ball, and the ball's own plane is this one. The ball test cost every call ~65
  // instructions; without it the box's visited-node counts are the same.)
  // g and u: the centroid and the direction from the nearest axis point to it (axisOffset), which
  // newDirection would compute again.
  bool centroidsOutside(const std::array<Vec3, 4>& p, Vec3& g, Vec3& u) const {
    return childCentroidsOutside(tool_, mag_, p, g, u);
  }

  // ---- the plane skip (doc/02-erosion.md, "Cached separating planes") ---------------------------
  // Whether a stored plane {x : x . w >= s} lies beyond this step's capsule (its largest x . w is
  // max(a . w, b . w) + radius), with the margin: then nothing of the node can change.
  [[nodiscard]] bool separated(std::uint32_t plane) const {
    const std::uint32_t q = plane >> kLevelShift;
    if (q == 0) return false;
    const Vec3& w = planeDirection(plane & kDirMask);
    const double level = static_cast<double>(q) * step_ - h_.planeRange;
    return level > std::max(dot(tool_.a, w), dot(tool_.b, w)) + tool_.radius + margin_;
  }
  // The direction of a new plane for a node with centroid g: from the nearest axis point to g.
  // False when g is on the axis.
  bool newDirection(const Vec3& g, std::uint32_t& d, Vec3& w) const {
    return directionOf(axisOffset(g), d, w);
  }
  // g less its nearest point on the axis.
  [[nodiscard]] Vec3 axisOffset(const Vec3& g) const {
    const Vec3 ag = sub(g, tool_.a);
    const double t = std::clamp(dot(ag, tool_.ab) * tool_.invL2, 0.0, 1.0);
    return {ag[0] - t * tool_.ab[0], ag[1] - t * tool_.ab[1], ag[2] - t * tool_.ab[2]};
  }
  // newDirection from axisOffset(g).
  static bool directionOf(const Vec3& u, std::uint32_t& d, Vec3& w) {
    if (!(dot(u, u) > 0)) return false;
    d = planeDirectionIndex(u);
    w = planeDirection(d);
    return true;
  }
  // Stores the plane (direction d, least x . w of what can change below the node: `level`) of
  // the node whose children are at `base`, rounded down by the margin and the quantization.
  void storePlane(std::uint64_t base, std::uint32_t d, double level) {
    // Times the inverse step rather than over it (the division was ~4 % of the walk). The
    // product is within an ulp or two of the quotient: where it rounds up to the integer the
    // quotient lies just below, the level stored exceeds level - margin by those ulps times the
    // step (~1e-14 mm), far inside the margin (1e-8 of the scale).
    const double q = std::floor((level - margin_ + slack_ + h_.planeRange) * invStep_);
    std::uint32_t plane = 0;  // below the range: no plane
    if (q >= 1.0) {
      plane = static_cast<std::uint32_t>(std::min(q, static_cast<double>(kLevelMax)))
                  << kLevelShift |
              d;
    }
    if constexpr (kPlan) {
      // A plan writes nothing shared, a real block's plane neither: planes of nearby blocks share
      // cache lines, and the applier writes them while the others plan (same bytes, +1 % on the
      // box at 2 threads). The walk never reads a plane it stored in the same step.
      plan_->add(PlanOp::kPlane, base, plane, 0, nullptr);
      return;
    }
    h_.planes[(base - h_.nRoots()) >> 3] = plane;
  }

  // Without a Protection every node may be eroded (and nothing else is evaluated).
  bool free(const std::array<Vec3, 4>& p) const {
    return h_.protection == nullptr || h_.protection->isFree(p);
  }
  void keep() const {
    if constexpr (kPlan) {
      plan_->add(PlanOp::kKeep, 0, 0, 0, nullptr);
    } else {
      if (h_.step) ++h_.step->protectedLeaves;
    }
  }

  // Whether a take reads the node's corners (ErodeHit::p): EraseOnContact's does not, in either
  // mode (a plan records the node, not its corners).
  static constexpr bool kTakeReadsPoints = !std::is_same_v<Strategy, EraseOnContact>;

  // The children's skip mask (skipMask, erosion_children.h), 0 without a test below a node
  // whose corners cleared the half-space (belowClear_). Sets belowClear_ for the visits of the
  // children; the caller restores the returned value after them.
  bool skippedChildren(const std::array<Vec3, 10>& pts, std::uint32_t& skipped) {
    const bool before = belowClear_;
    if (!before) skipped |= skipMask(skip_, skipClear_, pts, belowClear_);
    return before;
  }

  // visitChildren for children at the limit depth (incremental mode; the full walk keeps the
  // plain loop of visitChildren as the reference). The same decisions in the same order as the
  // general loop below, but a live leaf's centroid is tested first: when it is outside the
  // capsule dilated by a margin far above rounding, its 4 vertices cannot all test inside (the
  // distance to the axis is convex, so the centroid is no farther than the farthest vertex), the
  // general loop would leave it too, and its vertices are not tested. The vertices are tested
  // (each of the 10 points once) only for the children whose centroid is near or inside.
  // u: axisOffset of the node's centroid.
  bool visitLimitChildren(std::uint32_t r, std::uint64_t slot, std::uint64_t base,
                          std::uint64_t idx, int depth, const std::array<Vec3, 4>& p, LazyRefs& lr,
                          const Vec3& u) {
    std::array<Vec3, 10> pts;
    for (int k = 0; k < 4; ++k) pts[k] = p[k];
    for (int e = 0; e < 6; ++e) pts[4 + e] = mid(p[kEdges[e][0]], p[kEdges[e][1]]);
    std::uint32_t skipped = 0;
    const bool clearBefore = skippedChildren(pts, skipped);
    std::array<std::uint32_t, 8> cs;
    std::uint32_t nonErased = 0, leaves = 0, near = 0;
    for (int c = 0; c < 8; ++c) {
      cs[c] = state(base + c);
      nonErased |= static_cast<std::uint32_t>(!isErased(cs[c])) << c;
      leaves |= static_cast<std::uint32_t>(isLiveLeaf(cs[c])) << c;
    }
    // The centroids' distances of the children left (the others' are never read), and the mask
    // of the children that need no visit (erased, skipped, or a live leaf whose centroid is
    // outside the capsule dilated by the margin).
    std::array<double, 8> g2, gx, gy, gz;
    centroidDist2(tool_, pts, nonErased, g2, gx, gy, gz);
    std::uint32_t inside = 0;  // children whose centroid is inside the capsule
    for (std::uint32_t m = nonErased; m != 0; m &= m - 1) {
      const int c = std::countr_zero(m);
      near |= static_cast<std::uint32_t>(g2[c] <= far2_) << c;
      inside |= static_cast<std::uint32_t>(g2[c] <= tool_.r2) << c;
    }
    const std::uint32_t tests = nonErased & ~skipped;
    visited += bitCount8(tests);
    const std::uint32_t work = tests & (~leaves | near);
    bool allErased = (nonErased & ~work) == 0;
    // The points of the children whose vertex test decides, each tested once, and those
    // inside. A live leaf whose centroid is inside is taken whatever its vertices say (visit()
    // takes it as inside or by the centroid rule alike), so its points are not tested.
    const std::uint32_t decides = work & ~(leaves & inside);
    std::uint32_t points = 0, in = 0;
    for (std::uint32_t w = decides; w != 0; w &= w - 1) points |= kChildMask[std::countr_zero(w)];
    for (std::uint32_t m = points; m != 0; m &= m - 1) {
      const int q = std::countr_zero(m);
      in |= static_cast<std::uint32_t>(segDist2(tool_, pts[q]) <= tool_.r2) << q;
    }
    std::uint32_t goneMask = 0;  // children erased by their visits
    const std::array<NbRef, 4>* myRefs = nullptr;
    ParentNeighbourPaths paths;  // (serial walk) the neighbour paths of the children's erasures
    constexpr std::uint32_t kNoPlanRefs = std::numeric_limits<std::uint32_t>::max();
    std::uint32_t planRefs = kNoPlanRefs;  // (plan mode) where this node's refs were recorded
    for (std::uint32_t w = work; w != 0; w &= w - 1) {
      const int c = std::countr_zero(w);
      const bool leaf = leaves >> c & 1u;
      const bool allIn = (in & kChildMask[c]) == kChildMask[c];
      if (leaf && !(inside >> c & 1u) && !allIn) {
        allErased = false;
        continue;  // a limit leaf whose centroid is outside stays: no visit needed
      }
      // The child's corners: read by a Protection and by a strategy that keeps them.
      std::array<Vec3, 4> cp;
      if (!leaf || kTakeReadsPoints || h_.protection != nullptr) {
        for (int k = 0; k < 4; ++k) cp[k] = pts[kChildPoint[c][k]];
      }
      if (!myRefs) myRefs = &lr.get(r);
      LazyRefs clr;
      clr.parent = myRefs;
      clr.parentIdx = idx;
      clr.child = c;
      bool gone = false;
      if (leaf) {
        // visit() of a live limit leaf that is inside or has its centroid inside (g2[c] is its
        // segDist2, bit for bit): it is eroded unless protected, then kept.
        if (free(cp)) {
          // take() of a leaf, from this node's refs (recorded once for all children in a plan).
          if constexpr (kPlan) {
            if (planRefs == kNoPlanRefs) planRefs = plan_->addRefs(*myRefs);
            plan_->addChildTake(base + c, scheme::childIndex(idx, c), depth + 1, planRefs);
            gone = true;
          } else if constexpr (std::is_same_v<Strategy, EraseOnContact>) {
            eraseLimitChild(h_, r, base + c, scheme::childIndex(idx, c), depth + 1, *myRefs, c,
                            paths);
            gone = true;
          } else {
            gone = take(r, base + c, scheme::childIndex(idx, c), depth + 1, cp, clr);
          }
        } else {
          keep();
        }
      } else {
        const Classification ccls = allIn ? Classification::kInside : Classification::kCrossing;
        gone = visit(ccls, r, base + c, scheme::childIndex(idx, c), depth + 1, cp, clr);
      }
      goneMask |= static_cast<std::uint32_t>(gone) << c;
      allErased = allErased && gone;
    }
    belowClear_ = clearBefore;
    if (planes_ && !allErased) {
      // The plane: beyond it lie the centroids of the live leaves (a limit leaf changes only
      // when its centroid is inside the capsule) and any internal child whole.
      std::uint32_t d = 0;
      Vec3 w;
      if (directionOf(u, d, w)) {
        double level = std::numeric_limits<double>::infinity();
        const std::uint32_t live = nonErased & ~goneMask;
        for (std::uint32_t m = live; m != 0; m &= m - 1) {
          const int c = std::countr_zero(m);
          if (leaves >> c & 1u) {
            level = std::min(level, gx[c] * w[0] + gy[c] * w[1] + gz[c] * w[2]);
          } else {
            for (int k = 0; k < 4; ++k) level = std::min(level, dot(pts[kChildPoint[c][k]], w));
          }
        }
        storePlane(base, d, level);
      }
    }
    return settle(slot, allErased);
  }

  bool visitChildren(std::uint32_t r, std::uint64_t slot, std::uint64_t base, std::uint64_t idx,
                     int depth, const std::array<Vec3, 4>& p, LazyRefs& lr) {
    const std::array<NbRef, 4>* myRefs = nullptr;
    // At the limit depth "outside" and "crossing" lead to the same centroid test, so the cheap
    // classification is enough there.
    const bool childAtLimit = depth + 1 >= h_.params.dMax && h_.params.aMin <= 0.0;
    // Children at the limit change only when a centroid is inside the capsule (all 4 vertices
    // inside puts the centroid inside too). The 8 children's centroids lie in this node scaled
    // by 1/2 about its centroid: when that ball is outside the capsule with a margin far above
    // rounding, no child can change and none is tested (incremental erosion only: the full walk
    // stays the reference that tests every node).
    Vec3 g, u;
    if (childAtLimit && h_.params.incremental && centroidsOutside(p, g, u)) {
      bool allErased = true;
      for (int c = 0; c < 8; ++c) allErased = allErased && isErased(state(base + c));
      std::uint32_t d = 0;
      Vec3 w;
      if (planes_ && !allErased && directionOf(u, d, w)) {
        // The children's centroids lie in the node scaled by 1/2 about g.
        double level = std::numeric_limits<double>::infinity();
        for (const Vec3& q : p) level = std::min(level, dot(mid(g, q), w));
        storePlane(base, d, level);
      }
      return settle(slot, allErased);
    }
    // The full walk keeps the plain loop below at the limit too: it is the reference that
    // tests/core/test_incremental_erosion.cpp compares visitLimitChildren against.
    if (childAtLimit && h_.params.incremental) {
      return visitLimitChildren(r, slot, base, idx, depth, p, lr, u);
    }
    // The children's states before their visits.
    std::array<std::uint32_t, 8> cs;
    for (int c = 0; c < 8; ++c) cs[c] = state(base + c);
    prefetchChildBlocks(base, cs);
    // The plane skip. A child with children at the limit whose stored plane separates it from
    // the capsule holds nothing this step can change, and is skipped like the sweep's. This
    // node's own plane (above the limit parents: it holds the node's live leaf children whole)
    // separating says that every live leaf child is outside: none is classified.
    std::uint32_t skipped = 0;
    bool leavesOut = false;
    if (planes_ && !(base & kVirtual)) {
      leavesOut = separated(h_.planes[(base - h_.nRoots()) >> 3]);
      if (limitParentAt(depth + 1)) {
        for (int c = 0; c < 8; ++c) {
          if (isInternal(cs[c]) && separated(h_.planes[cs[c] & kBlockMask])) skipped |= 1u << c;
        }
      }
    }
    std::uint32_t liveLeaves = 0;  // live leaf children before the visits
    std::uint32_t nonErased = 0;
    for (int c = 0; c < 8; ++c) {
      liveLeaves |= static_cast<std::uint32_t>(isLiveLeaf(cs[c])) << c;
      nonErased |= static_cast<std::uint32_t>(!isErased(cs[c])) << c;
    }
    if (leavesOut) skipped |= liveLeaves;
    if (nonErased != 0 && (nonErased & ~skipped) == 0) {
      // Every child left is skipped by the planes (on the box about 300 times a step, in a fifth
      // of the visits two levels above the limit): what the loop below would do, without the 10
      // points, the sweep's mask or a test. No child is visited, none changes, none is counted; the
      // node's plane is what the end of the loop would store (no live leaf child is held when the
      // node's own plane does not separate: each is skipped by a plane, so none is a leaf).
      std::uint32_t d = 0;
      Vec3 w;
      if (!leavesOut && newDirection(centroid(p), d, w)) storePlane(base, d, h_.planeRange);
      ++planeSettled;
      return settle(slot, false);
    }
    // The 8 children share 10 points (4 vertices, 6 edge midpoints): test each point once.
    std::array<Vec3, 10> pts;
    for (int k = 0; k < 4; ++k) pts[k] = p[k];
    for (int e = 0; e < 6; ++e) pts[4 + e] = mid(p[kEdges[e][0]], p[kEdges[e][1]]);
    // Children the last step decided (erosion_sweep.h) are skipped like erased ones: nothing in
    // them can change.
    const bool clearBefore = skippedChildren(pts, skipped);
    std::uint32_t goneMask = 0;
    // Only the points of children with material left are tested (erased children are skipped).
    std::uint32_t needed = 0;
    for (int c = 0; c < 8; ++c) {
      const bool left = !isErased(cs[c]) && !(skipped >> c & 1u);
      needed |= left ? kChildMask[c] : 0u;
    }
    // in: the points inside the capsule; deep: those inside by the margin of crossingDist2 (a
    // child with one is crossing: classifyNotInside would say so, it is not run).
    const double deep2 = childAtLimit ? -1.0 : crossingDist2(tool_, classifyScale(tool_, p));
    std::uint32_t in = 0, deep = 0;
    for (std::uint32_t m = needed; m != 0; m &= m - 1) {
      const int k = std::countr_zero(m);
      const double d2 = segDist2(tool_, pts[k]);
      in |= static_cast<std::uint32_t>(d2 <= tool_.r2) << k;
      deep |= static_cast<std::uint32_t>(d2 < deep2) << k;
    }
    // Erased children have nothing left to erode; skipped ones are not erased and stay so.
    const std::uint32_t toVisit = nonErased & ~skipped;
    bool allErased = (nonErased & skipped) == 0;
    visited += bitCount8(toVisit);
    for (std::uint32_t m = toVisit; m != 0; m &= m - 1) {
      const int c = std::countr_zero(m);
      std::array<Vec3, 4> cp;
      for (int k = 0; k < 4; ++k) cp[k] = pts[kChildPoint[c][k]];
      const bool allIn = (in & kChildMask[c]) == kChildMask[c];
      if (childAtLimit && !allIn && isLiveLeaf(cs[c]) && segDist2(tool_, centroid(cp)) > tool_.r2) {
        allErased = false;
        continue;  // a limit leaf whose centroid is outside stays: no visit needed
      }
      const Classification ccls = allIn          ? Classification::kInside
                                  : childAtLimit ? Classification::kCrossing
                                  : (deep & kChildMask[c])
                                      ? Classification::kCrossing
                                      : classifyNotInside(tool_, cp, !isInternal(cs[c]));
      bool gone = false;
      if (ccls != Classification::kOutside) {
        if (!myRefs) myRefs = &lr.get(r);
        LazyRefs clr;
        clr.parent = myRefs;
        clr.parentIdx = idx;
        clr.child = c;
        gone = visit(ccls, r, base + c, scheme::childIndex(idx, c), depth + 1, cp, clr);
        goneMask |= static_cast<std::uint32_t>(gone) << c;
      } else if (planes_ && isInternal(cs[c]) && !(base & kVirtual)) {
        // An internal child found outside: the plane through its nearest vertex, normal to the
        // direction from the tool, holds it whole (cheaper to test than to classify it again).
        std::uint32_t d = 0;
        Vec3 w;
        if (newDirection(centroid(cp), d, w)) {
          double level = std::numeric_limits<double>::infinity();
          for (const Vec3& q : cp) level = std::min(level, dot(q, w));
          storePlane(h_.blockBase(cs[c]), d, level);
        }
      }
      allErased = allErased && gone;
    }
    belowClear_ = clearBefore;
    std::uint32_t d = 0;
    Vec3 w;
    if (planes_ && !leavesOut && !allErased && newDirection(centroid(p), d, w)) {
      // This node's plane: its live leaf children (as they were before the visits, less those
      // the visits erased; one refined now lies in its own tet) lie beyond it whole. Leaf
      // children only shrink (refined, erased), so it stays true.
      const std::uint32_t held = liveLeaves & ~goneMask;
      std::uint32_t used = 0;
      for (int c = 0; c < 8; ++c) {
        if (!(held >> c & 1u)) continue;
        for (int k = 0; k < 4; ++k) used |= 1u << kChildPoint[c][k];
      }
      double level = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 10; ++k) {
        if (used >> k & 1u) level = std::min(level, dot(pts[k], w));
      }
      storePlane(base, d, std::min(level, h_.planeRange));
    }
    return settle(slot, allErased);
  }

  // Asks the cache for what the visits of the internal children read first, their planes and
  // their children's states: blocks lie anywhere in the pool, and on the box these reads were
  // the walk's hottest instructions (cache misses). A hint only: nothing is read or changed.
  void prefetchChildBlocks(std::uint64_t base, const std::array<std::uint32_t, 8>& cs) const {
    if (base & kVirtual) return;  // (plan mode) a virtual node's children have no block yet
    for (int c = 0; c < 8; ++c) {
      if (!isInternal(cs[c])) continue;
      const std::uint32_t b = cs[c] & kBlockMask;
      __builtin_prefetch(h_.pool.data() + h_.blockBase(cs[c]));
      if (planes_) __builtin_prefetch(h_.planes.data() + b);
    }
  }

  // The end of a node's visit (settleNode); returns whether the node collapsed.
  bool settle(std::uint64_t slot, bool allErased) {
    const bool collapse = allErased && Strategy::kCollapsesErasedBlocks;
    if constexpr (kPlan) {
      if (collapse) {
        plan_->add(PlanOp::kCollapse, slot, 0, 0, nullptr);
      } else if (!(state(slot) & kMayShow) || (slot & kVirtual)) {
        plan_->add(PlanOp::kSettle, slot, 0, 0, nullptr);
      }
    } else {
      settleNode(h_, slot, allErased, Strategy::kCollapsesErasedBlocks);
    }
    return collapse;
  }

  HierarchyState& h_;
  const CapsuleQuery& tool_;
  Strategy& strategy_;
  const SweepSkip& skip_;
  PlanBuffer* plan_;
  // The plane skip: on; the rounding margin, the level quantum and the test hook's slack (mm).
  bool planes_ = false;
  double margin_ = 0.0;
  double step_ = 1.0;
  double invStep_ = 1.0;
  double slack_ = 0.0;
  // skippedChildren: how far above the skip half-space a node's corners must be to skip testing
  // its midpoints.
  double skipClear_ = 0.0;
  // Whether the walk is below a node whose corners cleared the skip half-space (skipMask's
  // `cleared`): every node there has a mask of 0, not computed.
  bool belowClear_ = false;
  // The rounding scale near the limit (centroidsOutside, visitLimitChildren) and the squared
  // distance beyond which a limit leaf's centroid is certainly outside the capsule.
  double mag_ = 1.0;
  double far2_ = 0.0;
};

// The classification of a root that the walk starts from.
inline Classification classifyRoot(const HierarchyState& h, const CapsuleQuery& tool,
                                   const std::array<Vec3, 4>& p) {
  return h.params.dMax == 0 && h.params.aMin <= 0.0 ? classifyAtLimit(tool, p) : classify(tool, p);
}

}  // namespace tetdrill::core::hierarchy::frontier
