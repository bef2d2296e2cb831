// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/offscreen.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "tetdrill/core/error.h"
#include "tetdrill/render/bone_scene.h"

// Last: Xlib's macros (None, Bool, Status...) must not reach the headers above.
#include <X11/Xlib.h>

#include <chrono>
#include <memory>
#include <thread>

namespace tetdrill::render {

bool haveDisplay() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

RgbImage grabWindow(vtkRenderWindow* window) {
  RgbImage img;
  const int* size = window->GetSize();
  img.width = size[0];
  img.height = size[1];
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  vtkNew<vtkUnsignedCharArray> data;
  // Read the buffer that was just rendered (front when swapped, back otherwise).
  window->GetPixelData(0, 0, img.width - 1, img.height - 1, window->GetDoubleBuffer() ? 0 : 1, data,
                       0);
  if (data->GetNumberOfValues() != static_cast<vtkIdType>(img.rgb.size()))
    throw ProcessingError("render: could not read back the rendered image");
  std::memcpy(img.rgb.data(), data->GetPointer(0), img.rgb.size());
  return img;
}

namespace {

struct DisplayCloser {
  void operator()(Display* d) const {
    if (d != nullptr) XCloseDisplay(d);
  }
};

/// The X connection for one offscreen render, opened with a few retries: under a loaded Xvfb a
/// connection attempt now and then fails (VTK then reports "bad X server connection" and the
/// image is lost), which made render tests flaky.
std::unique_ptr<Display, DisplayCloser> openDisplay() {
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (Display* d = XOpenDisplay(nullptr)) return std::unique_ptr<Display, DisplayCloser>(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(50 * (attempt + 1)));
  }
  const char* name = std::getenv("DISPLAY");
  throw ProcessingError(std::string("render: cannot connect to the X display ") +
                        (name != nullptr ? name : ""));
}

}  // namespace

RgbImage renderOffscreen(BoneScene& scene, int width, int height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw InputError("--size: " + std::to_string(width) + "x" + std::to_string(height) +
                     " is out of range (16..8192 per side)");
  if (!haveDisplay())
    throw ProcessingError(
        "render: no X display (DISPLAY is unset); run under xvfb-run -a -s \"-screen 0 "
        "1280x1024x24\"");
  // Declared before the window so that it is closed after the window is gone.
  const std::unique_ptr<Display, DisplayCloser> display = openDisplay();
  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(display.get());
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(width, height);
  window->AddRenderer(scene.renderer());
  window->Render();
  window->Render();  // the first frame after creating the context can come back blank
  RgbImage img;
  img.width = width;
  img.height = height;
  img.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  vtkNew<vtkUnsignedCharArray> data;
  window->GetPixelData(0, 0, width - 1, height - 1, 0, data, 0);
  if (data->GetNumberOfValues() != static_cast<vtkIdType>(img.rgb.size())) {
    window->RemoveRenderer(scene.renderer());
    throw ProcessingError("render: could not read back the offscreen image");
  }
  std::memcpy(img.rgb.data(), data->GetPointer(0), img.rgb.size());
  window->RemoveRenderer(scene.renderer());
  window->Finalize();
  return img;
}

void writePng(const RgbImage& image, const std::filesystem::path& file) {
  if (image.width <= 0 || image.height <= 0) throw ProcessingError("png: empty image");
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::memcpy(data->GetScalarPointer(), image.rgb.data(), image.rgb.size());
  const std::filesystem::path tmp = file.string() + ".tmp-tetdrill";
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.string().c_str());
  writer->SetInputData(data);
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(tmp, ec) ||
      std::filesystem::file_size(tmp, ec) == 0) {
    std::filesystem::remove(tmp, ec);
    throw InputError(file.string() + ": cannot write PNG");
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(file.string() + ": cannot write PNG (" + ec.message() + ")");
  }
}

RgbImage readPng(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(file.string() + ": no such file");
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(file.string().c_str()))
    throw InputError(file.string() + ": not a PNG file");
  reader->SetFileName(file.string().c_str());
  reader->Update();
  vtkImageData* d = reader->GetOutput();
  int dims[3];
  d->GetDimensions(dims);
  const int nc = d->GetNumberOfScalarComponents();
  if (dims[0] <= 0 || dims[1] <= 0 || nc < 3 || d->GetScalarType() != VTK_UNSIGNED_CHAR)
    throw InputError(file.string() + ": unsupported PNG (expected 8-bit RGB)");
  RgbImage img;
  img.width = dims[0];
  img.height = dims[1];
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  const auto* src = static_cast<const std::uint8_t*>(d->GetScalarPointer());
  for (std::size_t i = 0; i < static_cast<std::size_t>(img.width) * img.height; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = src[nc * i + c];
  return img;
}

}  // namespace tetdrill::render
