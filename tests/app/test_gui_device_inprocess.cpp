// SPDX-License-Identifier: AGPL-3.0-or-later
// The Device menu in process (under xvfb-run): the mouse drives the virtual device, so the burr
// erodes in the simulator's collision thread; the session is one undoable stroke; a missing HID
// device is an error dialog and the window carries on; plain mouse strokes pick after updates.
// Events go through QTest to the real widgets; nothing asserts on timing (holding the button only
// has to erode something).
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QMessageBox>
#include <QStatusBar>
#include <QTest>
#include <QTimer>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "gui_inprocess.h"
#include "gui_test_support.h"
#include "gui_window.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::gui {
namespace {

namespace fs = std::filesystem;

/// The one QApplication of this process, with settings and autosave kept in the test output.
QApplication& app() {
  return test::inProcessApp("tetdrill_gui_device_tests",
                            fs::path(TETDRILL_TEST_OUTPUT) / "inprocess");
}

nlohmann::json report(const MainWindow& w) {
  return nlohmann::json::parse(w.statsJson().toStdString());
}

QAction* action(MainWindow& w, const QString& text) {
  for (QAction* a : w.findChildren<QAction*>()) {
    if (a->text() == text) return a;
  }
  ADD_FAILURE() << "no action " << text.toStdString();
  return nullptr;
}

TEST(GuiDeviceInProcess, MouseDrivesTheVirtualDeviceAndUndoRestores) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow(1.5));
  ASSERT_TRUE(test::showOnCube12(w));
  w.setCameraPreset("top");  // the view's centre is on the top face
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  QAction* start = action(w, "Drill with &virtual device (mouse)");
  QAction* stop = action(w, "&Stop device");
  ASSERT_NE(start, nullptr);
  ASSERT_NE(stop, nullptr);
  EXPECT_FALSE(stop->isEnabled());
  start->trigger();
  EXPECT_TRUE(stop->isEnabled());
  EXPECT_TRUE(report(w).value("device_running", false));
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mouseMove(view, centre);
  QTest::qWait(200);
  QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, centre);
  QTest::qWait(1500);  // the burr keeps cutting while the button is held
  QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, centre);
  QTest::qWait(100);
  // Unplugged mid-session: a status-bar warning, the session goes on.
  auto* drill = w.findChild<DeviceDrill*>();
  ASSERT_NE(drill, nullptr);
  ASSERT_NE(drill->virtualDevice(), nullptr);
  drill->virtualDevice()->setConnected(false);
  EXPECT_TRUE(
      QTest::qWaitFor([&] { return w.statusBar()->currentMessage().contains("lost"); }, 20000))
      << w.statusBar()->currentMessage().toStdString();
  EXPECT_TRUE(drill->running());
  drill->virtualDevice()->setConnected(true);
  stop->trigger();
  EXPECT_FALSE(stop->isEnabled());
  const nlohmann::json r = report(w);
  ASSERT_TRUE(r.contains("device_session")) << r.dump();
  const nlohmann::json& d = r["device_session"];
  EXPECT_GT(d["haptic_ticks"].get<double>(), 0.0);
  EXPECT_GT(d["max_force_n"].get<double>(), 0.0) << "the burr never pressed into the bone";
  EXPECT_LE(d["max_force_n"].get<double>(), d["force_limit_n"].get<double>() * (1 + 1e-9));
  EXPECT_GT(d["removed_volume_mm3"].get<double>(), 0.0) << r.dump();
  // The workspace has the simulator's mesh back.
  EXPECT_NEAR(r["removed_volume_mm3"].get<double>(), d["removed_volume_mm3"].get<double>(), 1e-3);
  EXPECT_GT(r["triangles"].get<double>(), 12.0);
  // One stroke: undo restores the undrilled cube.
  QAction* undo = action(w, "&Undo last stroke");
  ASSERT_NE(undo, nullptr);
  undo->trigger();
  EXPECT_NEAR(report(w)["removed_volume_mm3"].get<double>(), 0.0, 1e-9);
}

TEST(GuiDeviceInProcess, MissingHidDeviceIsAnErrorDialogAndTheWindowCarriesOn) {
  REQUIRE_DISPLAY();
  app();
  WindowOptions o;  // interactive: errors are dialogs
  MainWindow w(o);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  w.openInput("cube12", false);
  QString shown;
  // The dialog is modal (exec()): close it from a timer once it is up.
  QTimer closer;
  closer.setInterval(50);
  QObject::connect(&closer, &QTimer::timeout, [&] {
    if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
      shown = box->informativeText();
      box->accept();
    }
  });
  closer.start();
  QAction* hid = action(w, "Drill with &HID device");
  ASSERT_NE(hid, nullptr);
  hid->trigger();
  closer.stop();
  EXPECT_TRUE(shown.contains("HID")) << shown.toStdString();
  // Still usable: no session, the mesh is there and can be drilled by a script.
  const nlohmann::json r = report(w);
  EXPECT_FALSE(r.value("device_running", false));
  EXPECT_TRUE(r["mesh"].get<bool>());
  EXPECT_FALSE(action(w, "&Stop device")->isEnabled());
  EXPECT_TRUE(w.hasScene());
}

// Not a device: the mouse path picks the surface after every update too (a stale VTK cell map
// once crashed it), and the burr must cut where the cursor is.
TEST(GuiDeviceInProcess, MouseStrokeWithoutADevicePicksAfterUpdates) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow());
  ASSERT_TRUE(test::showOnCube12(w));
  w.setCameraPreset("top");
  auto* view = w.findChild<VtkView*>("drillView");
  ASSERT_NE(view, nullptr);
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mouseMove(view, centre);
  QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, centre);
  QTest::qWait(1200);  // the drill timer keeps picking and cutting deeper
  QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, centre);
  EXPECT_GT(report(w)["removed_volume_mm3"].get<double>(), 0.0);
}

}  // namespace
}  // namespace tetdrill::gui
