// SPDX-License-Identifier: AGPL-3.0-or-later
// The mouse in the microscope and in stereo, in process (needs an X display, else skips):
// the plain wheel steps the microscope's zoom and keeps its working distance and focus (a plain
// view still dollies); side-by-side picking maps the cursor in either half to that eye, checked
// against the picture itself; and the drill's handle stays inside the near plane when it points
// at the viewer.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCursor>
#include <QLabel>
#include <QScreen>
#include <QTest>
#include <QWheelEvent>

#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "gui_inprocess.h"
#include "gui_window.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::gui {
namespace {

namespace fs = std::filesystem;

QApplication& app() {
  return test::inProcessApp("tetdrill_gui_microscope_tests",
                            fs::path(TETDRILL_TEST_OUTPUT) / "inprocess");
}

void wheel(QWidget* view, int angle, Qt::KeyboardModifiers mods = Qt::NoModifier) {
  const QPointF pos(view->width() / 2.0, view->height() / 2.0);
  QWheelEvent e(pos, view->mapToGlobal(pos), QPoint(), QPoint(0, angle), Qt::NoButton, mods,
                Qt::NoScrollPhase, false);
  QApplication::sendEvent(view, &e);
}

vtkRenderer* rendererOf(VtkView* view) {
  return view->renderWindow()->GetRenderers()->GetFirstRenderer();
}

std::array<double, 3> focalPoint(vtkCamera* cam) {
  std::array<double, 3> f{};
  cam->GetFocalPoint(f.data());
  return f;
}

TEST(GuiMicroscopeMouse, WheelStepsTheZoomAndKeepsTheWorkingDistance) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.0));
  ASSERT_TRUE(test::showOnCube12(w));
  auto* view = w.findChild<VtkView*>("drillView");
  auto* status = w.findChild<QLabel*>("statusMicroscope");
  ASSERT_NE(view, nullptr);
  ASSERT_NE(status, nullptr);
  w.setMicroscope(10.0);
  vtkCamera* cam = rendererOf(view)->GetActiveCamera();
  const std::array<double, 3> f0 = focalPoint(cam);
  ASSERT_NEAR(cam->GetDistance(), render::kMicroscopeWorkingDistanceMm, 1e-9);

  const auto expectScope = [&](double zoom, const char* text) {
    EXPECT_TRUE(status->text().startsWith(text)) << status->text().toStdString();
    EXPECT_NEAR(cam->GetDistance(), render::kMicroscopeWorkingDistanceMm, 1e-9);
    EXPECT_NEAR(cam->GetViewAngle(), render::microscopeViewAngleDeg(zoom), 1e-9);
    const std::array<double, 3> f = focalPoint(cam);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], f0[k], 1e-9);
  };
  wheel(view, 120);  // one notch away from the user: in
  expectScope(16.0, "Microscope 16×");
  wheel(view, 120);  // the last step stays
  expectScope(16.0, "Microscope 16×");
  wheel(view, -240);
  expectScope(6.0, "Microscope 6×");
  wheel(view, -60);  // half a notch: nothing yet
  expectScope(6.0, "Microscope 6×");
  wheel(view, -60);  // the other half: one step
  expectScope(4.0, "Microscope 4× · field 50 mm · 250 mm working distance");
  w.saveWindowScreenshot(QString::fromStdString(
      (fs::path(TETDRILL_TEST_OUTPUT) / "gui_microscope_wheel_4x.png").string()));
  // Shift+wheel is still the handpiece tilt, and leaves the zoom alone.
  wheel(view, 120, Qt::ShiftModifier);
  EXPECT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 5.0);
  expectScope(4.0, "Microscope 4×");

  // A plain view: the wheel dollies as before.
  w.setCameraPreset("iso");
  const double d0 = cam->GetDistance();
  wheel(view, 120);
  EXPECT_NEAR(cam->GetDistance(), d0 / 1.1, 1e-6 * d0);
  EXPECT_FALSE(status->isVisible());
}

