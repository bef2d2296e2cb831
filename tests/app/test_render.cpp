// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill_render: baselines of the paper's cube before/after a known stroke, incremental update
// against a full rebuild, the drill, sessions and input loading. Label `render`: these run with
// DISPLAY unset (no_display.cpp), so every picture comes from the headless backend.
#include <gtest/gtest.h>

#include <vtkActor.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "../core/oracle_geometry.h"
#include "device_scenes.h"
#include "image_compare.h"
#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/session.h"
#include "tetdrill/render/step_surface_scene.h"

namespace tetdrill {
namespace {

constexpr int kW = 400;
constexpr int kH = 300;

using test::cube;
using test::knownStroke;

TEST(CameraPreset, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(render::parseCameraPreset("iso"), render::CameraPreset::kIso);
  EXPECT_EQ(render::parseCameraPreset("left"), render::CameraPreset::kLeft);
  EXPECT_EQ(render::parseCameraPreset("bottom"), render::CameraPreset::kBottom);
  try {
    (void)render::parseCameraPreset("sideways");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    // The library names its parameter, not a command-line flag (issue 15).
    EXPECT_EQ(std::string(e.what()).rfind("camera", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("sideways"), std::string::npos);
  }
  try {
    (void)render::parseCameraPreset("sideways", "--camera");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--camera", 0), 0u) << e.what();
  }
}

TEST(BoneScene, CubeSurfaceHasTwelveTrianglesAndSmoothedNormals) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  scene.setMesh(mesh, 1000);  // one chunk
  EXPECT_EQ(scene.triangleCount(), 12u);
  const auto b = scene.bounds();
  EXPECT_DOUBLE_EQ(b[0], -5.0);
  EXPECT_DOUBLE_EQ(b[5], 5.0);
  // Every chunk's poly data carries point normals, and the cube's 90 degree edges stay sharp:
  // every normal is one of the six axis directions.
  std::size_t points = 0;
  for (vtkProp* p : scene.surfaceProps()) {
    auto* actor = vtkActor::SafeDownCast(p);
    ASSERT_NE(actor, nullptr);
    vtkPolyData* pd = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput());
    ASSERT_NE(pd, nullptr);
    vtkDataArray* n = pd->GetPointData()->GetNormals();
    ASSERT_NE(n, nullptr);
    for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
      double v[3];
      n->GetTuple(i, v);
      EXPECT_NEAR(std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]), 1.0, 1e-6);
    }
    points += static_cast<std::size_t>(pd->GetNumberOfPoints());
  }
  EXPECT_EQ(points, 36u);
}

TEST(SmoothedSurface, GentleFoldIsSmoothedSharpFoldIsKept) {
  // Two triangles sharing the edge (0,0,0)-(1,0,0), folded by `angle` degrees.
  auto fold = [](double angleDeg) {
    const double a = angleDeg * M_PI / 180.0;
    core::SurfaceMesh s;
    s.points = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -std::cos(a), std::sin(a)};
    s.triangles = {{0, 1, 2}, {1, 0, 3}};
    return render::smoothedSurface(s);
  };
  // Corner 0 (triangle 0) and corner 4 (triangle 1) are both the point (0,0,0).
  auto normalAt = [](vtkPolyData* pd, vtkIdType i) {
    double v[3];
    pd->GetPointData()->GetNormals()->GetTuple(i, v);
    return std::array<double, 3>{v[0], v[1], v[2]};
  };
  auto gentle = fold(30.0);
  EXPECT_EQ(gentle->GetNumberOfPoints(), 6);
  const auto g0 = normalAt(gentle, 0), g4 = normalAt(gentle, 4);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(g0[k], g4[k], 1e-6);
  EXPECT_GT(std::abs(g0[1]), 0.1);  // tilted between the two faces, not either face's normal
  auto sharp = fold(90.0);
  const auto s0 = normalAt(sharp, 0), s4 = normalAt(sharp, 4);
  EXPECT_NEAR(s0[2], 1.0, 1e-6);  // triangle 0 lies in z = 0: its own normal
  EXPECT_LT(s0[0] * s4[0] + s0[1] * s4[1] + s0[2] * s4[2], 0.1);
}

