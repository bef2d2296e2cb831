// SPDX-License-Identifier: AGPL-3.0-or-later
// The drill kit of tetdrill-gui in process (issue 13), under xvfb-run:
// - the burr rack sets the burr (radius, the mouse drill's removal: a diamond burr removes less
//   than a cutting burr of the same size over the same stroke) and the stats show it;
// - a burr change inside a session is recorded at its step, and the reopened recording shows the
//   same burr at the same step and replays to the recorded volume (per-step specific energy);
// - the drill sound: with no audio output (forced by TETDRILL_TEST_NO_AUDIO=1, and the CI case)
//   turning it on gives one status line and no crash; where an output exists a sink is opened and
//   pulls samples, audible while the burr spins; off in automation;
// - the foot pedal: Device ▸ Foot pedal ▸ a pedal that is not connected is an error dialog and
//   the session carries on; a (scripted) pedal drives the device session's spin.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <QAction>
#include <QApplication>
#include <QAudioDevice>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMediaDevices>
#include <QMenu>
#include <QMessageBox>
#include <QStatusBar>
#include <QTest>
#include <QTimer>
#include <QToolButton>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "gui_inprocess.h"
#include "gui_test_support.h"
#include "gui_window.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/gui/burr_rack.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/drill_audio.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"

namespace tetdrill::gui {
namespace {

namespace fs = std::filesystem;

fs::path outDir() {
  const fs::path d = fs::path(TETDRILL_TEST_OUTPUT) / ("rack-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

QApplication& app() { return test::inProcessApp("tetdrill_gui_rack_tests", outDir()); }

double removed(const MainWindow& w) {
  return nlohmann::json::parse(w.statsJson().toStdString())["removed_volume_mm3"].get<double>();
}

/// A window on cube12 seen from the top, the view's centre on the top face.
struct Window {
  explicit Window(bool automation = true)
      : w(automation ? test::automationWindow(1.5) : test::interactiveWindow(1.5)) {
    EXPECT_TRUE(test::showOnCube12(w));
    w.setCameraPreset("top");
    view = w.findChild<VtkView*>("drillView");
  }
  /// Holds the left button at the view's centre for `ms`.
  void stroke(int ms) {
    const QPoint centre(view->width() / 2, view->height() / 2);
    QTest::mouseMove(view, centre);
    QTest::qWait(50);
    QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, centre);
    QTest::qWait(ms);
    QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, centre);
    QTest::qWait(50);
  }
  MainWindow w;
  VtkView* view = nullptr;
};

TEST(GuiRack, RackSetsTheBurrAndItsCutFollowsThePedal) {
  REQUIRE_DISPLAY();
  app();
  Window win;
  MainWindow& w = win.w;
  auto* rack = w.findChild<BurrRack*>("burrRack");
  ASSERT_NE(rack, nullptr);
  EXPECT_EQ(rack->catalogue().size(), 12u);
  EXPECT_EQ(w.currentBurr(), "");
  auto* cutting = w.findChild<QToolButton*>("burr-cutting:4");
  auto* diamond = w.findChild<QToolButton*>("burr-diamond:4");
  ASSERT_NE(cutting, nullptr);
  ASSERT_NE(diamond, nullptr);
  // Choosing a burr does not move the 3D view (the dock keeps its width).
  const QRect viewAt(win.view->mapTo(&w, QPoint(0, 0)), win.view->size());
  QTest::mouseClick(cutting, Qt::LeftButton);
  QApplication::processEvents();
  EXPECT_EQ(QRect(win.view->mapTo(&w, QPoint(0, 0)), win.view->size()), viewAt);
  EXPECT_EQ(w.currentBurr(), "cutting:4");
  EXPECT_TRUE(cutting->isChecked());
  auto* radius = w.findChild<QDoubleSpinBox*>("burrRadius");
  ASSERT_NE(radius, nullptr);
  EXPECT_EQ(radius->value(), 2.0);
  auto* stat = w.findChild<QLabel*>("stat_burr");
  ASSERT_NE(stat, nullptr);
  EXPECT_EQ(stat->toolTip().toStdString(), "cutting 4 mm");
  win.stroke(800);
  const double cut = removed(w);
  ASSERT_GT(cut, 0.0);
  // Undo, the same stroke with the diamond burr of the same size.
  for (QAction* a : w.findChildren<QAction*>())
    if (a->text() == "&Undo last stroke") a->trigger();
  ASSERT_NEAR(removed(w), 0.0, 1e-9);
  QTest::mouseClick(diamond, Qt::LeftButton);
  EXPECT_EQ(w.currentBurr(), "diamond:4");
  EXPECT_FALSE(cutting->isChecked());
  EXPECT_EQ(stat->toolTip().toStdString(), "diamond 4 mm");
  // Pedal up: a rack burr gets no energy, so the mouse cuts nothing (its cut goes through the
  // budget). Which burr removes more per second is checked by SimulateBurrs on a fixed script:
  // here the removal at full pedal depends on how many drill ticks a loaded machine's event
  // loop runs (the cutting burr removes all its ticks reach), so it is not compared.
  const fs::path up = outDir() / "pedal-up.csv";
  std::ofstream(up) << "t,level\n0,0\n";
  w.setPedal("scripted:" + QString::fromStdString(up.string()));
  EXPECT_EQ(w.pedalLevel(), 0.0);
  win.stroke(800);
  EXPECT_EQ(removed(w), 0.0) << "pedal up, diamond 4 mm";
  w.setPedal("");
  win.stroke(800);
  EXPECT_GT(removed(w), 0.0) << "full pedal, diamond 4 mm";
  // A second click chooses none; a typed radius also leaves the rack.
  QTest::mouseClick(diamond, Qt::LeftButton);
  EXPECT_EQ(w.currentBurr(), "");
  w.setBurr("cutting:2");
  EXPECT_EQ(radius->value(), 1.0);
  radius->setValue(1.25);
  EXPECT_EQ(w.currentBurr(), "");
  EXPECT_THROW(w.setBurr("cutting:7"), InputError);
}

TEST(GuiRack, BurrChangeIsRecordedAndReopensAtTheSameStep) {
  REQUIRE_DISPLAY();
  app();
  const fs::path file = outDir() / "change.tdrec";
  std::size_t first = 0;
  double total = 0.0;
  {
    Window win;
    win.w.setBurr("cutting:4");
    win.stroke(500);
    win.w.setBurr("diamond:2");
    win.stroke(500);
    total = removed(win.w);
    win.w.saveRecording(QString::fromStdString(file.string()));
  }
  const core::Recording rec = core::readRecording(file);
  EXPECT_EQ(rec.header.burr, "cutting:4");
  ASSERT_EQ(rec.burrs.size(), 1u);
  first = rec.burrs[0].step;
  ASSERT_GT(first, 0u);
  ASSERT_GT(rec.steps.size(), first);
  EXPECT_EQ(rec.burrs[0].id, "diamond:2");
  EXPECT_EQ(rec.burrs[0].radiusMm, 1.0);
  EXPECT_EQ(rec.burrs[0].specificEnergyJPerMm3, 0.15);
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    EXPECT_EQ(rec.steps[i].burr.radius, i < first ? 2.0 : 1.0) << i;
    EXPECT_EQ(rec.steps[i].erosion, core::StepErosion::Budget) << i;
  }
  EXPECT_NEAR(rec.steps.back().cumulativeMm3, total, 1e-3);  // the stats JSON is rounded

