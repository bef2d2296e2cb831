// SPDX-License-Identifier: AGPL-3.0-or-later
// The frontier walk of one erosion step (erosion.h, paper §3.2) and the plain step.
#include "erosion.h"

#include <cmath>
#include <type_traits>

#include "erosion_walk.h"

namespace tetdrill::core::hierarchy {

using namespace frontier;  // the frontier walk (erosion_walk.h) is what this file runs

template <class Strategy>
bool walkFrontier(HierarchyState& h, const CapsuleQuery& tool, Strategy& strategy,
                  const SweepSkip& skip, bool planes) {
  // A non-finite or empty tool erodes nothing (no exceptions in the haptic loop).
  bool finite = std::isfinite(tool.radius) && tool.radius > 0;
  for (int j = 0; j < 3; ++j)
    finite = finite && std::isfinite(tool.a[j]) && std::isfinite(tool.b[j]);
  if (!finite) return false;
  if (skip.mode == SweepSkip::Mode::kAll) return true;
  h.grid.near(tool.a, tool.b, tool.radius, h.near);
  if constexpr (std::is_same_v<Strategy, EraseOnContact>) {
    if (h.params.threads > 1 && parallelPays(h)) {
      walkParallel(h, tool, skip, planes);
      return true;
    }
  }
  FrontierWalk<Strategy> walk(h, tool, strategy, skip, nullptr, planes);
  for (const std::uint32_t r : h.near) {
    if (walk.rootSeparated(r)) continue;
    const auto p = h.rootPoints(r);
    if (skip.mode == SweepSkip::Mode::kHalfSpace && skip.skips(p)) continue;
    ++walk.visited;
    const Classification cls = classifyRoot(h, tool, p);
    if (cls == Classification::kOutside) continue;
    LazyRefs lr;
    lr.own = rootRefs(h, r);
    walk.visit(cls, r, r, 0, 0, p, lr);
  }
  if (h.step) h.step->visitedNodes += walk.visited;
  h.planeSettledVisits += walk.planeSettled;
  return true;
}

template bool walkFrontier<EraseOnContact>(HierarchyState&, const CapsuleQuery&, EraseOnContact&,
                                           const SweepSkip&, bool);
template bool walkFrontier<CollectForBudget>(HierarchyState&, const CapsuleQuery&,
                                             CollectForBudget&, const SweepSkip&, bool);

namespace {

// What this plain step may skip (erosion_sweep.h): nothing unless the last change to the
// hierarchies was a plain step and every internal node still holds a live leaf.
SweepSkip skipFor(HierarchyState& h, const CapsuleQuery& tool) {
  if (!h.params.incremental || !h.sweptValid) return {};
  if (h.collapsedUnknown) {
    // A scan costs one pass over the hierarchies: after a failed one, wait a while.
    if (h.collapseScanWait > 0) {
      --h.collapseScanWait;
      return {};
    }
    if (h.hasUncollapsedErased()) {
      h.collapseScanWait = 255;
      return {};
    }
    h.collapsedUnknown = false;
  }
  return sweepSkip(CapsuleQuery(h.swept), tool);
}

// Whether this plain step may use the cached planes (doc/02-erosion.md, "Cached separating
// planes"). They stay valid while only plain steps change the hierarchies (erasing only shrinks
// what lies beyond a plane, refining splits a node inside its own tet); anything else (a budget
// step, fragment removal, a load, a carve, a protection change: forgetSweep) or a step with the
// skip off forgets them all, so that a skipped node never holds an uncollapsed erased block that
// the full walk would collapse. Only short steps use them (planeStepLimit).
bool preparePlanes(HierarchyState& h, const Capsule& c) {
  if (!h.params.incremental || !h.params.planeSkip) {
    h.planesStale = true;
    return false;
  }
  const std::size_t nBlocks = (h.pool.size() - h.nRoots()) / 8;
  if (h.planesStale || h.planes.size() != nBlocks) {
    h.planes.assign(nBlocks, HierarchyState::kNoPlane);
    h.planesStale = false;
    double m2 = 0.0;
    for (std::size_t i = 0; i + 2 < h.mesh.points.size(); i += 3) {
      const double* q = &h.mesh.points[i];
      m2 = std::max(m2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    }
    h.planeRange = 1.0 + 1.01 * std::sqrt(m2);  // |x . w| < planeRange in every node
    // The mean edge of the limit level: a plane rarely outlives a step much longer than a
    // fraction of it, and making planes then costs more than they save.
    double edges = 0.0;
    for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
      const auto p = h.rootPoints(r);
      for (int i = 0; i < 4; ++i) {
        for (int j = i + 1; j < 4; ++j) edges += std::sqrt(dot(sub(p[i], p[j]), sub(p[i], p[j])));
      }
    }
    const double meanEdge = h.nRoots() ? edges / (6.0 * h.nRoots()) : 0.0;
    h.planeStepLimit = 0.3 * std::ldexp(meanEdge, -h.params.dMax);
  }
  // A longer step neither uses nor makes planes. The planes stay true through it all the same
  // (a plain step only shrinks what they hold), so nothing is forgotten.
  const Vec3 ab = sub(c.b, c.a);
  return dot(ab, ab) <= h.planeStepLimit * h.planeStepLimit;
}

}  // namespace

StepResult erode(HierarchyState& h, const Capsule& capsule) {
  const CapsuleQuery tool(capsule);
  StepResult res;
  h.step = &res;
  h.clearChanged();
  EraseOnContact strategy;
  const SweepSkip skip = skipFor(h, tool);
  const bool planes = preparePlanes(h, capsule);
  h.sweptValid = walkFrontier(h, tool, strategy, skip, planes);
  h.swept = capsule;
  h.step = nullptr;
  h.takeChanged(res);
  return res;
}

}  // namespace tetdrill::core::hierarchy
