// SPDX-License-Identifier: AGPL-3.0-or-later
// Smooth cut surfaces (issue 16, core/smooth_surface.h): the ball and the stroke of the issue
// against their exact swept surfaces, the rim, and the mesh checks a 3D-printing slicer makes
// (closed, manifold, oriented, no self-intersections: brute force as the oracle).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "smooth_surface_checks.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;
using namespace tetdrill::smooth_checks;  // NOLINT(google-build-using-namespace)

namespace {

// A triangle on the cube's faces (|coordinate| == half for all corners, same coordinate).
bool onCubeFace(const tc::SurfaceMesh& s, std::size_t t, double half) {
  for (int d = 0; d < 3; ++d) {
    bool all = true;
    for (const std::uint32_t v : s.triangles[t]) {
      all = all && std::abs(std::abs(s.points[3 * v + d]) - half) < 1e-9;
    }
    if (all) return true;
  }
  return false;
}

// Triangles on a cube face whose normal points into the cube (an inverted wall sliver).
std::size_t invertedWallTriangles(const tc::SurfaceMesh& s, double half) {
  std::size_t n = 0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    if (!onCubeFace(s, t, half)) continue;
    const auto& tr = s.triangles[t];
    const tc::Vec3 nrm =
        tc::cross(tc::sub(pt(s, tr[1]), pt(s, tr[0])), tc::sub(pt(s, tr[2]), pt(s, tr[0])));
    const tc::Vec3 c = centroid(s, t);
    int d = 0;  // the face's axis: the coordinate at +-half
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(c[k]) - half) < 1e-9) d = k;
    }
    n += nrm[d] * c[d] <= 0.0;
  }
  return n;
}

struct BallMetrics {
  double area = 0.0, rms = 0.0, maxDist = 0.0;
  std::size_t faces = 0;
};

BallMetrics ballMetrics(const tc::SurfaceMesh& s, const tc::Vec3& c, double r) {
  BallMetrics m;
  double sum = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const tc::Vec3 x = centroid(s, t);
    if (tc::dist(x, c) > r + 1.0) continue;
    const double a = area(s, t);
    const double d = std::abs(tc::dist(x, c) - r);
    m.area += a;
    sum += a * d * d;
    m.maxDist = std::max(m.maxDist, d);
    ++m.faces;
  }
  m.rms = std::sqrt(sum / m.area);
  return m;
}

