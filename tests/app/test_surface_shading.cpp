// SPDX-License-Identifier: AGPL-3.0-or-later
// render::surface_shading (no VTK, no display): corner normals, capsule normals and their band,
// boundary shading and barycentrics, each against values worked out by hand in the comments.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill {
namespace {

using render::SurfaceShading;

constexpr double kTol = 1e-6;  // normals are stored as float

void expectNormal(const float* n, double x, double y, double z) {
  EXPECT_NEAR(n[0], x, kTol);
  EXPECT_NEAR(n[1], y, kTol);
  EXPECT_NEAR(n[2], z, kTol);
}

core::HierarchicalMesh cube(int dMax) {
  core::TetMesh m = core::makeCube12();  // side 10: [-5, 5]^3, 12 roots around the centre
  core::validateAndOrient(m, "cube12");
  core::ErosionParams p;
  p.dMax = dMax;
  return core::HierarchicalMesh(std::move(m), p);
}

/// Two triangles sharing the edge (0,0,0)-(1,0,0): triangle 0 in z = 0 (its third corner at
/// (0.5, height, 0)), triangle 1 folded down by `angleDeg`.
core::SurfaceMesh fold(double angleDeg, double height = 1.0) {
  const double a = angleDeg * M_PI / 180.0;
  core::SurfaceMesh s;
  s.points = {0, 0, 0, 1, 0, 0, 0.5, height, 0, 0.5, -std::cos(a), std::sin(a)};
  s.triangles = {{0, 1, 2}, {1, 0, 3}};
  return s;
}

TEST(SurfaceShading, GentleFoldAveragesTheTwoFaceNormals) {
  // Area normals: triangle 0 (1,0,0) x (0.5,1,0) = (0,0,1); triangle 1 (-1,0,0) x
  // (-0.5,-cos a, sin a) = (0, sin a, cos a), both of length 1. At 30 degrees (< 60) the shared
  // corners take their normalized sum (0, sin 30, 1 + cos 30) / |.| = (0, sin 15, cos 15), the
  // half-angle direction; the unshared corners keep their own face's normal.
  const std::vector<float> n = render::smoothedCornerNormals(fold(30.0));
  ASSERT_EQ(n.size(), 18u);
  const double s15 = std::sin(15.0 * M_PI / 180.0), c15 = std::cos(15.0 * M_PI / 180.0);
  expectNormal(&n[0], 0.0, s15, c15);   // triangle 0, corner (0,0,0)
  expectNormal(&n[3], 0.0, s15, c15);   // triangle 0, corner (1,0,0)
  expectNormal(&n[6], 0.0, 0.0, 1.0);   // triangle 0, corner (0.5,1,0): its face only
  expectNormal(&n[9], 0.0, s15, c15);   // triangle 1, corner (1,0,0)
  expectNormal(&n[12], 0.0, s15, c15);  // triangle 1, corner (0,0,0)
  expectNormal(&n[15], 0.0, 0.5, std::sqrt(3.0) / 2.0);  // triangle 1's own (0, sin 30, cos 30)
}

TEST(SurfaceShading, FoldNormalsAreWeightedByArea) {
  // Triangle 0 twice as tall: area normal (0,0,2). Shared corners: (0, sin 30, 2 + cos 30)/|.|.
  const std::vector<float> n = render::smoothedCornerNormals(fold(30.0, 2.0));
  const double y = 0.5, z = 2.0 + std::sqrt(3.0) / 2.0, l = std::sqrt(y * y + z * z);
  expectNormal(&n[0], 0.0, y / l, z / l);
  expectNormal(&n[12], 0.0, y / l, z / l);
}

TEST(SurfaceShading, SharpFoldKeepsEachFacesNormal) {
  // 90 degrees > kFeatureAngleDeg (60): nothing is averaged across the edge.
  const std::vector<float> n = render::smoothedCornerNormals(fold(90.0));
  expectNormal(&n[0], 0.0, 0.0, 1.0);
  expectNormal(&n[12], 0.0, 1.0, 0.0);  // triangle 1: (0, sin 90, cos 90)
}

TEST(SurfaceShading, DuplicatedPointsAreMergedExactly) {
  // The 30 degree fold again, but triangle 1 refers to its own copies of the shared points (as
  // appendVisibleTriangles writes one copy per root): the result must not change.
  core::SurfaceMesh s = fold(30.0);
  s.points.insert(s.points.end(), {1, 0, 0, 0, 0, 0});
  s.triangles[1] = {4, 5, 3};
  const std::vector<float> n = render::smoothedCornerNormals(s);
  const double s15 = std::sin(15.0 * M_PI / 180.0), c15 = std::cos(15.0 * M_PI / 180.0);
  expectNormal(&n[0], 0.0, s15, c15);
  expectNormal(&n[12], 0.0, s15, c15);
}

TEST(SurfaceShading, CapsuleNormalPointsToTheAxisWithinItsBand) {
  SurfaceShading shading;
  core::Capsule c;
  c.a = {0.0, 0.0, 0.0};
  c.b = {10.0, 0.0, 0.0};
  c.radius = 1.0;
  shading.addCapsule(c);
  // Band 1 * 0.12 + 0.05 = 0.17 mm, reach 1 + 2 * 0.17 = 1.34 mm from the axis.
  double n[3] = {0.0, 0.0, 0.0};
  const double p1[3] = {5.0, 0.0, 1.1};  // 1.1 from the axis: within one band, full weight
  EXPECT_NEAR(shading.capsuleNormal(p1, n), 1.0, 1e-12);
  EXPECT_NEAR(n[0], 0.0, 1e-12);
  EXPECT_NEAR(n[2], -1.0, 1e-12);
  const double p2[3] = {5.0, -1.3, 0.0};  // in the second band: (1.34 - 1.3) / 0.17
  EXPECT_NEAR(shading.capsuleNormal(p2, n), 0.04 / 0.17, 1e-9);
  EXPECT_NEAR(n[1], 1.0, 1e-12);
  const double p3[3] = {11.2, 0.0, 0.0};  // past the end cap: 1.2 from b, (1.34 - 1.2) / 0.17
  EXPECT_NEAR(shading.capsuleNormal(p3, n), 0.14 / 0.17, 1e-9);
  EXPECT_NEAR(n[0], -1.0, 1e-12);
  const double far[3] = {5.0, 0.0, 1.4};  // past the reach
  EXPECT_EQ(shading.capsuleNormal(far, n), 0.0);
  shading.truncateCapsules(0);
  EXPECT_EQ(shading.capsuleNormal(p1, n), 0.0);
  EXPECT_TRUE(shading.capsules().empty());
}

// capsuleNormal skips capsules by a bound (beyond reach, or unable to beat the best score so
// far): weight and normal must stay those of the plain scan over every capsule, bit for bit.
// A dense straight plunge (a capsule every 0.024 mm, a 250 Hz device) and a wobbly one with
// varying radius (some smaller than the band), with points around the cut.
TEST(SurfaceShading, CapsuleNormalSkipsOnlyWhatThePlainScanWouldNotPick) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const bool wobble : {false, true}) {
    SurfaceShading shading;
    core::Vec3 at{20.0, 1.0, -3.0};
    for (int i = 0; i < 600; ++i) {
      core::Capsule c{at, {at[0] - 0.024, at[1], at[2]}, 2.0};
      if (wobble) {
        c.b = {at[0] - 0.024 + 0.01 * u(rng), at[1] + 0.01 * u(rng), at[2] + 0.01 * u(rng)};
        c.radius = i % 50 == 0 ? 0.04 : 2.0 + 0.3 * u(rng);
      }
      shading.addCapsule(c);
      at = c.b;
    }
    std::size_t hit = 0;
    for (int n = 0; n < 4000; ++n) {
      const double ang = M_PI * u(rng), rad = 2.0 + 0.6 * u(rng);
      const double x[3] = {20.0 - 15.0 * (0.5 + 0.5 * u(rng)) - 0.2, 1.0 + rad * std::cos(ang),
                           -3.0 + rad * std::sin(ang)};
      // The plain scan (surface_shading.cpp before the bound, no root: no least band).
      double best = -1.0, bestW = 0.0, want[3] = {0.0, 0.0, 0.0};
      for (const core::Capsule& c : shading.capsules()) {
        const double band = c.radius * render::kSphereBand + render::kSphereBandMm;
        const double reach = c.radius + 2.0 * band;
        double ab[3], ax[3], len2 = 0.0, t = 0.0;
        for (int k = 0; k < 3; ++k) {
          ab[k] = c.b[k] - c.a[k];
          ax[k] = x[k] - c.a[k];
          len2 += ab[k] * ab[k];
          t += ab[k] * ax[k];
        }
        t = len2 > 0.0 ? std::clamp(t / len2, 0.0, 1.0) : 0.0;
        double d[3], dist2 = 0.0;
        for (int k = 0; k < 3; ++k) {
          d[k] = c.a[k] + t * ab[k] - x[k];
          dist2 += d[k] * d[k];
        }
        if (dist2 > reach * reach || dist2 < 1e-18) continue;
        const double dist = std::sqrt(dist2);
        const double w = std::clamp((reach - dist) / band, 0.0, 1.0);
        const double score = w + dist / c.radius;
        if (score > best) {
          best = score;
          bestW = w;
          for (int k = 0; k < 3; ++k) want[k] = d[k] / dist;
        }
      }
      double got[3] = {0.0, 0.0, 0.0};
      const double w = shading.capsuleNormal(x, got);
      ASSERT_EQ(w, best < 0.0 ? 0.0 : bestW) << n;
      for (int k = 0; k < 3; ++k) ASSERT_EQ(got[k], want[k]) << n;
      hit += best >= 0.0 ? 1 : 0;
    }
    EXPECT_GT(hit, 1000u);  // most points are near the cut
  }
}

