// SPDX-License-Identifier: AGPL-3.0-or-later
// Offscreen rendering of a BoneScene and PNG screenshots (written atomically).
#pragma once
#include <cstdint>
#include <filesystem>
#include <vector>

class vtkRenderWindow;

namespace tetdrill::render {

class BoneScene;

/// An RGB image, rows bottom-up as OpenGL reads them.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 bytes per pixel
};

/// Renders the scene offscreen at width x height. Needs an X display (VTK here is built with
/// VTK_USE_X only, ../shared/PLATFORM.md trap 3). Throws ProcessingError when the window cannot
/// be created; InputError when the size is out of 16..8192.
RgbImage renderOffscreen(BoneScene& scene, int width, int height);

/// Reads back the current contents of `window` (rendered before the call).
RgbImage grabWindow(vtkRenderWindow* window);

/// Writes an image as PNG via a temporary file and a rename (nothing half-written on failure).
void writePng(const RgbImage& image, const std::filesystem::path& file);

/// Reads a PNG (for tests and baselines); throws InputError on a missing or corrupt file.
RgbImage readPng(const std::filesystem::path& file);

/// True when an X display can be opened (DISPLAY set); rendering needs one here.
bool haveDisplay();

}  // namespace tetdrill::render
