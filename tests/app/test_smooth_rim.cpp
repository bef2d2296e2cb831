// SPDX-License-Identifier: AGPL-3.0-or-later
// The rim of a smooth cut on screen (issue 16): a corner on the original surface that a cut face
// uses slides onto the rim curve, as in the exported smooth surface (smoothSurface), so the
// opening shows no saw-teeth. Checked on cube12 after strokes over the top face, a plunge and a
// budget-limited plunge: every such corner the scene shows lies within half a limit sub-tet edge
// of the swept region, every exact corner is shown at one position (no cracks between roots or
// cells), and the incremental scene equals a from-scratch one bit for bit. The old rule (such
// corners stay) fails the rim check: the negative control.
#include <gtest/gtest.h>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <vector>

#include "../core/oracle_geometry.h"
#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

using Pt = test::ShownPoint;

/// Order-free bits of a scene (as test_render.cpp's sceneBits): corners sorted per triangle.
std::vector<std::array<Pt, 3>> sortedBits(std::vector<std::array<Pt, 3>> tris) {
  for (auto& t : tris) std::sort(t.begin(), t.end());
  std::sort(tris.begin(), tris.end());
  return tris;
}

constexpr double kHalf = 5.0;  // cube12 (10 mm): [-5, 5]^3

bool onCubeFace(const Pt& p, int axis, double side) {
  return std::abs(static_cast<double>(p[axis]) - side) < 1e-5;
}
bool onCube(const Pt& p) {
  for (int a = 0; a < 3; ++a)
    if (onCubeFace(p, a, kHalf) || onCubeFace(p, a, -kHalf)) return true;
  return false;
}
/// A triangle of the original surface: all three corners on one face of the cube.
bool originalTriangle(const std::array<Pt, 3>& t) {
  for (int a = 0; a < 3; ++a)
    for (const double side : {kHalf, -kHalf})
      if (onCubeFace(t[0], a, side) && onCubeFace(t[1], a, side) && onCubeFace(t[2], a, side))
        return true;
  return false;
}

struct RimCheck {
  std::size_t rimCorners = 0;  ///< distinct exact corners on the cube used by a cut triangle
  std::size_t outside = 0;     ///< of them shown farther than half a limit edge outside the cut
  double worst = 0.0;          ///< largest signed distance of such a shown corner (mm)
  std::size_t cracked = 0;     ///< exact corners shown at more than one position
  std::size_t exactCorners = 0;
};

double sweptDistance(const Pt& p, const std::vector<core::Capsule>& caps) {
  double sd = 1e300;
  const core::Vec3 x{p[0], p[1], p[2]};
  for (const core::Capsule& c : caps)
    sd = std::min(sd, core::SmoothProjector::capsuleDistance(x, c));
  return sd;
}

/// From-scratch smooth and exact scenes of `mesh` (the same extraction order, so their
/// triangles pair up one to one): the rim and crack checks.
RimCheck checkRim(const core::HierarchicalMesh& mesh, const std::vector<core::Capsule>& caps,
                  bool rimFromCutFaces, std::vector<std::array<Pt, 3>>* fullBits) {
  render::BoneScene smooth, exact;
  smooth.setSmoothRimFromCutFaces(rimFromCutFaces);
  // Corners pair up by index with the exact scene's: folded triangles keep the extraction's
  // corner order (orienting them swaps two corners and moves none, test_smooth_fold.cpp).
  smooth.setSmoothOrientFolds(false);
  test::buildSmoothAndExact(smooth, exact, mesh, caps);
  const auto s = test::shownCorners(smooth);
  const auto e = test::shownCorners(exact);
  if (fullBits != nullptr) *fullBits = sortedBits(s);
  RimCheck out;
  EXPECT_EQ(s.size(), e.size());
  if (s.size() != e.size()) return out;
  // The limit sub-tet edge: cube12's longest root edge (a face diagonal, 10 sqrt 2) / 2^dMax.
  const double leafEdge = 10.0 * std::sqrt(2.0) / std::ldexp(1.0, mesh.params().dMax);
  std::map<Pt, Pt> shownAt;
  std::map<Pt, bool> rim;
  for (std::size_t t = 0; t < e.size(); ++t) {
    const bool cut = !originalTriangle(e[t]);
    for (int k = 0; k < 3; ++k) {
      const auto [it, fresh] = shownAt.emplace(e[t][k], s[t][k]);
      if (!fresh && it->second != s[t][k]) ++out.cracked;
      if (cut && onCube(e[t][k])) rim[e[t][k]] = true;
    }
  }
  out.exactCorners = shownAt.size();
  for (const auto& [x, on] : rim) {
    ++out.rimCorners;
    const double sd = sweptDistance(shownAt[x], caps);
    out.worst = std::max(out.worst, sd);
    if (sd > 0.5 * leafEdge) {
      ++out.outside;
      if (std::getenv("TETDRILL_RIM_DEBUG") != nullptr)
        std::printf("outside: exact %.5f %.5f %.5f shown %.5f %.5f %.5f sd(exact) %.4f sd %.4f\n",
                    x[0], x[1], x[2], shownAt[x][0], shownAt[x][1], shownAt[x][2],
                    sweptDistance(x, caps), sd);
    }
  }
  return out;
}