/// A triangle exposed by erosion (not on the mesh boundary) in z = 0 of root 0: corners
/// (0,0,0), (1,0,0), (0,1,0), face normal (0,0,1).
core::VisibleTriangle cutTriangle() {
  core::VisibleTriangle t;
  t.root = 0;
  t.corners = {core::Vec3{0, 0, 0}, core::Vec3{1, 0, 0}, core::Vec3{0, 1, 0}};
  t.onBoundary = false;
  return t;
}

TEST(SurfaceShading, CutTriangleWithoutCapsulesKeepsItsFaceNormal) {
  const core::HierarchicalMesh mesh = cube(5);
  SurfaceShading shading;
  shading.setRoots(mesh);
  shading.beginRoot(0);
  float out[9];
  shading.cornerNormals(cutTriangle(), out);
  for (int k = 0; k < 3; ++k) expectNormal(&out[3 * k], 0.0, 0.0, 1.0);
}

TEST(SurfaceShading, CutCornersBlendTowardsTheCapsuleNormal) {
  // The band is at least the root's deepest sub-tet: cube12's longest root edge is a face
  // diagonal, 10 sqrt 2; with dMax 5 that is 10 sqrt 2 / 32 = 0.4419 mm > 2 * 0.12 + 0.05.
  const core::HierarchicalMesh mesh = cube(5);
  SurfaceShading shading;
  shading.setRoots(mesh);
  core::Capsule c;
  c.a = c.b = {0.0, 2.4, 0.0};
  c.radius = 2.0;
  shading.addCapsule(c);
  shading.beginRoot(0);
  float out[9];
  shading.cornerNormals(cutTriangle(), out);
  const double band = 10.0 * std::sqrt(2.0) / 32.0;
  const double reach = 2.0 + 2.0 * band;
  // Corner (0,0,0): 2.4 from the centre, (reach - 2.4) / band = 1.095 -> weight 1: (0,1,0).
  expectNormal(&out[0], 0.0, 1.0, 0.0);
  // Corner (1,0,0): 2.6 from the centre, weight w = (reach - 2.6) / band = 0.642, capsule normal
  // (-1, 2.4, 0) / 2.6; blended (1 - w) (0,0,1) + w (-1, 2.4, 0) / 2.6, then normalized.
  const double w = (reach - 2.6) / band;
  const double b[3] = {-w / 2.6, w * 2.4 / 2.6, 1.0 - w};
  const double l = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  expectNormal(&out[3], b[0] / l, b[1] / l, b[2] / l);
  // Corner (0,1,0): 1.4 from the centre, inside: weight 1, (0,1,0).
  expectNormal(&out[6], 0.0, 1.0, 0.0);

  // dMax 8: the deepest sub-tet (10 sqrt 2 / 256 = 0.055 mm) is below the capsule's own band,
  // 2 * 0.12 + 0.05 = 0.29 mm, so that one counts: reach 2.58. Corner (0,0,0) now weighs
  // (2.58 - 2.4) / 0.29 = 0.621: (0, w, 1 - w) normalized; corner (1,0,0) is past the reach
  // and keeps the face normal; corner (0,1,0) is still inside.
  const core::HierarchicalMesh fine = cube(8);
  SurfaceShading fineShading;
  fineShading.setRoots(fine);
  fineShading.addCapsule(c);
  fineShading.beginRoot(0);
  fineShading.cornerNormals(cutTriangle(), out);
  const double w0 = 0.18 / 0.29;
  const double l0 = std::sqrt(w0 * w0 + (1.0 - w0) * (1.0 - w0));
  expectNormal(&out[0], 0.0, w0 / l0, (1.0 - w0) / l0);
  expectNormal(&out[3], 0.0, 0.0, 1.0);
  expectNormal(&out[6], 0.0, 1.0, 0.0);
}

