// SPDX-License-Identifier: AGPL-3.0-or-later
// View ▸ Microscope and View ▸ Stereo in process (QtTest on the real window; needs an X display,
// else skips): the zoom steps and their + / - shortcuts, the status bar, the stereo entries, and
// crystal eyes disabled with the reason as its tooltip where the display has no stereo visual.
#include <gtest/gtest.h>

#include <QtGui/qguiapplication_platform.h>
#include <QAction>
#include <QApplication>
#include <QLabel>
#include <QTest>

#include <filesystem>
#include <string>

#include "gui_inprocess.h"
#include "gui_test_support.h"
#include "gui_window.h"
#include "tetdrill/core/error.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/stereo.h"

namespace tetdrill::gui {
namespace {

namespace fs = std::filesystem;

QApplication& app() {
  return test::inProcessApp("tetdrill_gui_microscope_tests",
                            fs::path(TETDRILL_TEST_OUTPUT) / "inprocess");
}

QAction* named(MainWindow& w, const QString& name) {
  QAction* a = w.findChild<QAction*>(name);
  EXPECT_NE(a, nullptr) << "no action " << name.toStdString();
  return a;
}

TEST(GuiMicroscopeInProcess, ZoomStepsShortcutsStatusAndStereoEntries) {
  REQUIRE_DISPLAY();
  app();
  MainWindow w(test::automationWindow());
  ASSERT_TRUE(test::showOnCube12(w));
  auto* status = w.findChild<QLabel*>("statusMicroscope");
  ASSERT_NE(status, nullptr);
  EXPECT_FALSE(status->isVisible());

  QAction* ten = named(w, "microscope10x");
  ASSERT_NE(ten, nullptr);
  ten->trigger();
  EXPECT_TRUE(status->isVisible());
  EXPECT_TRUE(ten->isChecked());
  EXPECT_EQ(status->text().toStdString(), "Microscope 10× · field 20 mm · 250 mm working distance");

  QAction* in = named(w, "microscopeZoomIn");
  QAction* out = named(w, "microscopeZoomOut");
  ASSERT_NE(in, nullptr);
  ASSERT_NE(out, nullptr);
  EXPECT_TRUE(in->shortcuts().contains(QKeySequence(Qt::Key_Plus)));
  EXPECT_EQ(out->shortcut(), QKeySequence(Qt::Key_Minus));
  in->trigger();
  EXPECT_TRUE(status->text().startsWith("Microscope 16×"));
  in->trigger();  // the last step stays
  EXPECT_TRUE(status->text().startsWith("Microscope 16×"));
  out->trigger();
  out->trigger();
  EXPECT_TRUE(status->text().startsWith("Microscope 6× · field 33.3 mm"))
      << status->text().toStdString();
  EXPECT_TRUE(named(w, "microscope6x")->isChecked());

  // Stereo entries: crystal eyes only with a stereo visual, else disabled with the reason.
  auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>();
  ASSERT_NE(x11, nullptr);
  std::string why;
  const bool quad = render::displayOffersStereoVisual(x11->display(), &why);
  QAction* crystal = named(w, "stereo-crystal-eyes");
  ASSERT_NE(crystal, nullptr);
  EXPECT_EQ(crystal->isEnabled(), quad);
  if (!quad) {
    EXPECT_EQ(crystal->toolTip().toStdString(), why);
    EXPECT_THROW(w.setStereo("crystal-eyes"), InputError);
  }
  QAction* ana = named(w, "stereo-anaglyph");
  ASSERT_NE(ana, nullptr);
  ana->trigger();
  EXPECT_TRUE(ana->isChecked());
  EXPECT_TRUE(status->text().endsWith(" · stereo: anaglyph")) << status->text().toStdString();
  named(w, "stereo-side-by-side")->trigger();
  EXPECT_TRUE(status->text().endsWith("stereo: side-by-side"));
  EXPECT_FALSE(ana->isChecked());
  named(w, "stereo-off")->trigger();
  EXPECT_FALSE(status->text().contains("stereo"));

  // A framing preset leaves the microscope; --camera microscope comes back at the last step.
  w.setCameraPreset("iso");
  EXPECT_FALSE(status->isVisible());
  EXPECT_FALSE(named(w, "microscope6x")->isChecked());
  w.setCameraPreset("microscope");
  EXPECT_TRUE(status->text().startsWith("Microscope 6×"));
  EXPECT_THROW(w.setMicroscope(7.0), InputError);
}

}  // namespace
}  // namespace tetdrill::gui