TEST(BoneScene, IncrementalUpdateMatchesFullRebuild) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene incremental;
  // The exact faces: with smooth cuts every root of cube12 is within the stroke's reach.
  incremental.setSmoothCuts(false);
  incremental.setMesh(mesh, 2);  // several chunks, so that only some are rebuilt
  render::BoneScene full;
  full.setSmoothCuts(false);
  const std::vector<std::uint32_t> changed = knownStroke(mesh, {&incremental, &full});
  ASSERT_FALSE(changed.empty());
  const render::SurfaceUpdateInfo info = incremental.updateRoots(mesh, changed);
  EXPECT_GT(info.rebuiltChunks, 0u);
  EXPECT_LT(info.rebuiltChunks, incremental.surfaceProps().size());
  full.setMesh(mesh, 2);
  EXPECT_EQ(incremental.triangleCount(), full.triangleCount());
  EXPECT_EQ(incremental.triangleCount(), mesh.visibleSurface().triangles.size());
  EXPECT_GT(incremental.triangleCount(), 12u);

  incremental.applyCamera(render::CameraPreset::kIso);
  full.applyCamera(render::CameraPreset::kIso);
  const auto a = render::renderOffscreen(incremental, kW, kH);
  const auto f = render::renderOffscreen(full, kW, kH);
  const test::ImageDiff d = test::diffImages(a, f);
  ASSERT_TRUE(d.sameSize);
  EXPECT_LT(d.meanAbs, 0.05);
}

/// Every triangle the scene's chunks hold (corner coordinates rounded to 1e-4 mm, sorted per
/// triangle so that the comparison is about the surface, not the corner order), checking on the
/// way that each chunk's poly data is well formed: ids in range, one unit normal per point.
/// A triangle as a comparable key: corners rounded to 1e-4 mm and sorted.
std::array<double, 9> triangleKey(std::array<std::array<double, 3>, 3> c) {
  for (auto& p : c)
    for (double& x : p) x = std::round(x * 1e4) / 1e4;
  std::sort(c.begin(), c.end());
  std::array<double, 9> t{};
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d) t[3 * k + d] = c[k][d];
  return t;
}

