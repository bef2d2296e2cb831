// SPDX-License-Identifier: AGPL-3.0-or-later
// The standard views of `tetdrill render --camera` and tetdrill-gui's View menu, and the camera
// frame the GUI places the handpiece by.
#pragma once
#include <array>
#include <string_view>

#include "tetdrill/core/tet_mesh.h"

class vtkRenderer;

namespace tetdrill::render {

/// Standard views. Directions are in the mesh frame (LPS for CT meshes: +x left, +y posterior,
/// +z superior), so `front` looks at the patient's face and `left` at the left side.
enum class CameraPreset { kIso, kFront, kBack, kLeft, kRight, kTop, kBottom };

/// Parses "iso|front|back|left|right|top|bottom"; throws InputError naming `option` otherwise (the
/// parameter's name by default; the CLI passes its flag, the GUI its own word).
CameraPreset parseCameraPreset(std::string_view name, std::string_view option = "camera");

/// Names accepted by parseCameraPreset, for help texts.
std::string_view cameraPresetNames();

/// Points the active camera of `renderer` at `bounds` (xmin,xmax,ymin,ymax,zmin,zmax; a unit
/// box around the origin when empty) from the preset's direction, 30 degree view angle, the
/// bounds filling the view.
void applyCameraPreset(vtkRenderer* renderer, CameraPreset preset, std::array<double, 6> bounds);

/// Where the active camera is and how it is turned (mesh frame, mm; the two directions unit).
struct CameraFrame {
  core::Vec3 position{};
  core::Vec3 viewUp{0.0, 0.0, 1.0};
  core::Vec3 directionOfProjection{0.0, 0.0, -1.0};  ///< from the camera towards what it sees
};

/// The active camera of `renderer`.
[[nodiscard]] CameraFrame cameraFrame(vtkRenderer* renderer);

}  // namespace tetdrill::render