TEST(SurfaceShading, CubeBoundaryTrianglesShadeWithTheirFaceAxis) {
  // cube12's faces meet at 90 degrees (> 60): every boundary corner keeps its face's outward
  // axis normal, e.g. (0,0,1) on z = 5, however deep the face is refined.
  core::HierarchicalMesh mesh = cube(5);
  core::Capsule c;
  c.a = {-3.0, -3.0, 5.0};
  c.b = {3.5, 1.0, 4.0};
  c.radius = 2.0;
  (void)mesh.erode(c);  // refines the top face around the stroke
  SurfaceShading shading;
  shading.setRoots(mesh);
  shading.addCapsule(c);
  struct Check final : core::VisibleTriangleSink {
    const SurfaceShading* shading = nullptr;
    std::size_t boundary = 0;
    void add(const core::VisibleTriangle& t) override {
      if (!t.onBoundary) return;
      ++boundary;
      int axis = -1;
      double sign = 0.0;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::abs(t.corners[0][k]) - 5.0) < 1e-12 &&
            t.corners[0][k] == t.corners[1][k] && t.corners[0][k] == t.corners[2][k]) {
          axis = k;
          sign = t.corners[0][k] > 0 ? 1.0 : -1.0;
        }
      }
      ASSERT_GE(axis, 0) << "a boundary triangle off the cube's faces";
      float out[9];
      shading->cornerNormals(t, out);
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(out[3 * k + d], d == axis ? sign : 0.0, kTol);
    }
  } check;
  check.shading = &shading;
  for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
    shading.beginRoot(r);
    mesh.forEachVisibleTriangle(r, core::kAllRenderCells, check);
  }
  EXPECT_GT(check.boundary, 12u);  // the stroke refined the top face into many triangles
}

