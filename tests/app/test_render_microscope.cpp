// SPDX-License-Identifier: AGPL-3.0-or-later
// The microscope view and stereo (issue 13), label `render` (EGL, no display): the field-of-view
// model, the camera at the working distance with its headlight, a known sphere whose projected
// size follows the zoom, red/cyan disparity of the anaglyph, a horizontal shift between the
// halves of side-by-side, and the baselines (microscope 4x and 10x, anaglyph, side by side).
#include <gtest/gtest.h>

#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkLightCollection.h>
#include <vtkRenderer.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "image_compare.h"
#include "microscope_scenes.h"
#include "render_scenes.h"
#include "tetdrill/core/error.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/stereo.h"

namespace tetdrill {
namespace {

constexpr int kW = 400;
constexpr int kH = 300;

int lightsOn(vtkRenderer* r) {
  int n = 0;
  r->GetLights()->InitTraversal();
  while (vtkLight* l = r->GetLights()->GetNextItem()) n += l->GetSwitch() != 0 ? 1 : 0;
  return n;
}

TEST(Microscope, FieldOfViewModelAndZoomSteps) {
  EXPECT_DOUBLE_EQ(render::microscopeFieldMm(4.0), 50.0);
  EXPECT_DOUBLE_EQ(render::microscopeFieldMm(16.0), 12.5);
  // 2 atan(25 / 250) and 2 atan(6.25 / 250).
  EXPECT_NEAR(render::microscopeViewAngleDeg(4.0), 11.421, 1e-3);
  EXPECT_NEAR(render::microscopeViewAngleDeg(16.0), 2.8642, 1e-3);
  EXPECT_NEAR(render::microscopeEyeAngleDeg(), 5.0388, 1e-3);  // 2 atan(11 / 250)
  EXPECT_EQ(render::parseMicroscopeZoom("10"), 10.0);
  EXPECT_EQ(render::parseMicroscopeZoom("16x"), 16.0);
  EXPECT_THROW((void)render::parseMicroscopeZoom("7"), InputError);
  EXPECT_THROW((void)render::parseMicroscopeZoom("10xx"), InputError);
  EXPECT_THROW((void)render::parseMicroscopeZoom(""), InputError);
  try {
    (void)render::parseMicroscopeZoom("3", "--zoom");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--zoom: '3' is not a microscope zoom step (expected 4, 6, 10 or 16)");
  }
  EXPECT_EQ(render::nextMicroscopeZoom(10.0, 1), 16.0);
  EXPECT_EQ(render::nextMicroscopeZoom(16.0, 1), 16.0);
  EXPECT_EQ(render::nextMicroscopeZoom(6.0, -1), 4.0);
  EXPECT_EQ(render::nextMicroscopeZoom(4.0, -1), 4.0);
  EXPECT_EQ(render::nextMicroscopeZoom(7.0, 0), 6.0);
  EXPECT_EQ(render::parseCameraPreset("microscope"), render::CameraPreset::kMicroscope);
  EXPECT_EQ(render::parseStereoMode("side-by-side"), render::StereoMode::kSideBySide);
  EXPECT_EQ(render::parseStereoMode("anaglyph"), render::StereoMode::kAnaglyph);
  EXPECT_THROW((void)render::parseStereoMode("red-blue"), InputError);
}

TEST(Microscope, CameraAtTheWorkingDistanceLitFromTheViewingDirection) {
  render::BoneScene scene;
  vtkRenderer* ren = scene.renderer();
  const int kitLights = lightsOn(ren);
  ASSERT_GT(kitLights, 1);
  render::MicroscopeView v;
  v.zoom = 6.0;
  v.focus = {1.0, 2.0, 3.0};
  v.directionOfProjection = {0.0, 0.0, -2.0};
  v.viewUp = {0.0, 1.0, 0.0};
  render::applyMicroscope(ren, v);
  vtkCamera* cam = ren->GetActiveCamera();
  double p[3], f[3];
  cam->GetPosition(p);
  cam->GetFocalPoint(f);
  EXPECT_NEAR(p[0], 1.0, 1e-9);
  EXPECT_NEAR(p[1], 2.0, 1e-9);
  EXPECT_NEAR(p[2], 253.0, 1e-9);
  EXPECT_NEAR(f[2], 3.0, 1e-9);
  EXPECT_NEAR(cam->GetViewAngle(), render::microscopeViewAngleDeg(6.0), 1e-9);
  EXPECT_NEAR(cam->GetEyeAngle(), render::microscopeEyeAngleDeg(), 1e-9);
  // One light, at the camera and following it.
  EXPECT_TRUE(render::microscopeLightOn(ren));
  EXPECT_EQ(lightsOn(ren), 1);
  render::applyMicroscope(ren, v);  // again: still one headlight
  EXPECT_EQ(lightsOn(ren), 1);
  // A framing preset gives the light kit back.
  scene.applyCamera(render::CameraPreset::kIso);
  EXPECT_FALSE(render::microscopeLightOn(ren));
  EXPECT_EQ(lightsOn(ren), kitLights);
  EXPECT_NEAR(cam->GetViewAngle(), 30.0 / 1.05, 1e-9);  // the presets zoom 1.05
  v.zoom = 0.0;
  EXPECT_THROW(render::applyMicroscope(ren, v), InputError);
}

// The known sphere's diameter on the image follows the field-of-view model: 4x shows a field
// four times as wide as 16x.
TEST(Microscope, ZoomSixteenShowsAQuarterOfTheFieldOfFour) {
  render::BoneScene empty;
  render::applyMicroscope(empty.renderer(), test::sphereView(4.0));
  const render::RgbImage background = render::renderOffscreen(empty, kW, kH);
  render::BoneScene scene;
  test::addSphere(scene);
  double measured[2] = {0, 0};
  int i = 0;
  for (const double zoom : {4.0, 16.0}) {
    render::applyMicroscope(scene.renderer(), test::sphereView(zoom));
    const render::RgbImage img = render::renderOffscreen(scene, kW, kH);
    const test::Extent e = test::extent(test::foreground(img, background, -1, 0, kW));
    const double want = test::expectedSpherePixels(zoom, kH);
    std::printf("zoom %gx: sphere %d x %d px, model %.1f px\n", zoom, e.width, e.height, want);
    EXPECT_NEAR(e.height, want, 2.0 + 0.04 * want) << zoom;
    EXPECT_NEAR(e.width, want, 2.0 + 0.04 * want) << zoom;
    EXPECT_NEAR(e.centreX, 0.5 * (kW - 1), 1.5) << zoom;
    measured[i++] = e.height;
  }
  EXPECT_NEAR(measured[1] / measured[0], 4.0, 0.5);
}

/// The sphere scene at 10x in a stereo mode, and the background alone in the same mode.
struct StereoShots {
  render::RgbImage image;
  render::RgbImage background;
};

StereoShots sphereShots(render::StereoMode mode, int w, int h) {
  StereoShots s;
  render::BoneScene empty;
  render::applyMicroscope(empty.renderer(), test::sphereView(10.0));
  s.background = render::renderOffscreen(empty, w, h, mode);
  render::BoneScene scene;
  test::addSphere(scene);
  render::applyMicroscope(scene.renderer(), test::sphereView(10.0));
  s.image = render::renderOffscreen(scene, w, h, mode);
  return s;
}

// Anaglyph: the red channel is the left eye, green (and blue) the right. The sphere, 10 mm in
// front of the focal plane, is seen shifted right by the left eye: the red silhouette lies to
// the right of the green one by the model's disparity. In a mono render they coincide.
TEST(Stereo, AnaglyphRedAndCyanShowTheSphereWithTheModelsDisparity) {
  const double want = test::expectedDisparityPixels(10.0, kH);
  for (const render::StereoMode mode : {render::StereoMode::kOff, render::StereoMode::kAnaglyph}) {
    const StereoShots s = sphereShots(mode, kW, kH);
    const test::Mask red = test::foreground(s.image, s.background, 0, 0, kW);
    const test::Mask green = test::foreground(s.image, s.background, 1, 0, kW);
    ASSERT_GT(red.count(), 200u);
    ASSERT_GT(green.count(), 200u);
    const test::Shift shift = test::bestShift(red, green);
    const test::Extent er = test::extent(red);
    const test::Extent eg = test::extent(green);
    std::printf("%s: red is green shifted by %d px (mismatch %zu px; model %.1f px)\n",
                render::stereoModeName(mode), shift.dx, shift.left, want);
    EXPECT_EQ(er.height, eg.height);  // a horizontal shift only
    if (mode == render::StereoMode::kOff) {
      EXPECT_EQ(shift.dx, 0);
      EXPECT_LT(test::mismatch(red, green, 0), red.count() / 20);
    } else {
      EXPECT_NEAR(shift.dx, want, 2.0);
      // The unshifted channels disagree on most of the silhouette.
      EXPECT_GT(test::mismatch(red, green, 0), red.count() / 2);
    }
  }
}

// Side by side: the left half is the left eye, the right half the right eye; each half is a
// whole view (the sphere in its middle, its size as in mono), the halves differ by the model's
// horizontal shift.
TEST(Stereo, SideBySideHalvesDifferByTheModelsHorizontalShift) {
  const double want = test::expectedDisparityPixels(10.0, kH);
  const StereoShots s = sphereShots(render::StereoMode::kSideBySide, 2 * kW, kH);
  const test::Mask left = test::foreground(s.image, s.background, -1, 0, kW);
  const test::Mask right = test::foreground(s.image, s.background, -1, kW, kW);
  const test::Extent el = test::extent(left);
  const test::Extent er = test::extent(right);
  const double size = test::expectedSpherePixels(10.0, kH);
  std::printf("side by side: sphere left half %d x %d at x %.1f, right half %d x %d at x %.1f\n",
              el.width, el.height, el.centreX, er.width, er.height, er.centreX);
  EXPECT_NEAR(el.height, size, 2.0 + 0.04 * size);
  EXPECT_NEAR(er.height, size, 2.0 + 0.04 * size);
  EXPECT_NEAR(el.width, el.height, 2.0);  // each half has its own aspect ratio: round
  EXPECT_EQ(el.height, er.height);
  const test::Shift shift = test::bestShift(left, right);
  std::printf("side by side: left half is the right half shifted by %d px (model %.1f)\n", shift.dx,
              want);
  EXPECT_NEAR(shift.dx, want, 2.0);
  EXPECT_LT(shift.left, left.count() / 10);
  EXPECT_NEAR(0.5 * (el.centreX + er.centreX), 0.5 * (kW - 1), 1.5);
}

TEST(Stereo, OffscreenCrystalEyesIsRefusedWithOneLine) {
  render::BoneScene scene;
  try {
    (void)render::renderOffscreen(scene, kW, kH, render::StereoMode::kCrystalEyes);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("crystal-eyes"), std::string::npos);
  }
}

TEST(MicroscopeBaseline, Cube12At4xAnd10x) {
  const render::RgbImage four = test::cubeUnderMicroscope(4.0, render::StereoMode::kOff, kW, kH);
  const render::RgbImage ten = test::cubeUnderMicroscope(10.0, render::StereoMode::kOff, kW, kH);
  EXPECT_TRUE(test::matchesBaseline(four, "cube12_microscope_4x"));
  EXPECT_TRUE(test::matchesBaseline(ten, "cube12_microscope_10x"));
  EXPECT_GT(test::diffImages(four, ten).meanAbs, 5.0);
}

TEST(MicroscopeBaseline, Cube12AnaglyphAndSideBySideAt6x) {
  const render::RgbImage mono = test::cubeUnderMicroscope(6.0, render::StereoMode::kOff, kW, kH);
  const render::RgbImage ana =
      test::cubeUnderMicroscope(6.0, render::StereoMode::kAnaglyph, kW, kH);
  const render::RgbImage sbs =
      test::cubeUnderMicroscope(6.0, render::StereoMode::kSideBySide, 2 * kW, kH);
  EXPECT_TRUE(test::matchesBaseline(ana, "cube12_microscope_anaglyph"));
  EXPECT_TRUE(test::matchesBaseline(sbs, "cube12_microscope_side_by_side"));
  EXPECT_GT(test::diffImages(mono, ana).meanAbs, 2.0);
}

struct Cli {
  int rc = -1;
  std::string err;
};

/// `tetdrill ARGS`, stderr kept (one file per call: ctest runs tests in parallel processes).
Cli runCli(const std::string& args, const std::string& tag) {
  const auto errFile = std::filesystem::path(TETDRILL_TEST_OUTPUT) / ("scope_" + tag + ".stderr");
  const int status = std::system(
      (std::string(TETDRILL_CLI_EXE) + " " + args + " > /dev/null 2> " + errFile.string()).c_str());
  Cli r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errFile);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

TEST(RenderCommandMicroscope, WritesTheMicroscopeAndStereoPictures) {
  const auto dir = std::filesystem::path(TETDRILL_TEST_OUTPUT);
  const auto mono = dir / "cli_scope_16x.png";
  const auto ana = dir / "cli_scope_16x_anaglyph.png";
  const auto sbs = dir / "cli_scope_16x_sbs.png";
  for (const auto& f : {mono, ana, sbs}) std::filesystem::remove(f);
  const std::string base = "render cube12 --camera microscope --zoom 16 --size 320x240 ";
  ASSERT_EQ(runCli(base + "--out " + mono.string(), "mono").rc, 0);
  ASSERT_EQ(runCli(base + "--stereo anaglyph --out " + ana.string(), "ana").rc, 0);
  ASSERT_EQ(runCli(base + "--stereo side-by-side --out " + sbs.string(), "sbs").rc, 0);
  const render::RgbImage m = render::readPng(mono);
  const render::RgbImage a = render::readPng(ana);
  const render::RgbImage s = render::readPng(sbs);
  EXPECT_EQ(m.width, 320);
  EXPECT_EQ(a.height, 240);
  EXPECT_GT(test::diffImages(m, a).meanAbs, 2.0);
  EXPECT_GT(test::diffImages(m, s).meanAbs, 2.0);
  // The same render in process (the centre of the cube, iso direction, 16x).
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kMicroscope);
  render::MicroscopeView v;
  v.zoom = 16.0;
  render::applyMicroscope(scene.renderer(), v);
  EXPECT_TRUE(test::sameWithinBaselineThreshold(m, render::renderOffscreen(scene, 320, 240)));
}

TEST(RenderCommandMicroscope, BadZoomOrStereoIsOneLineExitTwoNothingWritten) {
  const auto png = std::filesystem::path(TETDRILL_TEST_OUTPUT) / "cli_scope_bad.png";
  std::filesystem::remove(png);
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"--camera microscope --zoom 7", "--zoom: '7' is not a microscope zoom step"},
      {"--camera iso --zoom 10", "--zoom: only with --camera microscope"},
      {"--camera microscope --stereo wobble", "--stereo: unknown stereo mode 'wobble'"},
      {"--camera microscope --stereo crystal-eyes", "--stereo: crystal-eyes needs a stereo"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const Cli r = runCli(std::string("render cube12 ") + c.args + " --out " + png.string(),
                         "bad" + std::to_string(i++));
    EXPECT_EQ(r.rc, 2) << c.args;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(png)) << c.args;
  }
}

}  // namespace
}  // namespace tetdrill