std::vector<std::array<double, 9>> sceneTriangles(const render::BoneScene& scene) {
  std::vector<std::array<double, 9>> out;
  for (vtkProp* prop : scene.surfaceProps()) {
    auto* actor = vtkActor::SafeDownCast(prop);
    vtkPolyData* pd = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInputDataObject(0, 0));
    if (pd == nullptr || pd->GetNumberOfPolys() == 0) continue;
    const vtkIdType np = pd->GetNumberOfPoints();
    vtkDataArray* normals = pd->GetPointData()->GetNormals();
    EXPECT_NE(normals, nullptr);
    if (normals == nullptr) return out;
    EXPECT_EQ(normals->GetNumberOfTuples(), np);
    for (vtkIdType i = 0; i < np; ++i) {
      double n[3];
      normals->GetTuple(i, n);
      EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-4);
    }
    vtkCellArray* polys = pd->GetPolys();
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(count, ids);) {
      EXPECT_EQ(count, 3);
      std::array<std::array<double, 3>, 3> c{};
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(ids[k], 0);
        EXPECT_LT(ids[k], np);
        if (ids[k] < 0 || ids[k] >= np) return out;
        pd->GetPoint(ids[k], c[static_cast<std::size_t>(k)].data());
      }
      out.push_back(triangleKey(c));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::array<double, 9>> meshTriangles(const core::HierarchicalMesh& mesh) {
  const core::SurfaceMesh s = mesh.visibleSurface();
  std::vector<std::array<double, 9>> out;
  for (const auto& tri : s.triangles) {
    std::array<std::array<double, 3>, 3> c{};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[k][d] = static_cast<float>(s.points[3 * tri[k] + d]);
    out.push_back(triangleKey(c));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The incremental path (changed cells of changed roots, chunks re-assembled in place, grown and
// shrunk, split when large) against the slow truth after every step: the scene shows exactly
// the mesh's visible surface (core::visibleSurface, checked by the core oracles).
TEST(BoneScene, EveryStepShowsExactlyTheVisibleSurface) {
  core::ErosionParams params;
  params.dMax = 4;
  core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, 11),
                              params);
  render::BoneScene scene;
  scene.setSmoothCuts(false);  // the exact faces (the smooth cut: SmoothCutIncrementalEqualsFull)
  scene.setMesh(mesh, 3);
  ASSERT_EQ(sceneTriangles(scene), meshTriangles(mesh));
  // Strokes across the top (z = 8), deeper and back: chunks grow (refinement) and shrink
  // (material and refined faces removed), and large ones split.
  const std::vector<core::Capsule> path =
      oracle::randomCapsules(14, {0, 0, 6}, {12, 12, 8}, 0.5, 0.6, 1.6, 3.0, 2024);
  std::size_t steps = 0;
  for (const core::Capsule& c : path) {
    const core::StepResult r = mesh.erode(c);
    if (r.changedRoots.empty()) continue;
    scene.addErodedCapsule(c);
    scene.updateRoots(mesh, r.changedRoots, r.changedCells);
    ++steps;
    const auto shown = sceneTriangles(scene);
    const auto truth = meshTriangles(mesh);
    ASSERT_EQ(shown.size(), truth.size()) << "after step " << steps;
    ASSERT_EQ(shown, truth) << "after step " << steps;
  }
  EXPECT_GE(steps, 8U);
  EXPECT_EQ(scene.triangleCount(), mesh.visibleSurface().triangles.size());
}

// Smooth cut surfaces (issue 16): the corners move by a rule of each corner alone, so the
// incremental path shows exactly what a full rebuild with the same capsules shows; and the cut
// did move (off the exact faces), the original surface away from it did not.
TEST(BoneScene, SmoothCutIncrementalEqualsFull) {
  core::ErosionParams params;
  params.dMax = 4;
  core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, 11),
                              params);
  render::BoneScene scene;
  ASSERT_TRUE(scene.smoothCuts());  // the default
  scene.setMesh(mesh, 3);
  const std::vector<core::Capsule> path =
      oracle::randomCapsules(14, {0, 0, 6}, {12, 12, 8}, 0.5, 0.6, 1.6, 3.0, 2024);
  for (const core::Capsule& c : path) {
    const core::StepResult r = mesh.erode(c);
    if (r.changedRoots.empty()) continue;
    scene.addErodedCapsule(c);
    scene.updateRoots(mesh, r.changedRoots, r.changedCells);
  }
  render::BoneScene full;
  test::buildFromScratch(full, scene, mesh, 3);
  const auto shown = sceneTriangles(scene);
  EXPECT_EQ(shown, sceneTriangles(full));
  const auto exact = meshTriangles(mesh);
  ASSERT_EQ(shown.size(), exact.size());
  std::vector<std::array<double, 9>> common;
  std::set_intersection(shown.begin(), shown.end(), exact.begin(), exact.end(),
                        std::back_inserter(common));
  EXPECT_LT(common.size(), exact.size() / 2);  // the cut moved (most triangles are the cut's)
  // The bottom (z = 0), far from every capsule, did not move.
  auto bottom = [](const std::vector<std::array<double, 9>>& tris) {
    return std::count_if(tris.begin(), tris.end(),
                         [](const auto& t) { return t[2] == 0 && t[5] == 0 && t[8] == 0; });
  };
  EXPECT_GT(bottom(exact), 0);
  EXPECT_EQ(bottom(shown), bottom(exact));
  EXPECT_EQ(bottom(common), bottom(exact));
}

// The per-corner cache of the smooth cut (ChunkedSurface::invalidateSmooth): after random
// strokes (several seeds, spheres and capsules, one to three capsules per update) the shown
// positions equal a from-scratch scene's bit for bit.
TEST(BoneScene, SmoothCutCacheEqualsFromScratchAfterRandomStrokes) {
  for (const std::uint32_t seed : {7u, 31u, 4242u}) {
    core::ErosionParams params;
    params.dMax = 4;
    core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed),
                                params);
    render::BoneScene scene;
    scene.setMesh(mesh, 2);
    const std::vector<core::Capsule> path =
        oracle::randomCapsules(18, {0, 0, 5}, {12, 12, 8}, 0.5, 0.4, 1.8, 2.5, seed);
    test::PendingChanges pending;
    for (std::size_t i = 0; i < path.size(); ++i) {
      test::erodeStep(mesh, path[i], pending, {&scene});
      if (i % 3 == 1) continue;  // some updates carry two capsules
      test::updateScenes(mesh, pending, {&scene});
    }
    test::updateScenes(mesh, pending, {&scene});
    render::BoneScene full;
    test::buildFromScratch(full, scene, mesh, 2);
    const auto shown = sceneTriangles(scene);
    EXPECT_EQ(shown, sceneTriangles(full)) << "seed " << seed;
    EXPECT_EQ(shown.size(), meshTriangles(mesh).size());
  }
}