TEST(SmoothSurface, BallOfTheIssueMeetsAreaDistanceAndVolume) {
  // tetdrill drill --mesh cube12 --at 0.3,-0.2,0.1 --radius 2 --dmax 5 --smooth-surface
  const tc::Vec3 c{0.3, -0.2, 0.1};
  const double r = 2.0;
  tc::ErosionParams params;
  params.dMax = 5;
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  const tc::Capsule cap{c, c, r};
  hm.erode(cap);
  const tc::SurfaceMesh exact = hm.visibleSurface();
  tc::SmoothSurfaceStats st;
  const tc::SurfaceMesh smooth = tc::smoothSurface(hm, exact, {&cap, 1}, {}, &st);
  const double sphereArea = 4.0 * std::numbers::pi * r * r;
  const BallMetrics e = ballMetrics(exact, c, r);
  const BallMetrics m = ballMetrics(smooth, c, r);
  RecordProperty("exact_area", std::to_string(e.area));
  RecordProperty("smooth_area", std::to_string(m.area));
  RecordProperty("smooth_rms", std::to_string(m.rms));
  std::printf("exact: %zu faces, area %.2f, rms %.4f max %.4f\n", e.faces, e.area, e.rms,
              e.maxDist);
  std::printf("smooth: %zu faces, area %.2f, rms %.5f max %.4f; moved %zu, flipped %zu -> %zu\n",
              m.faces, m.area, m.rms, m.maxDist, st.movedVertices, st.flippedAfterMove,
              st.flippedAtEnd);
  // The exact surface is closed and oriented but has a few non-manifold edges (sub-tets that
  // touch along an edge); the smooth one splits each per material wedge: closed and manifold.
  EXPECT_TRUE(closedOriented(exact));
  const std::size_t exactNonManifold = nonManifoldEdges(exact);
  EXPECT_LE(exactNonManifold, 3u);
  EXPECT_GT(e.area, 1.5 * sphereArea);  // the staircase the issue measured
  EXPECT_NEAR(m.area, sphereArea, 0.05 * sphereArea);
  EXPECT_LE(m.rms, 0.005);
  EXPECT_GT(exactNonManifold, 0u);
  EXPECT_TRUE(closedManifoldOriented(smooth));
  EXPECT_EQ(nonManifoldEdges(smooth), 0u);
  const double remaining = hm.remainingVolumeMm3();
  EXPECT_NEAR(enclosedVolume(exact), remaining, 1e-6 * remaining);
  EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
  // No self-intersections (what a slicer rejects): no pair crossing, none touching where the
  // mesh does not join them, also with the coordinates rounded to float as STL stores them.
  const PairCounts bad = badPairs(smooth);
  const PairCounts badStl = badPairs(roundedToFloat(smooth));
  std::printf(
      "ball d5: %zu crossing, %zu touching pairs (float: %zu, %zu); separation moved %zu "
      "vertices for %zu offending pairs\n",
      bad.crossing, bad.touching, badStl.crossing, badStl.touching, st.relaxedVertices,
      st.offendingBefore);
  EXPECT_EQ(bad.crossing, 0u);
  EXPECT_EQ(bad.touching, 0u);
  EXPECT_EQ(badStl.crossing, 0u);
  EXPECT_EQ(badStl.touching, 0u);
  EXPECT_EQ(st.offendingAtEnd, 0u);
  EXPECT_GT(st.offendingBefore, 0u);  // the wedges at the split edges did meet before
}

// A groove across the top of cube12: a 1.5 mm burr from x = -7 to 7 at depth 0.7 mm, as 14
// capsules of 1 mm (a swept path: the union matters, not one capsule).
struct Stroke {
  tc::HierarchicalMesh hm;
  std::vector<tc::Capsule> caps;
};

Stroke stroke(int dMax) {
  tc::ErosionParams params;
  params.dMax = dMax;
  Stroke s{tc::HierarchicalMesh(tc::makeCube12(10.0), params), {}};
  for (int i = 0; i < 14; ++i) {
    s.caps.push_back({{-7.0 + i, 0.3, 4.2}, {-6.0 + i, 0.3, 4.2}, 1.5});
    s.hm.erode(s.caps.back());
  }
  return s;
}

// The exact swept surface inside the cube: the cylinder's part below z = 5 over x in [-5, 5].
double strokeExactArea() {
  const double arc = 2.0 * std::numbers::pi - 2.0 * std::acos(0.8 / 1.5);
  return 10.0 * 1.5 * arc;
}

