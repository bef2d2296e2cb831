// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill render`: exit codes, the PNG it writes, nothing written on bad input, one line on
// stderr when a backend cannot start or the output cannot be written. Runs with DISPLAY unset
// (no_display.cpp): the pictures come from the EGL backend.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "image_compare.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

struct CliRun {
  int rc = -1;
  std::string err;  ///< what the command printed on stderr
};

/// Runs `tetdrill ARGS` with `env` prepended (e.g. "VAR=value"), stdout dropped, stderr kept.
CliRun run(const std::string& args, const std::string& env = "") {
  // One file per test and call: ctest runs these tests in parallel processes.
  static int calls = 0;
  const auto errFile =
      std::filesystem::path(TETDRILL_TEST_OUTPUT) /
      (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
       std::to_string(++calls) + ".stderr.txt");
  const std::string cmd = "env " + env + " " + std::string(TETDRILL_CLI_EXE) + " " + args +
                          " > /dev/null 2> " + errFile.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errFile);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

std::filesystem::path out(const std::string& name) {
  auto p = std::filesystem::path(TETDRILL_TEST_OUTPUT) / name;
  std::filesystem::remove(p);
  return p;
}

long lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

// libglvnd reads its list of EGL vendors from this variable: pointing it at nothing is how a
// machine without libegl-mesa0 looks to us (doc/01-architecture.md, "Offscreen rendering").
constexpr const char* kNoEglVendor = "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json";