/// Every triangle the scene's chunks show, bit for bit: the 9 floats the mapper gets (corners
/// sorted per triangle), as raw bits, sorted.
std::vector<std::array<std::uint32_t, 9>> sceneBits(const render::BoneScene& scene) {
  std::vector<std::array<std::uint32_t, 9>> out;
  for (const auto& corners : test::shownCorners(scene)) {
    std::array<std::array<std::uint32_t, 3>, 3> c{};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        std::memcpy(&c[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)],
                    &corners[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)], 4);
    std::sort(c.begin(), c.end());
    std::array<std::uint32_t, 9> t{};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) t[3 * k + d] = c[k][d];
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// A device session on cube12 (a plunge, a slide at depth, back up) through the haptics
/// Simulator, its step surfaces merged and applied every `frameSteps` collision steps as
/// DeviceDrill does (BoneScene::updateCellsFrom, the mesh never read); a queue of `capacity`
/// entries (small: entries are dropped and owed). Returns the scene's surface bits and those
/// of a from-scratch scene of the final mesh with the same capsules.
struct DeviceRun {
  std::vector<std::array<std::uint32_t, 9>> shown, full;
  std::size_t capsules = 0, dropped = 0, stale = 0, projections = 0, shadedCorners = 0;
};
DeviceRun runDeviceSession(int frameSteps, std::size_t capacity, double guardSlack) {
  render::BoneScene scene;
  scene.setSmoothGuardSlack(guardSlack);
  DeviceRun out;
  const haptics::SimulationStats st = test::runCube12DeviceSession(
      scene, frameSteps, capacity, [&](const core::HierarchicalMesh& finalMesh) {
        render::BoneScene full;
        test::buildFromScratch(full, scene, finalMesh, 2);
        out.full = sceneBits(full);
      });
  out.dropped = st.surfacesDropped;
  out.capsules = scene.erodedCapsuleCount();
  out.stale = scene.staleSmoothCells();
  out.projections = scene.smoothProjections();
  out.shown = sceneBits(scene);
  return out;
}

// A device session's smooth cut (the GUI default) goes through the same per-corner cache as the
// mouse: its surface equals a from-scratch scene's bit for bit, applied per step, per GUI frame
// (merged entries), and with a tiny queue (dropped entries owed to later ones). The check can
// fail: guards 0.05 mm too small leave stale corners.
TEST(BoneScene, DeviceSessionSmoothCutEqualsFromScratchBitForBit) {
  struct Case {
    int frameSteps;
    std::size_t capacity;
  };
  for (const Case c : {Case{1, 256}, Case{8, 256}, Case{8, 2}}) {
    const DeviceRun run = runDeviceSession(c.frameSteps, c.capacity, 0.0);
    SCOPED_TRACE("frame steps " + std::to_string(c.frameSteps) + ", queue " +
                 std::to_string(c.capacity));
    ASSERT_GT(run.capsules, 20u);
    ASSERT_GT(run.shown.size(), 1000u);
    EXPECT_EQ(run.stale, 0u);
    EXPECT_TRUE(run.shown == run.full) << run.shown.size() << " vs " << run.full.size();
    if (c.capacity == 2) {
      EXPECT_GT(run.dropped, 0u);
    }
  }
  const DeviceRun tooSmall = runDeviceSession(8, 256, -0.05);
  EXPECT_EQ(tooSmall.shown.size(), tooSmall.full.size());
  EXPECT_FALSE(tooSmall.shown == tooSmall.full);
}