TEST(SmoothSurface, StrokeMeetsAreaBoundAndRimStaysOnTheCube) {
  const Stroke s = stroke(5);
  tc::SmoothSurfaceStats st;
  const tc::SurfaceMesh exact = s.hm.visibleSurface();
  const tc::SurfaceMesh smooth = tc::smoothSurface(s.hm, exact, s.caps, {}, &st);
  double cutExact = 0.0, cutSmooth = 0.0;
  for (std::size_t t = 0; t < exact.triangles.size(); ++t) {
    if (!onCubeFace(exact, t, 5.0)) cutExact += area(exact, t);
  }
  for (std::size_t t = 0; t < smooth.triangles.size(); ++t) {
    if (!onCubeFace(smooth, t, 5.0)) cutSmooth += area(smooth, t);
  }
  const double want = strokeExactArea();
  std::printf(
      "stroke: exact cut area %.2f, smooth %.2f, swept %.2f; moved %zu (rim %zu), "
      "flipped %zu -> %zu\n",
      cutExact, cutSmooth, want, st.movedVertices, st.rimVertices, st.flippedAfterMove,
      st.flippedAtEnd);
  EXPECT_GT(cutExact, 1.2 * want);
  EXPECT_NEAR(cutSmooth, want, 0.05 * want);
  EXPECT_TRUE(closedManifoldOriented(smooth));
  // Where the groove leaves through the end walls, a sliver of a wall may end with all three
  // corners on the rim circle, inverted; the separation moves it back. Every wall triangle faces
  // out of the cube, and no pair crosses or touches.
  EXPECT_EQ(invertedWallTriangles(smooth, 5.0), 0u);
  const PairCounts bad = badPairs(smooth);
  std::printf(
      "stroke d5: %zu crossing, %zu touching pairs; separation moved %zu vertices for %zu "
      "offending pairs\n",
      bad.crossing, bad.touching, st.relaxedVertices, st.offendingBefore);
  EXPECT_EQ(bad.crossing, 0u);
  EXPECT_EQ(bad.touching, 0u);
  EXPECT_EQ(st.offendingAtEnd, 0u);
  EXPECT_GT(st.rimVertices, 0u);
  // The rim: nothing stands out of the cube by more than half a limit sub-tet edge.
  const double halfLeaf = 0.5 * 10.0 / 32.0;
  double worst = 0.0;
  for (std::size_t v = 0; v < smooth.points.size() / 3; ++v) {
    const tc::Vec3 p = pt(smooth, static_cast<std::uint32_t>(v));
    worst = std::max(worst, std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) - 5.0);
  }
  EXPECT_LE(worst, halfLeaf);
  const double remaining = s.hm.remainingVolumeMm3();
  EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
}

TEST(SmoothSurface, NoSelfIntersectionsBruteForce) {
  // Small cases, every triangle pair: what a slicer rejects.
  {
    tc::ErosionParams params;
    params.dMax = 4;
    tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
    const tc::Capsule cap{{0.3, -0.2, 0.1}, {0.3, -0.2, 0.1}, 2.0};
    hm.erode(cap);
    tc::SmoothSurfaceStats st;
    const tc::SurfaceMesh smooth = tc::smoothSurface(hm, hm.visibleSurface(), {&cap, 1}, {}, &st);
    EXPECT_TRUE(closedManifoldOriented(smooth));
    const PairCounts bad = badPairs(smooth);
    const BallMetrics m = ballMetrics(smooth, cap.a, cap.radius);
    const double remaining = hm.remainingVolumeMm3();
    std::printf(
        "ball d4: area %.2f, rms %.5f max %.4f, volume %+.3f %%; %zu crossing, %zu "
        "touching; separation moved %zu vertices for %zu offending pairs\n",
        m.area, m.rms, m.maxDist, 100.0 * (enclosedVolume(smooth) / remaining - 1.0), bad.crossing,
        bad.touching, st.relaxedVertices, st.offendingBefore);
    EXPECT_EQ(bad.crossing, 0u);
    EXPECT_EQ(bad.touching, 0u);
    EXPECT_EQ(badPairs(roundedToFloat(smooth)).touching, 0u);
    EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
  }
  {
    const Stroke s = stroke(4);
    const tc::SurfaceMesh smooth = tc::smoothSurface(s.hm, s.caps);
    EXPECT_TRUE(closedManifoldOriented(smooth));
    const PairCounts bad = badPairs(smooth);
    EXPECT_EQ(bad.crossing, 0u);
    EXPECT_EQ(bad.touching, 0u);
    EXPECT_EQ(invertedWallTriangles(smooth, 5.0), 0u);
  }
}

TEST(SmoothSurface, OracleFindsAPlantedIntersectionAndHole) {
  // The checks above must be able to fail: two crossing triangles, and an open mesh.
  tc::SurfaceMesh s;
  s.points = {0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, -1, 0.5, 0.5, 1, 3, 3, 1};
  s.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_EQ(selfIntersections(s), 1u);
  EXPECT_FALSE(closedManifoldOriented(s));
}

