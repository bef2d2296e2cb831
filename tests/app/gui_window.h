// SPDX-License-Identifier: AGPL-3.0-or-later
// The window of the in-process GUI tests: a MainWindow of 1100x750 (automation, or interactive
// for tests of error dialogs), shown, with the paper's cube open.
#pragma once
#include <QTest>

#include "tetdrill/gui/main_window.h"

namespace tetdrill::test {

/// Automation options (no dialogs, no sound, no saved settings); burrRadiusMm <= 0: the default.
inline gui::WindowOptions automationWindow(double burrRadiusMm = 0.0) {
  gui::WindowOptions o;
  o.automation = true;
  if (burrRadiusMm > 0.0) o.burrRadiusMm = burrRadiusMm;
  return o;
}

/// Interactive options (errors are dialogs), but never a sound unless a test turns it on;
/// burrRadiusMm as above.
inline gui::WindowOptions interactiveWindow(double burrRadiusMm = 0.0) {
  gui::WindowOptions o = automationWindow(burrRadiusMm);
  o.automation = false;
  o.sound = false;
  return o;
}

/// Resizes to 1100x750, shows and waits for the window, then opens cube12. False when the
/// window was never exposed.
[[nodiscard]] inline bool showOnCube12(gui::MainWindow& w) {
  w.resize(1100, 750);
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return false;
  w.openInput("cube12", false);
  return true;
}

}  // namespace tetdrill::test
