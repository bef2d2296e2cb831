// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-gui end to end in automation mode (under xvfb-run): open, drill a scripted stroke,
// export, screenshot, reopen; bad input gives a message and a non-zero exit, never a crash.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "gui_test_support.h"
#include "image_compare.h"
#include "require_display.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

using RunResult = test::GuiRun;

fs::path outDir() { return fs::path(TETDRILL_TEST_OUTPUT) / "gui"; }

fs::path fresh(const std::string& name) { return test::freshPath(outDir(), name); }

/// Runs tetdrill-gui with its settings and autosave kept inside the test output folder.
RunResult runGui(const std::string& args) {
  return test::runGuiIn(outDir(), TETDRILL_GUI_EXE, args);
}

void writeCsv(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

double meshVolume(const fs::path& vtu) { return core::totalVolume(io::readTetMesh(vtu)); }

/// Volume (mm^3) of the points of the cube [-5, 5]^3 within `radius` of the polyline `pts`, by
/// Monte Carlo over the tube's bounding box (fixed seed); `sigma` its standard error.
struct TubeVolume {
  double volume = 0.0;
  double sigma = 0.0;
};
TubeVolume tubeInCube(const std::vector<core::Vec3>& pts, double radius) {
  core::Vec3 lo{5, 5, 5}, hi{-5, -5, -5};
  for (const auto& p : pts) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], std::max(-5.0, p[d] - radius));
      hi[d] = std::max(hi[d], std::min(5.0, p[d] + radius));
    }
  }
  const auto distance = [&](const core::Vec3& q) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const core::Vec3& a = pts[i];
      const core::Vec3& b = pts[i + 1];
      double ab2 = 0.0, t = 0.0;
      for (int d = 0; d < 3; ++d) {
        ab2 += (b[d] - a[d]) * (b[d] - a[d]);
        t += (q[d] - a[d]) * (b[d] - a[d]);
      }
      t = ab2 > 0.0 ? std::clamp(t / ab2, 0.0, 1.0) : 0.0;
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) d2 += std::pow(q[d] - (a[d] + t * (b[d] - a[d])), 2);
      best = std::min(best, std::sqrt(d2));
    }
    return best;
  };
  std::mt19937_64 rng(2718);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = 400000;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    core::Vec3 q{};
    for (int d = 0; d < 3; ++d) q[d] = lo[d] + u01(rng) * (hi[d] - lo[d]);
    hits += distance(q) < radius ? 1 : 0;
  }
  const double box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  const double f = static_cast<double>(hits) / n;
  return {box * f, box * std::sqrt(f * (1.0 - f) / n)};
}

/// Longest edge of the depth-`dMax` leaves of cube12 (refined where `capsules` cross it): every
/// point of such a leaf is closer than that to its centroid.
double limitLeafEdge(const std::vector<core::Capsule>& capsules, int dMax) {
  core::HierarchicalMesh hm(core::makeCube12(10.0), core::ErosionParams{dMax});
  for (const auto& c : capsules) (void)hm.erode(c);
  const core::SubTetMesh leaves = hm.remainingSubTets();
  double edge = 0.0;
  for (std::size_t t = 0; t < leaves.tets.size(); ++t) {
    if (leaves.depth[t] != dMax) continue;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        double d2 = 0.0;
        for (int d = 0; d < 3; ++d) {
          d2 += std::pow(
              leaves.points[3 * leaves.tets[t][i] + d] - leaves.points[3 * leaves.tets[t][j] + d],
              2);
        }
        edge = std::max(edge, std::sqrt(d2));
      }
  }
  return edge;
}

/// Fraction of the pixels of the window region [x0, x1) x [y0, y1) that differ from the
/// region's top-left pixel (the 3D view's background) by more than 24 in some channel.
double foregroundFraction(const render::RgbImage& img, int x0, int y0, int x1, int y1) {
  const auto at = [&](int x, int y, int c) {
    return static_cast<int>(img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x) + c]);
  };
  int fg = 0, all = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      ++all;
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs = differs || std::abs(at(x, y, c) - at(x0, y0, c)) > 24;
      fg += differs ? 1 : 0;
    }
  return all > 0 ? static_cast<double>(fg) / all : 0.0;
}