  Window win;
  MainWindow& w = win.w;
  w.openRecording(QString::fromStdString(file.string()));
  EXPECT_EQ(w.currentBurr(), "cutting:4");
  auto timeOf = [&](std::size_t step) {
    return QString::number(rec.steps[step].tS - rec.header.startS, 'g', 17);
  };
  w.seekReplay(timeOf(first - 1));
  EXPECT_EQ(w.currentBurr(), "cutting:4");
  w.seekReplay(timeOf(first));
  EXPECT_EQ(w.currentBurr(), "diamond:2");
  w.seekReplay("end");
  EXPECT_EQ(w.currentBurr(), "diamond:2");
  // Replayed with each step's burr: the recorded volume (with the header's energy for all steps
  // the diamond steps would remove 3x more).
  EXPECT_NEAR(removed(w), rec.steps.back().cumulativeMm3, 1e-3);
  EXPECT_GT(rec.steps.back().cumulativeMm3, rec.steps[first - 1].cumulativeMm3 + 0.5)
      << "the diamond stroke removed too little to tell the energies apart";
}

TEST(GuiRack, DrillSoundWithoutAnOutputIsOffWithOneLine) {
  REQUIRE_DISPLAY();
  app();
  ::setenv("TETDRILL_TEST_NO_AUDIO", "1", 1);
  {
    Window win;
    MainWindow& w = win.w;
    auto* action = w.findChild<QAction*>("drillSoundAction");
    ASSERT_NE(action, nullptr);
    EXPECT_FALSE(action->isChecked()) << "off in automation";
    ASSERT_NE(w.drillAudio(), nullptr);
    EXPECT_FALSE(w.drillAudio()->enabled());
    action->trigger();  // as a user would
    EXPECT_FALSE(action->isChecked());
    EXPECT_FALSE(w.drillAudio()->enabled());
    EXPECT_EQ(w.statusBar()->currentMessage().toStdString(),
              "No audio output device: the drill sound is off");
    win.stroke(200);  // drilling goes on
    EXPECT_GT(removed(w), 0.0);
  }
  ::unsetenv("TETDRILL_TEST_NO_AUDIO");
}

TEST(GuiRack, DrillSoundOpensASinkThatPullsWhereAnOutputExists) {
  REQUIRE_DISPLAY();
  app();
  if (QMediaDevices::defaultAudioOutput().isNull())
    GTEST_SKIP() << "no audio output device here (the no-device case is the test above)";
  Window win;
  MainWindow& w = win.w;
  w.setBurr("cutting:4");
  w.setDrillSound(true);
  ASSERT_TRUE(w.drillAudio()->enabled()) << w.statusBar()->currentMessage().toStdString();
  EXPECT_TRUE(QTest::qWaitFor([&] { return w.drillAudio()->samplesPulled() > 4800; }, 5000));
  const std::uint64_t before = w.drillAudio()->audibleSamples();
  const std::uint64_t pulledBefore = w.drillAudio()->samplesPulled();
  // Hold the burr on the bone until the pulled sound is audible (the sink pulls ahead of what
  // it plays, so allow it a few seconds of the spinning drill).
  const QPoint centre(win.view->width() / 2, win.view->height() / 2);
  QTest::mouseMove(win.view, centre);
  QTest::mousePress(win.view, Qt::LeftButton, Qt::NoModifier, centre);
  const bool audible =
      QTest::qWaitFor([&] { return w.drillAudio()->audibleSamples() > before; }, 5000);
  const double rpm = w.drillAudio()->published().rpm;
  QTest::mouseRelease(win.view, Qt::LeftButton, Qt::NoModifier, centre);
  EXPECT_TRUE(audible) << "silent while drilling: published " << rpm << " rpm, pulled "
                       << w.drillAudio()->samplesPulled() - pulledBefore << " samples meanwhile";
  EXPECT_GT(rpm, 10000.0);
  w.setDrillSound(false);
  EXPECT_FALSE(w.drillAudio()->enabled());
}

/// Runs `trigger`, answers the error dialog it opens with OK, returns its informative text.
std::string answerErrorDialog(const std::function<void()>& trigger) {
  std::string info;
  QTimer poll;
  poll.setInterval(20);
  QObject::connect(&poll, &QTimer::timeout, [&] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (box == nullptr || box->objectName() != "errorDialog" || !info.empty()) return;
    info = box->informativeText().toStdString();
    QTest::mouseClick(box->button(QMessageBox::Ok), Qt::LeftButton);
  });
  poll.start();
  trigger();
  EXPECT_TRUE(QTest::qWaitFor([&] { return !info.empty(); }, 20000));
  return info;
}