/// Runs `tools` (erode, with an energy budget per step when energyJ > 0) through an incremental
/// scene; returns the capsules shown (the cut ones) and checks the scene against a from-scratch
/// one bit for bit.
struct Drilled {
  std::vector<core::Capsule> caps;
  std::vector<std::array<Pt, 3>> incremental;
  std::size_t limited = 0;
};
Drilled drill(core::HierarchicalMesh& mesh, const std::vector<core::Capsule>& tools, double energyJ,
              bool rimFromCutFaces) {
  render::BoneScene scene;
  scene.setSmoothRimFromCutFaces(rimFromCutFaces);
  scene.setMesh(mesh, 2);
  Drilled out;
  for (const core::Capsule& tool : tools) {
    core::StepResult r;
    core::Capsule cut = tool;
    if (energyJ > 0.0) {
      core::ErosionBudget budget;
      budget.energyJ = energyJ;
      r = mesh.erode(tool, budget);
      cut = core::cutCapsule(tool, r);
      out.limited += r.budgetLimited ? 1 : 0;
    } else {
      r = mesh.erode(tool);
    }
    if (r.changedRoots.empty()) continue;
    if (cut.radius <= 0.0) continue;
    scene.addErodedCapsule(cut);
    out.caps.push_back(cut);
    scene.updateRoots(mesh, r.changedRoots, r.changedCells);
  }
  out.incremental = sortedBits(test::shownCorners(scene));
  return out;
}

/// Strokes across the top face (z = 5): the burr's centre a little below it, so the rim is long
/// and meets the top at a slant.
std::vector<core::Capsule> topStrokes() {
  std::vector<core::Capsule> tools;
  auto stroke = [&](core::Vec3 a, core::Vec3 b, double radius, int steps) {
    core::Vec3 prev = a;
    for (int i = 1; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      const core::Vec3 q{a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]),
                         a[2] + s * (b[2] - a[2])};
      tools.push_back({prev, q, radius});
      prev = q;
    }
  };
  stroke({-3.2, -2.0, 4.4}, {2.9, -1.1, 4.3}, 1.5, 12);
  stroke({2.0, 2.6, 4.8}, {-2.5, 0.4, 4.1}, 1.0, 9);
  return tools;
}

/// A plunge into the top face at (0.3, -0.2), down to z = 2 in steps.
std::vector<core::Capsule> plunge() {
  std::vector<core::Capsule> tools;
  core::Vec3 prev{0.3, -0.2, 6.5};
  for (int i = 1; i <= 12; ++i) {
    const core::Vec3 q{0.3, -0.2, 6.5 - 0.375 * i};
    tools.push_back({prev, q, 1.5});
    prev = q;
  }
  return tools;
}

void expectRimClosed(const char* what, const std::vector<core::Capsule>& tools, double energyJ) {
  core::HierarchicalMesh mesh = test::cube(5);
  const Drilled d = drill(mesh, tools, energyJ, true);
  std::vector<std::array<Pt, 3>> full;
  const RimCheck now = checkRim(mesh, d.caps, true, &full);
  EXPECT_EQ(d.incremental, full) << what << ": the incremental scene equals a from-scratch one";
  EXPECT_GT(now.rimCorners, 20u) << what;
  EXPECT_EQ(now.outside, 0u) << what << ": worst " << now.worst << " mm";
  EXPECT_EQ(now.cracked, 0u) << what;
  // The negative control: the rule of one triangle at a time leaves saw-teeth.
  const RimCheck old = checkRim(mesh, d.caps, false, nullptr);
  EXPECT_GT(old.outside, 0u) << what;
  EXPECT_EQ(old.cracked, 0u) << what;
  std::printf(
      "[rim] %s: %zu rim corners, %zu exact corners; outside by > half a limit edge: "
      "%zu (worst %.4f mm), old rule %zu (worst %.4f mm); cracks %zu, old %zu%s\n",
      what, now.rimCorners, now.exactCorners, now.outside, now.worst, old.outside, old.worst,
      now.cracked, old.cracked, d.limited > 0 ? "; budget-limited steps" : "");
}

