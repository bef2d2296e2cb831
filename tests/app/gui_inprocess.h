// SPDX-License-Identifier: AGPL-3.0-or-later
// Shared by the in-process tetdrill-gui tests (widgets driven with QtTest): the one QApplication
// of a test executable, and the display check.
#pragma once
#include <QApplication>

#include <filesystem>

#include "gui_test_support.h"
#include "require_display.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::test {

/// The executable's one QApplication, created on first use with its settings, autosave and
/// runtime folders under `out` (prepareInProcessQt). Never destroyed: tearing Qt down among the
/// other statics at exit crashed (VTK's X window outlives the display connection).
inline QApplication& inProcessApp(const char* name, const std::filesystem::path& out) {
  static int argc = 1;
  static char* argv[] = {const_cast<char*>(name), nullptr};
  static QApplication* a = [&] {
    prepareInProcessQt(out);
    return new QApplication(argc, argv);
  }();
  return *a;
}

}  // namespace tetdrill::test
