// SPDX-License-Identifier: AGPL-3.0-or-later
// Under Xvfb (label app): the microscope's stereo pictures through VTK's offscreen X window match
// the baselines the EGL backend made (test_render_microscope.cpp), the anaglyph's red and cyan
// show the sphere with the model's disparity there too, and the display's lack of a stereo
// visual is reported in one sentence.
#include <gtest/gtest.h>

#include <X11/Xlib.h>

#include <cstdio>
#include <string>

#include "image_compare.h"
#include "microscope_scenes.h"
#include "render_scenes.h"
#include "require_display.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/stereo.h"

namespace tetdrill {
namespace {

constexpr int kW = 400;
constexpr int kH = 300;

TEST(StereoX11, AnaglyphAndSideBySideMatchTheBaselines) {
  REQUIRE_DISPLAY();
  const render::RgbImage ana = test::cubeUnderMicroscope(6.0, render::StereoMode::kAnaglyph, kW, kH,
                                                         render::RenderBackend::kX11);
  const render::RgbImage sbs = test::cubeUnderMicroscope(6.0, render::StereoMode::kSideBySide,
                                                         2 * kW, kH, render::RenderBackend::kX11);
  const render::RgbImage ten = test::cubeUnderMicroscope(10.0, render::StereoMode::kOff, kW, kH,
                                                         render::RenderBackend::kX11);
  const std::filesystem::path dir(TETDRILL_TEST_OUTPUT);
  render::writePng(ana, dir / "x11_cube12_microscope_anaglyph.png");
  render::writePng(sbs, dir / "x11_cube12_microscope_side_by_side.png");
  const std::filesystem::path base(TETDRILL_APP_BASELINES);
  EXPECT_TRUE(test::sameWithinBaselineThreshold(
      ana, render::readPng(base / "cube12_microscope_anaglyph.png")));
  EXPECT_TRUE(test::sameWithinBaselineThreshold(
      sbs, render::readPng(base / "cube12_microscope_side_by_side.png")));
  EXPECT_TRUE(
      test::sameWithinBaselineThreshold(ten, render::readPng(base / "cube12_microscope_10x.png")));
}

TEST(StereoX11, AnaglyphDisparityOfTheKnownSphere) {
  REQUIRE_DISPLAY();
  render::BoneScene empty;
  render::applyMicroscope(empty.renderer(), test::sphereView(10.0));
  const render::RgbImage bg = render::renderOffscreen(empty, kW, kH, render::StereoMode::kAnaglyph,
                                                      render::RenderBackend::kX11);
  render::BoneScene scene;
  test::addSphere(scene);
  render::applyMicroscope(scene.renderer(), test::sphereView(10.0));
  const render::RgbImage img = render::renderOffscreen(scene, kW, kH, render::StereoMode::kAnaglyph,
                                                       render::RenderBackend::kX11);
  const test::Mask red = test::foreground(img, bg, 0, 0, kW);
  const test::Mask green = test::foreground(img, bg, 1, 0, kW);
  ASSERT_GT(red.count(), 200u);
  const test::Shift s = test::bestShift(red, green);
  std::printf("x11 anaglyph: red is green shifted by %d px (model %.1f)\n", s.dx,
              test::expectedDisparityPixels(10.0, kH));
  EXPECT_NEAR(s.dx, test::expectedDisparityPixels(10.0, kH), 2.0);
}

TEST(StereoX11, StereoVisualQueryAnswersWithAReason) {
  REQUIRE_DISPLAY();
  Display* d = XOpenDisplay(nullptr);
  ASSERT_NE(d, nullptr);
  std::string why;
  const bool stereo = render::displayOffersStereoVisual(d, &why);
  XCloseDisplay(d);
  std::printf("stereo visual: %s%s\n", stereo ? "yes" : "no, ", why.c_str());
  if (stereo) {
    EXPECT_TRUE(why.empty());
  } else {
    EXPECT_NE(why.find("stereo"), std::string::npos);
    EXPECT_EQ(why.find('\n'), std::string::npos);
  }
  EXPECT_FALSE(render::displayOffersStereoVisual(nullptr, &why));
}

}  // namespace
}  // namespace tetdrill