// The mouse path's cache, bit for bit (the test above compares to 1e-4 mm), and a guard 0.05 mm
// too small fails it.
TEST(BoneScene, SmoothCutCacheIsBitForBitAndATooSmallGuardFails) {
  for (const double slack : {0.0, -0.05}) {
    core::ErosionParams params;
    params.dMax = 5;
    core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, 77),
                                params);
    render::BoneScene scene;
    scene.setSmoothGuardSlack(slack);
    scene.setMesh(mesh, 2);
    test::PendingChanges pending;
    for (const core::Capsule& c :
         oracle::randomCapsules(16, {0, 0, 5}, {12, 12, 8}, 0.4, 0.4, 1.6, 2.0, 77)) {
      test::erodeStep(mesh, c, pending, {&scene});
      test::updateScenes(mesh, pending, {&scene});
    }
    render::BoneScene full;
    test::buildFromScratch(full, scene, mesh, 2);
    const auto shown = sceneBits(scene), truth = sceneBits(full);
    ASSERT_EQ(shown.size(), truth.size());
    if (slack == 0.0) {
      EXPECT_TRUE(shown == truth);
    } else {
      EXPECT_FALSE(shown == truth);
    }
  }
}

TEST(BoneScene, UpdateWithoutChangesRebuildsNothing) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  EXPECT_EQ(scene.updateRoots(mesh, {}).rebuiltChunks, 0u);
  const std::uint32_t outOfRange[] = {999u};
  EXPECT_EQ(scene.updateRoots(mesh, outOfRange).rebuiltChunks, 0u);
}

TEST(RenderBaseline, Cube12BeforeDrilling) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kIso);
  const auto img = render::renderOffscreen(scene, kW, kH);
  EXPECT_TRUE(test::matchesBaseline(img, "cube12_iso_before"));
}

TEST(RenderBaseline, Cube12AfterKnownStroke) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kIso);
  const auto before = render::renderOffscreen(scene, kW, kH);
  scene.updateRoots(mesh, knownStroke(mesh, {&scene}));
  const auto after = render::renderOffscreen(scene, kW, kH);
  EXPECT_TRUE(test::matchesBaseline(after, "cube12_iso_after_stroke"));
  // The stroke is on the top face, in the upper half of the image: it must change there, and
  // leave the lower half (the front faces below the stroke) essentially as it was.
  EXPECT_GT(test::changedFraction(before, after, 0, kH / 2, kW, kH), 0.02);
  EXPECT_LT(test::changedFraction(before, after, 0, 0, kW, kH / 4), 0.01);
}

// The known stroke, exact sub-tet faces (left) and the smooth cut (right), side by side: the
// README's picture (doc/images/smooth-cut.png).
TEST(RenderBaseline, Cube12ExactVsSmoothCut) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene exact, smooth;
  exact.setSmoothCuts(false);
  knownStroke(mesh, {&exact, &smooth});
  std::vector<render::RgbImage> img;
  for (render::BoneScene* sc : {&exact, &smooth}) {
    sc->setMesh(mesh);
    sc->applyCamera(render::CameraPreset::kIso);
    img.push_back(render::renderOffscreen(*sc, kW, kH));
  }
  // The cut looks different (its silhouette and rim), the rest of the cube does not.
  const test::ImageDiff d = test::diffImages(img[0], img[1]);
  std::printf("exact vs smooth: mean %.3f, over %.5f\n", d.meanAbs, d.fractionOver);
  EXPECT_GT(d.meanAbs, 0.1);
  EXPECT_LT(test::changedFraction(img[0], img[1], 0, 0, kW, kH / 4), 0.01);
  render::RgbImage pair;
  pair.width = 2 * kW;
  pair.height = kH;
  pair.rgb.resize(std::size_t{3} * pair.width * pair.height);
  for (int y = 0; y < kH; ++y)
    for (int i = 0; i < 2; ++i)
      std::copy_n(&img[i].rgb[std::size_t{3} * y * kW], 3 * kW,
                  &pair.rgb[std::size_t{3} * (y * pair.width + i * kW)]);
  EXPECT_TRUE(test::matchesBaseline(pair, "cube12_iso_exact_vs_smooth"));
}

TEST(RenderBaseline, Cube12FrontWithDrill) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kFront);
  const auto plain = render::renderOffscreen(scene, kW, kH);
  render::DrillPose pose;
  pose.center = {2.0, -6.0, 2.0};
  pose.axis = {0.3, -1.0, 0.5};
  pose.burrRadius = 1.5;
  scene.setDrill(pose);
  EXPECT_TRUE(scene.drillVisible());
  const auto withDrill = render::renderOffscreen(scene, kW, kH);
  EXPECT_TRUE(test::matchesBaseline(withDrill, "cube12_front_drill"));
  EXPECT_GT(test::diffImages(plain, withDrill).fractionOver, 0.002);
  scene.setDrillVisible(false);
  EXPECT_LT(test::diffImages(plain, render::renderOffscreen(scene, kW, kH)).meanAbs, 0.05);
}

