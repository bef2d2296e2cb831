// SPDX-License-Identifier: AGPL-3.0-or-later
// Dark triangles in the groove of a smooth cut on screen (issue 16). Each corner of a cut moves
// on its own (per-corner projection, no untangling as in the export's smoothSurface), so a small
// triangle can fold over: its shown winding turns against the swept boundary. Its corner normals
// (the capsule's) still point out of the cut, so seen from outside the triangle is back-facing
// and VTK's two-sided lighting negates its normals: it shows dark. The renderer winds such a
// triangle the other way (positions and normals unchanged). Checked on cube12 after a plunge and
// stroke like the scripted device session that showed one (/tmp/rim10-shots/gui.sh), plain and
// budget-limited: no shown triangle whose corner normals point against its winding (from scratch
// and incremental), none wound clearly against the swept region's outward normal, orienting
// moves no corner, and the incremental scene's positions equal a from-scratch one's bit for bit.
// The old rule (winding kept) has hundreds of dark triangles: the negative control.
#include <gtest/gtest.h>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

using Pt = test::ShownPoint;

constexpr double kHalf = 5.0;  // cube12 (10 mm): [-5, 5]^3

/// A triangle of the original surface: all three corners on one face of the cube.
bool originalTriangle(const std::array<Pt, 3>& t) {
  for (int a = 0; a < 3; ++a)
    for (const double side : {kHalf, -kHalf}) {
      bool all = true;
      for (const Pt& p : t) all = all && std::abs(static_cast<double>(p[a]) - side) < 1e-5;
      if (all) return true;
    }
  return false;
}
using Tri = test::ShownTriangle;

std::array<double, 3> windingNormal(const std::array<Pt, 3>& p) {
  const double u[3] = {static_cast<double>(p[1][0]) - p[0][0],
                       static_cast<double>(p[1][1]) - p[0][1],
                       static_cast<double>(p[1][2]) - p[0][2]};
  const double v[3] = {static_cast<double>(p[2][0]) - p[0][0],
                       static_cast<double>(p[2][1]) - p[0][1],
                       static_cast<double>(p[2][2]) - p[0][2]};
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// Order-free positions of a scene (as test_render.cpp's sceneBits): corners sorted per
/// triangle, then the triangles sorted. The winding follows the corner normals (not part of the
/// from-scratch equality: a corner normal is not shaded again when a later capsule changes it).
std::vector<std::array<Pt, 3>> positionBits(const std::vector<Tri>& tris) {
  std::vector<std::array<Pt, 3>> out;
  for (const Tri& t : tris) {
    std::array<Pt, 3> p = t.p;
    std::sort(p.begin(), p.end());
    out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Triangles whose corner normals point against their winding: seen from the side the normals
/// face (outside the cut) they are back-facing, and two-sided lighting negates their normals.
std::size_t darkTriangles(const std::vector<Tri>& tris) {
  std::size_t dark = 0;
  for (const Tri& t : tris) {
    std::array<double, 3> sum{0.0, 0.0, 0.0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) sum[d] += t.n[k][d];
    if (dot(windingNormal(t.p), sum) < 0.0) ++dark;
  }
  return dark;
}

struct FoldCount {
  std::size_t shown = 0;
  std::size_t dark = 0;          ///< corner normals against the shown winding (back-facing: dark)
  std::size_t againstExact = 0;  ///< shown winding against the exact face's winding
  std::size_t onSwept = 0;       ///< cut triangles within a limit edge of the swept boundary
  std::size_t againstSwept = 0;  ///< of them, wound against the swept region's outward normal
};

/// From-scratch smooth and exact scenes (the same extraction order: triangles pair up).
FoldCount countFolds(const core::HierarchicalMesh& mesh, const std::vector<core::Capsule>& caps,
                     bool orient, std::vector<Tri>* tris) {
  render::BoneScene smooth, exact;
  smooth.setSmoothOrientFolds(orient);
  test::buildSmoothAndExact(smooth, exact, mesh, caps);
  const auto s = test::shownTriangles(smooth);
  const auto e = test::shownTriangles(exact);
  if (tris != nullptr) *tris = s;
  FoldCount out;
  out.shown = s.size();
  const double leafEdge = 10.0 * std::sqrt(2.0) / std::ldexp(1.0, mesh.params().dMax);
  EXPECT_EQ(s.size(), e.size());
  if (s.size() != e.size()) return out;
  for (std::size_t t = 0; t < s.size(); ++t) {
    const auto g = windingNormal(s[t].p);
    std::array<double, 3> sum{0.0, 0.0, 0.0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) sum[d] += s[t].n[k][d];
    const auto ge = windingNormal(e[t].p);
    if (dot(g, sum) < 0.0) ++out.dark;
    if (dot(g, ge) < 0.0) ++out.againstExact;
    // The swept region's outward normal (towards the nearest capsule's axis, out of the
    // material) at the centroid of a cut triangle lying on its boundary.
    if (!originalTriangle(e[t].p)) {
      core::Vec3 c{0.0, 0.0, 0.0};
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) c[d] += s[t].p[k][d] / 3.0;
      double best = 1e300;
      std::array<double, 3> toAxis{0.0, 0.0, 0.0};
      for (const core::Capsule& cap : caps) {
        const double sd = core::SmoothProjector::capsuleDistance(c, cap);
        if (sd >= best) continue;
        best = sd;
        const core::Vec3 ab = core::sub(cap.b, cap.a);
        const double l2 = core::dot(ab, ab);
        const double u =
            l2 > 0.0 ? std::clamp(core::dot(core::sub(c, cap.a), ab) / l2, 0.0, 1.0) : 0.0;
        for (int d = 0; d < 3; ++d) toAxis[d] = cap.a[d] + u * ab[d] - c[d];
      }
      if (std::abs(best) < leafEdge) {
        ++out.onSwept;
        // Clearly against (a sliver seen edge-on, whose winding is a near tie, is not counted).
        if (dot(g, toAxis) < -0.5 * std::sqrt(dot(g, g) * dot(toAxis, toAxis))) ++out.againstSwept;
      }
    }
  }
  return out;
}

/// The scripted device path of /tmp/rim10-shots/stroke.csv: down at (-3, -1.5) from z = 7 to
/// 4.3, across to (3, -0.5), up again; burr radius 1.5 mm, steps of `step` mm.
std::vector<core::Capsule> plungeAndStroke(double step) {
  const std::vector<core::Vec3> path = {
      {-3.0, -1.5, 7.0}, {-3.0, -1.5, 4.3}, {3.0, -0.5, 4.3}, {3.0, -0.5, 7.0}};
  std::vector<core::Capsule> tools;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil(core::dist(path[i], path[i + 1]) / step)));
    core::Vec3 prev = path[i];
    for (int j = 1; j <= n; ++j) {
      const double s = static_cast<double>(j) / n;
      const core::Vec3 q{path[i][0] + s * (path[i + 1][0] - path[i][0]),
                         path[i][1] + s * (path[i + 1][1] - path[i][1]),
                         path[i][2] + s * (path[i + 1][2] - path[i][2])};
      tools.push_back({prev, q, 1.5});
      prev = q;
    }
  }
  return tools;
}

