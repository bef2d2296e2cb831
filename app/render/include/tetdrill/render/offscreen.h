// SPDX-License-Identifier: AGPL-3.0-or-later
// Offscreen rendering of a BoneScene and PNG screenshots (written atomically).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tetdrill/render/stereo.h"

class vtkRenderWindow;

namespace tetdrill::render {

class BoneScene;

/// An RGB image, rows bottom-up as OpenGL reads them.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 bytes per pixel
};

/// How an offscreen picture gets its OpenGL context (doc/01-architecture.md, "Offscreen
/// rendering").
enum class RenderBackend {
  kAuto,    ///< OSMesa when VTK has it, else EGL when it initialises, else X11 when DISPLAY is set
  kEgl,     ///< an EGL context on Mesa's surfaceless platform: no X server (egl_context.h)
  kX11,     ///< VTK's offscreen X window on DISPLAY (Xvfb or a desktop)
  kOsMesa,  ///< VTK's own OSMesa window; only with a VTK built with VTK_OPENGL_HAS_OSMESA
};

/// Parses "auto", "egl", "x11" (and "osmesa" when this build has it); InputError names the value.
RenderBackend parseRenderBackend(std::string_view name);

/// The names parseRenderBackend accepts, for help texts: "auto, egl, x11".
std::string renderBackendNames();

/// The name of a backend ("egl").
const char* renderBackendName(RenderBackend backend);

/// Renders the scene offscreen at width x height through `backend`; `used`, when given, receives
/// the backend that rendered. Throws InputError when the size is out of 16..8192 or the backend
/// cannot start (EGL does not initialise, no X display): one line saying why; ProcessingError
/// when rendering itself fails (a VTK or OpenGL error).
RgbImage renderOffscreen(BoneScene& scene, int width, int height,
                         RenderBackend backend = RenderBackend::kAuto,
                         RenderBackend* used = nullptr);
/// The same in a stereo mode (stereo.h): anaglyph or side-by-side (kOff: mono). InputError for
/// crystal-eyes, which needs a stereo window on a display.
RgbImage renderOffscreen(BoneScene& scene, int width, int height, StereoMode stereo,
                         RenderBackend backend = RenderBackend::kAuto,
                         RenderBackend* used = nullptr);

/// Reads back the current contents of `window` (rendered before the call).
RgbImage grabWindow(vtkRenderWindow* window);

/// Writes an image as PNG via a temporary file and a rename (nothing half-written on failure).
void writePng(const RgbImage& image, const std::filesystem::path& file);

/// Reads a PNG (for tests and baselines); throws InputError on a missing or corrupt file.
RgbImage readPng(const std::filesystem::path& file);

/// True when DISPLAY is set (the X11 backend and the GUI need an X display; EGL does not).
bool haveDisplay();

}  // namespace tetdrill::render