TEST(Session, RoundTripKeepsDrilledStateAndSettings) {
  core::HierarchicalMesh mesh = cube();
  knownStroke(mesh);
  render::SessionSettings s;
  s.burrRadiusMm = 2.25;
  s.spinning = false;
  s.camera = "top";
  s.source = "cube12";
  const auto file = std::filesystem::path(TETDRILL_TEST_OUTPUT) / "roundtrip.tdsession";
  render::saveSession(file, mesh, s);
  const render::SceneInput in = render::loadSceneInput(file.string());
  ASSERT_TRUE(in.mesh.has_value());
  EXPECT_DOUBLE_EQ(in.settings.burrRadiusMm, 2.25);
  EXPECT_FALSE(in.settings.spinning);
  EXPECT_EQ(in.settings.camera, "top");
  EXPECT_NEAR(in.mesh->remainingVolumeMm3(), mesh.remainingVolumeMm3(), 1e-9);
  EXPECT_EQ(in.mesh->visibleSurface().triangles.size(), mesh.visibleSurface().triangles.size());
}

// Sessions from another format version or byte order get one clear line (issue 14).
TEST(Session, OtherVersionOrByteOrderIsRefusedWithAClearLine) {
  const auto dir = std::filesystem::path(TETDRILL_TEST_OUTPUT);
  const auto good = dir / "versions.tdsession";
  render::saveSession(good, cube(), {});
  std::ifstream src(good, std::ios::binary);
  std::string magic, json, rest;
  std::getline(src, magic);
  std::getline(src, json);
  rest.assign(std::istreambuf_iterator<char>(src), {});
  ASSERT_EQ(magic, "TETDRILL-SESSION 1");
  ASSERT_NE(json.find("\"byte_order\":\"little\""), std::string::npos) << json;
  ASSERT_EQ(rest.substr(0, 8), "TDRLSESS");
  const auto expectRefused = [&](const std::string& name, const std::string& bytes,
                                 const std::string& fragment) {
    const auto f = dir / name;
    std::ofstream(f, std::ios::binary) << bytes;
    try {
      (void)render::loadSession(f);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectRefused("v2.tdsession", "TETDRILL-SESSION 2\n" + json + "\n" + rest,
                "session format version 2 (this TetDrill reads version 1)");
  std::string bigJson = json;
  bigJson.replace(bigJson.find("\"little\""), 8, "\"big\"");
  expectRefused("big_json.tdsession", magic + "\n" + bigJson + "\n" + rest, "big-endian machine");
  std::string swapped = rest;
  std::swap(swapped[8], swapped[11]);  // version 1 as a big-endian writer stores it
  std::swap(swapped[9], swapped[10]);
  expectRefused("big_binary.tdsession", swapped, "other byte order");
  EXPECT_NO_THROW((void)render::loadSession(good));  // the control
}

// The capsules that cut the mesh travel with the session, so a reopened session shades its cuts
// as the live scene did (the cut normals come from them), and a damaged capsule list is refused.
TEST(Session, ErodedCapsulesRoundTripAndShadeTheReopenedCuts) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene live;
  live.setMesh(mesh);
  live.updateRoots(mesh, knownStroke(mesh, {&live}));
  ASSERT_EQ(live.erodedCapsuleCount(), 8U);
  const auto file = std::filesystem::path(TETDRILL_TEST_OUTPUT) / "capsules.tdsession";
  render::saveSession(file, mesh, {}, live.erodedCapsules());
  const render::SceneInput in = render::loadSceneInput(file.string());
  ASSERT_TRUE(in.mesh.has_value());
  ASSERT_EQ(in.erodedCapsules.size(), 8U);
  for (std::size_t i = 0; i < 8; ++i) {
    const core::Capsule& a = live.erodedCapsules()[i];
    const core::Capsule& b = in.erodedCapsules[i];
    EXPECT_EQ(a.a, b.a);
    EXPECT_EQ(a.b, b.b);
    EXPECT_EQ(a.radius, b.radius);
  }
  // A corrupted list: a capsule with 6 numbers.
  {
    std::ifstream src(file, std::ios::binary);
    std::string magic, json, rest;
    std::getline(src, magic);
    std::getline(src, json);
    rest.assign(std::istreambuf_iterator<char>(src), {});
    const std::size_t at = json.find(",2.0]");
    ASSERT_NE(at, std::string::npos) << json;
    json.erase(at, 4);  // drop the radius of the first capsule
    const auto bad = std::filesystem::path(TETDRILL_TEST_OUTPUT) / "bad_capsules.tdsession";
    std::ofstream(bad, std::ios::binary) << magic << "\n" << json << "\n" << rest;
    try {
      (void)render::loadSceneInput(bad.string());
      ADD_FAILURE() << "a malformed capsule was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad_capsules.tdsession"), std::string::npos);
    }
  }
  render::BoneScene reopened, bare;
  for (const core::Capsule& c : in.erodedCapsules) reopened.addErodedCapsule(c);
  reopened.setMesh(*in.mesh);
  bare.setMesh(*in.mesh);
  for (render::BoneScene* sc : {&live, &reopened, &bare})
    sc->applyCamera(render::CameraPreset::kIso);
  const auto l = render::renderOffscreen(live, kW, kH);
  const auto r = render::renderOffscreen(reopened, kW, kH);
  const auto b = render::renderOffscreen(bare, kW, kH);
  const test::ImageDiff same = test::diffImages(l, r);
  const test::ImageDiff without = test::diffImages(l, b);
  ASSERT_TRUE(same.sameSize);
  EXPECT_LT(same.meanAbs, 0.05);
  // Without the capsules the cut is shaded by its jagged sub-tet faces: visibly different.
  EXPECT_GT(without.meanAbs, 4.0 * same.meanAbs + 0.05);
}

