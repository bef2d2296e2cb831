// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-gui --device end to end (under xvfb-run): a scripted trajectory drives the haptics
// Simulator's three threads inside the GUI, the collision thread erodes, the exported mesh and the
// --report agree; a missing HID device is a one-line error and exit 2, never a crash. Nothing
// here asserts on timing: real-time runs vary, so the bounds follow from the trajectory alone.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gui_test_support.h"
#include "image_compare.h"
#include "require_display.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/recorded_mesh.h"
#include "tetdrill/render/session.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

using RunResult = test::GuiRun;

fs::path outDir() { return fs::path(TETDRILL_TEST_OUTPUT) / "gui_device"; }

fs::path fresh(const std::string& name) { return test::freshPath(outDir(), name); }

/// Runs tetdrill-gui with its settings, autosave and runtime folder inside the test output.
RunResult runGui(const std::string& args) {
  return test::runGuiIn(outDir(), TETDRILL_GUI_EXE, args);
}

/// The --report line (the one JSON object tetdrill-gui prints).
nlohmann::json reportOf(const std::string& output) {
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("{\"mesh\"", 0) == 0) return nlohmann::json::parse(line);
  }
  ADD_FAILURE() << "no --report line in:\n" << output;
  return nlohmann::json::object();
}

/// True when p lies in some tet of m (barycentric signs; a slow oracle, meshes here are small).
bool inside(const core::TetMesh& m, const core::Vec3& p) {
  auto det = [](const core::Vec3& a, const core::Vec3& b, const core::Vec3& c,
                const core::Vec3& d) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
  };
  for (const auto& t : m.tets) {
    const core::Vec3 a = m.point(t[0]), b = m.point(t[1]), c = m.point(t[2]), d = m.point(t[3]);
    const double whole = det(a, b, c, d);
    const std::array<double, 4> part = {det(p, b, c, d), det(a, p, c, d), det(a, b, p, d),
                                        det(a, b, c, p)};
    bool in = true;
    for (double x : part) in = in && x * whole >= -1e-12 * std::abs(whole);
    if (in) return true;
  }
  return false;
}

constexpr double kPi = 3.14159265358979323846;

