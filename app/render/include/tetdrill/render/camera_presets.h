// SPDX-License-Identifier: AGPL-3.0-or-later
// The standard views of `tetdrill render --camera` and tetdrill-gui's View menu, the operating
// microscope view (fixed working distance, zoom steps, coaxial light), and the camera frame the
// GUI places the handpiece by.
#pragma once
#include <array>
#include <string_view>

#include "tetdrill/core/tet_mesh.h"

class vtkRenderer;

namespace tetdrill::render {

/// Standard views. Directions are in the mesh frame (LPS for CT meshes: +x left, +y posterior,
/// +z superior), so `front` looks at the patient's face and `left` at the left side.
/// kMicroscope is the operating microscope (applyMicroscope) at the default zoom, looking along
/// the iso direction at the centre of the bounds.
enum class CameraPreset { kIso, kFront, kBack, kLeft, kRight, kTop, kBottom, kMicroscope };

/// Parses "iso|front|back|left|right|top|bottom|microscope"; throws InputError naming `option`
/// otherwise (the parameter's name by default; the CLI passes its flag, the GUI its own word).
CameraPreset parseCameraPreset(std::string_view name, std::string_view option = "camera");

/// Names accepted by parseCameraPreset, for help texts.
std::string_view cameraPresetNames();

/// Points the active camera of `renderer` at `bounds` (xmin,xmax,ymin,ymax,zmin,zmax; a unit
/// box around the origin when empty) from the preset's direction, 30 degree view angle, the
/// bounds filling the view, lit by the scene's light kit. kMicroscope: applyMicroscope at
/// kMicroscopeDefaultZoom, focused on the centre of the bounds, from the iso direction.
void applyCameraPreset(vtkRenderer* renderer, CameraPreset preset, std::array<double, 6> bounds);

/// The operating microscope model (README, "Microscope view"). Like an ENT microscope with a
/// 250 mm objective: the camera stays at the working distance from the focus point and the zoom
/// changes only the field of view, whose diameter is kMicroscopeFieldAt1xMm / zoom (10x
/// eyepieces with field number 20 mm: 50 mm at 4x, 12.5 mm at 16x). The field's diameter spans
/// the view's height: view angle = 2 atan(field / (2 working distance)).
inline constexpr double kMicroscopeWorkingDistanceMm = 250.0;
inline constexpr double kMicroscopeFieldAt1xMm = 200.0;
/// Distance between the two optical paths at the objective (a typical stereo base): the eyes'
/// convergence angle at the focus is 2 atan(base / (2 working distance)) = 5.04 degrees.
inline constexpr double kMicroscopeStereoBaseMm = 22.0;
/// The zoom steps of the GUI's View > Microscope and of `tetdrill render --zoom`.
inline constexpr std::array<double, 4> kMicroscopeZooms{4.0, 6.0, 10.0, 16.0};
inline constexpr double kMicroscopeDefaultZoom = 10.0;

/// Parses a zoom step ("10" or "10x"); throws InputError naming `option` unless it is one of
/// kMicroscopeZooms.
double parseMicroscopeZoom(std::string_view text, std::string_view option = "zoom");
/// The field of view's diameter at the focus (mm) for a zoom factor > 0.
[[nodiscard]] double microscopeFieldMm(double zoom);
/// The camera's (vertical) view angle in degrees for a zoom factor > 0.
[[nodiscard]] double microscopeViewAngleDeg(double zoom);
/// The stereo eye angle (degrees) that the camera is given: the convergence angle above.
[[nodiscard]] double microscopeEyeAngleDeg();
/// The next zoom step above (`steps` > 0) or below (< 0) `zoom`, clamped to 4x..16x.
[[nodiscard]] double nextMicroscopeZoom(double zoom, int steps);

/// Where the microscope looks: the focus point and the viewing direction (from the objective
/// towards the focus; need not be unit) with the view-up hint.
struct MicroscopeView {
  double zoom = kMicroscopeDefaultZoom;
  core::Vec3 focus{};
  core::Vec3 directionOfProjection{-1.0, 1.0, -0.8};  ///< the iso preset's
  core::Vec3 viewUp{0.0, 0.0, 1.0};
};

/// Places the active camera kMicroscopeWorkingDistanceMm from the focus along the viewing
/// direction, sets the zoom's view angle and the stereo eye angle, and lights the scene from
/// the viewing direction (setMicroscopeLight(true)). Throws InputError when zoom <= 0.
void applyMicroscope(vtkRenderer* renderer, const MicroscopeView& view);

/// Microscope light on: the renderer's lights are switched off and one headlight (a light at
/// the camera that follows it) is added, as the microscope's coaxial illumination. Off: the
/// headlight is removed and the other lights are switched back on. Idempotent.
void setMicroscopeLight(vtkRenderer* renderer, bool on);
/// True when the microscope's headlight is on.
[[nodiscard]] bool microscopeLightOn(vtkRenderer* renderer);

/// Sets the active camera's near and far planes around every visible prop of `renderer`, the
/// drill's burr, shaft and handle included (vtkRenderer::ResetCameraClippingRange): a handle
/// that points at the viewer is not cut off by a near plane fitted to the bone alone. VTK keeps
/// near >= far / 1000 (24-bit depth), so a handle that reaches past the camera does not cost
/// the bone its depth precision.
void fitClippingRange(vtkRenderer* renderer);

/// Where the active camera is and how it is turned (mesh frame, mm; the two directions unit).
struct CameraFrame {
  core::Vec3 position{};
  core::Vec3 viewUp{0.0, 0.0, 1.0};
  core::Vec3 directionOfProjection{0.0, 0.0, -1.0};  ///< from the camera towards what it sees
};

/// The active camera of `renderer`.
[[nodiscard]] CameraFrame cameraFrame(vtkRenderer* renderer);

}  // namespace tetdrill::render
