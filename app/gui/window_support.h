// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to tetdrill_gui_lib: small helpers shared by the files that implement MainWindow
// (main_window, mouse_drill, file_actions, device_menu, automation).
#pragma once
#include <QLocale>
#include <QString>

#include <cmath>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::gui::detail {

inline core::Vec3 sub(const core::Vec3& a, const core::Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline double dot(const core::Vec3& a, const core::Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline core::Vec3 normalized(core::Vec3 v) {
  const double l = std::sqrt(dot(v, v));
  if (l > 1e-12)
    for (double& x : v) x /= l;
  return v;
}

/// A count with the locale's digit grouping (stats dock).
inline QString humanCount(double v) {
  return QLocale().toString(static_cast<qlonglong>(std::llround(v)));
}

}  // namespace tetdrill::gui::detail
