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
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "gui_inprocess.h"
#include "gui_window.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/stereo.h"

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

// Side by side, per microscope focus: what the picture shows (bone light, background dark) and
// what picking finds, at display pixel centres of both halves.
struct SideBySideCheck {
  int samples = 0;       ///< cursor positions at least 1 px from any silhouette
  int disagree = 0;      ///< of those, where pick and picture disagree
  int bone[2] = {};      ///< samples on bone, left and right half
  double shift[2] = {};  ///< mean horizontal pick edge − picture edge (px), left and right half
  int edges[2] = {};     ///< silhouette crossings behind `shift`
};

SideBySideCheck checkSideBySide(MainWindow& w, VtkView* view, const std::string& png) {
  view->renderNow();
  const render::RgbImage shot = render::grabWindow(view->renderWindow());
  render::writePng(shot, fs::path(TETDRILL_TEST_OUTPUT) / png);
  SideBySideCheck c;
  if (shot.width < 100) return c;
  const int width = shot.width;
  // Display pixel (x, y), origin bottom left.
  const auto bone = [&](int x, int y) {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return shot.rgb[i] + shot.rgb[i + 1] + shot.rgb[i + 2] > 3 * 110;
  };
  // Picks at display point (x, y) (pixel centres at +0.5) through the widget, as the mouse does
  // (VtkView::toDisplay inverted).
  const double dpr = view->devicePixelRatioF();
  const auto pick = [&](double x, double y) {
    core::Vec3 p, n;
    return w.pickInView(QPointF(x / dpr, view->height() - 1 - y / dpr), p, n);
  };
  const int rightStart = (width + 1) / 2;  // vtkStereoCompositor's ceil(W / 2)
  const auto half = [&](int x) { return x < rightStart ? 0 : 1; };
  // 1. Every 7th pixel whose 3 × 3 neighbourhood is all bone or all background (so the pixel
  // centre is at least 1 px from the silhouette): pick and picture must agree.
  for (int y = 6; y < shot.height - 6; y += 7) {
    for (int x = 6; x < width - 6; x += 7) {
      if (std::abs(x - rightStart) < 6) continue;  // the seam
      const bool b = bone(x, y);
      bool edge = false;
      for (int dy = -1; dy <= 1 && !edge; ++dy)
        for (int dx = -1; dx <= 1 && !edge; ++dx) edge = bone(x + dx, y + dy) != b;
      if (edge) continue;
      ++c.samples;
      if (pick(x + 0.5, y + 0.5) != b) ++c.disagree;
      if (b) ++c.bone[half(x)];
    }
  }
  // 2. Along every 9th row, where the picture changes between pixels x and x + 1 (edge at x + 1),
  // the pick's own edge by bisection: the mean offset of rising (into bone) and falling edges is
  // the half's shift. The picker's tolerance widens both alike and cancels.
  double sum[2][2] = {};
  int count[2][2] = {};
  for (int y = 10; y < shot.height - 10; y += 9) {
    for (int x = 8; x + 9 < width - 2; ++x) {
      if (std::abs(x - rightStart) < 10) continue;
      const bool a = bone(x, y);
      if (a == bone(x + 1, y)) continue;
      double lo = x - 6.5, hi = x + 7.5;
      if (pick(lo, y + 0.5) != a || pick(hi, y + 0.5) == a) continue;
      for (int it = 0; it < 12; ++it) {
        const double m = 0.5 * (lo + hi);
        (pick(m, y + 0.5) == a ? lo : hi) = m;
      }
      const int h = half(x);
      sum[h][a ? 1 : 0] += 0.5 * (lo + hi) - (x + 1.0);
      count[h][a ? 1 : 0] += 1;
    }
  }
  for (int h = 0; h < 2; ++h) {
    c.edges[h] = count[h][0] + count[h][1];
    if (count[h][0] > 0 && count[h][1] > 0)
      c.shift[h] = 0.5 * (sum[h][0] / count[h][0] + sum[h][1] / count[h][1]);
  }
  return c;
}

