// SPDX-License-Identifier: AGPL-3.0-or-later
// The mouse drill's handpiece tilt in process (under xvfb-run): Shift+wheel tilts the shaft
// towards the viewer, Ctrl+Shift+wheel sideways, a plain wheel only zooms; the tilted drill is
// drawn (a baseline of the 3D view with the tilted shaft).
#include <gtest/gtest.h>

#include <QApplication>
#include <QTest>
#include <QWheelEvent>

#include <cmath>
#include <filesystem>

#include "gui_inprocess.h"
#include "gui_window.h"
#include "image_compare.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::gui {
namespace {

namespace fs = std::filesystem;

QApplication& app() {
  return test::inProcessApp("tetdrill_gui_device_tests",
                            fs::path(TETDRILL_TEST_OUTPUT) / "inprocess");
}

double angleDeg(const core::Vec3& a, const core::Vec3& b) {
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) /
                   std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) *
                             (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

void wheel(QWidget* view, int notches, Qt::KeyboardModifiers mods) {
  const QPointF pos(view->width() / 2.0, view->height() / 2.0);
  QWheelEvent e(pos, view->mapToGlobal(pos), QPoint(), QPoint(0, 120 * notches), Qt::NoButton, mods,
                Qt::NoScrollPhase, false);
  QApplication::sendEvent(view, &e);
}

// The 3D view's pixels out of a window screenshot (PNG rows are bottom-up).
render::RgbImage viewPixels(const render::RgbImage& shot, const QRect& r) {
  render::RgbImage out;
  out.width = r.width();
  out.height = r.height();
  out.rgb.resize(static_cast<std::size_t>(3) * out.width * out.height);
  for (int y = 0; y < out.height; ++y) {
    const int srcTop = r.top() + (out.height - 1 - y);  // top-down row of output row y
    const int src = shot.height - 1 - srcTop;
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.rgb[3 * (static_cast<std::size_t>(y) * out.width + x) + c] =
            shot.rgb[3 * (static_cast<std::size_t>(src) * shot.width + r.left() + x) + c];
  }
  return out;
}

TEST(GuiMouseTilt, ShiftWheelTiltsTheHandpieceAndTheViewShowsIt) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.5));
  ASSERT_TRUE(test::showOnCube12(w));
  w.setCameraPreset("front");
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  const core::Vec3 n{0.0, -1.0, 0.0};
  const core::Vec3 a0 = w.mouseDrillAxis(n);
  // A plain wheel zooms and leaves the axis alone.
  wheel(view, 1, Qt::NoModifier);
  EXPECT_LT(angleDeg(a0, w.mouseDrillAxis(n)), 1e-9);
  // Shift+wheel: 3 notches, 5 degrees each, about the screen's horizontal axis.
  wheel(view, 3, Qt::ShiftModifier);
  EXPECT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 15.0);
  const core::Vec3 a1 = w.mouseDrillAxis(n);
  EXPECT_NEAR(angleDeg(a0, a1), 15.0, 1e-6);
  // Ctrl+Shift+wheel: sideways, 2 notches.
  wheel(view, -2, Qt::ShiftModifier | Qt::ControlModifier);
  EXPECT_DOUBLE_EQ(w.mouseDrillTiltDeg(true), -10.0);
  // The front camera looks along +y with +z up: a turn about the view direction keeps the axis's
  // y component and turns its projection on the screen (x, z) by 10 degrees.
  const core::Vec3 a2 = w.mouseDrillAxis(n);
  EXPECT_NEAR(a2[1], a1[1], 1e-9);
  EXPECT_NEAR(angleDeg({a1[0], 0.0, a1[2]}, {a2[0], 0.0, a2[2]}), 10.0, 1e-6);
  EXPECT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 15.0);
  // Clamped at 60 degrees.
  wheel(view, 40, Qt::ShiftModifier);
  EXPECT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 60.0);

  // The picture: the drill over the front face, untilted and tilted 40 degrees sideways.
  w.setCameraPreset("front");
  wheel(view, -12, Qt::ShiftModifier);  // forward tilt back to 0
  wheel(view, 2, Qt::ShiftModifier | Qt::ControlModifier);
  ASSERT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 0.0);
  ASSERT_DOUBLE_EQ(w.mouseDrillTiltDeg(true), 0.0);
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mouseMove(view, centre);
  QTest::qWait(100);
  const fs::path out(TETDRILL_TEST_OUTPUT);
  const QRect rect(view->mapTo(&w, QPoint(0, 0)), view->size());
  w.saveWindowScreenshot(QString::fromStdString((out / "gui_tilt_upright_window.png").string()));
  wheel(view, 8, Qt::ShiftModifier | Qt::ControlModifier);
  QTest::mouseMove(view, centre + QPoint(1, 0));
  QTest::qWait(100);
  w.saveWindowScreenshot(QString::fromStdString((out / "gui_tilt_tilted_window.png").string()));
  const render::RgbImage upright =
      viewPixels(render::readPng(out / "gui_tilt_upright_window.png"), rect);
  const render::RgbImage tilted =
      viewPixels(render::readPng(out / "gui_tilt_tilted_window.png"), rect);
  EXPECT_GT(test::diffImages(upright, tilted).fractionOver, 0.002) << "the tilt is not drawn";
  EXPECT_TRUE(test::matchesBaseline(tilted, "gui_mouse_drill_tilted"));
}

}  // namespace
}  // namespace tetdrill::gui