// --threads: the mesh shown erodes on that many threads, before and after a device session
// (the simulator's collision loop erodes the lent mesh); auto (the default) gives 1 or 2; a
// count outside 1..64 is one line and exit 2.
TEST(GuiDevice, ErosionThreadsReachTheMeshAndSurviveADeviceSession) {
  REQUIRE_DISPLAY();
  const fs::path csv = fresh("threads_plunge.csv");  // the folder made on a fresh build
  std::ofstream(csv) << "t,x,y,z\n0,0.3,-0.2,7\n0.3,0.3,-0.2,4\n";
  RunResult r = runGui("cube12 --threads 3 --device scripted:" + csv.string() + " --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  nlohmann::json rep = reportOf(r.output);
  EXPECT_EQ(rep.value("erosion_threads", -1), 3) << r.output;
  EXPECT_TRUE(rep.contains("device_session")) << r.output;
  r = runGui("cube12 --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  rep = reportOf(r.output);
  const int autoThreads = rep.value("erosion_threads", -1);
  EXPECT_TRUE(autoThreads == 1 || autoThreads == 2) << r.output;
  r = runGui("cube12 --threads 0 --report --quit");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--threads"), std::string::npos) << r.output;
}

TEST(GuiDevice, ScriptedTrajectoryErodesThroughTheSimulator) {
  REQUIRE_DISPLAY();
  const fs::path vtu = fresh("device_drilled.vtu");
  const fs::path csv = outDir() / "plunge.csv";
  // The spinning burr (radius 1.5 mm) plunges from 3 mm above the top face (z = 5) of the 10 mm
  // cube to 2.5 mm below it in 1 s and stays there for 0.5 s.
  std::ofstream(csv) << "t,x,y,z\n0,0.3,-0.2,8\n1,0.3,-0.2,2.5\n1.5,0.3,-0.2,2.5\n";
  const fs::path rec = fresh("device_session.tdrec");
  const RunResult r =
      runGui("cube12 --burr-radius 1.5 --device scripted:" + csv.string() + " --export " +
             vtu.string() + " --export " + rec.string() + " --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json rep = reportOf(r.output);
  ASSERT_TRUE(rep.contains("device_session")) << r.output;
  const nlohmann::json& d = rep["device_session"];
  EXPECT_GT(d["haptic_ticks"].get<double>(), 0.0) << r.output;
  EXPECT_GT(d["collision_steps"].get<double>(), 0.0) << r.output;
  EXPECT_DOUBLE_EQ(d["force_limit_n"].get<double>(), 3.0);
  EXPECT_LE(d["max_force_n"].get<double>(), 3.0 * (1 + 1e-9)) << r.output;
  EXPECT_GT(d["max_force_n"].get<double>(), 0.3) << r.output;  // it pressed into the bone
  EXPECT_LE(d["max_live_force_n"].get<double>(), 3.0 * (1 + 1e-9)) << r.output;
  EXPECT_TRUE(d["all_forces_finite"].get<bool>());
  EXPECT_EQ(d["device_lost_events"].get<int>(), 0);
  // Removed: some material, never more than the burr's path through the cube can reach: a
  // cylinder and a half ball of the radius plus one level-5 sub-tet (<= 0.6 mm) from z = 5 down
  // to z = 2.5.
  const double removed = d["removed_volume_mm3"].get<double>();
  const double reach = 1.5 + 0.6;
  const double bound = kPi * reach * reach * 2.5 + 2.0 / 3.0 * kPi * reach * reach * reach;
  EXPECT_GT(removed, 1.0) << r.output;
  EXPECT_LT(removed, bound) << r.output;
  EXPECT_NEAR(rep["removed_volume_mm3"].get<double>(), removed, 1e-3);
  // The exported mesh is the simulator's: its volume dropped by exactly that much, the hole is
  // on the burr's axis just under the top face, and a far corner is untouched.
  const core::TetMesh out = io::readTetMesh(vtu);
  const double volume = core::totalVolume(out);
  EXPECT_LT(volume, 1000.0 - 1.0);
  EXPECT_NEAR(volume, 1000.0 - removed, 1e-3);
  EXPECT_FALSE(inside(out, {0.3, -0.2, 4.6})) << "no hole where the burr entered";
  EXPECT_TRUE(inside(out, {-4.0, -4.0, 4.0}));
  EXPECT_TRUE(inside(out, {0.3, -0.2, -3.0}));  // below the deepest burr reach (z = 1)
  // The session's recording (every collision step with the energy it eroded with) replays to
  // the same mesh, although the replay runs no device and no threads.
  const fs::path replayed = fresh("device_replayed.vtu");
  const RunResult again = runGui(rec.string() + " --replay-seek end --export " + replayed.string() +
                                 " --report --quit");
  ASSERT_EQ(again.exitCode, 0) << again.output;
  EXPECT_NEAR(reportOf(again.output)["removed_volume_mm3"].get<double>(), removed, 1e-4);
  EXPECT_DOUBLE_EQ(core::totalVolume(io::readTetMesh(replayed)), volume);
}

// A scripted 6-DoF trajectory that only turns the handpiece (40 degrees about y, burr fixed beside
// the cube): the screenshot at the end shows the shaft as a script that holds the final pose from
// the start does, and not as an upright one. (The end of the session once showed the early tilt
// of the last timer tick.)
TEST(GuiDevice, TurningTheHandpieceTiltsTheShaftInTheScreenshot) {
  REQUIRE_DISPLAY();
  const double half = 0.5 * 40.0 * M_PI / 180.0;
  const std::string q =
      std::to_string(std::cos(half)) + ",0," + std::to_string(std::sin(half)) + ",0";
  const auto shot = [&](const std::string& name, const std::string& rows) {
    const fs::path csv = outDir() / (name + ".csv");
    std::ofstream(csv) << "t,x,y,z,qw,qx,qy,qz\n" << rows;
    const fs::path png = fresh(name + ".png");
    const RunResult r =
        runGui("cube12 --size 1600x1000 --camera front --burr-radius 1.5 --device scripted:" +
               csv.string() + " --screenshot " + png.string() + " --quit");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    // The 3D view's part of the window, left of the docks (whose numbers differ between runs).
    const render::RgbImage whole = render::readPng(png);
    render::RgbImage view;
    if (whole.width < 1200 || whole.height < 900) return view;
    view.width = whole.width - 420;
    view.height = whole.height - 160;
    view.rgb.resize(3u * static_cast<std::size_t>(view.width) * view.height);
    for (int y = 0; y < view.height; ++y) {
      const auto* from = &whole.rgb[3u * (static_cast<std::size_t>(y + 80) * whole.width)];
      std::copy(from, from + 3 * view.width,
                &view.rgb[3u * static_cast<std::size_t>(y) * view.width]);
    }
    return view;
  };
  const render::RgbImage turned = shot("turn", "0,7.5,0,-2,1,0,0,0\n1,7.5,0,-2," + q + "\n");
  const render::RgbImage held = shot("held", "0,7.5,0,-2," + q + "\n1,7.5,0,-2," + q + "\n");
  const render::RgbImage upright = shot("upright", "0,7.5,0,-2,1,0,0,0\n1,7.5,0,-2,1,0,0,0\n");
  ASSERT_TRUE(!turned.rgb.empty() && !held.rgb.empty() && !upright.rgb.empty());
  EXPECT_TRUE(test::sameWithinBaselineThreshold(turned, held)) << "the end shows the final tilt";
  EXPECT_GT(test::diffImages(turned, upright).fractionOver, 0.002) << "the tilt is not drawn";
  EXPECT_TRUE(test::matchesBaseline(turned, "gui_device_handpiece_turned"));
}

TEST(GuiDevice, VirtualDeviceRestingAboveRemovesNothing) {
  REQUIRE_DISPLAY();
  const RunResult r = runGui("cube12 --device virtual --device-seconds 0.5 --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json rep = reportOf(r.output);
  ASSERT_TRUE(rep.contains("device_session")) << r.output;
  EXPECT_GT(rep["device_session"]["haptic_ticks"].get<double>(), 0.0);
  EXPECT_EQ(rep["device_session"]["max_force_n"].get<double>(), 0.0);  // never touched
  EXPECT_EQ(rep["device_session"]["removed_volume_mm3"].get<double>(), 0.0);
  EXPECT_EQ(rep["removed_volume_mm3"].get<double>(), 0.0);
}

TEST(GuiDevice, MissingHidDeviceIsAOneLineErrorAndExitTwo) {
  REQUIRE_DISPLAY();
  const RunResult r = runGui("cube12 --device hid:FFFF:FFFE --quit");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  std::istringstream lines(r.output);
  std::string line;
  int errors = 0;
  while (std::getline(lines, line)) {
    if (line.find("error") == std::string::npos) continue;
    ++errors;
    EXPECT_NE(line.find("FFFF:FFFE"), std::string::npos) << line;
  }
  EXPECT_EQ(errors, 1) << r.output;
}

TEST(GuiDevice, MissingTrajectoryFileNamesIt) {
  REQUIRE_DISPLAY();
  const RunResult r =
      runGui("cube12 --device scripted:" + (outDir() / "nope.csv").string() + " --quit");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("nope.csv"), std::string::npos) << r.output;
}

// One surface path (issue 10 part 4): the capsules that shade a device session's cuts are what
// the collision thread's swept burrs cut (core::cutCapsule), not guesses from the telemetry.
// Oracle: the session's recording (every collision step, exact to the bit) replayed on the
// undrilled cube by the core alone gives the capsules of the steps that changed the surface (the
// mouse path's rule); the saved session must hold exactly those, bit for bit, with the same volume,
// and the scene built from the step surfaces alone must show as many triangles as the reopened
// session.
std::vector<core::Capsule> replayedCapsules(const fs::path& rec, double& remainingMm3) {
  const core::Recording r = core::readRecording(rec);
  core::HierarchicalMesh mesh = render::loadRecordedMesh(rec, r.header);
  std::vector<core::Capsule> out;
  for (const core::RecordedStep& s : r.steps) {
    core::StepResult res;
    if (s.erosion == core::StepErosion::Kinematic) {
      res = mesh.erode(s.burr);
    } else if (s.erosion == core::StepErosion::Budget) {
      core::ErosionBudget budget;
      budget.energyJ = s.energyJ;
      budget.specificEnergyJPerMm3 = r.header.specificEnergyJPerMm3;
      budget.minDensityHu = r.header.minDensityHu;
      res = mesh.erode(s.burr, budget);
    }
    // What the step really cut (a budget-limited step: the burr's axis, a smaller radius).
    if (!res.changedRoots.empty()) out.push_back(core::cutCapsule(s.burr, res));
  }
  remainingMm3 = mesh.remainingVolumeMm3();
  return out;
}

void expectSameCapsuleBits(const std::vector<core::Capsule>& got,
                           const std::vector<core::Capsule>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const core::Capsule& a = got[i];
    const core::Capsule& b = want[i];
    EXPECT_EQ(std::memcmp(a.a.data(), b.a.data(), 3 * sizeof(double)), 0) << "capsule " << i;
    EXPECT_EQ(std::memcmp(a.b.data(), b.b.data(), 3 * sizeof(double)), 0) << "capsule " << i;
    EXPECT_EQ(std::memcmp(&a.radius, &b.radius, sizeof(double)), 0) << "capsule " << i;
  }
}

// A plunge with a slide at depth: many steps, and cuts that the smooth surface shows.
fs::path plungeAndSlideCsv() {
  const fs::path csv = outDir() / "plunge_slide.csv";
  std::ofstream(csv) << "t,x,y,z\n0,0.3,-0.2,8\n0.8,0.3,-0.2,3\n1.4,2.3,0.8,3\n1.6,2.3,0.8,3\n";
  return csv;
}

void checkSavedDeviceSession(const std::string& env, const std::string& tag, bool expectDrops) {
  const fs::path session = fresh(tag + ".tdsession");
  const fs::path rec = fresh(tag + ".tdrec");
  const RunResult r = test::runGuiIn(
      outDir(), env + TETDRILL_GUI_EXE,
      "cube12 --burr-radius 1.5 --device scripted:" + plungeAndSlideCsv().string() + " --export " +
          session.string() + " --export " + rec.string() + " --report --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json rep = reportOf(r.output);
  ASSERT_TRUE(rep.contains("device_session")) << r.output;
  const nlohmann::json& d = rep["device_session"];
  ASSERT_GT(d["removed_volume_mm3"].get<double>(), 1.0) << r.output;
  ASSERT_TRUE(d.contains("surfaces_dropped")) << r.output;
  // With the default queue, drops depend on how far a loaded machine lets the GUI fall behind:
  // only the forced case asserts them; the checks below hold either way.
  if (expectDrops) {
    EXPECT_GT(d["surfaces_dropped"].get<double>(), 0.0) << r.output;
  }
  double replayedRemaining = 0.0;
  const std::vector<core::Capsule> want = replayedCapsules(rec, replayedRemaining);
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(d["eroded_capsules"].get<std::size_t>(), want.size());
  const render::Session saved = render::loadSession(session);
  expectSameCapsuleBits(saved.erodedCapsules, want);
  // The energy budget limited some of the plunge's steps: their capsules are the thinner ones
  // they really cut (core::cutCapsule), which the smooth floor follows.
  std::size_t thinner = 0;
  for (const core::Capsule& c : saved.erodedCapsules) thinner += c.radius < 1.5 ? 1 : 0;
  EXPECT_GT(thinner, 0u);
  EXPECT_DOUBLE_EQ(saved.mesh.remainingVolumeMm3(), replayedRemaining);
  // The scene built from the step surfaces alone (before the mesh came back) showed what the
  // saved mesh shows: as many triangles as the reopened session.
  const RunResult again = runGui(session.string() + " --report --quit");
  ASSERT_EQ(again.exitCode, 0) << again.output;
  const nlohmann::json reopened = reportOf(again.output);
  EXPECT_EQ(d["live_triangles"].get<double>(), reopened["triangles"].get<double>()) << r.output;
  EXPECT_EQ(rep["triangles"].get<double>(), reopened["triangles"].get<double>());
  EXPECT_NEAR(reopened["removed_volume_mm3"].get<double>(), d["removed_volume_mm3"].get<double>(),
              1e-3);
}

TEST(GuiDevice, SavedDeviceSessionHoldsTheCollisionThreadsExactCapsules) {
  REQUIRE_DISPLAY();
  checkSavedDeviceSession("", "exact_capsules", false);
}

// A tiny queue (test hook) and a 30 Hz GUI: most step surfaces are dropped, the stats report
// them, and nothing is lost (the capsules and the picture are still exact).
TEST(GuiDevice, DroppedSurfacesAreReportedAndNothingIsLost) {
  REQUIRE_DISPLAY();
  checkSavedDeviceSession("TETDRILL_TEST_SURFACE_QUEUE=1 ", "dropped_surfaces", true);
}

}  // namespace
}  // namespace tetdrill
