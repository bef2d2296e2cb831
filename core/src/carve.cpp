// SPDX-License-Identifier: AGPL-3.0-or-later
// The carve walk (carve.h): per root, refine the nodes where the field's sign may change down to
// the root's carve depth and Erase (visibility.h, the drill's own Erase) every node found empty.
#include "carve_walk.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "erosion.h"
#include "hierarchy_state.h"
#include "neighbours.h"
#include "visibility.h"

namespace tetdrill::core::hierarchy {

namespace {

class CarveWalk {
 public:
  CarveWalk(HierarchyState& h, const CarveField& field, const CarveParams& params)
      : h_(h), field_(field), rule_(params.rule) {}

  std::uint64_t decided = 0;

  void visit(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth, int target,
             const std::array<Vec3, 4>& p, LazyRefs& lr) {
    const std::uint32_t s = h_.pool[slot];
    if (isErased(s)) return;
    Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (const Vec3& x : p) {
      const Vec3 q = field_.toIndex(x);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], q[a]);
        hi[a] = std::max(hi[a], q[a]);
      }
    }
    double mn = 0.0, mx = 0.0;
    field_.bounds(lo, hi, rule_, mn, mx);
    if (mn >= 0.0) return;  // all material
    if (mx < 0.0) {         // all empty
      if (isInternal(s)) {
        eraseSubtree(h_, r, slot, idx, depth, lr.get(r));
      } else {
        eraseLeaf(h_, r, slot, idx, depth, lr.get(r));
      }
      return;
    }
    if (!isInternal(s)) {
      if (depth >= target) {
        ++decided;
        if (field_.value(centroid(p), rule_) < 0.0) eraseLeaf(h_, r, slot, idx, depth, lr.get(r));
        return;
      }
      refine(h_, r, slot, idx, lr.get(r));
    }
    visitChildren(r, slot, idx, depth, target, p, lr);
  }

 private:
  void visitChildren(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth, int target,
                     const std::array<Vec3, 4>& p, LazyRefs& lr) {
    const std::array<NbRef, 4>& myRefs = lr.get(r);
    const std::uint64_t base = h_.blockBase(h_.pool[slot]);
    bool allErased = true;
    for (int c = 0; c < 8; ++c) {
      std::array<Vec3, 4> cp;
      for (int k = 0; k < 4; ++k) {
        const scheme::VertexPair v = scheme::kChildVertices[c][k];
        cp[k] = mid(p[v.a], p[v.b]);
      }
      LazyRefs clr;
      clr.parent = &myRefs;
      clr.parentIdx = idx;
      clr.child = c;
      visit(r, base + c, scheme::childIndex(idx, c), depth + 1, target, cp, clr);
      allErased = allErased && isErased(h_.pool[base + c]);
    }
    std::uint32_t& state = h_.pool[slot];
    if (allErased) {
      // Same region as one erased leaf, less memory (as the drill's walk does).
      h_.freeBlocks.push_back(state & kBlockMask);
      state = kErased;
    } else if (!(state & kMayShow)) {
      for (int c = 0; c < 8; ++c) {
        if (mayShow(h_.pool[base + c])) {
          state |= kMayShow;
          break;
        }
      }
    }
  }

  HierarchyState& h_;
  const CarveField& field_;
  CarveRule rule_;
};

}  // namespace

CarveResult carve(HierarchyState& h, const CarveField& field, const CarveParams& params) {
  if (params.maxDepth < 0 || params.maxDepth > kMaxDepth) {
    throw InputError("carve depth: " + std::to_string(params.maxDepth) + " is out of range 0.." +
                     std::to_string(kMaxDepth));
  }
  CarveParams capped = params;
  capped.maxDepth = std::min(params.maxDepth, h.params.dMax);
  StepResult counters;
  h.step = &counters;
  h.clearChanged();
  CarveWalk walk(h, field, capped);
  CarveResult res;
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
    const std::array<Vec3, 4> p = h.rootPoints(r);
    const int target = carveDepthFor(p, capped);
    res.deepest = std::max(res.deepest, target);
    LazyRefs lr;
    lr.own = rootRefs(h, r);
    walk.visit(r, r, 0, 0, target, p, lr);
  }
  h.clearChanged();
  h.step = nullptr;
  h.forgetSweep();
  // The carved material is what drilling starts from (removed = initial - remaining). Not kept
  // by save/load (the session format has no field for it: load() counts the roots' volume).
  h.initialVolume = h.remaining();
  res.removedVolumeMm3 = counters.removedVolumeMm3;
  res.erasedNodes = counters.erasedNodes;
  res.refinedNodes = counters.refinedNodes;
  res.leavesDecided = walk.decided;
  return res;
}

}  // namespace tetdrill::core::hierarchy
