// SPDX-License-Identifier: AGPL-3.0-or-later
// Stereo views through VTK's stereo modes: anaglyph (red left eye, cyan right eye), side by side
// (the window split into a left-eye and a right-eye half) and crystal eyes (quad-buffered
// stereo, only on a display that offers a stereo visual). The eyes' angle is the camera's
// (applyMicroscope sets the microscope's convergence angle, camera_presets.h).
#pragma once
#include <string>
#include <string_view>

class vtkRenderWindow;

namespace tetdrill::render {

enum class StereoMode { kOff, kAnaglyph, kSideBySide, kCrystalEyes };

/// Parses "off|anaglyph|side-by-side|crystal-eyes"; throws InputError naming `option` otherwise.
StereoMode parseStereoMode(std::string_view name, std::string_view option = "stereo");
/// Names accepted by parseStereoMode, for help texts.
std::string_view stereoModeNames();
/// The name of a mode ("side-by-side").
const char* stereoModeName(StereoMode mode);
/// The VTK stereo type of a mode (VTK_STEREO_ANAGLYPH...; 0 for kOff).
int vtkStereoType(StereoMode mode);

/// Turns stereo rendering of `window` on in `mode` (off for kOff). Side by side renders the
/// left eye into the left half of every renderer's viewport and the right eye into the right
/// half, each half with its own aspect ratio. Crystal eyes makes the window stereo capable
/// (its OpenGL context is made again at the next Render()); only where
/// displayOffersStereoVisual().
void applyStereo(vtkRenderWindow* window, StereoMode mode);

/// Whether the X display (a Display*) offers a double-buffered RGBA GLX visual with stereo
/// (quad-buffered) support, which crystal eyes needs. When not, `why` (if given) says why in
/// a short sentence for a tooltip.
bool displayOffersStereoVisual(void* xDisplay, std::string* why = nullptr);

}  // namespace tetdrill::render
