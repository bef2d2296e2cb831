// SPDX-License-Identifier: AGPL-3.0-or-later
// Under Xvfb (label app): the same scene through the EGL backend (no X) and through the X11
// backend gives the same picture within the baseline threshold, in process and through
// `tetdrill render`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "image_compare.h"
#include "render_scenes.h"
#include "require_display.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

constexpr int kW = 400;
constexpr int kH = 300;

void expectSameThroughBothBackends(render::BoneScene& scene, const std::string& name) {
  const render::RgbImage egl = render::renderOffscreen(scene, kW, kH, render::RenderBackend::kEgl);
  const render::RgbImage x11 = render::renderOffscreen(scene, kW, kH, render::RenderBackend::kX11);
  const std::filesystem::path dir(TETDRILL_TEST_OUTPUT);
  render::writePng(egl, dir / (name + "_egl.png"));
  render::writePng(x11, dir / (name + "_x11.png"));
  const ::testing::AssertionResult same = test::sameWithinBaselineThreshold(egl, x11);
  EXPECT_TRUE(same) << name;
  std::cout << "egl vs x11, " << name << ": " << same.message() << "\n";
  // Both also match the committed baseline where there is one.
  if (std::filesystem::exists(std::filesystem::path(TETDRILL_APP_BASELINES) / (name + ".png"))) {
    EXPECT_TRUE(test::matchesBaseline(egl, name)) << "egl";
    EXPECT_TRUE(test::matchesBaseline(x11, name)) << "x11";
  }
}

TEST(RenderBackends, EglAndX11ShowTheSameScene) {
  REQUIRE_DISPLAY();
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kIso);
  expectSameThroughBothBackends(scene, "cube12_iso_before");
  scene.updateRoots(mesh, test::knownStroke(mesh, {&scene}));
  expectSameThroughBothBackends(scene, "cube12_iso_after_stroke");
  scene.applyCamera(render::CameraPreset::kFront);
  render::DrillPose pose;
  pose.center = {2.0, -6.0, 2.0};
  pose.axis = {0.3, -1.0, 0.5};
  pose.burrRadius = 1.5;
  scene.setDrill(pose);
  expectSameThroughBothBackends(scene, "cube12_front_drilled_with_drill");
}

int run(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The "done when": `tetdrill render drilled.vtp --out shot.png` with DISPLAY unset writes
// the picture it writes on the X server, within the baseline threshold.
TEST(RenderBackends, RenderCommandWithoutDisplayMatchesXvfb) {
  REQUIRE_DISPLAY();
  core::HierarchicalMesh mesh = test::cube();
  test::knownStroke(mesh);
  const std::filesystem::path dir(TETDRILL_TEST_OUTPUT);
  const std::filesystem::path vtp = dir / "drilled.vtp";
  io::writeSurface(mesh.visibleSurface(), vtp);
  const std::filesystem::path headless = dir / "shot_no_display.png";
  const std::filesystem::path onX = dir / "shot_xvfb.png";
  std::filesystem::remove(headless);
  std::filesystem::remove(onX);
  const std::string exe = TETDRILL_CLI_EXE;
  ASSERT_EQ(run("env -u DISPLAY " + exe + " render " + vtp.string() + " --out " +
                headless.string() + " > /dev/null"),
            0);
  ASSERT_EQ(run(exe + " render " + vtp.string() + " --backend x11 --out " + onX.string() +
                " > /dev/null"),
            0);
  const render::RgbImage a = render::readPng(headless);
  const render::RgbImage b = render::readPng(onX);
  EXPECT_EQ(a.width, 1024);
  const ::testing::AssertionResult same = test::sameWithinBaselineThreshold(a, b);
  EXPECT_TRUE(same);
  std::cout << "tetdrill render, no display vs Xvfb: " << same.message() << "\n";
  // And not trivially: the drilled cube differs from the undrilled one beyond that threshold.
  const std::filesystem::path plain = dir / "shot_cube12.png";
  ASSERT_EQ(
      run("env -u DISPLAY " + exe + " render cube12 --out " + plain.string() + " > /dev/null"), 0);
  EXPECT_FALSE(test::sameWithinBaselineThreshold(a, render::readPng(plain)));
}

}  // namespace
}  // namespace tetdrill