TEST(GuiApp, VersionNeedsNoDisplay) {
  const RunResult r = runGui("--version");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("tetdrill-gui"), std::string::npos) << r.output;
}

TEST(GuiApp, Cube12ScriptedStrokeExportAndReopen) {
  REQUIRE_DISPLAY();
  const fs::path before = fresh("cube_before.png");
  const fs::path after = fresh("cube_after.png");
  const fs::path vtu = fresh("cube_drilled.vtu");
  const fs::path stl = fresh("cube_drilled.stl");
  const fs::path session = fresh("cube_drilled.tdsession");
  const fs::path csv = outDir() / "cube_path.csv";
  // Across the top face (z = +5 mm) of the 10 mm cube, 1.5 mm into it.
  writeCsv(csv, "t,x,y,z\n0,-3.5,-3.5,4.5\n1,0,0,4\n2,3.5,2,4.5\n");
  RunResult r = runGui("cube12 --size 1000x700 --screenshot " + before.string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runGui("cube12 --size 1000x700 --burr-radius 1.5 --drill " + csv.string() + " --export " +
             vtu.string() + " --export " + stl.string() + " --export " + session.string() +
             " --screenshot " + after.string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ASSERT_TRUE(fs::exists(vtu));
  ASSERT_TRUE(fs::exists(stl));
  ASSERT_TRUE(fs::exists(session));
  // The exported remaining material lost what the stroke removed (cube: 1000 mm^3), bounded by
  // the path's geometry: at d_max 5 a leaf is erased iff its centroid is inside the tube, and
  // every point of a leaf is within w (its longest edge) of its centroid, so the removed volume
  // lies between the tube of radius 1.5 - w and that of 1.5 + w, both clipped by the cube
  // (Monte Carlo, 4 sigma). Nothing of the GUI's erosion is used for the bounds.
  const double v = meshVolume(vtu);
  const double removed = 1000.0 - v;
  const std::vector<core::Vec3> stroke = {{-3.5, -3.5, 4.5}, {0, 0, 4}, {3.5, 2, 4.5}};
  const double w =
      limitLeafEdge(core::sweepCapsules(core::readToolPathCsv(csv.string()), 1.5, 0.75), 5);
  ASSERT_GT(w, 0.05);
  ASSERT_LT(w, 0.75);
  const TubeVolume inner = tubeInCube(stroke, 1.5 - w);
  const TubeVolume outer = tubeInCube(stroke, 1.5 + w);
  const TubeVolume exact = tubeInCube(stroke, 1.5);
  EXPECT_GT(removed, inner.volume - 4 * inner.sigma)
      << "w " << w << ", tube " << exact.volume << " mm^3";
  EXPECT_LT(removed, outer.volume + 4 * outer.sigma)
      << "w " << w << ", tube " << exact.volume << " mm^3";
  // Screenshots: same window size, and the 3D view changed (burr drawn, crater cut).
  const render::RgbImage a = render::readPng(before);
  const render::RgbImage b = render::readPng(after);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  EXPECT_GE(a.width, 1000);
  // The 3D view is the left part of the window (docks on the right).
  EXPECT_GT(test::changedFraction(a, b, a.width / 10, a.height / 5, a.width / 2, 4 * a.height / 5),
            0.01);
  // Reopen both exports: the drilled mesh and the session load and render.
  const fs::path reopened = fresh("cube_reopened.png");
  r = runGui(vtu.string() + " --size 1000x700 --screenshot " + reopened.string() + " --quit");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  ASSERT_TRUE(fs::exists(reopened));
  // The reopened mesh is drawn: the 3D view shows the cube as the first run did (same camera,
  // same window), its foreground fraction within a quarter of the undrilled cube's, and the
  // crater makes it differ from the undrilled picture.
  const render::RgbImage c = render::readPng(reopened);
  ASSERT_EQ(c.width, a.width);
  ASSERT_EQ(c.height, a.height);
  const int x0 = a.width / 10, y0 = a.height / 5, x1 = a.width / 2, y1 = 4 * a.height / 5;
  const double fgBefore = foregroundFraction(a, x0, y0, x1, y1);
  const double fgReopened = foregroundFraction(c, x0, y0, x1, y1);
  EXPECT_GT(fgBefore, 0.05);
  EXPECT_NEAR(fgReopened, fgBefore, 0.25 * fgBefore);
  EXPECT_GT(test::changedFraction(a, c, x0, y0, x1, y1), 0.005);
  r = runGui(session.string() + " --export " + fresh("cube_session.vtu").string() + " --quit");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(meshVolume(outDir() / "cube_session.vtu"), v, 1e-6 * v);
}

// Smooth cut surfaces (issue 16): the view and File > Export surface show the smooth cut by
// default and the exact sub-tet faces with --exact-faces (View > Exact sub-tet faces); the
// smooth export has far less area (the staircase's excess) and the pictures differ.
TEST(GuiApp, SmoothCutByDefaultExactFacesOnRequest) {
  REQUIRE_DISPLAY();
  const fs::path csv = outDir() / "smooth_path.csv";
  writeCsv(csv, "t,x,y,z\n0,-3.5,-3.5,4\n1,3.5,2,4\n");
  auto area = [](const fs::path& f) {
    const core::SurfaceMesh s = io::readSurface(f);
    double a = 0.0;
    for (const auto& t : s.triangles) {
      const double* p = &s.points[3 * t[0]];
      const double* q = &s.points[3 * t[1]];
      const double* r = &s.points[3 * t[2]];
      const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
      const double v[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
      const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                           u[0] * v[1] - u[1] * v[0]};
      a += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return a;
  };
  std::string shot[2], vtp[2];
  for (int exact = 0; exact < 2; ++exact) {
    shot[exact] = fresh(exact ? "cut_exact.png" : "cut_smooth.png").string();
    vtp[exact] = fresh(exact ? "cut_exact.vtp" : "cut_smooth.vtp").string();
    const RunResult r =
        runGui(std::string("cube12 --size 1000x700 --burr-radius 1.5 ") +
               (exact ? "--exact-faces " : "") + "--drill " + csv.string() + " --export " +
               vtp[exact] + " --screenshot " + shot[exact] + " --quit");
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  const double smooth = area(vtp[0]), exact = area(vtp[1]);
  EXPECT_LT(smooth, exact - 10.0) << smooth << " vs " << exact;  // the cut's staircase
  EXPECT_GT(smooth, 600.0);                                      // the cube is still there
  const render::RgbImage a = render::readPng(shot[0]);
  const render::RgbImage b = render::readPng(shot[1]);
  EXPECT_GT(test::diffImages(a, b).meanAbs, 0.05);
}

TEST(GuiApp, CorruptFileIsAnErrorNotACrash) {
  REQUIRE_DISPLAY();
  const fs::path bad = outDir() / "corrupt.vtu";
  fs::create_directories(outDir());
  std::ofstream(bad) << "<?xml version=\"1.0\"?><VTKFile type=\"UnstructuredGrid\">broken";
  const fs::path shot = fresh("corrupt.png");
  const RunResult r = runGui(bad.string() + " --screenshot " + shot.string() + " --quit");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("corrupt.vtu"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(shot));
  const RunResult missing = runGui("/nonexistent/bone.vtu --quit");
  EXPECT_EQ(missing.exitCode, 2) << missing.output;
  const RunResult badPath = runGui("cube12 --drill /nonexistent/path.csv --quit");
  EXPECT_EQ(badPath.exitCode, 2) << badPath.output;
}

const fs::path kHeadSq = fs::path(TETDRILL_SHARED_DATA) / "ct/headsq-quarter/headsq_itk.mhd";

TEST(GuiApp, CtThresholdSelectingNothingIsAnError) {
  REQUIRE_DISPLAY();
  if (!fs::exists(kHeadSq)) GTEST_SKIP() << "no " << kHeadSq;
  const RunResult r =
      runGui(kHeadSq.string() + " --hu-offset -1024 --lower-hu 20000 --upper-hu 30000 --quit");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
}

using test::jsonNumber;

TEST(GuiApp, CtEndToEndSegmentMeshDrillExportReopen) {
  REQUIRE_DISPLAY();
  if (!fs::exists(kHeadSq)) GTEST_SKIP() << "no " << kHeadSq;
  const fs::path before = fresh("ct_before.png");
  const fs::path after = fresh("ct_after.png");
  const fs::path vtuBefore = fresh("ct_before.vtu");
  const fs::path vtuAfter = fresh("ct_after.vtu");
  const fs::path rec = fresh("ct_drill.tdrec");
  fs::remove(outDir() / "ct_drill-mesh.vtu");
  const fs::path csv = outDir() / "ct_path.csv";
  const std::string common =
      kHeadSq.string() + " --hu-offset -1024 --size 1100x750 --camera left --report";
  RunResult r = runGui(common + " --export " + vtuBefore.string() + " --screenshot " +
                       before.string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(jsonNumber(r.output, "removed_volume_mm3"), 0.0, 1e-9) << r.output;
  // A stroke into the left side of the skull (+x in LPS, facing the `left` camera): from 5 mm
  // outside the widest point inwards, at mid height and mid depth.
  const core::TetMesh m = io::readTetMesh(vtuBefore);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < m.numPoints(); ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], m.points[3 * i + k]);
      hi[k] = std::max(hi[k], m.points[3 * i + k]);
    }
  const double y = 0.5 * (lo[1] + hi[1]);
  const double z = 0.5 * (lo[2] + hi[2]);
  {
    std::ofstream out(csv);
    out << "t,x,y,z,radius\n";
    out << "0," << hi[0] + 5.0 << "," << y << "," << z << ",3\n";
    out << "1," << hi[0] - 30.0 << "," << y << "," << z << ",3\n";
  }
  r = runGui(common + " --drill " + csv.string() + " --export " + vtuAfter.string() + " --export " +
             rec.string() + " --screenshot " + after.string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const double removed = jsonNumber(r.output, "removed_volume_mm3");
  EXPECT_GT(removed, 50.0) << r.output;
  // The exported remaining material is the initial volume less what was drilled.
  const double initial = jsonNumber(r.output, "initial_volume_mm3");
  EXPECT_NEAR(meshVolume(vtuAfter), initial - removed, 1e-6 * initial);
  const render::RgbImage a = render::readPng(before);
  const render::RgbImage b = render::readPng(after);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  EXPECT_GT(
      test::changedFraction(a, b, a.width / 10, a.height / 5, 6 * a.width / 10, 4 * a.height / 5),
      0.002);
  // Reopen the export: it loads as a tet mesh with the drilled volume, and renders.
  const fs::path reopened = fresh("ct_reopened.png");
  r = runGui(vtuAfter.string() + " --camera left --report --screenshot " + reopened.string() +
             " --quit");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(jsonNumber(r.output, "initial_volume_mm3"), initial - removed, 1e-6 * initial);
  EXPECT_TRUE(fs::exists(reopened));
  // The recording of the meshed CT names its undrilled roots, written beside it, and replays to
  // the same removed volume.
  ASSERT_TRUE(fs::exists(outDir() / "ct_drill-mesh.vtu"));
  EXPECT_NEAR(meshVolume(outDir() / "ct_drill-mesh.vtu"), initial, 1e-9 * initial);
  r = runGui(rec.string() + " --replay-seek end --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_DOUBLE_EQ(jsonNumber(r.output, "removed_volume_mm3"), removed) << r.output;
}

}  // namespace
}  // namespace tetdrill