TEST(RenderCommand, WritesPngOfRequestedSizeWithoutADisplay) {
  ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  const auto png = out("cli_cube_front.png");
  const CliRun r = run("render cube12 --camera front --size 320x240 --out " + png.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  // Nothing on stderr: in particular not VTK's harmless GLEW line (vtk_error_filter.cpp).
  EXPECT_EQ(r.err, "");
  const render::RgbImage img = render::readPng(png);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  // The cube fills the middle of the image: its centre pixel is bone coloured (bright, warm),
  // unlike the dark blue-grey background in the corner.
  const std::size_t mid = 3 * (static_cast<std::size_t>(120) * 320 + 160);
  EXPECT_GT(img.rgb[mid], 100);
  EXPECT_GT(img.rgb[mid], img.rgb[mid + 2]);
  EXPECT_LT(img.rgb[0], 60);
}

TEST(RenderCommand, BadInputExitsTwoAndWritesNothing) {
  const auto png = out("cli_bad.png");
  EXPECT_EQ(run("render cube12 --camera sideways --out " + png.string()).rc, 2);
  EXPECT_EQ(run("render /nonexistent/mesh.vtu --out " + png.string()).rc, 2);
  EXPECT_EQ(run("render cube12 --size 12by7 --out " + png.string()).rc, 2);
  const CliRun badBackend = run("render cube12 --backend vulkan --out " + png.string());
  EXPECT_EQ(badBackend.rc, 2);
  EXPECT_NE(badBackend.err.find("--backend"), std::string::npos) << badBackend.err;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(RenderCommand, EglThatCannotInitialiseIsOneLineAndExitTwo) {
  const auto png = out("cli_no_egl.png");
  const CliRun egl = run("render cube12 --backend egl --out " + png.string(), kNoEglVendor);
  EXPECT_EQ(egl.rc, 2);
  EXPECT_EQ(lines(egl.err), 1) << egl.err;
  EXPECT_NE(egl.err.find("render backend egl: cannot initialise EGL"), std::string::npos)
      << egl.err;
  // auto, with no EGL and no display: one line naming both reasons.
  const CliRun none = run("render cube12 --out " + png.string(), kNoEglVendor);
  EXPECT_EQ(none.rc, 2);
  EXPECT_EQ(lines(none.err), 1) << none.err;
  EXPECT_NE(none.err.find("no render backend"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("DISPLAY is unset"), std::string::npos) << none.err;
  // x11 with no display.
  const CliRun x11 = run("render cube12 --backend x11 --out " + png.string());
  EXPECT_EQ(x11.rc, 2);
  EXPECT_EQ(lines(x11.err), 1) << x11.err;
  EXPECT_NE(x11.err.find("render backend x11"), std::string::npos) << x11.err;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(RenderCommand, UnwritableOutputIsOneLineAndExitTwo) {
  // A folder that does not exist, a folder nobody may create files in (even root: /proc), and
  // an output that is a folder.
  const std::string dir = TETDRILL_TEST_OUTPUT;
  for (const std::string& target :
       {std::string("/nonexistent-tetdrill/shot.png"), std::string("/proc/shot.png"), dir}) {
    const CliRun r = run("render cube12 --size 64x64 --out " + target);
    EXPECT_EQ(r.rc, 2) << target << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << target << ": " << r.err;
    EXPECT_NE(r.err.find(target + ": cannot write PNG"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists("/nonexistent-tetdrill"));
  EXPECT_FALSE(std::filesystem::exists(dir + ".tmp-tetdrill"));
}

// A scripted 6-DoF trajectory that rotates the handpiece (qw,qx,qy,qz columns) draws the shaft
// tilted: image baseline of the end pose, and the shaft's pixels move to the side the rotation
// tilts it to (35 deg about +y: the handle towards +x, the image's right in the front view).
std::filesystem::path writeTrajectory(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::path(TETDRILL_TEST_OUTPUT) / name;
  std::ofstream(p) << text;
  return p;
}

// Mean column of the pixels that differ from `plain` by more than 40 levels in the upper half
// (rows are bottom-up): where the shaft and handle are drawn.
double drillColumn(const render::RgbImage& img, const render::RgbImage& plain) {
  double sum = 0.0, n = 0.0;
  for (int y = img.height / 2; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * img.width + x);
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(img.rgb[i + c] - plain.rgb[i + c]));
      if (d > 40) sum += x, n += 1.0;
    }
  return n > 0 ? sum / n : -1.0;
}

TEST(RenderCommand, TrajectoryWithRotationDrawsTheShaftTilted) {
  const double half = 0.5 * 35.0 * std::acos(-1.0) / 180.0;
  const auto traj = writeTrajectory("tilt_trajectory.csv",
                                    "t,x,y,z,qw,qx,qy,qz,buttons\n0,-2,-8,1,1,0,0,0,0\n1,-2,-8,1," +
                                        std::to_string(std::cos(half)) + ",0," +
                                        std::to_string(std::sin(half)) + ",0,0\n");
  const auto plainPng = out("traj_plain.png");
  const auto uprightPng = out("traj_upright.png");
  const auto tiltedPng = out("traj_tilted.png");
  const std::string base = "render cube12 --camera front --size 320x240 ";
  ASSERT_EQ(run(base + "--out " + plainPng.string()).rc, 0);
  CliRun r = run(base + "--trajectory " + traj.string() + " --at 0 --out " + uprightPng.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run(base + "--trajectory " + traj.string() + " --out " + tiltedPng.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const render::RgbImage plain = render::readPng(plainPng);
  const render::RgbImage upright = render::readPng(uprightPng);
  const render::RgbImage tilted = render::readPng(tiltedPng);
  EXPECT_TRUE(test::matchesBaseline(tilted, "cube12_front_trajectory_tilted"));
  EXPECT_GT(test::diffImages(upright, tilted).fractionOver, 0.005);
  const double cu = drillColumn(upright, plain), ct = drillColumn(tilted, plain);
  ASSERT_GT(cu, 0.0) << "no drill drawn";
  EXPECT_GT(ct, cu + 10.0) << "upright column " << cu << ", tilted " << ct;
}

TEST(RenderCommand, MalformedTrajectoryIsOneLineNamingFileAndLineExitTwo) {
  const auto traj = writeTrajectory("tilt_bad.csv",
                                    "t,x,y,z,qw,qx,qy,qz\n0,0,0,9,1,0,0,0\n"
                                    "1,0,0,9,2,0,0,0\n");
  const auto png = out("traj_bad.png");
  const CliRun r =
      run("render cube12 --size 64x64 --trajectory " + traj.string() + " --out " + png.string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("tilt_bad.csv:3: qw,qx,qy,qz is not a unit quaternion"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(png));
}

}  // namespace
}  // namespace tetdrill
