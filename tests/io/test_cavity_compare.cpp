// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill compare`'s measures (io/cavity_compare.h) on cavities whose values are known by hand:
// box-shaped cavities of whole 1 mm cubes in a grid mesh (each cube 6 tets; a root is erased
// when a tiny sphere sits on its centroid at dMax 0), so volumes, overlaps and Dice are sums of
// cubes; a shifted copy has a 95 % Hausdorff distance of the shift.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <string>

#include "phantoms.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/io/cavity_compare.h"
#include "tetdrill/io/mesh_files.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;
using core::Vec3;

// An n^3 grid of 1 mm cubes from the origin, each split into the 6 Kuhn tets of its diagonal.
core::TetMesh cubeGrid(int n) {
  core::TetMesh m;
  auto id = [&](int i, int j, int k) {
    return static_cast<std::uint32_t>((k * (n + 1) + j) * (n + 1) + i);
  };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        m.points.insert(m.points.end(), {double(i), double(j), double(k)});
  static constexpr int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                      {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : kPerm) {
          std::array<int, 3> c{i, j, k};
          std::array<std::uint32_t, 4> t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          m.tets.push_back(t);
        }
  core::validateAndOrient(m, "cube grid");
  return m;
}

// Erases the roots whose centroid lies in [lo, hi) (whole cubes) and writes the remainder.
fs::path drillBox(const core::TetMesh& mesh, const Vec3& lo, const Vec3& hi, const fs::path& file) {
  core::ErosionParams params;
  params.dMax = 0;
  core::HierarchicalMesh hm(mesh, params);
  for (std::size_t r = 0; r < mesh.tets.size(); ++r) {
    Vec3 c{0, 0, 0};
    for (std::uint32_t v : mesh.tets[r])
      for (int a = 0; a < 3; ++a) c[a] += 0.25 * mesh.points[3 * std::size_t{v} + a];
    bool in = true;
    for (int a = 0; a < 3; ++a) in = in && c[a] >= lo[a] && c[a] < hi[a];
    if (in) hm.erode(core::Capsule{c, c, 0.05});
  }
  io::writeSubTetsVtu(hm.remainingSubTets(), file);
  return file;
}

class CavityCompare : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel processes.
    dir = test::freshDir(std::string("cavity_compare_") +
                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    mesh = cubeGrid(10);
  }
  fs::path dir;
  core::TetMesh mesh;
  io::CavityCompareParams params{0.1};
};

TEST_F(CavityCompare, OverlappingBoxesGiveTheHandComputedDiceAndVolumes) {
  // A: 4x4x4 = 64 mm3; B: 5x4x4 = 80 mm3 shifted by 1 in x; both: 3x4x4 = 48 mm3.
  const auto a = drillBox(mesh, {2, 2, 2}, {6, 6, 6}, dir / "a.vtu");
  const auto b = drillBox(mesh, {3, 2, 2}, {8, 6, 6}, dir / "b.vtu");
  const io::CavityComparison c = io::compareCavities(mesh, "grid", a, b, params);
  EXPECT_NEAR(c.volumeAMm3, 64.0, 1e-9);
  EXPECT_NEAR(c.volumeBMm3, 80.0, 1e-9);
  EXPECT_NEAR(c.volumeDifferenceMm3, 16.0, 1e-9);
  EXPECT_NEAR(c.volumeDifferencePercent, 25.0, 1e-9);
  EXPECT_NEAR(c.dice, 2.0 * 48.0 / (64.0 + 80.0), 1e-9);  // whole cubes of 10^3 voxel centres
  EXPECT_EQ(c.voxelsA, 64000u);
  EXPECT_EQ(c.voxelsBoth, 48000u);
  // B's far face is 2 mm from A's surface: the largest distance, but only its face's share.
  EXPECT_NEAR(c.hausdorffMaxMm, 2.0, 0.15);
  ASSERT_TRUE(c.surfaceA);
  EXPECT_GT(c.surfaceA->GetNumberOfPoints(), 1000);
}

