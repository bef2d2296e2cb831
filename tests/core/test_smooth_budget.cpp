// SPDX-License-Identifier: AGPL-3.0-or-later
// Smooth cut surfaces (issue 16) of steps the energy budget limits (material resistance, the
// device sessions' mode): such a step cuts the capsule with the tool's axis and the radius
// StepResult::cutRadiusMm (core::cutCapsule), not the tool's capsule, and removes exactly what a
// plain step with that capsule removes (coarse candidates that straddle the radius are split).
// Oracles, brute force over every capsule: (1) at the limit depth, every removed cell's centroid
// lies in the union of the cut capsules, no remaining one does, and a plain erosion by the cut
// capsules removes the same cells; (2) the smooth corners a renderer shows (SmoothProjector, per
// corner) and the exported smooth surface lie within a quarter of a limit sub-tet edge of that
// union's boundary, on it at the plunge's entrance; (3) each step charges what it removed. With
// the tools' capsules instead (the rule of session 7) the floor stays where the budget left it,
// well inside them: (2) fails; with coarse candidates erased whole (session 8) (1) and the
// entrance part of (2) fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "smooth_surface_checks.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;
using namespace tetdrill::smooth_checks;  // NOLINT(google-build-using-namespace)

namespace {

constexpr double kHalf = 5.0;               // cube12 of side 10
constexpr double kLeaf = 10.0 / 32.0;       // limit sub-tet edge along the cube's sides, d_max 5
constexpr double kTolerance = kLeaf / 4.0;  // the bound on the smooth corners
constexpr double kEnergy = 0.002;           // J per 0.02 mm step: the cut radius falls to ~0.5 mm

// The oracle's own capsule distance (not the projector's): distance to the axis minus radius.
double capsuleSd(const tc::Vec3& p, const tc::Capsule& c) {
  const tc::Vec3 ab = tc::sub(c.b, c.a);
  const double l2 = tc::norm2(ab);
  const double t = l2 > 0 ? std::clamp(tc::dot(tc::sub(p, c.a), ab) / l2, 0.0, 1.0) : 0.0;
  return tc::dist(p, tc::add(c.a, tc::scale(ab, t))) - c.radius;
}

double unionSd(const tc::Vec3& p, const std::vector<tc::Capsule>& caps) {
  double sd = std::numeric_limits<double>::infinity();
  for (const tc::Capsule& c : caps) sd = std::min(sd, capsuleSd(p, c));
  return sd;
}

// ---- the removed region at the limit depth ------------------------------------------------------
// A cell of the limit depth (d_max): root, node index and the centroid, computed here from the
// root tet by the midpoint rule along the node's path (the test's own arithmetic).
struct LimitCell {
  std::uint32_t root = 0;
  std::uint64_t index = 0;
  tc::Vec3 g{};
};

std::array<tc::Vec3, 4> childCorners(const std::array<tc::Vec3, 4>& p, int c) {
  std::array<tc::Vec3, 4> q;
  for (int k = 0; k < 4; ++k) {
    const tc::scheme::VertexPair v =
        tc::scheme::kChildVertices[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
    q[static_cast<std::size_t>(k)] = v.a == v.b ? p[v.a] : tc::mid(p[v.a], p[v.b]);
  }
  return q;
}

std::array<tc::Vec3, 4> nodeCorners(const tc::TetMesh& m, std::uint32_t root, std::uint64_t index) {
  std::vector<int> digits;
  for (std::uint64_t i = index; i != 0; i = tc::scheme::parentIndex(i)) {
    digits.push_back(tc::scheme::childNumber(i));
  }
  std::array<tc::Vec3, 4> p;
  for (int k = 0; k < 4; ++k) p[static_cast<std::size_t>(k)] = m.point(m.tets[root][k]);
  for (auto it = digits.rbegin(); it != digits.rend(); ++it) p = childCorners(p, *it);
  return p;
}

tc::Vec3 centroidOf(const std::array<tc::Vec3, 4>& p) {
  return tc::scale(tc::add(tc::add(p[0], p[1]), tc::add(p[2], p[3])), 0.25);
}

void descend(std::uint32_t root, std::uint64_t index, int depth, const std::array<tc::Vec3, 4>& p,
             int dMax, std::vector<LimitCell>& out) {
  if (depth >= dMax) {
    out.push_back({root, index, centroidOf(p)});
    return;
  }
  for (int c = 0; c < 8; ++c) {
    descend(root, tc::scheme::childIndex(index, c), depth + 1, childCorners(p, c), dMax, out);
  }
}

// The limit cells of the leaves of `leaves` (of hm) whose ball about the centroid comes within
// `reach` of the union of `caps` (every leaf for an infinite reach), sorted by root and index.
std::vector<LimitCell> limitCells(const tc::HierarchicalMesh& hm, const tc::SubTetMesh& leaves,
                                  const std::vector<tc::Capsule>& caps, double reach) {
  std::vector<LimitCell> out;
  for (std::size_t t = 0; t < leaves.tets.size(); ++t) {
    const std::array<tc::Vec3, 4> p =
        nodeCorners(hm.rootMesh(), leaves.rootId[t], leaves.nodeIndex[t]);
    const tc::Vec3 g = centroidOf(p);
    double rr = 0.0;
    for (const tc::Vec3& q : p) rr = std::max(rr, tc::dist(q, g));
    if (std::isfinite(reach) && unionSd(g, caps) - rr > reach) continue;
    descend(leaves.rootId[t], leaves.nodeIndex[t], leaves.depth[t], p, hm.params().dMax, out);
  }
  std::sort(out.begin(), out.end(), [](const LimitCell& a, const LimitCell& b) {
    return a.root != b.root ? a.root < b.root : a.index < b.index;
  });
  return out;
}

std::string saved(const tc::HierarchicalMesh& hm) {
  std::ostringstream os;
  hm.save(os);
  return os.str();
}

// A device-like run on cube12 at radius 1.5: a plunge from above into the top face, then a slide
// sideways at depth (the GUI test's script), 0.02 mm per step, each step given little energy
// (what is left carries over): the burr runs ahead of its cut, as a hand pressing a slow burr.
struct BudgetRun {
  tc::HierarchicalMesh hm{tc::makeCube12(10.0), tc::ErosionParams{5}};
  std::vector<tc::Capsule> burrs;  // every step that changed the mesh: the tool
  std::vector<tc::Capsule> cuts;   // the same steps: what they cut (core::cutCapsule)
  std::size_t limited = 0;
  double minCut = 1e9;
  std::size_t steps = 0;     // every step
  double worstCharge = 0.0;  // max |energy in - energy out - removed volume x 0.05 J/mm^3|
  double leastLeftJ = 1e9;   // least energy carried over
};

BudgetRun budgetRun(double energyPerStep) {
  BudgetRun run;
  const tc::Vec3 path[] = {{0.3, -0.2, 8.0}, {0.3, -0.2, 3.0}, {2.3, 0.8, 3.0}};
  tc::ErosionBudget budget;
  tc::Vec3 at = path[0];
  for (int seg = 0; seg < 2; ++seg) {
    const int n = static_cast<int>(std::ceil(tc::dist(path[seg], path[seg + 1]) / 0.02));
    for (int i = 1; i <= n; ++i) {
      const tc::Vec3 next = tc::lerp(path[seg], path[seg + 1], static_cast<double>(i) / n);
      const tc::Capsule burr{at, next, 1.5};
      at = next;
      budget.energyJ = std::min(budget.energyJ + energyPerStep, 0.05);
      const double in = budget.energyJ;
      const tc::StepResult r = run.hm.erode(burr, budget);
      ++run.steps;
      // cube12 has no densities: 1000 HU, 0.05 J per mm^3 removed.
      run.worstCharge =
          std::max(run.worstCharge, std::abs(in - budget.energyJ - 0.05 * r.removedVolumeMm3));
      run.leastLeftJ = std::min(run.leastLeftJ, budget.energyJ);
      if (r.changedRoots.empty()) continue;
      run.burrs.push_back(burr);
      run.cuts.push_back(tc::cutCapsule(burr, r));
      if (r.budgetLimited) {
        ++run.limited;
        run.minCut = std::min(run.minCut, r.cutRadiusMm);
        EXPECT_LE(r.cutRadiusMm, burr.radius);
        EXPECT_GE(r.cutRadiusMm, 0.0);
      }
    }
  }
  return run;
}

bool onCube(const tc::Vec3& p) {
  return std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) > kHalf - 1e-9;
}

// `beyond`: corners farther than kTolerance from the union's boundary, except those the rule left
// at their exact position because no capsule is within one band (`kept`: the faces of a coarse
// node erased whole, which the rule before left standing beyond the cut). `worstAll`: the largest
// distance of any corner; `entrance`, `worstEntrance`: the same for the corners of the plunge's
// entrance walls (z >= kEntranceZ, above the slide's reach).
constexpr double kEntranceZ = 4.0;
struct CornerStats {
  std::size_t corners = 0, beyond = 0, kept = 0, entrance = 0;
  double worst = 0.0, worstAll = 0.0, worstEntrance = 0.0;
  void add(const tc::Vec3& exact, const tc::Vec3& p, const std::vector<tc::Capsule>& truth,
           double band) {
    const double d = std::abs(unionSd(p, truth));
    ++corners;
    worstAll = std::max(worstAll, d);
    if (exact[2] >= kEntranceZ) {
      ++entrance;
      worstEntrance = std::max(worstEntrance, d);
    }
    if (d <= kTolerance) return;
    if (p == exact && std::abs(unionSd(exact, truth)) > band) {
      ++kept;
      return;
    }
    ++beyond;
    worst = std::max(worst, d);
  }
};

// What a renderer shows: each corner of the exact surface moved by the per-corner rule (rim
// corners outside the cut stay, as on screen), measured against the union of `truth`.
CornerStats screenCorners(const tc::HierarchicalMesh& hm, const std::vector<tc::Capsule>& shade,
                          const std::vector<tc::Capsule>& truth) {
  const tc::SmoothProjector proj(hm, shade);
  struct Sink final : tc::VisibleTriangleSink {
    std::vector<tc::VisibleTriangle> tris;
    void add(const tc::VisibleTriangle& t) override { tris.push_back(t); }
  } sink;
  for (std::uint32_t r = 0; r < hm.rootMesh().numTets(); ++r) {
    hm.forEachVisibleTriangle(r, tc::kAllRenderCells, sink);
  }
  CornerStats s;
  for (const tc::VisibleTriangle& t : sink.tris) {
    if (t.onBoundary) continue;  // the original surface
    for (int k = 0; k < 3; ++k) {
      tc::Vec3 p = t.corners[k];
      if (onCube(p)) continue;  // the rim: within the original surface
      (void)proj.move(p, proj.constraintOf(t.root, t.bary[k]), false);
      s.add(t.corners[k], p, truth, proj.band());
    }
  }
  return s;
}

// The exported smooth surface's cut vertices (off the cube's faces) against the union of `truth`.
// (Vertex ids of the exact surface are kept; the vertices added by subdivision follow.)
CornerStats exportVertices(const tc::SurfaceMesh& exact, const tc::SurfaceMesh& smooth,
                           const std::vector<tc::Capsule>& truth, double band) {
  CornerStats s;
  for (std::size_t v = 0; v < smooth.points.size() / 3; ++v) {
    const tc::Vec3 p = pt(smooth, static_cast<std::uint32_t>(v));
    if (onCube(p)) continue;
    const tc::Vec3 e = 3 * v < exact.points.size() ? pt(exact, static_cast<std::uint32_t>(v))
                                                   : tc::Vec3{1e300, 0, 0};
    s.add(e, p, truth, band);
  }
  return s;
}

TEST(SmoothBudget, CutCapsulesAreTheRemovedRegion) {
  const BudgetRun run = budgetRun(kEnergy);
  std::printf("budget run: %zu cutting steps, %zu limited by the energy, cut radius down to %.3f\n",
              run.cuts.size(), run.limited, run.minCut);
  ASSERT_GT(run.limited, run.cuts.size() / 2);  // the case of the issue: most steps limited
  ASSERT_LT(run.minCut, 1.5 - kLeaf);           // and well inside the burr
  // Every removed sub-tet was a candidate whose centroid lay within the cut radius.
  const tc::SubTetMesh removed = run.hm.removedSubTets();
  double worstRemoved = -1e9;
  for (std::size_t t = 0; t < removed.tets.size(); ++t) {
    tc::Vec3 c{0, 0, 0};
    for (const std::uint32_t v : removed.tets[t]) {
      c = tc::add(c, {removed.points[3 * v], removed.points[3 * v + 1], removed.points[3 * v + 2]});
    }
    worstRemoved = std::max(worstRemoved, unionSd(tc::scale(c, 0.25), run.cuts));
  }
  std::printf("removed centroids: at most %.3g mm outside the cut capsules\n", worstRemoved);
  EXPECT_LE(worstRemoved, 1e-9);
  // No remaining sub-tet's centroid lies in the cut capsules; many lie deep in the burrs' (the
  // budget left them).
  const tc::SubTetMesh left = run.hm.remainingSubTets();
  double deepestCut = 0.0, deepestBurr = 0.0;
  for (std::size_t t = 0; t < left.tets.size(); ++t) {
    tc::Vec3 c{0, 0, 0};
    for (const std::uint32_t v : left.tets[t]) {
      c = tc::add(c, {left.points[3 * v], left.points[3 * v + 1], left.points[3 * v + 2]});
    }
    c = tc::scale(c, 0.25);
    deepestCut = std::min(deepestCut, unionSd(c, run.cuts));
    deepestBurr = std::min(deepestBurr, unionSd(c, run.burrs));
  }
  std::printf("remaining centroids: %.3g mm into the cut capsules, %.3f into the burrs'\n",
              -deepestCut, -deepestBurr);
  EXPECT_GE(deepestCut, -1e-9);  // none inside (the rule before: 0.23 mm)
  EXPECT_LT(deepestBurr, -kLeaf);
}

TEST(SmoothBudget, ScreenCornersLieOnTheCutNotInsideTheBurr) {
  const BudgetRun run = budgetRun(kEnergy);
  const CornerStats cut = screenCorners(run.hm, run.cuts, run.cuts);
  const CornerStats burr = screenCorners(run.hm, run.burrs, run.cuts);
  std::printf(
      "screen corners off the cut (> %.3f mm): shaded with the cut capsules %zu of %zu (worst "
      "%.3f mm; %zu on coarse erased nodes; worst of all %.2g mm, of the %zu at the entrance "
      "%.2g mm); with the burrs' %zu (worst %.3f mm)\n",
      kTolerance, cut.beyond, cut.corners, cut.worst, cut.kept, cut.worstAll, cut.entrance,
      cut.worstEntrance, burr.beyond, burr.worst);
  ASSERT_GT(cut.corners, 100u);
  ASSERT_GT(cut.entrance, 100u);
  EXPECT_EQ(cut.beyond, 0u);
  // The removed region is the union of the cut capsules: no coarse node stands beyond it, and
  // every corner goes onto its boundary, at the entrance too (the rule before: 6 corners of
  // coarse nodes erased whole, up to 0.46 mm beyond).
  EXPECT_EQ(cut.kept, 0u);
  EXPECT_LE(cut.worstAll, 1e-6);
  EXPECT_LE(cut.worstEntrance, 1e-6);
  // The rule before: the burrs' capsules leave the floor where the budget stopped.
  EXPECT_GT(burr.beyond, cut.corners / 10);
  EXPECT_GT(burr.worst, kLeaf);
}

TEST(SmoothBudget, ExportLiesOnTheCutAndStaysClosedAndManifold) {
  const BudgetRun run = budgetRun(kEnergy);
  tc::SmoothSurfaceStats st;
  const tc::SurfaceMesh exact = run.hm.visibleSurface();
  const tc::SurfaceMesh smooth = tc::smoothSurface(run.hm, exact, run.cuts, {}, &st);
  const double band = tc::SmoothProjector(run.hm, run.cuts).band();
  const CornerStats cut = exportVertices(exact, smooth, run.cuts, band);
  const tc::SurfaceMesh before = tc::smoothSurface(run.hm, exact, run.burrs);
  const CornerStats burr = exportVertices(exact, before, run.cuts, band);
  std::printf(
      "export vertices off the cut (> %.3f mm): %zu of %zu (worst %.3f mm; %zu on coarse erased "
      "nodes; worst of all %.2g mm, of the %zu at the entrance %.2g mm); with the burrs' capsules "
      "%zu of %zu (worst %.3f mm)\n",
      kTolerance, cut.beyond, cut.corners, cut.worst, cut.kept, cut.worstAll, cut.entrance,
      cut.worstEntrance, burr.beyond, burr.corners, burr.worst);
  EXPECT_EQ(cut.beyond, 0u);
  EXPECT_EQ(cut.kept, 0u);
  EXPECT_LE(cut.worstAll, kTolerance);
  EXPECT_LE(cut.worstEntrance, kTolerance / 4);  // the smoothing passes move them a little
  EXPECT_GT(burr.beyond, burr.corners / 10);
  EXPECT_TRUE(closedManifoldOriented(smooth));
  const PairCounts bad = badPairs(smooth);
  EXPECT_EQ(bad.crossing, 0u);
  EXPECT_EQ(bad.touching, 0u);
  EXPECT_EQ(st.offendingAtEnd, 0u);
  const double remaining = run.hm.remainingVolumeMm3();
  EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
}

// The guarantee of a budget-limited step: it removes exactly what a plain step with its cut
// capsule removes. At the limit depth: every removed cell's centroid lies in a cut capsule, no
// remaining cell's centroid does, and a second hierarchy eroded plainly, step by step, with the
// reported cut capsules has removed the same cells (the saved bytes differ: the budget walk
// refines what crosses the burr's capsule and leaves erased blocks uncollapsed). The rule before
// (a coarse node erased whole when its centroid was within the cut radius) fails all three.
TEST(SmoothBudget, RemovalIsThePlainCutOfTheCutCapsules) {
  const BudgetRun run = budgetRun(kEnergy);
  ASSERT_GT(run.limited, run.cuts.size() / 2);
  const std::vector<LimitCell> removed = limitCells(run.hm, run.hm.removedSubTets(), run.cuts,
                                                    std::numeric_limits<double>::infinity());
  double worstRemoved = -1e9;
  std::size_t removedOutside = 0;
  for (const LimitCell& c : removed) {
    const double sd = unionSd(c.g, run.cuts);
    worstRemoved = std::max(worstRemoved, sd);
    removedOutside += sd > 1e-9 ? 1 : 0;
  }
  const std::vector<LimitCell> left = limitCells(run.hm, run.hm.remainingSubTets(), run.cuts, 0.0);
  double deepestLeft = 1e9;
  std::size_t leftInside = 0;
  for (const LimitCell& c : left) {
    const double sd = unionSd(c.g, run.cuts);
    deepestLeft = std::min(deepestLeft, sd);
    leftInside += sd < -1e-9 ? 1 : 0;
  }
  std::printf(
      "limit cells: %zu removed, %zu of them outside the cut capsules (worst %.3g mm); %zu left "
      "near them, %zu inside (deepest %.3g mm)\n",
      removed.size(), removedOutside, worstRemoved, left.size(), leftInside, -deepestLeft);
  ASSERT_GT(removed.size(), 1000u);
  EXPECT_EQ(removedOutside, 0u);
  EXPECT_EQ(leftInside, 0u);

  tc::HierarchicalMesh plain(tc::makeCube12(10.0), tc::ErosionParams{5});
  for (const tc::Capsule& c : run.cuts) (void)plain.erode(c);
  const std::vector<LimitCell> plainRemoved =
      limitCells(plain, plain.removedSubTets(), run.cuts, std::numeric_limits<double>::infinity());
  std::size_t same = 0;  // in both (both lists are sorted by root and index)
  for (std::size_t i = 0, j = 0; i < removed.size() && j < plainRemoved.size();) {
    const auto ki = std::make_pair(removed[i].root, removed[i].index);
    const auto kj = std::make_pair(plainRemoved[j].root, plainRemoved[j].index);
    if (ki == kj) ++same;
    if (!(kj < ki)) ++i;
    if (!(ki < kj)) ++j;
  }
  std::printf("plain erosion by the cut capsules: %zu limit cells removed, %zu the same\n",
              plainRemoved.size(), same);
  EXPECT_EQ(removed.size(), plainRemoved.size());
  EXPECT_EQ(same, removed.size());
  EXPECT_EQ(run.hm.remainingVolumeMm3(), plain.remainingVolumeMm3());
  EXPECT_NE(saved(run.hm), saved(plain));  // see above: the same region, not the same tree
}

// Energy: a step charges exactly what it removed (0.05 J per mm^3 at 1000 HU), never more than
// it has; the rest carries over.
TEST(SmoothBudget, StepsChargeWhatTheyRemoved) {
  const BudgetRun run = budgetRun(kEnergy);
  std::printf("%zu steps: worst charge error %.3g J, least energy left %.3g J\n", run.steps,
              run.worstCharge, run.leastLeftJ);
  EXPECT_LE(run.worstCharge, 1e-12);
  EXPECT_GE(run.leastLeftJ, 0.0);
}

// The same run twice: the same bytes (the .tdrec replay recomputes every step from the burr and
// the energy).
TEST(SmoothBudget, TheSameRunGivesTheSameState) {
  const BudgetRun a = budgetRun(kEnergy);
  const BudgetRun b = budgetRun(kEnergy);
  EXPECT_EQ(saved(a.hm), saved(b.hm));
  ASSERT_EQ(a.cuts.size(), b.cuts.size());
  for (std::size_t i = 0; i < a.cuts.size(); ++i) EXPECT_EQ(a.cuts[i].radius, b.cuts[i].radius);
}

// A burr held still where the nodes inside its capsule are coarse: the nearest costs more than
// the energy the step may store (0.05 J here). Whole, it would never fit and the burr would stop
// for good; split, its nearest parts go first, and the hole grows step by step.
TEST(SmoothBudget, ACoarseNodeTheEnergyCannotPayIsSplitNotAStop) {
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), tc::ErosionParams{5});
  const tc::Capsule burr{{0.4, 0.3, 0.2}, {0.4, 0.3, 0.2}, 2.5};
  tc::ErosionBudget budget;
  double removed = 0.0;
  std::size_t cutting = 0;
  for (int i = 0; i < 100; ++i) {
    budget.energyJ = std::min(budget.energyJ + 0.01, 0.05);
    const tc::StepResult r = hm.erode(burr, budget);
    removed += r.removedVolumeMm3;
    cutting += r.removedVolumeMm3 > 0.0 ? 1 : 0;
    EXPECT_TRUE(r.budgetLimited) << i;
  }
  std::printf("a still burr in coarse material: %.3f mm^3 removed in %zu of 100 steps\n", removed,
              cutting);
  // 100 steps of 0.01 J at 0.05 J/mm^3: at most 20 mm^3, all but what the last steps left over.
  EXPECT_GT(removed, 15.0);
  EXPECT_LE(removed, 20.0 + 1e-9);
  EXPECT_GT(cutting, 50u);
}

// Without a budget (or with plenty of energy) nothing is limited and the cut capsule is the tool.
TEST(SmoothBudget, PlentyOfEnergyCutsTheWholeCapsule) {
  const BudgetRun run = budgetRun(1.0);
  EXPECT_EQ(run.limited, 0u);
  ASSERT_FALSE(run.cuts.empty());
  for (std::size_t i = 0; i < run.cuts.size(); ++i) {
    EXPECT_EQ(run.cuts[i].radius, run.burrs[i].radius) << i;
  }
  tc::HierarchicalMesh plain(tc::makeCube12(10.0), tc::ErosionParams{5});
  const tc::StepResult r = plain.erode(tc::Capsule{{0, 0, 6}, {0, 0, 4}, 1.5});
  EXPECT_FALSE(r.budgetLimited);
  EXPECT_EQ(tc::cutCapsule(tc::Capsule{{0, 0, 6}, {0, 0, 4}, 1.5}, r).radius, 1.5);
}

}  // namespace