TEST(SceneInput, RejectsMissingUnknownAndCorruptFiles) {
  const std::filesystem::path out(TETDRILL_TEST_OUTPUT);
  EXPECT_THROW(render::loadSceneInput((out / "missing.vtu").string()), InputError);
  { std::ofstream(out / "notes.txt") << "hello\n"; }
  EXPECT_THROW(render::loadSceneInput((out / "notes.txt").string()), InputError);
  { std::ofstream(out / "corrupt.vtp") << "<VTKFile type=\"PolyData\"> garbage"; }
  EXPECT_THROW(render::loadSceneInput((out / "corrupt.vtp").string()), InputError);
  { std::ofstream(out / "corrupt.tdsession") << "TETDRILL-SESSION 1\n{}\nnot a mesh"; }
  EXPECT_THROW(render::loadSceneInput((out / "corrupt.tdsession").string()), InputError);
}

TEST(SceneInput, SurfaceFileRendersLikeTheMesh) {
  core::HierarchicalMesh mesh = cube();
  const auto vtp = std::filesystem::path(TETDRILL_TEST_OUTPUT) / "cube_surface.vtp";
  io::writeSurface(mesh.visibleSurface(), vtp);
  const render::SceneInput in = render::loadSceneInput(vtp.string());
  ASSERT_TRUE(in.surface);
  EXPECT_FALSE(in.mesh.has_value());
  render::BoneScene fromFile;
  fromFile.setStaticSurface(in.surface);
  EXPECT_EQ(fromFile.triangleCount(), 12u);
  render::BoneScene fromMesh;
  fromMesh.setMesh(mesh);
  fromMesh.applyCamera(render::CameraPreset::kIso);
  fromFile.applyCamera(render::CameraPreset::kIso);
  const test::ImageDiff d = test::diffImages(render::renderOffscreen(fromMesh, kW, kH),
                                             render::renderOffscreen(fromFile, kW, kH));
  EXPECT_LT(d.meanAbs, 0.5);
}

TEST(Offscreen, RejectsBadSizes) {
  render::BoneScene scene;
  EXPECT_THROW(render::renderOffscreen(scene, 0, 100), InputError);
  EXPECT_THROW(render::renderOffscreen(scene, 100, 100000), InputError);
}

}  // namespace
}  // namespace tetdrill
