// SPDX-License-Identifier: AGPL-3.0-or-later
// The plane settle of the frontier walk (issue 10, core/src/erosion_walk.h, doc/02-erosion.md
// "Cached separating planes"): a visit whose children left are all skipped by their planes
// settles at once, without the 10 points, the sweep's mask or a test. On slow strokes at the
// limit (the bench's regime, where it fires) the hierarchy must stay node for node that of the
// full reference walk (incremental = false) and of the walk without planes, after every step;
// the settle must fire, or this proves nothing; and a deliberately unsafe plane (the test hook
// ErosionParams::planeTestSlackMm) must fail the same comparison.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "erosion.h"
#include "hierarchy_state.h"
#include "oracle_geometry.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;
using core::Vec3;

hc::HierarchyState makeState(const core::TetMesh& mesh, core::ErosionParams p) {
  hc::HierarchyState h;
  h.mesh = mesh;
  h.params = p;
  h.treeTable = core::TreeTable::shared(p.treeTableDepth);
  h.init();
  return h;
}

// 10 um steps: straight, back over the own groove, zig-zags, a stop, radius changes, a jump.
std::vector<core::Capsule> slowStrokes() {
  std::vector<core::Capsule> path;
  Vec3 pos{-3.0, -1.0, 4.4};
  double r = 1.0;
  auto move = [&](const Vec3& d, int n) {
    for (int k = 0; k < n; ++k) {
      const Vec3 next{pos[0] + d[0], pos[1] + d[1], pos[2] + d[2]};
      path.push_back({pos, next, r});
      pos = next;
    }
  };
  move({0.01, 0.0, -0.001}, 150);
  move({-0.01, 0.0, 0.0}, 50);
  for (int z = 0; z < 4; ++z) move({0.004, z % 2 ? 0.012 : -0.012, 0.0}, 20);
  for (int k = 0; k < 3; ++k) path.push_back({pos, pos, r});
  r = 1.1;
  move({0.0, 0.01, -0.002}, 30);
  pos = {1.5, 1.5, 4.6};
  r = 0.9;
  move({-0.01, -0.004, -0.001}, 60);
  return path;
}

bool sameStep(const core::StepResult& a, const core::StepResult& b) {
  return a.changedRoots == b.changedRoots && a.changedCells == b.changedCells &&
         a.removedVolumeMm3 == b.removedVolumeMm3 && a.erasedNodes == b.erasedNodes &&
         a.refinedNodes == b.refinedNodes && a.protectedLeaves == b.protectedLeaves;
}

struct Outcome {
  int firstDifference = -1;   // the first step whose result or nodes differ from the full walk
  std::uint64_t settled = 0;  // visits the plane settle decided
};

// Erodes the strokes with the planes (and the given slack), without them, and with the full
// walk; compares every step's result and the node pools.
Outcome run(const core::TetMesh& mesh, int dMax, double slack) {
  core::ErosionParams p;
  p.dMax = dMax;
  p.incremental = true;
  p.planeSkip = true;
  p.planeTestSlackMm = slack;
  hc::HierarchyState kin = makeState(mesh, p);
  p.planeSkip = false;
  p.planeTestSlackMm = 0.0;
  hc::HierarchyState plain = makeState(mesh, p);
  p.incremental = false;
  hc::HierarchyState full = makeState(mesh, p);
  Outcome out;
  const std::vector<core::Capsule> path = slowStrokes();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const core::StepResult a = hc::erode(kin, path[i]);
    const core::StepResult b = hc::erode(plain, path[i]);
    const core::StepResult c = hc::erode(full, path[i]);
    EXPECT_TRUE(sameStep(b, c) && plain.pool == full.pool) << "without planes, step " << i;
    if (!sameStep(a, c) || kin.pool != full.pool) {
      out.firstDifference = static_cast<int>(i);
      break;
    }
  }
  out.settled = kin.planeSettledVisits;
  EXPECT_EQ(plain.planeSettledVisits, 0u);
  EXPECT_EQ(full.planeSettledVisits, 0u);
  return out;
}

TEST(PlaneSettle, SlowStrokesMatchTheFullWalkNodeForNode) {
  const Outcome cube = run(core::makeCube12(10.0), 5, 0.0);
  EXPECT_EQ(cube.firstDifference, -1);
  EXPECT_GT(cube.settled, 100u);  // it has to fire
  const Outcome kuhn =
      run(oracle::makeJitteredKuhnMesh(4, 4, 4, 2.5, {-5, -5, -5}, 0.2, 7), 4, 0.0);
  EXPECT_EQ(kuhn.firstDifference, -1);
  EXPECT_GT(kuhn.settled, 100u);
}

// Negative control: planes 0.05 mm beyond their proven level skip (and settle) nodes that do
// change, and the comparison sees it.
TEST(PlaneSettle, AnUnsafePlaneFailsTheComparison) {
  const Outcome cube = run(core::makeCube12(10.0), 5, 0.05);
  EXPECT_GE(cube.firstDifference, 0);
  EXPECT_GT(cube.settled, 0u) << "step " << cube.firstDifference;
}

}  // namespace
}  // namespace tetdrill
