// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-gui's microscope and stereo (View ▸ Microscope, View ▸ Stereo; --camera microscope
// --zoom N --stereo MODE) end to end under xvfb-run: the zoom steps change the picture, the
// anaglyph shows red and cyan fringes that the mono view does not, bad values are one line and
// a non-zero exit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "gui_test_support.h"
#include "image_compare.h"
#include "require_display.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

fs::path outDir() { return fs::path(TETDRILL_TEST_OUTPUT) / "gui_microscope"; }

test::GuiRun runGui(const std::string& args) {
  return test::runGuiIn(outDir(), TETDRILL_GUI_EXE, args);
}

/// Fraction of the 3D view's pixels (the window's left 60 %, below the tool bar, above the
/// status bar) whose red and green differ by more than 60 levels: red or cyan fringes. The bone
/// and the grey background have red close to green.
double redCyanFraction(const render::RgbImage& img) {
  std::size_t n = 0;
  std::size_t total = 0;
  // Rows are bottom-up: skip 40 rows of status bar at the bottom, 80 of menus at the top.
  for (int y = 40; y < img.height - 80; ++y)
    for (int x = 0; x < img.width * 6 / 10; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * img.width + x);
      n += std::abs(int(img.rgb[i]) - int(img.rgb[i + 1])) > 60 ? 1 : 0;
      ++total;
    }
  return total == 0 ? 0.0 : static_cast<double>(n) / static_cast<double>(total);
}

render::RgbImage shot(const std::string& name, const std::string& options) {
  const fs::path png = test::freshPath(outDir(), name);
  const test::GuiRun r =
      runGui("cube12 --size 900x600 " + options + " --screenshot " + png.string() + " --quit");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  return render::readPng(png);
}

TEST(GuiMicroscope, ZoomStepsAndAnaglyphChangeTheView) {
  REQUIRE_DISPLAY();
  const render::RgbImage four = shot("scope_4x.png", "--camera microscope --zoom 4");
  const render::RgbImage sixteen = shot("scope_16x.png", "--camera microscope --zoom 16");
  const render::RgbImage mono = shot("scope_6x.png", "--zoom 6");
  const render::RgbImage ana = shot("scope_6x_anaglyph.png", "--zoom 6 --stereo anaglyph");
  EXPECT_GT(test::diffImages(four, sixteen).meanAbs, 5.0);
  const double fringeMono = redCyanFraction(mono);
  const double fringeAna = redCyanFraction(ana);
  std::printf("red/cyan pixels: mono %.4f, anaglyph %.4f\n", fringeMono, fringeAna);
  EXPECT_LT(fringeMono, 0.0005);
  EXPECT_GT(fringeAna, fringeMono + 0.0015);
}

TEST(GuiMicroscope, BadZoomOrStereoIsOneLineAndNonZeroExit) {
  REQUIRE_DISPLAY();
  const test::GuiRun zoom = runGui("cube12 --zoom 7 --quit");
  EXPECT_NE(zoom.exitCode, 0);
  EXPECT_NE(zoom.output.find("--zoom: '7' is not a microscope zoom step"), std::string::npos)
      << zoom.output;
  const test::GuiRun mode = runGui("cube12 --stereo wobble --quit");
  EXPECT_NE(mode.exitCode, 0);
  EXPECT_NE(mode.output.find("unknown stereo mode 'wobble'"), std::string::npos) << mode.output;
}

}  // namespace
}  // namespace tetdrill