TEST(SurfaceShading, TriangleOfRootRecoversBarycentricsAndTheBoundary) {
  const core::HierarchicalMesh mesh = cube(5);
  SurfaceShading shading;
  shading.setRoots(mesh);
  const core::TetMesh& roots = mesh.rootMesh();
  const auto& tet = roots.tets[0];
  std::array<core::Vec3, 4> p;
  int apex = -1;  // the slot of the cube's centre (0,0,0): the other three span a cube face
  for (int j = 0; j < 4; ++j) {
    p[j] = roots.point(tet[j]);
    if (p[j] == core::Vec3{0.0, 0.0, 0.0}) apex = j;
  }
  ASSERT_GE(apex, 0);
  int face[3], c = 0;
  for (int j = 0; j < 4; ++j)
    if (j != apex) face[c++] = j;
  // The face's own corners: barycentrics are the unit vectors, the apex weight exactly 0.
  const core::VisibleTriangle onFace =
      shading.triangleOfRoot(0, {p[face[0]].data(), p[face[1]].data(), p[face[2]].data()});
  EXPECT_TRUE(onFace.onBoundary);
  EXPECT_EQ(onFace.root, 0u);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(onFace.bary[k][j], j == face[k] ? 1.0 : 0.0, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(onFace.bary[k][apex], 0.0);
  // Through the centre: on faces shared with neighbours, not on the boundary. The midpoint of
  // two face corners has weights 1/2, 1/2.
  core::Vec3 mid;
  for (int d = 0; d < 3; ++d) mid[d] = 0.5 * (p[face[0]][d] + p[face[1]][d]);
  const core::VisibleTriangle inner =
      shading.triangleOfRoot(0, {p[apex].data(), p[face[0]].data(), mid.data()});
  EXPECT_FALSE(inner.onBoundary);
  EXPECT_NEAR(inner.bary[0][apex], 1.0, 1e-12);
  EXPECT_NEAR(inner.bary[2][face[0]], 0.5, 1e-12);
  EXPECT_NEAR(inner.bary[2][face[1]], 0.5, 1e-12);
}

}  // namespace
}  // namespace tetdrill
