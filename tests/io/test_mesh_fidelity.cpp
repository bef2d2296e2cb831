// SPDX-License-Identifier: AGPL-3.0-or-later
// The fidelity measure itself (io/mesh_fidelity.h), independent of the mesher: a partial-volume
// sphere phantom on a rotated, anisotropic grid measured against tet balls built by hand from an
// icosphere (radius exactly known), so the expected distances and volume ratios are analytic:
// the ball of the phantom's radius is within a fraction of a voxel, balls scaled by 0.8 and 1.1
// are 0.2 r and 0.1 r away with volume ratios 0.512 and 1.331.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <utility>

#include "phantoms.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/mesh_fidelity.h"
#include "tetdrill/io/segmentation.h"

using namespace tetdrill;

namespace {

constexpr double kRadius = 7.3;
const core::Vec3 kCentre{1.2, -0.7, 0.4};

// Unit icosphere (subdivided icosahedron, outward triangles).
std::pair<std::vector<core::Vec3>, std::vector<std::array<std::uint32_t, 3>>> icosphere(
    int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<core::Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                               {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                               {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  const auto normalize = [](core::Vec3 p) {
    const double n = std::hypot(p[0], p[1], p[2]);
    return core::Vec3{p[0] / n, p[1] / n, p[2] / n};
  };
  for (auto& p : v) p = normalize(p);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    const auto middle = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize({v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2]}));
      const auto id = static_cast<std::uint32_t>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& tri : f) {
      const std::uint32_t ab = middle(tri[0], tri[1]), bc = middle(tri[1], tri[2]),
                          ca = middle(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  return {v, f};
}

// Ball of radius r about c: one tet per icosphere triangle, joined with the centre (vertex 0).
core::TetMesh ball(const core::Vec3& c, double r) {
  const auto [v, f] = icosphere(4);
  core::TetMesh m;
  m.points = {c[0], c[1], c[2]};
  for (const auto& p : v) {
    for (int a = 0; a < 3; ++a) m.points.push_back(c[a] + r * p[a]);
  }
  for (const auto& tri : f) m.tets.push_back({0, tri[0] + 1, tri[1] + 1, tri[2] + 1});
  core::validateAndOrient(m, "ball");
  return m;
}

// Partial-volume sphere (HU -1000 outside, 1000 inside; 0 HU = the sphere) on a grid rotated 90
// degrees about z with spacing 0.9 x 1.0 x 1.1 mm, centred on the sphere; `cutBelowCentre`
// keeps only the slices at or above the centre (the sphere leaves the field of view).
io::CtVolume spherePhantom(bool cutBelowCentre = false) {
  io::ImageGrid g;
  g.size = {20, 18, cutBelowCentre ? std::size_t{9} : std::size_t{17}};
  g.spacing = {0.9, 1.0, 1.1};
  g.direction = {0, -1, 0, 1, 0, 0, 0, 0, 1};  // i -> +y, j -> -x, k -> +z
  const core::Vec3 mid{(20 - 1) / 2.0, (18 - 1) / 2.0, cutBelowCentre ? 0.0 : 8.0};
  // origin = centre - direction * (spacing .* mid)
  const core::Vec3 d{g.spacing[0] * mid[0], g.spacing[1] * mid[1], g.spacing[2] * mid[2]};
  g.origin = {kCentre[0] + d[1], kCentre[1] - d[0], kCentre[2] - d[2]};
  return test::makePhantom(g, [](const core::Vec3& p) {
    const double x = p[0] - kCentre[0], y = p[1] - kCentre[1], z = p[2] - kCentre[2];
    return x * x + y * y + z * z <= kRadius * kRadius;
  });
}

double boneVolume(const io::CtVolume& ct) {
  io::SegmentationParams p;
  p.lowerHu = 0.0;
  const io::LabelMap labels = io::segmentBone(ct, p);
  return double(labels.boneVoxels) * labels.voxelVolume();
}

double distanceFromCentre(const core::Vec3& p) {
  return std::hypot(p[0] - kCentre[0], p[1] - kCentre[1], p[2] - kCentre[2]);
}

}  // namespace

TEST(MeshFidelity, PhantomGridIsCentredOnTheSphere) {
  const io::CtVolume ct = spherePhantom();
  const core::Vec3 c = ct.toPhysical({9.5, 8.5, 8.0});
  EXPECT_NEAR(distanceFromCentre(c), 0.0, 1e-9);
  // Voxel count at 50 % partial volume ~ the analytic volume.
  EXPECT_NEAR(boneVolume(ct) / (4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3)), 1.0, 0.02);
}

