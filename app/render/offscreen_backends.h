// SPDX-License-Identifier: AGPL-3.0-or-later
// The render backends behind renderOffscreen (private to tetdrill_render).
#pragma once
#include "tetdrill/render/offscreen.h"

class vtkRenderer;

namespace tetdrill::render {

class EglContext;

/// Stereo (stereo.h): the window renders both eyes and composes them (applyStereo).
/// Renders `renderer` at width x height into a framebuffer object of `context` (current on this
/// thread) through a vtkGenericOpenGLRenderWindow. Throws ProcessingError when VTK or OpenGL
/// reports an error.
RgbImage renderWithEgl(const EglContext& context, vtkRenderer* renderer, int width, int height,
                       StereoMode stereo = StereoMode::kOff);

/// Renders through VTK's own offscreen X window on the display named by DISPLAY. Throws
/// ProcessingError when the display cannot be opened.
RgbImage renderWithX11(vtkRenderer* renderer, int width, int height,
                       StereoMode stereo = StereoMode::kOff);

/// Renders through VTK's own offscreen window when the VTK found was built with OSMesa
/// (TETDRILL_VTK_HAS_OSMESA); throws ProcessingError otherwise.
RgbImage renderWithOsMesa(vtkRenderer* renderer, int width, int height,
                          StereoMode stereo = StereoMode::kOff);

/// Reads back `width` x `height` RGB pixels of the last frame `window` rendered.
/// `front`: 1 for the front (displayed) buffer, 0 for the back buffer.
RgbImage readPixels(vtkRenderWindow* window, int width, int height, int front);

}  // namespace tetdrill::render