// The guard of SmoothProjector::move (what renderers cache by): a capsule added later whose
// signed distance at the exact vertex exceeds the guard leaves the result bit for bit as a
// projector built from scratch with all capsules gives it. Vertices of a real cut, random
// strokes; the check must be able to fail: some vertices within their guard do change.
TEST(SmoothSurface, GuardBoundsWhatALaterCapsuleChanges) {
  tc::ErosionParams params;
  params.dMax = 5;
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  std::vector<tc::Capsule> caps;
  for (int i = 0; i < 10; ++i) {
    const double x = -6.0 + 1.1 * i;
    caps.push_back({{x, 0.2 * i - 1.0, 4.6}, {x + 1.1, 0.2 * i - 0.8, 4.3 - 0.1 * i}, 1.2});
    hm.erode(caps.back());
  }
  const tc::SurfaceMesh exact = hm.visibleSurface();
  std::vector<std::uint32_t> rootOf(exact.points.size() / 3, tc::kNoTet);
  for (std::size_t t = 0; t < exact.triangles.size(); ++t) {
    for (const std::uint32_t v : exact.triangles[t]) rootOf[v] = exact.rootId[t];
  }
  // Later capsules: the stroke going on, one far away, one crossing the cut.
  const std::vector<tc::Capsule> later = {{{5.0, 1.0, 3.3}, {5.8, 1.2, 3.2}, 1.2},
                                          {{-4.0, -4.0, -4.0}, {-4.0, -4.0, -4.0}, 1.0},
                                          {{0.0, -2.0, 4.4}, {0.5, 2.0, 4.4}, 0.8}};
  std::size_t kept = 0, dropped = 0, changedWithin = 0;
  for (std::size_t n = 0; n < later.size(); ++n) {
    std::vector<tc::Capsule> all(caps.begin(), caps.begin() + static_cast<std::ptrdiff_t>(10));
    for (std::size_t k = 0; k <= n; ++k) all.push_back(later[k]);
    const std::vector<tc::Capsule> prev(all.begin(), all.end() - 1);
    const tc::SmoothProjector old(hm, prev);
    const tc::SmoothProjector fresh(hm, all);
    ASSERT_EQ(old.band(), fresh.band());
    for (std::size_t v = 0; v < rootOf.size(); ++v) {
      if (rootOf[v] == tc::kNoTet) continue;
      const tc::Vec3 p = pt(exact, static_cast<std::uint32_t>(v));
      const tc::SurfaceConstraint c = old.constraintOf(rootOf[v], old.snapBary(rootOf[v], p));
      tc::Vec3 a = p, b = p;
      double guard = 0.0;
      old.move(a, c, false, &guard);
      fresh.move(b, c, false);
      if (tc::SmoothProjector::capsuleDistance(p, all.back()) > guard) {
        ++kept;
        ASSERT_EQ(a, b) << "vertex " << v << " capsule " << n << " guard " << guard;
      } else {
        ++dropped;
        changedWithin += a != b;
      }
    }
  }
  std::printf("guard: %zu results kept, %zu dropped (%zu of them changed)\n", kept, dropped,
              changedWithin);
  EXPECT_GT(changedWithin, 0u);
  EXPECT_GT(kept, 10 * dropped);  // the guard is tight: most of the cut keeps its result
}

TEST(SmoothSurface, NoCapsulesNoChange) {
  tc::HierarchicalMesh hm(tc::makeCube12(10.0));
  const tc::Capsule cap{{5.0, 5.0, 5.0}, {5.0, 5.0, 5.0}, 2.0};
  hm.erode(cap);
  const tc::SurfaceMesh exact = hm.visibleSurface();
  const tc::SurfaceMesh same = tc::smoothSurface(hm, exact, {});
  EXPECT_EQ(same.points, exact.points);  // hanging vertices resolved, nothing moved
  EXPECT_GE(same.triangles.size(), exact.triangles.size());
  EXPECT_TRUE(closedManifoldOriented(same));
}

}  // namespace