TEST_F(CavityCompare, IdenticalCavitiesGiveDiceOneAndNoDistance) {
  const auto a = drillBox(mesh, {2, 3, 1}, {7, 6, 5}, dir / "a.vtu");
  const auto b = drillBox(mesh, {2, 3, 1}, {7, 6, 5}, dir / "b.vtu");
  const io::CavityComparison c = io::compareCavities(mesh, "grid", a, b, params);
  EXPECT_DOUBLE_EQ(c.dice, 1.0);
  EXPECT_DOUBLE_EQ(c.hausdorff95Mm, 0.0);
  EXPECT_DOUBLE_EQ(c.hausdorffMaxMm, 0.0);
  EXPECT_DOUBLE_EQ(c.volumeDifferenceMm3, 0.0);
  EXPECT_NEAR(c.volumeAMm3, 60.0, 1e-9);
}

TEST_F(CavityCompare, AShiftedCavityHasTheShiftAsHausdorff95) {
  const auto a = drillBox(mesh, {2, 2, 2}, {6, 6, 6}, dir / "a.vtu");
  for (int shift : {1, 2}) {
    const auto b = drillBox(mesh, {2.0 + shift, 2, 2}, {6.0 + shift, 6, 6}, dir / "b.vtu");
    const io::CavityComparison c = io::compareCavities(mesh, "grid", a, b, params);
    EXPECT_NEAR(c.hausdorff95Mm, shift, 0.15) << "shift " << shift;
    EXPECT_NEAR(c.dice, (4.0 - shift) / 4.0, 1e-9);
    EXPECT_NEAR(c.volumeDifferenceMm3, 0.0, 1e-9);
  }
}

TEST_F(CavityCompare, RefinedCavitiesVoxelVolumeMatchesTheExactVolume) {
  // Capsule cuts refined to depth 3: the cavity's nodes (the complement of the remaining leaves)
  // against the exact removed volume (the original minus the remaining leaves).
  core::ErosionParams p;
  p.dMax = 3;
  for (int k = 0; k < 2; ++k) {
    core::HierarchicalMesh hm(mesh, p);
    hm.erode(core::Capsule{{1.3, 2.2 + k, 3.1}, {8.2, 6.7, 5.4 + k}, 1.7});
    io::writeSubTetsVtu(hm.remainingSubTets(), dir / (k == 0 ? "a.vtu" : "b.vtu"));
  }
  const io::CavityComparison c =
      io::compareCavities(mesh, "grid", dir / "a.vtu", dir / "b.vtu", params);
  const double h3 = c.voxelMm * c.voxelMm * c.voxelMm;
  EXPECT_NEAR(static_cast<double>(c.voxelsA) * h3, c.volumeAMm3, 0.02 * c.volumeAMm3);
  EXPECT_NEAR(static_cast<double>(c.voxelsB) * h3, c.volumeBMm3, 0.02 * c.volumeBMm3);
  EXPECT_GT(c.dice, 0.5);
  EXPECT_LT(c.dice, 0.95);
  EXPECT_GT(c.hausdorff95Mm, 0.3);
  EXPECT_LT(c.hausdorff95Mm, 1.6);
}

TEST_F(CavityCompare, BadInputIsOneLine) {
  const auto a = drillBox(mesh, {2, 2, 2}, {6, 6, 6}, dir / "a.vtu");
  const auto none = drillBox(mesh, {20, 20, 20}, {21, 21, 21}, dir / "none.vtu");
  const auto expectError = [&](const fs::path& x, const core::TetMesh& m, const std::string& part) {
    try {
      (void)io::compareCavities(m, "grid", a, x, params);
      ADD_FAILURE() << "no error for " << x;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(part), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  expectError(none, mesh, "empty cavity");
  std::ofstream(dir / "text.vtu") << "not xml\n";
  expectError(dir / "text.vtu", mesh, "text.vtu");
  std::ofstream(dir / "b.csv") << "t,x,y,z\n";
  expectError(dir / "b.csv", mesh, "not a .vtu");
  io::writeTetMeshVtu(mesh, dir / "plain.vtu");
  expectError(dir / "plain.vtu", mesh, "not a drilled VTU");
  // Drilled from another original: a grid moved by 0.5 mm.
  core::TetMesh moved = mesh;
  for (std::size_t i = 0; i < moved.points.size(); i += 3) moved.points[i] += 0.5;
  const auto other = drillBox(moved, {2.5, 2, 2}, {6.5, 6, 6}, dir / "other.vtu");
  expectError(other, mesh, "different original");
}

}  // namespace
}  // namespace tetdrill