// Side by side: whether a cursor position picks the surface must agree with whether the picture
// shows the bone there, in both halves. Each half shows its eye's picture squeezed to half the
// width; picking over the whole window (the old behaviour) puts the cube's shadow in the wrong
// places: at twice the width, and over both halves at once.
TEST(GuiMicroscopeMouse, SideBySidePicksWhatEachHalfShows) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.0));
  ASSERT_TRUE(test::showOnCube12(w));
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  // The microscope focuses on the surface under the pointer, which earlier tests on the same X
  // server leave anywhere: put it outside the view, so that the focus is the cube's middle.
  const QRect viewRect(view->mapToGlobal(QPoint(0, 0)), view->size());
  const QRect screen = QGuiApplication::primaryScreen()->geometry();
  for (const QPoint& corner : {screen.bottomRight(), screen.topRight(), screen.bottomLeft()}) {
    if (!viewRect.contains(corner)) {
      QCursor::setPos(corner);
      break;
    }
  }
  QTest::qWait(50);
  w.setMicroscope(4.0);  // the whole cube and background around it in each half
  w.setStereo("side-by-side");
  view->renderNow();
  const render::RgbImage shot = render::grabWindow(view->renderWindow());
  ASSERT_GT(shot.width, 100);
  render::writePng(shot, fs::path(TETDRILL_TEST_OUTPUT) / "gui_side_by_side_pick.png");
  // Display pixel (x, y), origin bottom left: bone is light, the background dark.
  const auto bone = [&](int x, int y) {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * shot.width + x);
    return shot.rgb[i] + shot.rgb[i + 1] + shot.rgb[i + 2] > 3 * 110;
  };
  const double dpr = view->devicePixelRatioF();
  int agree = 0, disagree = 0, boneLeft = 0, boneRight = 0;
  for (int y = 6; y < shot.height - 6; y += 7) {
    for (int x = 6; x < shot.width - 6; x += 7) {
      const bool b = bone(x, y);
      bool edge = false;  // near a silhouette (or the seam): either answer is fine
      for (int dy = -2; dy <= 2 && !edge; ++dy)
        for (int dx = -2; dx <= 2 && !edge; ++dx) edge = bone(x + dx, y + dy) != b;
      if (edge || std::abs(x - shot.width / 2) < 6) continue;
      core::Vec3 p, n;
      const QPointF widget(x / dpr, (shot.height - 1 - y) / dpr);
      const bool hit = w.pickInView(widget, p, n);
      (hit == b ? agree : disagree) += 1;
      if (b) (x < shot.width / 2 ? boneLeft : boneRight) += 1;
    }
  }
  EXPECT_GT(boneLeft, 100);
  EXPECT_GT(boneRight, 100);
  // 0 here. A CI run of the whole suite, before the pointer was moved away above (the focus, and
  // so the cube's place in each half, then depended on where an earlier test left the pointer),
  // saw 47 of 12,907 (0.4 %); up to 1 % is tolerated. Picking over the whole window, the old
  // behaviour, gets about 11 % wrong.
  EXPECT_LE(100 * disagree, agree + disagree)
      << disagree << " of " << agree + disagree << " cursor positions";
  // To look at: the burr under a cursor on the right half's cube (in both halves, as each eye
  // sees it).
  const QPoint cursor(static_cast<int>(0.75 * view->width()), view->height() / 2);
  QTest::mouseMove(view, cursor);
  QTest::qWait(100);
  QTest::mouseMove(view, cursor + QPoint(1, 0));
  QTest::qWait(100);
  w.saveWindowScreenshot(QString::fromStdString(
      (fs::path(TETDRILL_TEST_OUTPUT) / "gui_side_by_side_drill.png").string()));
  w.setStereo("off");
}

TEST(GuiMicroscopeMouse, HandlePointingAtTheViewerStaysInsideTheNearPlane) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.5));
  ASSERT_TRUE(test::showOnCube12(w));
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  w.setCameraPreset("front");
  w.setMicroscope(4.0);
  wheel(view, 12 * 120, Qt::ShiftModifier);  // 60 degrees towards the viewer
  ASSERT_DOUBLE_EQ(w.mouseDrillTiltDeg(false), 60.0);
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mouseMove(view, centre);
  QTest::qWait(100);
  QTest::mouseMove(view, centre + QPoint(1, 0));
  QTest::qWait(100);
  vtkRenderer* ren = rendererOf(view);
  vtkCamera* cam = ren->GetActiveCamera();
  // Depth of the drill's handle end: the nearest corner of everything drawn, along the view.
  double b[6];
  ren->ComputeVisiblePropBounds(b);
  double pos[3], dop[3];
  cam->GetPosition(pos);
  cam->GetDirectionOfProjection(dop);
  double nearest = 1e300;
  for (int c = 0; c < 8; ++c) {
    const double q[3] = {b[c & 1], b[2 + ((c >> 1) & 1)], b[4 + ((c >> 2) & 1)]};
    nearest = std::min(
        nearest, (q[0] - pos[0]) * dop[0] + (q[1] - pos[1]) * dop[1] + (q[2] - pos[2]) * dop[2]);
  }
  const double* range = cam->GetClippingRange();
  // The handle reaches well in front of the cube (which is within ~12 mm of the focus)...
  EXPECT_LT(nearest, cam->GetDistance() - 30.0);
  // ...and the near plane is in front of it, while still far from the camera (depth precision).
  EXPECT_LE(range[0], nearest);
  EXPECT_GT(range[0], 0.5 * nearest);
  w.saveWindowScreenshot(
      QString::fromStdString((fs::path(TETDRILL_TEST_OUTPUT) / "gui_handle_near.png").string()));
}

}  // namespace
}  // namespace tetdrill::gui