/// Drills `tools` (with an energy budget per step when energyJ > 0, as a device session's
/// material resistance) through an incremental scene; returns the cut capsules.
std::vector<core::Capsule> drill(core::HierarchicalMesh& mesh,
                                 const std::vector<core::Capsule>& tools, double energyJ,
                                 std::vector<Tri>* tris) {
  render::BoneScene scene;
  scene.setMesh(mesh, 2);
  std::vector<core::Capsule> caps;
  for (const core::Capsule& tool : tools) {
    core::StepResult r;
    core::Capsule cut = tool;
    if (energyJ > 0.0) {
      core::ErosionBudget budget;
      budget.energyJ = energyJ;
      r = mesh.erode(tool, budget);
      cut = core::cutCapsule(tool, r);
    } else {
      r = mesh.erode(tool);
    }
    if (r.changedRoots.empty() || cut.radius <= 0.0) continue;
    scene.addErodedCapsule(cut);
    caps.push_back(cut);
    scene.updateRoots(mesh, r.changedRoots, r.changedCells);
  }
  *tris = test::shownTriangles(scene);
  return caps;
}

void expectNoDarkTriangles(const char* what, double step, double energyJ) {
  core::HierarchicalMesh mesh = test::cube(5);
  std::vector<Tri> incremental, full;
  const std::vector<core::Capsule> caps = drill(mesh, plungeAndStroke(step), energyJ, &incremental);
  const FoldCount now = countFolds(mesh, caps, true, &full);
  EXPECT_EQ(positionBits(incremental), positionBits(full))
      << what << ": the incremental scene equals a from-scratch one";
  EXPECT_EQ(darkTriangles(incremental), 0u) << what << ": the incremental scene";
  EXPECT_EQ(now.dark, 0u) << what;
  EXPECT_EQ(now.againstSwept, 0u) << what;
  std::vector<Tri> kept;
  const FoldCount old = countFolds(mesh, caps, false, &kept);
  // Orienting moves nothing: triangle t is the same with corners 1 and 2 swapped or not (so the
  // rim and crack checks of test_smooth_rim.cpp, which pair corners by index, hold for both).
  ASSERT_EQ(full.size(), kept.size());
  std::size_t swapped = 0, other = 0;
  for (std::size_t t = 0; t < full.size(); ++t) {
    const Tri& a = full[t];
    const Tri& b = kept[t];
    if (a.p == b.p) continue;
    if (a.p[0] == b.p[0] && a.p[1] == b.p[2] && a.p[2] == b.p[1] && a.n[1] == b.n[2] &&
        a.n[2] == b.n[1]) {
      ++swapped;
    } else {
      ++other;
    }
  }
  EXPECT_EQ(other, 0u) << what;
  EXPECT_EQ(swapped, old.dark) << what;
  EXPECT_GT(old.dark, 0u) << what << ": the negative control";
  EXPECT_GT(old.againstSwept, 0u) << what;
  std::printf(
      "[fold] %s: %zu capsules, %zu triangles (%zu cut ones on the swept boundary); "
      "dark %zu (old %zu); wound against the swept boundary %zu (old %zu); against the "
      "exact face %zu (old %zu); wound the other way %zu\n",
      what, caps.size(), now.shown, now.onSwept, now.dark, old.dark, now.againstSwept,
      old.againstSwept, now.againstExact, old.againstExact, swapped);
}

TEST(SmoothFold, PlungeAndStrokeShowNoDarkTriangle) {
  expectNoDarkTriangles("plunge and stroke", 0.25, 0.0);
}

TEST(SmoothFold, BudgetLimitedPlungeAndStrokeShowNoDarkTriangle) {
  expectNoDarkTriangles("budget-limited plunge and stroke", 0.1, 0.05);
}

}  // namespace
}  // namespace tetdrill
