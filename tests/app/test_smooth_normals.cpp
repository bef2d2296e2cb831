// SPDX-License-Identifier: AGPL-3.0-or-later
// The shading normals of an incrementally updated BoneScene (issue 16: "the smooth surface of a
// reopened session equals that of the live one"): after random strokes, a cube12 stroke in short
// steps and a device session, every shown triangle's corner positions AND normals equal those of
// a scene built from scratch from the same mesh and capsules, bit for bit, with smooth cuts and
// with exact faces. (The other equality tests compare positions only.) Label `render`.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../core/oracle_geometry.h"
#include "device_scenes.h"
#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/step_surface_scene.h"

namespace tetdrill {
namespace {

using TriBits = test::TriangleBits;
using test::triangleBits;

/// How an incremental scene differs from a from-scratch one.
struct NormalDiff {
  std::size_t triangles = 0;        ///< shown by the incremental scene
  std::size_t positionsDiffer = 0;  ///< triangles with no equal positions in the other scene
  std::size_t normalsDiffer = 0;    ///< triangles with equal positions but other normals
  double maxAngleDeg = 0.0;         ///< the largest angle between paired corner normals
  [[nodiscard]] bool equal() const { return positionsDiffer == 0 && normalsDiffer == 0; }
};

std::string describe(const NormalDiff& d) {
  return std::to_string(d.normalsDiffer) + " of " + std::to_string(d.triangles) +
         " triangles with other normals (largest angle " + std::to_string(d.maxAngleDeg) +
         " deg), " + std::to_string(d.positionsDiffer) + " with other positions";
}

float bitsFloat(std::uint32_t b) {
  float f = 0.0f;
  std::memcpy(&f, &b, 4);
  return f;
}

/// Pairs the triangles of both scenes by their positions (sorted, so equal positions pair in
/// order) and compares their normals.
NormalDiff compareScenes(const render::BoneScene& scene, const render::BoneScene& full) {
  std::vector<TriBits> a, b;
  for (const test::ShownTriangle& t : test::shownTriangles(scene)) a.push_back(triangleBits(t));
  for (const test::ShownTriangle& t : test::shownTriangles(full)) b.push_back(triangleBits(t));
  auto posKey = [](const TriBits& t) {
    std::array<std::uint32_t, 9> k{};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) k[3 * c + d] = t[6 * c + d];
    return k;
  };
  auto byPos = [&](const TriBits& x, const TriBits& y) {
    const auto kx = posKey(x), ky = posKey(y);
    return kx != ky ? kx < ky : x < y;
  };
  std::sort(a.begin(), a.end(), byPos);
  std::sort(b.begin(), b.end(), byPos);
  NormalDiff d;
  d.triangles = a.size();
  std::size_t j = 0;
  for (const TriBits& t : a) {
    while (j < b.size() && posKey(b[j]) < posKey(t)) ++j;
    if (j == b.size() || posKey(b[j]) != posKey(t)) {
      ++d.positionsDiffer;
      continue;
    }
    const TriBits& u = b[j++];
    if (t == u) continue;
    ++d.normalsDiffer;
    for (int c = 0; c < 3; ++c) {
      double dot = 0.0, la = 0.0, lb = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double x = bitsFloat(t[6 * c + 3 + k]), y = bitsFloat(u[6 * c + 3 + k]);
        dot += x * y;
        la += x * x;
        lb += y * y;
      }
      const double cosA = la > 0.0 && lb > 0.0 ? dot / std::sqrt(la * lb) : 1.0;
      d.maxAngleDeg =
          std::max(d.maxAngleDeg, std::acos(std::clamp(cosA, -1.0, 1.0)) * 180.0 / M_PI);
    }
  }
  if (b.size() > a.size()) d.positionsDiffer += b.size() - a.size();
  return d;
}

/// With TETDRILL_NORMALS_PNG set to a folder: writes NAME-live.png (the incremental scene),
/// NAME-reopened.png (from scratch) and NAME-diff.png (their difference, times 8), iso view.
void writeImages(render::BoneScene& live, render::BoneScene& full, const std::string& name) {
  const char* dir = std::getenv("TETDRILL_NORMALS_PNG");
  if (dir == nullptr || *dir == 0) return;
  const std::filesystem::path folder(dir);
  live.applyCamera(render::CameraPreset::kIso);
  full.applyCamera(render::CameraPreset::kIso);
  const render::RgbImage a = render::renderOffscreen(live, 1000, 800);
  const render::RgbImage b = render::renderOffscreen(full, 1000, 800);
  render::writePng(a, folder / (name + "-live.png"));
  render::writePng(b, folder / (name + "-reopened.png"));
  render::RgbImage d = a;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < d.rgb.size() && i < b.rgb.size(); ++i) {
    const int v = std::abs(int{a.rgb[i]} - int{b.rgb[i]});
    differ += v != 0 ? 1 : 0;
    d.rgb[i] = static_cast<std::uint8_t>(std::min(255, 8 * v));
  }
  render::writePng(d, folder / (name + "-diff.png"));
  std::printf("%s: %zu of %zu colour values differ\n", name.c_str(), differ, d.rgb.size());
}