TEST(SmoothRim, StrokesOverTheTopFaceCloseTheRim) { expectRimClosed("strokes", topStrokes(), 0.0); }

TEST(SmoothRim, PlungeClosesTheRim) { expectRimClosed("plunge", plunge(), 0.0); }

// Material resistance: each step's energy cuts a thinner capsule than the burr (as the walls9
// device session did); the scene shows the cut capsules.
TEST(SmoothRim, BudgetLimitedPlungeClosesTheRim) {
  core::HierarchicalMesh probe = test::cube(5);
  std::size_t limited = 0;
  for (const core::Capsule& tool : plunge()) {
    core::ErosionBudget budget;
    budget.energyJ = 0.05;
    limited += probe.erode(tool, budget).budgetLimited ? 1 : 0;
  }
  EXPECT_GT(limited, 0u) << "the budget limits some steps";
  expectRimClosed("budget plunge", plunge(), 0.05);
}

// Random strokes near the top face (several seeds): the rim set only grows while drilling, so a
// corner a cut face once used stays on it; the scene still equals a from-scratch one (which sees
// only the cut faces of now) bit for bit, and the rim is closed. The capsules keep off the cube's
// edges: a corner on an edge moves only along it (as in smoothSurface), so where a cut comes
// near an edge without crossing it, the corner stays on the edge (seen with seed 3 reaching the
// edges: two corners 0.23 and 0.27 mm from the cut, exactly on the original surface).
TEST(SmoothRim, RandomStrokesOverTheTopEqualAFromScratchScene) {
  for (const std::uint32_t seed : {3u, 17u, 2025u, 77u}) {
    core::HierarchicalMesh mesh = test::cube(5);
    const std::vector<core::Capsule> tools =
        oracle::randomCapsules(16, {-3, -3, 3.8}, {3, 3, 5.6}, 0.0, 0.6, 1.6, 2.5, seed);
    const Drilled d = drill(mesh, tools, 0.0, true);
    std::vector<std::array<Pt, 3>> full;
    const RimCheck now = checkRim(mesh, d.caps, true, &full);
    EXPECT_EQ(d.incremental, full) << "seed " << seed;
    EXPECT_EQ(now.outside, 0u) << "seed " << seed << ": worst " << now.worst << " mm";
    EXPECT_EQ(now.cracked, 0u) << "seed " << seed;
  }
}

// SmoothProjector::moveAsking equals move() with the answer given, bit for bit (position and
// guard), and asks only where the answer matters (a corner on the original surface outside the
// swept region, within one band): corners of cube12's top face around a capsule that cuts it.
TEST(SmoothRim, MoveAskingEqualsMoveAndAsksOnlyOnTheRim) {
  const core::HierarchicalMesh mesh = test::cube(5);
  const std::vector<core::Capsule> caps = {{{0.3, -0.2, 6.0}, {0.3, -0.2, 3.5}, 1.5}};
  const core::SmoothProjector proj(mesh, caps);
  struct Ask {
    bool answer;
    int* asked;
  };
  int asked = 0, differs = 0, points = 0;
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const core::Vec3 x{0.3 + 0.05 * i, -0.2 + 0.05 * j, 5.0};
      for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
        const auto b = proj.snapBary(r, x);
        if (*std::min_element(b.begin(), b.end()) < 0.0) continue;
        const core::SurfaceConstraint c = proj.constraintOf(r, b);
        ++points;
        for (const bool answer : {false, true}) {
          core::Vec3 p = x, q = x;
          double g1 = 0.0, g2 = 0.0;
          proj.move(p, c, answer, &g1);
          const Ask a{answer, &asked};
          const int before = asked;
          proj.moveAsking(
              q, c,
              [](const void* ctx) {
                const auto* k = static_cast<const Ask*>(ctx);
                ++*k->asked;
                return k->answer;
              },
              &a, &g2);
          EXPECT_EQ(p, q);
          EXPECT_EQ(g1, g2);
          if (asked != before) {
            const double sd = sweptDistance(
                {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])},
                caps);
            EXPECT_GT(c.planes, 0);
            EXPECT_GT(sd, -1e-6);
            EXPECT_LT(sd, proj.band() + 1e-6);
          }
          core::Vec3 stay = x, slide = x;
          proj.move(stay, c, false);
          proj.move(slide, c, true);
          differs += stay != slide ? 1 : 0;
        }
        break;
      }
    }
  }
  EXPECT_GT(points, 1000);
  EXPECT_GT(asked, 10);      // the rim ring around the hole
  EXPECT_LT(asked, points);  // and only there
  EXPECT_GT(differs, 0);
}

}  // namespace
}  // namespace tetdrill