TEST(MeshFidelity, BallOfThePhantomRadiusLiesOnTheIsoSurface) {
  const io::CtVolume ct = spherePhantom();
  const core::TetMesh m = ball(kCentre, kRadius);
  const io::FidelityReport f = io::measureFidelity(ct, 0.0, m, boneVolume(ct));
  EXPECT_NEAR(f.meanSpacingMm, 1.0, 1e-12);
  EXPECT_GT(f.isoTriangles, 1000u);
  EXPECT_GT(f.isoToMesh.samples, 500u);
  EXPECT_EQ(f.meshToIso.samples, m.numPoints() - 1);  // all boundary vertices, not the centre
  EXPECT_LT(f.isoToMesh.mean, 0.1);
  EXPECT_LT(f.isoToMesh.p95, 0.2);
  EXPECT_LT(f.isoToMesh.max, 0.4);
  EXPECT_LE(f.isoToMesh.p95, f.isoToMesh.max);
  EXPECT_LT(f.meshToIso.mean, 0.1);
  EXPECT_LT(f.meshToIso.max, 0.4);
  EXPECT_EQ(f.isoToMesh.fractionBeyondVoxel, 0.0);
  EXPECT_NEAR(f.meshVolumeMm3, core::totalVolume(m), 1e-9);
  EXPECT_NEAR(f.volumeRatio, 1.0, 0.03);
}

TEST(MeshFidelity, MeasureSeesShrunkAndGrownMeshes) {
  // Same ball scaled about the sphere's centre: every iso vertex is |1 - s| r from it.
  const io::CtVolume ct = spherePhantom();
  const double voxels = boneVolume(ct);
  const double unscaled = io::measureFidelity(ct, 0.0, ball(kCentre, kRadius), voxels).volumeRatio;
  for (const double s : {0.8, 1.1}) {
    const io::FidelityReport f = io::measureFidelity(ct, 0.0, ball(kCentre, s * kRadius), voxels);
    const double expected = std::abs(1.0 - s) * kRadius;  // 1.46 and 0.73 mm
    EXPECT_NEAR(f.isoToMesh.mean, expected, 0.12) << s;
    EXPECT_NEAR(f.meshToIso.mean, expected, 0.12) << s;
    EXPECT_NEAR(f.isoToMesh.max, expected, 0.4) << s;
    EXPECT_NEAR(f.volumeRatio, s * s * s * unscaled, 1e-6) << s;
    // The farthest iso vertex lies on the phantom's sphere.
    EXPECT_NEAR(distanceFromCentre(f.isoToMesh.maxAt), kRadius, 0.4) << s;
    EXPECT_NEAR(distanceFromCentre(f.meshToIso.maxAt), s * kRadius, 1e-6) << s;
    if (s < 1.0) {
      EXPECT_GT(f.isoToMesh.fractionBeyondVoxel, 0.99);  // 1.46 mm > the 1 mm mean spacing
    } else {
      EXPECT_LT(f.isoToMesh.fractionBeyondVoxel, 0.01);  // 0.73 mm < 1 mm
    }
  }
}

TEST(MeshFidelity, MeshToIsoSkipsVerticesBeyondTheFieldOfView) {
  // The CT holds the upper half of the sphere: mesh vertices below its first slice centre (less
  // 1e-3 voxel) are not compared, since the iso-surface is open there.
  const io::CtVolume ct = spherePhantom(true);
  const core::TetMesh m = ball(kCentre, kRadius);
  std::size_t inside = 0;
  for (std::uint32_t v = 1; v < m.numPoints(); ++v) {
    const core::Vec3 q = ct.toIndex(m.point(v));
    bool in = true;
    for (int a = 0; a < 3; ++a) {
      in = in && q[a] >= -1e-3 && q[a] <= double(ct.size[a] - 1) + 1e-3;
    }
    inside += in ? 1 : 0;
  }
  const io::FidelityReport f = io::measureFidelity(ct, 0.0, m, boneVolume(ct));
  ASSERT_GT(inside, 100u);
  ASSERT_LT(inside, m.numPoints() - 100);
  EXPECT_EQ(f.meshToIso.samples, inside);
  EXPECT_LT(f.meshToIso.mean, 0.1);
  EXPECT_LT(f.isoToMesh.mean, 0.1);
}

TEST(MeshFidelity, RejectsAnEmptyMeshAndACtWithoutSurface) {
  const io::CtVolume ct = spherePhantom();
  EXPECT_THROW(io::measureFidelity(ct, 0.0, core::TetMesh{}, 1.0), InputError);
  EXPECT_THROW(io::measureFidelity(ct, 5000.0, ball(kCentre, kRadius), 1.0), InputError);
}