TEST(GuiRack, PedalNotFoundIsADialogAndTheSessionCarriesOn) {
  REQUIRE_DISPLAY();
  app();
  Window win(false);  // interactive: errors are dialogs
  MainWindow& w = win.w;
  auto* menu = w.findChild<QMenu*>("pedalMenu");
  ASSERT_NE(menu, nullptr);
  emit menu->aboutToShow();
  QAction* pcsensor = nullptr;
  QAction* none = nullptr;
  for (QAction* a : menu->actions()) {
    if (a->data().toString() == "hid:0c45:7403") pcsensor = a;
    if (a->isCheckable() && a->data().toString().isEmpty()) none = a;
  }
  ASSERT_NE(pcsensor, nullptr) << "the PCsensor profile of data/devices/pedals";
  ASSERT_NE(none, nullptr);
  EXPECT_TRUE(none->isChecked());
  const std::string info = answerErrorDialog([&] { pcsensor->trigger(); });
  EXPECT_NE(info.find("no foot pedal 0c45:7403 connected"), std::string::npos) << info;
  EXPECT_EQ(w.pedalSpec(), "");
  EXPECT_EQ(w.pedalLevel(), 1.0);
  win.stroke(300);  // the session carries on
  EXPECT_GT(removed(w), 0.0);
}

TEST(GuiRack, ScriptedPedalDrivesTheDeviceSessionsSpin) {
  REQUIRE_DISPLAY();
  app();
  const fs::path d = outDir();
  auto write = [&](const char* name, const char* text) {
    std::ofstream(d / name) << text;
    return QString::fromStdString((d / name).string());
  };
  const QString device = write("device.csv",
                               "t,x,y,z,buttons\n0,0,0,9,1\n0.5,0,0,5.5,1\n1.0,0,0,3.5,1\n"
                               "1.5,2,1,3.5,1\n");
  const QString up = write("up.csv", "t,level\n0,0\n");
  const QString down = write("down.csv", "t,level\n0,1\n");
  Window win;
  MainWindow& w = win.w;
  w.setBurr("cutting:2");
  auto* drill = w.findChild<DeviceDrill*>();
  ASSERT_NE(drill, nullptr);
  w.setPedal("scripted:" + up);
  EXPECT_EQ(w.pedalLevel(), 0.0);
  w.runDeviceSession("scripted:" + device, 0.0);
  ASSERT_TRUE(drill->lastStats().has_value());
  EXPECT_EQ(drill->lastStats()->burr, "cutting:2");
  EXPECT_EQ(drill->lastStats()->meanRpm, 0.0) << "pedal up: no spin";
  EXPECT_EQ(drill->lastStats()->removedVolumeMm3, 0.0);
  w.setPedal("scripted:" + down);
  w.runDeviceSession("scripted:" + device, 0.0);
  ASSERT_TRUE(drill->lastStats().has_value());
  EXPECT_GT(drill->lastStats()->meanRpm, 10000.0) << "pedal down: the drill spins";
  EXPECT_NE(drill->lastStats()->pedal.find("down.csv"), std::string::npos);
  w.setPedal("");
  EXPECT_EQ(w.pedalSpec(), "");
}

}  // namespace
}  // namespace tetdrill::gui
