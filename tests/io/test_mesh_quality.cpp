// SPDX-License-Identifier: AGPL-3.0-or-later
// Tet shape measures on tets with known angles, and two independent dihedral computations
// (face normals in minDihedralAngleDeg, edge-orthogonal projections in dihedralHistogram) checked
// against each other on random tets.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "tetdrill/io/bone_mesher.h"

using namespace tetdrill;

namespace {

core::TetMesh oneTet(std::vector<double> points) {
  core::TetMesh m;
  m.points = std::move(points);
  m.tets.push_back({0, 1, 2, 3});
  return m;
}

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace

TEST(MeshQuality, RegularTetHasArccosOneThird) {
  // Alternate corners of a cube: edge sqrt(2), all dihedral angles acos(1/3) = 70.5288 deg.
  const core::TetMesh m = oneTet({1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1});
  EXPECT_NEAR(io::minDihedralAngleDeg(m), deg(std::acos(1.0 / 3.0)), 1e-9);
  EXPECT_NEAR(io::minDihedralAngleDeg(m), 70.5288, 1e-4);
  const auto h = io::dihedralHistogram(m);
  ASSERT_EQ(h.size(), 36u);
  EXPECT_EQ(h[14], 6u);  // [70, 75)
  EXPECT_EQ(std::accumulate(h.begin(), h.end(), std::size_t{0}), 6u);
  EXPECT_NEAR(io::maxRadiusEdgeRatio(m), std::sqrt(6.0) / 4.0, 1e-12);
}

TEST(MeshQuality, RightCornerTetHasNinetyAndArccosOneOverSqrt3) {
  // Corner of a cube: 90 deg at the three axis edges, acos(1/sqrt 3) = 54.7356 deg at the others.
  const core::TetMesh m = oneTet({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
  EXPECT_NEAR(io::minDihedralAngleDeg(m), deg(std::acos(1.0 / std::sqrt(3.0))), 1e-9);
  const auto h = io::dihedralHistogram(m, 5.0);
  EXPECT_EQ(h[10], 3u);  // [50, 55)
  EXPECT_EQ(h[18], 3u);  // [90, 95)
  // Circumcentre (0.5, 0.5, 0.5), radius sqrt(3)/2; shortest edge 1.
  EXPECT_NEAR(io::maxRadiusEdgeRatio(m), std::sqrt(3.0) / 2.0, 1e-12);
}

TEST(MeshQuality, SliverHasSmallAnglesAndLargeRatio) {
  // Square base with the fourth corner lifted by h: dihedral at the base diagonal ~ 2h rad.
  const double h = 1e-3;
  const core::TetMesh m = oneTet({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, h});
  EXPECT_LT(io::minDihedralAngleDeg(m), 0.2);
  EXPECT_GT(io::minDihedralAngleDeg(m), 0.0);
  EXPECT_GT(io::maxRadiusEdgeRatio(m), 0.7);
  // Nearly flat: about 0 deg at the four edges of the square, about 180 at the two diagonals.
  const auto hist = io::dihedralHistogram(m);
  EXPECT_EQ(hist[0], 4u);
  EXPECT_EQ(hist[35], 2u);
}

TEST(MeshQuality, HistogramAndMinimumAgreeOnRandomTets) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<double> p(12);
    for (double& x : p) x = u(rng);
    core::TetMesh m = oneTet(p);
    // Fine bins: the lowest non-empty bin holds the minimum.
    const double bin = 0.01;
    const auto h = io::dihedralHistogram(m, bin);
    std::size_t first = 0;
    while (first < h.size() && h[first] == 0) ++first;
    ASSERT_LT(first, h.size());
    const double minimum = io::minDihedralAngleDeg(m);
    EXPECT_NEAR(minimum, (double(first) + 0.5) * bin, bin) << trial;
    EXPECT_EQ(std::accumulate(h.begin(), h.end(), std::size_t{0}), 6u);
  }
}
