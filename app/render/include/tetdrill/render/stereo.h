// SPDX-License-Identifier: AGPL-3.0-or-later
// Stereo views through VTK's stereo modes: anaglyph (red left eye, cyan right eye), side by side
// (the window split into a left-eye and a right-eye half) and crystal eyes (quad-buffered
// stereo, only on a display that offers a stereo visual). The eyes' angle is the camera's
// (applyMicroscope sets the microscope's convergence angle, camera_presets.h).
#pragma once
#include <string>
#include <string_view>

class vtkRenderWindow;
class vtkRenderer;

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

/// World to clip coordinates (a row-major 4 × 4 matrix, clip z from -1 at the near plane to +1
/// at the far plane) of one eye of the renderer's camera, as VTK draws that eye: the camera's
/// projection at `aspect` with the eye's stereo shear (half the eye angle about the focal
/// distance), then its model-view transform. VTK's own display/world conversions and pickers
/// leave the shear out (vtkCamera::GetCompositeProjectionTransformMatrix turns stereo off: the
/// centre, "cyclopean" ray), which is right where both eyes are drawn over the same pixels
/// (anaglyph, crystal eyes) but not in a side-by-side half, where one eye alone is seen.
void eyeWorldToClip(vtkRenderer* renderer, bool leftEye, double aspect, double matrix[16]);

/// The ray under window display point (x, y) (VTK display pixels, origin bottom left, pixel
/// centres at +0.5) of a window in side-by-side stereo, as its halves show it. VTK draws each
/// eye over the whole window and keeps every other column (vtkStereoCompositor): the left half's
/// column i is the left eye's column 2i, the right half's column ceil(W/2) + i the right eye's
/// column 2i. So (x, y) is the eye's window point (2x - 0.5, y), or 2(x - ceil(W/2)) - 0.5 in the
/// right half, projected through eyeWorldToClip. `nearPoint` and `farPoint` are on the near and
/// far clipping planes; `leftEye` says which half (x, y) is in. False when the renderer has no
/// window or an empty viewport.
bool sideBySideRay(vtkRenderer* renderer, double x, double y, double nearPoint[3],
                   double farPoint[3], bool* leftEye = nullptr);

/// Whether the X display (a Display*) offers a double-buffered RGBA GLX visual with stereo
/// (quad-buffered) support, which crystal eyes needs. When not, `why` (if given) says why in
/// a short sentence for a tooltip.
bool displayOffersStereoVisual(void* xDisplay, std::string* why = nullptr);

}  // namespace tetdrill::render