// Side by side: whether a cursor position picks the surface must agree with whether the picture
// shows the bone there, in both halves, also with the microscope focused off the cube's middle
// (the microscope focuses on the surface under the pointer, so on any point of the bone). Each
// half shows its eye's picture, squeezed to half the width and sheared for that eye. Picking over
// the whole window (session 7) got about 11 % of cursor positions wrong. Picking through the
// eye's half with VTK's centre ray (session 8: vtkRenderer::DisplayToWorld leaves the eyes' shear
// out) put each half's pick a few pixels off the picture, the two halves in opposite directions:
// about 3 px with the cube 4 mm off the focal plane.
TEST(GuiMicroscopeMouse, SideBySidePicksWhatEachHalfShows) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.0));
  ASSERT_TRUE(test::showOnCube12(w));
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  // The pointer outside the view: the first focus is then the cube's middle, and no burr is
  // drawn under it (picking ignores the drill).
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
  vtkRenderer* ren = rendererOf(view);
  const render::CameraFrame frame = render::cameraFrame(ren);
  const std::array<double, 3> middle = focalPoint(ren->GetActiveCamera());
  const core::Vec3& dop = frame.directionOfProjection;
  const core::Vec3& up = frame.viewUp;
  const core::Vec3 right{dop[1] * up[2] - dop[2] * up[1], dop[2] * up[0] - dop[0] * up[2],
                         dop[0] * up[1] - dop[1] * up[0]};
  // Foci: the middle, then 4 mm behind and in front of it (along the view) and 2 mm aside, as
  // the pointer over a face, an edge or a corner of the 10 mm cube gives.
  struct Focus {
    const char* name;
    double side, rise, depth;  // mm along right, up, the view
  };
  for (const Focus& f :
       {Focus{"middle", 0, 0, 0}, Focus{"behind", 0, 0, 4}, Focus{"in_front", 0, 0, -4},
        Focus{"aside_behind", 2, -1.5, 3}, Focus{"aside_in_front", -2, 1.5, -3}}) {
    SCOPED_TRACE(f.name);
    render::MicroscopeView v;
    v.zoom = 4.0;
    for (int k = 0; k < 3; ++k)
      v.focus[k] = middle[k] + f.side * right[k] + f.rise * up[k] + f.depth * dop[k];
    v.directionOfProjection = dop;
    v.viewUp = up;
    render::applyMicroscope(ren, v);
    const SideBySideCheck c =
        checkSideBySide(w, view, std::string("gui_side_by_side_pick_") + f.name + ".png");
    EXPECT_GT(c.bone[0], 100);
    EXPECT_GT(c.bone[1], 100);
    EXPECT_GT(c.samples, 5000);
    // Only pixels on a silhouette (within 1 px of it) may disagree. Session 8's centre ray got
    // 7–54 wrong off the middle, and 8 at the middle (its columns were a quarter pixel off).
    EXPECT_EQ(c.disagree, 0) << c.disagree << " of " << c.samples << " cursor positions";
    // No shift left in either half (the centre ray: ±2–3 px, opposite in the two halves).
    for (int h = 0; h < 2; ++h) {
      EXPECT_GT(c.edges[h], 40) << "half " << h;
      EXPECT_LT(std::abs(c.shift[h]), 0.4)
          << "half " << h << ": pick edges " << c.shift[h] << " px off the picture's";
    }
    std::printf("side by side, focus %s: %d of %d disagree; shift left %+.2f px, right %+.2f px\n",
                f.name, c.disagree, c.samples, c.shift[0], c.shift[1]);
  }

  // Each eye's matrix as the picker builds it is the one VTK drew that eye with (the camera's
  // stereo projection, its shear set at the last stereo render).
  vtkCamera* cam = ren->GetActiveCamera();
  ASSERT_EQ(cam->GetStereo(), 1);
  const int wasLeft = cam->GetLeftEye();
  for (const int leftEye : {1, 0}) {
    cam->SetLeftEye(leftEye);
    double mine[16];
    render::eyeWorldToClip(ren, leftEye == 1, ren->GetTiledAspectRatio(), mine);
    vtkNew<vtkMatrix4x4> drawn;
    vtkMatrix4x4::Multiply4x4(cam->GetProjectionTransformMatrix(ren->GetTiledAspectRatio(), -1, 1),
                              cam->GetModelViewTransformMatrix(), drawn);
    for (int i = 0; i < 16; ++i)
      EXPECT_NEAR(mine[i], drawn->GetElement(i / 4, i % 4), 1e-9) << "eye " << leftEye << " " << i;
  }
  cam->SetLeftEye(wasLeft);

  // Crystal eyes and anaglyph draw both eyes over the same pixels, and the eyes fuse a point
  // where its two images' midpoint is: there picking keeps VTK's centre ray, which goes through
  // that midpoint (the eyes' shears are opposite). Checked on the picker's own path with the
  // window switched to those modes (no stereo visual here, so not drawn).
  vtkRenderWindow* window = view->renderWindow();
  const int* size = window->GetSize();
  for (const int type : {VTK_STEREO_CRYSTAL_EYES, VTK_STEREO_ANAGLYPH}) {
    window->SetStereoType(type);
    const double d[2] = {0.47 * size[0], 0.52 * size[1]};
    core::Vec3 p, n;
    ASSERT_TRUE(w.pickInView(QPointF(d[0] / view->devicePixelRatioF(),
                                     view->height() - 1 - d[1] / view->devicePixelRatioF()),
                             p, n))
        << type;
    double mid[2] = {};
    for (const bool leftEye : {true, false}) {
      double m[16];
      render::eyeWorldToClip(ren, leftEye, ren->GetTiledAspectRatio(), m);
      double clip[4];
      const double world[4] = {p[0], p[1], p[2], 1.0};
      vtkMatrix4x4::MultiplyPoint(m, world, clip);
      mid[0] += 0.5 * (0.5 * (clip[0] / clip[3] + 1.0) * size[0]);
      mid[1] += 0.5 * (0.5 * (clip[1] / clip[3] + 1.0) * size[1]);
    }
    EXPECT_NEAR(mid[0], d[0], 1e-3) << type;
    EXPECT_NEAR(mid[1], d[1], 1e-3) << type;
  }
  window->SetStereoType(VTK_STEREO_SPLITVIEWPORT_HORIZONTAL);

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
