// SPDX-License-Identifier: AGPL-3.0-or-later
// Picking the drilled surface of a BoneScene under the mouse (tetdrill-gui's mouse drilling and
// virtual device), so that the GUI needs no VTK of its own.
#pragma once
#include <cstddef>

#include "tetdrill/core/tet_mesh.h"

class vtkCellPicker;

namespace tetdrill::render {

class BoneScene;

/// A cell picker restricted to the scene's surface actors (never the drill).
class SurfacePicker {
 public:
  /// `scene` must outlive the picker. Nothing is pickable until refresh().
  explicit SurfacePicker(const BoneScene& scene);
  ~SurfacePicker();
  SurfacePicker(const SurfacePicker&) = delete;
  SurfacePicker& operator=(const SurfacePicker&) = delete;

  /// Picks from the scene's current surface actors (after setMesh(), undo, reset).
  void refresh();
  /// Nothing is pickable until the next refresh() (a static surface is view only).
  void clear();
  /// True when the number of surface actors changed since refresh(): a chunk split while
  /// drilling added one.
  [[nodiscard]] bool stale() const;
  /// Picks at VTK display coordinates (x, y) (origin bottom-left, device pixels): the surface
  /// point (mm) and its unit normal, turned towards the camera (a picked back side would push the
  /// burr inwards). False when nothing pickable is there.
  bool pick(double x, double y, core::Vec3& point, core::Vec3& normal);

 private:
  const BoneScene& scene_;
  vtkCellPicker* picker_;
  std::size_t pickCount_ = 0;
};

}  // namespace tetdrill::render