/// Applies `path` to a scene of `mesh` (smooth cuts or exact faces), updating after every
/// `perUpdate` capsules (0: the pattern of 1 and 2 of the position test, test_render.cpp), and
/// compares with a from-scratch scene at the end (images of both: `imageName`, writeImages).
NormalDiff incrementalVsScratch(core::HierarchicalMesh mesh, const std::vector<core::Capsule>& path,
                                bool smooth, std::size_t perUpdate,
                                const std::string& imageName = {}) {
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  scene.setMesh(mesh, 2);
  test::PendingChanges pending;
  for (std::size_t i = 0; i < path.size(); ++i) {
    test::erodeStep(mesh, path[i], pending, {&scene});
    const bool wait = perUpdate == 0 ? i % 3 == 1 : (i + 1) % perUpdate != 0;
    if (wait && i + 1 != path.size()) continue;
    test::updateScenes(mesh, pending, {&scene});
  }
  render::BoneScene full;
  test::buildFromScratch(full, scene, mesh, 2);
  const NormalDiff d = compareScenes(scene, full);
  if (!imageName.empty()) writeImages(scene, full, imageName);
  return d;
}

/// A device session on cube12 as test_render.cpp's DeviceSessionSmoothCutEqualsFromScratch runs
/// it (the step surfaces merged every `frameSteps` collision steps, BoneScene::updateCellsFrom).
NormalDiff deviceVsScratch(bool smooth, int frameSteps) {
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  render::BoneScene full;
  test::runCube12DeviceSession(scene, frameSteps, 256,
                               [&](const core::HierarchicalMesh& finalMesh) {
                                 test::buildFromScratch(full, scene, finalMesh, 2);
                               });
  EXPECT_GT(scene.erodedCapsuleCount(), 20u);
  return compareScenes(scene, full);
}

class IncrementalNormals : public ::testing::TestWithParam<bool> {};

TEST_P(IncrementalNormals, RandomStrokesEqualFromScratch) {
  const bool smooth = GetParam();
  for (const std::uint32_t seed : {7u, 31u, 4242u}) {
    core::ErosionParams params;
    params.dMax = 4;
    const core::HierarchicalMesh mesh(
        oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed), params);
    const std::vector<core::Capsule> path =
        oracle::randomCapsules(18, {0, 0, 5}, {12, 12, 8}, 0.5, 0.4, 1.8, 2.5, seed);
    for (const std::size_t perUpdate : {std::size_t{0}, std::size_t{1}, std::size_t{3}}) {
      const NormalDiff d = incrementalVsScratch(mesh, path, smooth, perUpdate);
      EXPECT_GT(d.triangles, 500u);
      EXPECT_TRUE(d.equal()) << "seed " << seed << ", per update " << perUpdate << ": "
                             << describe(d);
    }
  }
}

TEST_P(IncrementalNormals, Cube12StrokeEqualsFromScratch) {
  const bool smooth = GetParam();
  const NormalDiff d = incrementalVsScratch(test::cube(5), test::cube12GrooveStroke(), smooth, 1,
                                            smooth ? "cube12-stroke" : "cube12-stroke-exact");
  EXPECT_GT(d.triangles, 1000u);
  EXPECT_TRUE(d.equal()) << describe(d);
}

TEST_P(IncrementalNormals, DeviceSessionEqualsFromScratch) {
  for (const int frameSteps : {1, 8}) {
    const NormalDiff d = deviceVsScratch(GetParam(), frameSteps);
    EXPECT_GT(d.triangles, 1000u);
    EXPECT_TRUE(d.equal()) << "frame steps " << frameSteps << ": " << describe(d);
  }
}

INSTANTIATE_TEST_SUITE_P(Smooth, IncrementalNormals, ::testing::Values(true),
                         [](const ::testing::TestParamInfo<bool>&) {
                           return std::string("Smooth");
                         });

// Exact faces: the same cause as for smooth cuts (a new capsule changes the capsule normal of cut
// corners within SurfaceShading::normalReach in cells it does not erode). Before the exact faces
// kept a per-corner normal memo (ChunkedSurface::exactCorners, on e7da76e): cube12 stroke 1,246 of
// 3,356 triangles with other normals (up to 95 degrees), random strokes 704 to 1,768 of 9,681 to
// 14,477, the device session 712 / 782 of 2,295.
INSTANTIATE_TEST_SUITE_P(ExactFaces, IncrementalNormals, ::testing::Values(false),
                         [](const ::testing::TestParamInfo<bool>&) {
                           return std::string("ExactFaces");
                         });

}  // namespace
}  // namespace tetdrill
